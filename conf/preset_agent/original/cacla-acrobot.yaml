# CACLA on Acrobot as the original code ran it: the CACLA switches, plus the values of the
# original's CACLA Acrobot config (base-cacla-on.ini), except the control period, which every
# agent of a world shares (NFAC's; the config's 1 is the old 100 Hz default).
defaults:
  - original/cacla@_here_
  - _self_
decision_each: 20
gamma: 0.99  # per decision
alpha_actor: 0.05  # divided by the number of weights (alpha_per_connection)
alpha_critic: 0.05
critic_hidden: 20
standard_score: true
time_input: true
lecun: true  # measured: 5 of 8 runs at the goal within 100 episodes, against 0 of 8 without
