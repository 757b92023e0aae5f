# Stable-Baselines3's TD3, one model per seed. Every setting is in nfac/config/settings.py
# (Td3Config, Sb3Config); a setting left null takes rl-baselines3-zoo's value for the world
# (conf/zoo/td3.yaml), else SB3's default. `nfac-train --cfg job agent=td3` shows them.
defaults:
  - td3_schema
  - _self_
