# The random baseline shares the control period of the agents it is compared with, as the
# original's random agent read it from the same config.
decision_each: 2
