# Figure 2 at the paper's scale, on tuned settings: "150 different runs after meta-parameters
# optimization for each algorithm (the number of hidden units for the policy is the same: 5)".
# Each learner uses the winner of its study (make studies; docs/tuning.md), re-evaluated on fresh
# seeds and exported to sweeps/tuned/<agent>-<world>.yaml; the campaign refuses to start until
# the four files exist. The fits' caps are meta-parameters like the others: the tuned files'
# (tuned, or the preset's), never a cap chosen for cost. Seeds 0-149 are disjoint from every
# tuning (10000-10007) and re-evaluation (20000-20015) seed. Grow it on a bigger machine or a
# Dask cluster: campaign.seeds=150 after a smaller start keeps the finished chunks.
name: figure2-tuned
preset: original
seed: 0
seeds: 150
agents: [nfac, cacla, random]
worlds: [acrobot, cartpole]
episodes:
  acrobot: 1000
  cartpole: 3000
chunk_size: 10  # small chunks: each is committed as it finishes (results/figure2-tuned/chunks/)
overrides:
  nfac-acrobot: {tuned: sweeps/tuned/nfac-acrobot.yaml}
  nfac-cartpole: {tuned: sweeps/tuned/nfac-cartpole.yaml}
  cacla-acrobot: {tuned: sweeps/tuned/cacla-acrobot.yaml}
  cacla-cartpole: {tuned: sweeps/tuned/cacla-cartpole.yaml}
