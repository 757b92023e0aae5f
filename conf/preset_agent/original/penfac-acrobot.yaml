# PeNFAC has no ESANN-era original; preset=original gives it what every agent of the original
# code shares: the world's control period and gamma per decision (docs/fidelity.md).
decision_each: 14  # every agent of a world shares it (preset_agent/original/nfac-acrobot.yaml)
discount: per_decision
