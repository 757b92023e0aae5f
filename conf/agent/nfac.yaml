# Neural Fitted Actor-Critic (DESIGN section 5). Unpublished meta-parameters: tune with nfac-tune.
name: nfac
gamma: 0.99
decision_each: 1
actor_hidden: 5
critic_hidden: 25
epsilon: 0.05
sigma: 0.3
actor_on_nonpositive: true
critic_from_scratch: true
fitted_iterations: 30
iteration_tolerance: 1.0e-4
actor_tolerance: 1.0e-6
critic_tolerance: 1.0e-6
actor_epochs: 5000
critic_epochs: 10000
error_function: squared
