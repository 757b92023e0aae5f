# CACLA as the original code ran it (both worlds; docs/fidelity.md gives the evidence per line).
discount: per_decision  # the bootstrap uses gamma per decision
alpha_per_connection: true  # SGD rate alpha / number of weights; FANN halves the actor error
clip_derivative: true  # FANN's incremental training clips tanh values to +-0.98 too
epsilon: 0.1  # hard-coded for CACLA
