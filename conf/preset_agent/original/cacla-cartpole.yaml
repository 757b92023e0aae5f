# CACLA on Cartpole as the original code ran it: the CACLA switches, plus the values of the
# original's CACLA Cartpole config (cp-cacla-on.ini), except the control period, which every
# agent of a world shares (NFAC's).
defaults:
  - original/cacla@_here_
  - _self_
decision_each: 2
gamma: 0.99  # per decision
sigma: 0.3
alpha_actor: 0.01  # divided by the number of weights (alpha_per_connection)
alpha_critic: 0.01
critic_hidden: 20
variance: true  # CACLA+Var
