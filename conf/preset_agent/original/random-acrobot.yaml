# The random baseline shares the control period of the agents it is compared with, as the
# original's random agent read it from the same config.
decision_each: 14  # measured: the paper's random curve (median below 500 at ~660) needs 12-15 here;
# at 14 ours drops below 500 at 590 (1.4e-3 goals/episode), and NFAC reached the goal in 7 of 8
# runs within 150 episodes (benchmarks/RESULTS.md)
