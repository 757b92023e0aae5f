# CACLA (Van Hasselt & Wiering 2007), online. Unpublished meta-parameters: tune with nfac-tune.
name: cacla
gamma: 0.99
decision_each: 1
actor_hidden: 5
critic_hidden: 25
epsilon: 0.1
sigma: 0.3
alpha_actor: 0.01
alpha_critic: 0.01
variance: false
beta: 0.001
