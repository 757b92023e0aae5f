# A quick look at Figure 2: the same agents and worlds, fewer runs and episodes, and NFAC's
# fits capped (the paper's caps are 5000 actor / 10000 critic epochs and 30 fitted
# iterations). Sized to finish in about 15 minutes on 2 cores; the curves keep their shape but
# are not the paper's numbers. Tuned configs are used where they exist; the caps below win.
name: quick
seed: 0
seeds: 10
agents: [nfac, cacla, random]
worlds: [acrobot, cartpole]
episodes:
  acrobot: 200
  cartpole: 400
chunk_size: 4  # seeds per population chunk (one worker job); fixed once a campaign starts
overrides:
  nfac:
    agent:
      actor_epochs: 500
      critic_epochs: 500
      fitted_iterations: 10
