# Stable-Baselines3's agents and ours on one Gymnasium task (README: standard tasks):
#   nfac-campaign campaign=gym env=gym env.id=Pendulum-v1
#   nfac-campaign campaign=gym env=gym env.id=InvertedPendulum-v5 campaign.agents=[ppo,sac]
# env= names the task; without it the campaign's world is gym, which needs env.id. Each SB3 seed
# trains to `episodes` episodes with rl-baselines3-zoo's hyperparameters (conf/zoo/).
name: gym
preset: default
seed: 0
seeds: 4
agents: [sac, td3, ppo, cacla, random]
worlds: [gym]
episodes:
  gym: 100
chunk_size: 2
