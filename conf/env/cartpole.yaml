# Cartpole balance (README: the worlds). The settings are in nfac/config/settings.py (EnvConfig);
# exploration is the world's own, as in the paper (envs/tasks.py; tests/test_configs.py).
defaults:
  - schema
  - _self_

name: cartpole
exploration: gaussian
