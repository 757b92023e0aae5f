# Uniform random actions: the baseline curve, each held for decision_each physics steps (the
# original's random agent shared the control period of the agents it was compared with).
# Its settings are in nfac/config/settings.py (RandomConfig).
defaults:
  - random_schema
  - _self_
