# Stable-Baselines3's SAC, one model per seed. Every setting is in nfac/config/settings.py
# (SacConfig, Sb3Config); a setting left null takes rl-baselines3-zoo's value for the world
# (conf/zoo/sac.yaml), else SB3's default. `nfac-train --cfg job agent=sac` shows them.
defaults:
  - sac_schema
  - _self_
