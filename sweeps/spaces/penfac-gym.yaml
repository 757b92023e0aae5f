# penfac on a Gymnasium task (nfac-tune agent=penfac env=gym env.id=Pendulum-v1): the same space as
# sweeps/spaces/penfac-cartpole.yaml, whose Gaussian exploration is a task's too.
# Types: float | int | categorical; ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}  # per step or per decision: see discount
decision_each: {type: int, low: 1, high: 40, log: true}  # control period (physics steps)
critic_hidden: {type: int, low: 5, high: 50, step: 5}
sigma: {type: float, low: 0.05, high: 1.0, log: true}  # Gaussian exploration, truncated to [-1, 1]
lam: {type: float, low: 0.0, high: 1.0}  # lambda-returns and GAE
batch_episodes: {type: int, low: 1, high: 20, log: true}  # episodes per update
fitted_iterations: {type: int, low: 1, high: 40}
actor_steps: {type: int, low: 5, high: 200, log: true}  # Adam steps of the actor per update
alpha_actor: {type: float, low: 1.0e-5, high: 1.0e-1, log: true}
alpha_critic: {type: float, low: 1.0e-4, high: 1.0e-1, log: true}
beta_target: {type: float, low: 0.003, high: 0.3, log: true}  # the penalty's target distance
trust_region: {type: categorical, choices: [true, false]}
