# Any Gymnasium task with Box observations and Box actions (README: standard tasks):
#   nfac-train env=gym env.id=Pendulum-v1 agent=nfac
# The task's measure, direction, episode limit and solved threshold are in envs/gym_tasks.py;
# the settings are in nfac/config/settings.py (EnvConfig). Agents act in [-1, 1], scaled to the
# task's action bounds; exploration is Gaussian unless env.exploration says otherwise.
defaults:
  - schema
  - _self_

name: gym
id: ""  # required: env.id=<Gymnasium id>
exploration: gaussian
