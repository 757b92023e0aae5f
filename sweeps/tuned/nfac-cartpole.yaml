# nfac on cartpole (preset=original), tuned by nfac-tune (2026-12-24T03:33:36+00:00).
# score: mean over episodes of the quartile and median curves of best-so-far steps, higher is better.
# versions: nfac-platform 0.1.0, optuna 5.1.0, torch 2.13.0+cpu, mujoco 4.0.1, python 3.11.7; git 3c7d580fb6d9288c8093a0df6e14e22d5278e1f7 (dirty).
# use: nfac-train env=cartpole agent=nfac preset=original tuned=<this file> (its agent settings replace the defaults; the manifest records the file's hash).
tuned_for: {agent: nfac, env: cartpole, preset: original}
provenance:
  study: nfac-cartpole
  storage: journal:nfac-cartpole.log
  trial: 61
  trials: 60
  baseline: false
  episodes: 1000
  tuning_score: 442.173
  tuning_seeds: [10000, 10007]
  fresh_score: 434.30558333333335
  fresh_seeds: [20000, 20015]
agent: {gamma: 0.9753763259883526, decision_each: 2, critic_hidden: 50, sigma: 0.13624573031923093, discount: per_step,
  lecun: false, actor_on_nonpositive: false, critic_from_scratch: true, fitted_iterations: 9, actor_tolerance: 3.627820637094795e-07,
  critic_tolerance: 1.5025061636361709e-05, actor_epochs: 167, critic_epochs: 215}
