# CACLA on Cartpole as the original code ran it: the CACLA switches, plus the values of the
# original's CACLA Cartpole config (cp-cacla-on.ini), except the control period, which every
# agent of a world shares (NFAC's), and the rates (chosen by measurement, below).
defaults:
  - original/cacla@_here_
  - _self_
decision_each: 2
gamma: 0.99  # per decision
sigma: 0.3
# alpha / number of weights (alpha_per_connection). Measured, 8 seeds x 300 episodes: the
# example config's 0.01 left the median best-so-far at 64.5 (random: 62.5), 1.0 took it to 153.5
alpha_actor: 1.0
alpha_critic: 1.0
critic_hidden: 20
variance: true  # CACLA+Var
