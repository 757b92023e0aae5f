"""The original code's switches (docs/fidelity.md), each on a hand-computed example, and the
engine's promise for every one of them: a seed alone equals the same seed inside a population."""

import math

import numpy as np
import pytest
import torch

from envs.batched import Step
from nfac.config import agent_config, compose
from nfac.engine.agents.common import AgentSpec
from nfac.engine.agents.nfac import NFAC
from nfac.engine.explore import explorer
from nfac.engine.fit import Fitting
from nfac.engine.inputs import Inputs
from nfac.engine.nets import MLP
from nfac.engine.population import PopulationRun
from nfac.engine.rprop import RpropState, fann_irprop_minus
from tests.conftest import same_results, train_config

# --- discount over a repeat -----------------------------------------------------------------


@pytest.mark.parametrize("discount,expected", [("per_step", 0.9**3), ("per_decision", 0.9)])
def test_a_three_step_repeat_stores_the_discounted_sum_and_the_chosen_bootstrap(discount, expected):
    run = PopulationRun(
        train_config("nfac", "acrobot", decision_each=3, gamma=0.9, discount=discount)
    )
    rewards = iter([1.0, 2.0, 4.0])
    real_step = run.worlds.step

    def step(actions, idx):  # the world's own step, with known rewards
        out = real_step(actions, idx)
        return Step(out.obs, np.array([next(rewards)]), out.terminated, out.truncated)

    run.worlds.step = step
    run._decide(target=1)
    buffer = run.agent.buffer
    assert buffer.length[0] == 1
    assert buffer.r[0, 0, 0] == pytest.approx(1 + 0.9 * 2 + 0.81 * 4)  # both: the repeat's sum
    assert buffer.discount[0, 0, 0] == pytest.approx(expected)


# --- FANN's iRprop- ---------------------------------------------------------------------------


