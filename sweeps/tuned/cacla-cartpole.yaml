# cacla on cartpole (preset=original), tuned by nfac-tune (2026-12-20T14:10:16+00:00).
# score: mean over episodes of the quartile and median curves of best-so-far steps, higher is better.
# versions: nfac-platform 0.1.0, optuna 5.1.0, torch 2.13.0+cpu, mujoco 4.0.1, python 3.11.7; git 29b22e023e3c03997956dfd1c2b3b27015d4ea77 (dirty).
# use: nfac-train env=cartpole agent=cacla preset=original tuned=<this file> (its agent settings replace the defaults; the manifest records the file's hash).
tuned_for: {agent: cacla, env: cartpole, preset: original}
provenance:
  study: cacla-cartpole
  storage: journal:cacla-cartpole.log
  trial: 71
  trials: 80
  baseline: false
  episodes: 2000
  tuning_score: 447.9683333333333
  tuning_seeds: [10000, 10007]
  fresh_score: 438.6702916666667
  fresh_seeds: [20000, 20015]
agent: {gamma: 0.9187501367471009, decision_each: 1, critic_hidden: 15, sigma: 0.4645546151056859, discount: per_decision,
  standard_score: false, alpha_actor: 6.2554921895171445, alpha_critic: 1.237131174809845, variance: true}
