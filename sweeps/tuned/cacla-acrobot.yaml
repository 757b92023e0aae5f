# cacla on acrobot (preset=original), tuned by nfac-tune (2026-12-24T02:37:22+00:00).
# score: mean over episodes of the quartile and median curves of best-so-far steps, lower is better.
# versions: nfac-platform 0.1.0, optuna 5.1.0, torch 2.13.0+cpu, mujoco 4.0.1, python 3.11.7; git 3c7d580fb6d9288c8093a0df6e14e22d5278e1f7 (dirty).
# use: nfac-train env=acrobot agent=cacla preset=original tuned=<this file> (its agent settings replace the defaults; the manifest records the file's hash).
tuned_for: {agent: cacla, env: acrobot, preset: original}
provenance:
  study: cacla-acrobot
  storage: journal:cacla-acrobot.log
  trial: 70
  trials: 80
  baseline: false
  episodes: 1000
  tuning_score: 283.28183333333334
  tuning_seeds: [10000, 10007]
  fresh_score: 298.8915
  fresh_seeds: [20000, 20015]
agent: {gamma: 0.8593983014277943, decision_each: 37, critic_hidden: 20, epsilon: 0.3829582034852544,
  discount: per_step, standard_score: false, alpha_actor: 0.011192844947512874, alpha_critic: 1.9140150804050338,
  variance: false}
