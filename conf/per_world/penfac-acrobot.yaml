# Per-world defaults (keys land in `agent`; the preset and a tuned file win over these).
# The control period: one decision every 20 physics steps (0.2 s), for every agent on Acrobot,
# random included. Measured (benchmarks/RESULTS.md): NFAC with the other defaults reached the
# goal in 7 of 8 runs within 40 episodes at 20, in none of 16 within 300 at 1.
decision_each: 20