def test_fann_rprop_moves_by_plus_step_on_a_sign_change_and_floors_the_step():
    theta = torch.tensor([[0.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
    # previous gradients and steps: same sign, sign change, sign change with a tiny step, zero
    state = RpropState(
        torch.tensor([[0.1, 0.1, 1e-6, 0.1]], dtype=torch.float64),
        torch.tensor([[1.0, 1.0, 1.0, 0.0]], dtype=torch.float64),
    )
    grad = torch.tensor([[2.0, -2.0, -2.0, -3.0]], dtype=torch.float64)
    fann_irprop_minus(theta, grad, state)
    # same sign: step 0.1 * 1.2, grad > 0 -> down; sign change: step 0.1 * 0.5 and still +step;
    # tiny step floored at 1e-4 first, then halved; zero previous gradient: grows, grad < 0 -> up
    torch.testing.assert_close(state.step, torch.tensor([[0.12, 0.05, 5e-5, 0.12]]).double())
    torch.testing.assert_close(theta, torch.tensor([[-0.12, 0.05, 5e-5, 0.12]]).double())
    torch.testing.assert_close(state.prev_grad, torch.tensor([[2.0, 0.0, 0.0, -3.0]]).double())


def test_fann_rprop_clips_weights_at_1500():
    theta = torch.tensor([[1499.99]], dtype=torch.float64)
    state = RpropState(torch.tensor([[40.0]]).double(), torch.tensor([[-1.0]]).double())
    fann_irprop_minus(theta, torch.tensor([[-1.0]]).double(), state)
    assert theta.item() == 1500.0


# --- FANN's convergence bookkeeping ---------------------------------------------------------


def actor_fit(fann: bool, tolerance=1e-9, epochs=5):
    net = MLP(2, 3, 1, squash_output=True)
    fit = Fitting(net, 1, 4, tolerance, epochs, fann_convergence=fann)
    theta = torch.zeros(1, net.size, dtype=torch.float64)  # output tanh(0) = 0 everywhere
    x = torch.ones(1, 4, 2, dtype=torch.float64)
    y = torch.full((1, 4, 1), 0.5, dtype=torch.float64)
    fit.start(np.array([0]), x, y, torch.ones(1, 4, 1, dtype=torch.float64), np.array([4]))
    return fit, theta


@pytest.mark.parametrize("fann,mse", [(False, 0.25), (True, 0.0625)])
def test_the_actor_mse_is_on_halved_errors_as_fann_computes_it(fann, mse):
    fit, theta = actor_fit(fann)
    fit.epoch(theta)
    assert fit.mse[0] == pytest.approx(mse)  # the first epoch's error is at the zero weights


@pytest.mark.parametrize("fann,epochs", [(False, 1), (True, 3)])
def test_fann_checks_the_below_tolerance_stop_from_the_third_epoch(fann, epochs):
    fit, theta = actor_fit(fann, tolerance=1.0)  # every MSE is below it
    n = 0
    while fit.active[0] or n == 0:
        fit.epoch(theta)
        n += 1
    assert fit.epochs[0] == epochs


@pytest.mark.parametrize("fann,epochs", [(False, 5), (True, 6)])
def test_fann_runs_one_epoch_past_the_cap(fann, epochs):
    fit, theta = actor_fit(fann, tolerance=0.0, epochs=5)
    while fit.active[0] or fit.epochs[0] == 0:
        fit.epoch(theta)
    assert fit.epochs[0] == epochs


# --- the actor's Rprop state across episodes ------------------------------------------------


@pytest.mark.parametrize("keep", [False, True])
def test_the_actor_rprop_state_is_carried_into_the_next_fit_only_when_asked(keep):
    fit, theta = actor_fit(False, epochs=7)
    while fit.active[0] or fit.epochs[0] == 0:
        fit.epoch(theta)
    ended = fit.rprop.step[0].clone()
    assert not torch.allclose(ended, torch.full_like(ended, 0.1))
    x = torch.ones(1, 4, 2, dtype=torch.float64)
    y = torch.full((1, 4, 1), -0.5, dtype=torch.float64)
    mask = torch.ones(1, 4, 1, dtype=torch.float64)
    fit.start(np.array([0]), x, y, mask, np.array([4]), keep_rprop=keep)
    expected = ended if keep else torch.full_like(ended, 0.1)
    torch.testing.assert_close(fit.rprop.step[0], expected)


def test_nfac_with_persist_keeps_the_actor_state_across_two_episodes():
    run = PopulationRun(
        train_config("nfac", "acrobot", persist_actor_rprop=True, decision_each=20, actor_epochs=30)
    )
    run.run(until=1)
    after_first = run.agent.actor_fit.rprop.step[0].clone()
    assert not torch.allclose(after_first, torch.full_like(after_first, 0.1))
    # the second episode's actor fit starts from the first one's state: capture it at start
    starts = []
    original_start = run.agent.actor_fit.start

    def spy(*args, **kw):
        original_start(*args, **kw)
        starts.append(run.agent.actor_fit.rprop.step[0].clone())

    run.agent.actor_fit.start = spy
    run.run(until=2)
    torch.testing.assert_close(starts[0], after_first)


# --- derivative clipping and LeCun units ----------------------------------------------------


def test_clipped_derivatives_keep_a_saturated_unit_learning():
    x = torch.tensor([[[1.0]]], dtype=torch.float64)
    theta = torch.tensor([[50.0, 0.0, 10.0, 0.0]], dtype=torch.float64)  # saturated everywhere

    def grad(net):
        return net.gradient(theta, x, lambda y: y - 0.0)

    exact = grad(MLP(1, 1, 1, squash_output=True))
    clipped = grad(MLP(1, 1, 1, squash_output=True, clip_derivative=True))
    # output: 1 - 0.98^2 instead of ~0; hidden: 0.5 (1 - 0.98^2) instead of ~0
    y = math.tanh(10 * math.tanh(25) + 0)
    d_out = y * (1 - 0.98**2)
    assert exact.abs().max() < 1e-6
    torch.testing.assert_close(clipped[0, 3], torch.tensor(d_out).double())  # output bias
    torch.testing.assert_close(
        clipped[0, 1], torch.tensor(d_out * 10 * 0.5 * (1 - 0.98**2)).double()
    )


def test_lecun_units_are_sqrt3_tanh_and_the_gradient_matches_autograd():
    net = MLP(3, 4, 1, squash_output=False, lecun=True)
    rng = np.random.default_rng(0)
    theta = net.init_lecun(rng)[None].clone()
    x = torch.from_numpy(rng.normal(size=(1, 5, 3)))
    w1, b1, w2, b2 = (t.clone().requires_grad_() for t in net.unpack(theta))
    h = math.sqrt(3) * torch.tanh(math.atanh(1 / math.sqrt(3)) * (x @ w1 + b1))
    y = h @ w2 + b2
    torch.testing.assert_close(net.output(theta, x), y.detach())
    (0.5 * (y * y).sum()).backward()
    want = torch.cat([g.grad.reshape(-1) for g in (w1, b1, w2, b2)])
    torch.testing.assert_close(net.gradient(theta, x, lambda out: out)[0], want)


def test_lecun_init_draws_normal_weights_of_std_sqrt_fan_in_over_2():
    net = MLP(4, 500, 1, squash_output=True, lecun=True)
    theta = net.init_lecun(np.random.default_rng(1))
    w1, b1, w2, _ = net.unpack(theta[None])
    assert float(torch.cat([w1.flatten(), b1.flatten()]).std()) == pytest.approx(
        math.sqrt(5) / 2, rel=0.03
    )
    assert float(w2.std()) == pytest.approx(math.sqrt(501) / 2, rel=0.1)


# --- critic selection -----------------------------------------------------------------------


def test_best_selection_restores_the_lowest_error_iterate():
    cfg = agent_config("nfac", critic_selection="best", iteration_tolerance=0.0)
    rngs = [np.random.default_rng(0)]
    agent = NFAC(cfg, AgentSpec(4, 10, explorer("epsilon_greedy", 0.05, 0.3), rngs, rngs))
    idx = np.array([0])
    agent.best_error[:] = np.inf
    for k, error in enumerate([0.5, 0.3, 0.4]):  # three fitted iterations
        agent.iteration[idx] = k + 1
        agent.theta_critic[0] = float(k)
        assert not agent._keep_best(idx, np.array([error]))[0]
    assert agent.non_improving[0] == 1
    agent._stop(idx)
    assert (agent.theta_critic[0] == 1.0).all()  # the second iterate, error 0.3
    assert agent.iteration_error[0] == 0.3


def test_best_selection_stops_after_more_than_10_non_improving_iterations_or_below_tolerance():
    cfg = agent_config("nfac", critic_selection="best", iteration_tolerance=1e-4)
    rngs = [np.random.default_rng(0)]
    agent = NFAC(cfg, AgentSpec(4, 10, explorer("epsilon_greedy", 0.05, 0.3), rngs, rngs))
    idx = np.array([0])
    stops = []
    for k, error in enumerate([0.1] + [0.2] * 11):
        agent.iteration[idx] = k + 1
        stops.append(bool(agent._keep_best(idx, np.array([error]))[0]))
    assert stops == [False] * 11 + [True]  # the 11th non-improving iteration stops it
    agent.best_error[:], agent.non_improving[:] = np.inf, 0
    below = []
    for k in range(3):
        agent.iteration[idx] = k + 1
        below.append(bool(agent._keep_best(idx, np.array([1e-5]))[0]))
    assert below == [False, False, True]  # below the tolerance, from the third iteration


# --- CACLA and inputs ------------------------------------------------------------------------


def test_cacla_per_connection_rates_divide_by_the_weights_and_halve_the_actor():
    run = PopulationRun(
        train_config("cacla", "acrobot", alpha_per_connection=True, alpha_actor=0.31)
    )
    agent = run.agent
    assert agent.actor.size == 31 and agent.critic.size == 151
    assert agent.alpha_actor == pytest.approx(0.31 / 62)
    assert agent.alpha_critic == pytest.approx(0.01 / 151)


def test_inputs_are_z_scored_by_each_agents_running_statistics_and_get_the_time():
    inputs = Inputs(2, 1, standard_score=True, time_input=True)
    first = inputs.see(np.array([0, 1]), np.array([[1.0], [5.0]]), np.array([0, 0]))
    np.testing.assert_allclose(first, [[0.0, 0.0], [0.0, 0.0]])  # one sample: mean, no spread
    x = inputs.see(np.array([0]), np.array([[3.0]]), np.array([250]))
    np.testing.assert_allclose(x, [[1.0, 0.5]])  # mean 2, std 1; half the episode
    assert inputs.mean[1, 0] == 5.0  # agent 1 saw nothing new


def test_a_transitions_input_s_is_the_previous_transitions_s2():
    run = PopulationRun(train_config("cacla", "acrobot", standard_score=True, time_input=True))
    seen = []
    run.agent.observe = lambda idx, s, u, a, r, d, s2, ab: seen.append((s.copy(), s2.copy()))
    for _ in range(3):
        run._decide(target=1)
    for (_, s2), (s, _) in zip(seen[:-1], seen[1:], strict=True):
        np.testing.assert_array_equal(s, s2)
    assert seen[2][0][0, -1] == pytest.approx(2 / 500)  # time input after two steps


# --- the preset and independence ------------------------------------------------------------

SWITCHES = [
    {},
    {"agent.discount": "per_step"},
    {"agent.actor_on_nonpositive": "true"},
    {"agent.fann_convergence": "false"},
    {"agent.persist_actor_rprop": "false"},
    {"agent.rprop": "irprop-"},
    {"agent.error_function": "squared"},
    {"agent.clip_derivative": "false"},
    {"agent.lecun": "true"},
    {"agent.critic_selection": "last"},
]
FAST = ["agent.actor_epochs=60", "agent.critic_epochs=60", "agent.fitted_iterations=4"]


@pytest.mark.parametrize("switch", SWITCHES, ids=lambda s: ",".join(s) or "preset")
def test_every_switch_keeps_a_seed_alone_equal_to_it_inside_a_population(switch):
    world = "cartpole" if switch.get("agent.lecun") else "acrobot"
    flips = [f"{k}={v}" for k, v in switch.items()]
    base = ["preset=original", "episodes=3", "progress=false", "agent.decision_each=10", *FAST]
    together = PopulationRun(compose("nfac", world, *base, "seed=5", "population=4", *flips))
    alone = PopulationRun(compose("nfac", world, *base, "seed=7", "population=1", *flips))
    df = together.run()
    same_results(df[df.seed == 7], alone.run())
    torch.testing.assert_close(together.agent.theta_actor[2], alone.agent.theta_actor[0])
    torch.testing.assert_close(together.agent.theta_critic[2], alone.agent.theta_critic[0])


@pytest.mark.parametrize(
    "switch", [{}, {"agent.standard_score": "true", "agent.time_input": "true"}]
)
def test_cacla_switches_keep_a_seed_alone_equal_to_it_inside_a_population(switch):
    flips = [f"{k}={v}" for k, v in switch.items()]
    base = ["preset=original", "episodes=3", "progress=false", *flips]
    together = PopulationRun(compose("cacla", "cartpole", *base, "seed=5", "population=4"))
    alone = PopulationRun(compose("cacla", "cartpole", *base, "seed=7", "population=1"))
    df = together.run()
    same_results(df[df.seed == 7], alone.run())


def test_the_original_preset_sets_every_switch_and_default_keeps_todays_behaviour():
    original = compose("nfac", "acrobot", "preset=original").agent
    default = compose("nfac", "acrobot").agent
    assert compose("nfac", "acrobot", "preset=original").preset == "original"
    for name, value in {
        "discount": "per_decision",
        "actor_on_nonpositive": False,
        "rprop": "fann",
        "fann_convergence": True,
        "error_function": "tanh",
        "clip_derivative": True,
        "persist_actor_rprop": True,
        "critic_selection": "best",
        "actor_tolerance": 1e-4,
        "critic_tolerance": 1e-4,
    }.items():
        assert getattr(original, name) == value, name
        assert getattr(default, name) != value, name
    cacla = compose("cacla", "acrobot", "preset=original").agent
    assert cacla.alpha_per_connection and cacla.discount == "per_decision"
