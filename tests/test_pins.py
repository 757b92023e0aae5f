"""Pins for the one-line bugs that matter and that the other tests let through (found by mutating
the engine, the worlds' rules and the key numbers): each test fails under such a mutation."""

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
import torch

from analysis.figures import figure2
from analysis.load import check_frame
from envs import MAX_STEPS, BatchedWorlds
from nfac.config import EnvConfig, TrainConfig, agent_config
from nfac.engine.agents.cacla import CACLA
from nfac.engine.agents.common import AgentSpec
from nfac.engine.agents.nfac import NFAC
from nfac.engine.explore import explorer
from nfac.engine.fit import SATURATION, Fitting, error_signal
from nfac.engine.nets import MLP
from nfac.engine.population import PopulationRun
from nfac.engine.rprop import STEP_INIT
from tests.helpers.synthetic import first_success_steps, run_frame

GAMMA, C = 0.9, 0.5


# --- the loop: the world's flags become the agent's absorbing flag --------------------------------


def recorded_absorbing(world: str) -> tuple[list[np.ndarray], pd.DataFrame]:
    """Every absorbing flag the loop gives the agent, for 3 random agents' 2 episodes each."""
    cfg = TrainConfig(EnvConfig(world), agent_config("random"), 0, 3, 2, progress=False)
    run = PopulationRun(cfg)
    seen, observe = [], run.agent.observe

    def record(idx, s, u, a, r, discount, s2, absorbing):
        seen.append(np.array(absorbing, dtype=bool))
        observe(idx, s, u, a, r, discount, s2, absorbing)

    run.agent.observe = record
    return seen, run.run()


def test_the_500_step_limit_is_not_absorbing():
    seen, df = recorded_absorbing("acrobot")  # random agents never reach the goal
    assert (df.steps == MAX_STEPS).all() and not df.goal.any()
    assert sum(len(s) for s in seen) == 3 * 2 * MAX_STEPS
    assert not np.concatenate(seen).any()


def test_a_fall_is_absorbing():
    seen, df = recorded_absorbing("cartpole")  # random agents drop the pole within 500 steps
    assert (df.steps < MAX_STEPS).all()
    assert np.concatenate(seen).sum() == len(df)  # exactly one absorbing step per episode


# --- NFAC's update: the delta > 0 boundary, the absorbing mask, Rprop, the stopping rules ---------


def one_agent() -> AgentSpec:
    """One agent seeing 4 inputs, episodes of up to 10 decisions, greedy (no exploration)."""
    return AgentSpec(
        4,
        10,
        explorer("epsilon_greedy", 0.0, 0.3),
        [np.random.default_rng(0)],
        [np.random.default_rng(1)],
    )


def nfac_with_episode(rewards, absorbing, **kw) -> tuple[NFAC, np.ndarray, np.ndarray]:
    cfg = agent_config("nfac", gamma=GAMMA, **kw)
    agent = NFAC(cfg, one_agent())
    agent.theta_critic.zero_()
    agent.critic.unpack(agent.theta_critic)[3].fill_(C)  # V = C everywhere
    n = len(rewards)
    u, a = np.linspace(-0.5, 0.5, n), np.linspace(0.9, -0.9, n)
    for t in range(n):
        s = np.full((1, 4), t / 10)
        agent.observe(
            np.array([0]),
            s,
            u[t : t + 1],
            a[t : t + 1],
            np.array([rewards[t]]),
            np.array([GAMMA]),
            s + 1,
            np.array([absorbing[t]]),
        )
    return agent, u, a


def test_actor_targets_at_delta_zero_and_with_the_absorbing_mask():
    # deltas: 0.5 - 0.5 = 0 exactly (absorbing: not > 0, so u); 0.2 - 0.5 < 0 (absorbing; it
    # would be 0.2 + 0.45 - 0.5 > 0 if the mask were ignored, so u); 0.1 + 0.45 - 0.5 > 0 (a)
    agent, u, a = nfac_with_episode([0.5, 0.2, 0.1], [1.0, 1.0, 0.0])
    agent.end_episode(np.array([0]))
    targets = agent.actor_fit.y[0, :3, 0].numpy()
    np.testing.assert_array_equal(targets, [u[0], u[1], a[2]])


