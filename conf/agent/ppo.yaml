# Stable-Baselines3's PPO, one model per seed. Every setting is in nfac/config/settings.py
# (PpoConfig, Sb3Config); a setting left null takes rl-baselines3-zoo's value for the world
# (conf/zoo/ppo.yaml), else SB3's default. `nfac-train --cfg job agent=ppo` shows them.
defaults:
  - ppo_schema
  - _self_