def test_actor_targets_use_the_critic_before_its_update():
    """The actor's deltas come from the critic as it was at the episode's end, although the
    critic is then refitted (here toward values that would flip every delta)."""
    agent, u, a = nfac_with_episode(
        [1.0, 1.0, 1.0], [1.0, 1.0, 1.0], actor_epochs=5, critic_epochs=30, fitted_iterations=2
    )
    agent.end_episode(np.array([0]))  # deltas 1 - 0.5 > 0: targets a
    while not len(agent.advance_updates().idx):
        pass
    v = agent.critic.output(agent.theta_critic, torch.full((1, 3, 4), 0.1, dtype=torch.float64))
    assert (v > 0.6).all()  # the critic moved toward 1: its own deltas now differ
    np.testing.assert_array_equal(agent.actor_fit.y[0, :3, 0].numpy(), a)


def test_an_update_ends_and_reports_its_numbers():
    # the torch path: one epoch per call (the compiled kernel runs a whole fit in one call)
    agent, _, _ = nfac_with_episode(
        [0.1, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        actor_epochs=40,
        critic_epochs=40,
        fitted_iterations=3,
        fit_backend="torch",
    )
    agent.end_episode(np.array([0]))
    calls = 0
    while True:
        up, calls = agent.advance_updates(), calls + 1
        if len(up.idx):
            break
    assert list(up.idx) == [0] and not agent.busy[0] and agent.buffer.length[0] == 0
    assert up.fitted_iterations[0] == agent.iteration[0] >= 1
    assert up.critic_error[0] == agent.critic_fit.mse[0] and np.isfinite(up.critic_error[0])
    # the actor's epochs and every critic iteration's: one per call for a lone agent, and the
    # critic's first epoch in the call where the actor's fit ends
    assert up.epochs[0] == agent.epochs[0] == calls + 1
    assert up.epochs[0] >= agent.actor_fit.epochs[0] + agent.critic_fit.epochs[0]


def fitted_iterations(**kw) -> int:
    agent, _, _ = nfac_with_episode(
        [0.1, 0.0, 1.0], [0.0, 0.0, 1.0], actor_epochs=5, critic_epochs=5, **kw
    )
    agent.end_episode(np.array([0]))
    while not len((up := agent.advance_updates()).idx):
        pass
    return int(up.fitted_iterations[0])


def test_fitted_iterations_run_to_their_cap_while_the_error_moves():
    assert fitted_iterations(iteration_tolerance=0.0, fitted_iterations=4) == 4


def test_fitted_iterations_stop_after_two_calm_iterations():
    # iteration 1 has nothing to compare with; 2 and 3 are calm (any change < 1e9): stop at 3
    assert fitted_iterations(iteration_tolerance=1e9, fitted_iterations=10) == 3


def fitting(tolerance: float, max_epochs: int = 1000, error: str = "squared") -> Fitting:
    return Fitting(MLP(4, 5, 1, squash_output=False), 1, 16, tolerance, max_epochs, error)


def data(scale: float = 1.0):
    rng = np.random.default_rng(3)
    x = torch.from_numpy(rng.normal(size=(1, 16, 4)))
    y = torch.from_numpy(rng.normal(size=(1, 16, 1)) * scale)
    return x, y, torch.ones(1, 16, 1, dtype=torch.float64)


def run_fit(fit: Fitting, theta: torch.Tensor) -> int:
    epochs = 0
    while fit.active[0]:
        fit.epoch(theta)
        epochs += 1
    return epochs


def test_a_fit_starts_from_a_fresh_rprop_state():
    fit, theta = (
        fitting(0.0, max_epochs=20),
        torch.full((1, MLP(4, 5, 1, False).size), 0.1, dtype=torch.float64),
    )
    x, y, mask = data()
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    run_fit(fit, theta)
    assert not torch.all(fit.rprop.step == STEP_INIT)  # steps adapted during the fit
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    assert torch.all(fit.rprop.step == STEP_INIT) and torch.all(fit.rprop.prev_grad == 0)


def test_a_fit_stops_after_two_calm_epochs_not_one():
    """With a tolerance far above every change of the MSE (but below the MSE itself), epoch 1
    has nothing to compare with, epochs 2 and 3 are calm: the fit ends at epoch 3."""
    fit, theta = (
        fitting(tolerance=1e3),
        torch.zeros(1, MLP(4, 5, 1, False).size, dtype=torch.float64),
    )
    x, y, mask = data(scale=1e3)  # MSE ~ 1e6: far above the tolerance
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    assert run_fit(fit, theta) == 3 and fit.epochs[0] == 3
    assert fit.mse[0] > 1e3


def test_a_fit_stops_below_its_tolerance_and_at_its_epoch_cap():
    fit, theta = (
        fitting(tolerance=1e9),
        torch.zeros(1, MLP(4, 5, 1, False).size, dtype=torch.float64),
    )
    fit.start(np.array([0]), *data(), np.array([16]))
    assert run_fit(fit, theta) == 1  # MSE below the tolerance at once
    fit, theta = (
        fitting(tolerance=0.0, max_epochs=7),
        torch.zeros(1, MLP(4, 5, 1, False).size, dtype=torch.float64),
    )
    fit.start(np.array([0]), *data(), np.array([16]))
    assert run_fit(fit, theta) == 7


def test_the_tanh_error_function():
    d = torch.tensor([0.5, -0.5, 0.0, 1.5])
    plain = error_signal(d, "tanh", symmetric_output=False)
    np.testing.assert_allclose(plain[:3].numpy(), [np.log(3.0), -np.log(3.0), 0.0])
    assert plain[3] == SATURATION  # |d| >= 1: saturated
    halved = error_signal(d, "tanh", symmetric_output=True)  # tanh outputs: d / 2
    np.testing.assert_allclose(halved[0].item(), np.log(1.25 / 0.75))
    assert error_signal(d, "squared", symmetric_output=True) is d


def test_a_tanh_error_fit_learns():
    fit, theta = (
        fitting(0.0, max_epochs=200, error="tanh"),
        torch.zeros(1, MLP(4, 5, 1, False).size, dtype=torch.float64),
    )
    x, y, mask = data(scale=0.3)
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    fit.epoch(theta)
    first = fit.mse[0]
    run_fit(fit, theta)
    assert fit.mse[0] < 0.6 * first


# --- CACLA+Var ------------------------------------------------------------------------------------


def cacla_step(variance: bool, r: float) -> tuple[CACLA, float, float]:
    cfg = agent_config("cacla", gamma=GAMMA, variance=variance, beta=0.5, alpha_actor=0.01)
    agent = CACLA(cfg, one_agent())
    agent.theta_critic.zero_()
    s = np.full((1, 4), 0.3)
    x = torch.from_numpy(s)[:, None]
    before = agent.actor.output(agent.theta_actor, x).item()
    agent.observe(
        np.array([0]),
        s,
        np.array([before]),
        np.array([0.9]),
        np.array([r]),
        np.array([GAMMA]),
        s,
        np.array([1.0]),
    )
    return agent, before, agent.actor.output(agent.theta_actor, x).item()


def test_cacla_var_tracks_the_variance_and_repeats_large_updates():
    # delta = r - V = 3 (V = 0): var = 0.5 * 1 + 0.5 * 9 = 5; ceil(3 / sqrt 5) = 2 updates
    agent, before, after = cacla_step(True, 3.0)
    assert agent.variance[0] == pytest.approx(5.0)
    plain, _, once = cacla_step(False, 3.0)
    assert plain.variance[0] == 1.0  # plain CACLA leaves it alone
    assert abs(after - 0.9) < abs(once - 0.9) < abs(before - 0.9)  # twice moves further


def test_cacla_var_does_not_move_the_actor_on_a_negative_delta():
    agent, before, after = cacla_step(True, -3.0)
    assert after == before and agent.variance[0] == pytest.approx(5.0)


# --- the worlds' key numbers ----------------------------------------------------------------------


def acrobot_at_height(height: float):
    """Acrobot world 0 placed at rest, straight (q2 = 0), with its tip at ``height``."""
    worlds = BatchedWorlds("acrobot", 1)
    worlds.reset()
    q1 = np.arccos(1 - 2 * height)  # height = (1 - cos q1) / 2 when the links are aligned
    s = worlds.state[0]
    s[worlds._qpos : worlds._qpos + 2] = [q1, 0.0]
    s[worlds._qvel : worlds._qvel + 2] = 0.0
    return worlds.step(np.array([0.0]))


@pytest.mark.parametrize("height,goal", [(0.985, False), (0.9895, False), (0.9905, True)])
def test_the_acrobot_goal_is_a_height_above_0_99(height, goal):
    out = acrobot_at_height(height)
    assert bool(out.terminated[0]) is goal and out.reward[0] == (1.0 if goal else 0.0)


@pytest.mark.parametrize("degrees,fallen", [(92.8, False), (93.3, False), (94.0, True), (95, True)])
def test_the_pole_touches_the_ground_at_93_8_degrees(degrees, fallen):
    """The pole's corner reaches the ground at 93.83 degrees (hinge 0.02 m up, pole 0.2 m long
    and 0.0133 m wide): placed at rest on either side, one step (about 0.4 degrees) decides."""
    worlds = BatchedWorlds("cartpole", 1)
    worlds.reset()
    s = worlds.state[0]
    s[worlds._qpos : worlds._qpos + 2] = [0.0, np.radians(degrees)]
    s[worlds._qvel : worlds._qvel + 2] = 0.0
    out = worlds.step(np.array([0.0]))
    assert bool(out.terminated[0]) is fallen and out.reward[0] == (-1.0 if fallen else 1.0)


def test_the_measures_steps_to_the_goal_and_steps_the_pole_stayed_up():
    acrobot, cartpole = BatchedWorlds("acrobot", 1).task, BatchedWorlds("cartpole", 1).task
    steps, goal = acrobot.measure(
        np.array([37, 500]), np.array([True, False]), np.array([False, True])
    )
    assert steps.tolist() == [37, 500] and goal.tolist() == [True, False]
    # the failing step does not count; 500 steps up is the goal
    steps, goal = cartpole.measure(
        np.array([10, 11, 500]), np.array([True, True, False]), np.array([False, False, True])
    )
    assert steps.tolist() == [9, 10, 500] and goal.tolist() == [False, False, True]


def test_cartpole_pushes_span_the_whole_of_2_5_to_5_newtons():
    worlds = BatchedWorlds("cartpole", 400)
    worlds.seed(list(range(400)))
    x, dx, theta, dtheta = worlds.reset().T
    push = np.abs((0.085 * dx + 0.038 * (dx + 0.1 * np.cos(theta) * dtheta)) / 0.01)
    assert push.min() < 2.55 and push.max() > 4.95
    counts, _ = np.histogram(push, bins=5, range=(2.5, 5.0))
    assert counts.min() > 40  # uniform: about 80 in each fifth


# --- figures draw what they show ------------------------------------------------------------------


def test_figure2_draws_its_curves(tmp_path):
    frames = [
        run_frame("nfac", "acrobot", seed, first_success_steps(60, first, 300, "acrobot"))
        for seed, first in enumerate((10, 20, 30, 40))
    ]
    png = next(p for p in figure2(check_frame(pd.concat(frames)), tmp_path) if p.suffix == ".png")
    image = matplotlib.image.imread(png)[..., :3]
    colored = (image.max(axis=2) - image.min(axis=2)) > 0.25  # not white, grey or black
    assert colored.sum() > 500  # the median line and the quartile band


def test_cacla_reports_the_mean_squared_delta_of_its_episode():
    agent, _, _ = cacla_step(False, 3.0)  # one decision, delta = 3 - V(s) = 3 (V = 0)
    agent.end_episode(np.array([0]))
    up = agent.advance_updates()
    assert up.idx.tolist() == [0] and up.critic_error[0] == pytest.approx(9.0)
    assert agent.sq_delta[0] == 0.0 and agent.decisions[0] == 0  # reset for the next episode
