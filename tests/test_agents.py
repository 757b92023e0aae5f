"""NFAC's and CACLA's update rules on hand-built data: targets at the delta > 0 boundary, the
absorbing mask, when fitted iterations stop, CACLA+Var, the numbers an update reports."""

import numpy as np
import pytest
import torch

from nfac.config import agent_config, compose
from nfac.engine.agents.cacla import CACLA
from nfac.engine.agents.common import AgentSpec
from nfac.engine.agents.nfac import NFAC
from nfac.engine.agents.random import Random
from nfac.engine.explore import explorer

GAMMA = 0.9
C = 0.5  # the critic is the constant V = C


def make(agent_cls, **kw):
    cfg = agent_config(agent_cls.__name__.lower(), gamma=GAMMA, **kw)
    rngs = [np.random.default_rng(0)]
    spec = AgentSpec(4, 10, explorer("epsilon_greedy", 0.0, 0.3), rngs, [np.random.default_rng(1)])
    agent = agent_cls(cfg, spec)
    constant_critic(agent, C)
    return agent


def constant_critic(agent, value):
    """Zero weights and output bias ``value``: V(s) = value everywhere."""
    agent.theta_critic.zero_()
    agent.critic.unpack(agent.theta_critic)[3].fill_(value)


def hand_built_episode(agent):
    """Three transitions; the last is absorbing. rewards give delta = r + 0.9*0.5*(1-abs) - 0.5."""
    s = np.arange(12, dtype=float).reshape(3, 4) / 10
    r = np.array([0.1, 0.0, 1.0])  # deltas: +0.05, -0.05, +0.5 (absorbing: no bootstrap)
    absorbing = np.array([0.0, 0.0, 1.0])
    u = np.array([0.2, 0.3, -0.1])
    a = np.array([0.9, -0.8, 0.4])
    idx = np.array([0])
    for t in range(3):
        agent.observe(
            idx,
            s[t : t + 1],
            u[t : t + 1],
            a[t : t + 1],
            r[t : t + 1],
            np.array([GAMMA]),
            s[t : t + 1] + 1,
            absorbing[t : t + 1],
        )
    return u, a


def test_nfac_actor_targets_use_the_critic_before_its_update():
    agent = make(NFAC)
    u, a = hand_built_episode(agent)
    agent.end_episode(np.array([0]))
    targets = agent.actor_fit.y[0, :3, 0].numpy()
    np.testing.assert_array_equal(targets, [a[0], u[1], a[2]])  # a where delta > 0, else u
    np.testing.assert_array_equal(agent.actor_fit.mask[0, :4, 0].numpy(), [1, 1, 1, 0])


def test_nfac_switch_drops_nonpositive_delta_samples():
    agent = make(NFAC, actor_on_nonpositive=False)
    hand_built_episode(agent)
    agent.end_episode(np.array([0]))
    np.testing.assert_array_equal(agent.actor_fit.mask[0, :3, 0].numpy(), [1, 0, 1])
    assert agent.actor_fit.size[0] == 2


def test_nfac_critic_targets_bootstrap_on_truncation_not_on_absorbing():
    agent = make(NFAC, critic_from_scratch=False)
    hand_built_episode(agent)
    agent.end_episode(np.array([0]))
    agent._next_critic_iteration(np.array([0]))
    targets = agent.critic_fit.y[0, :3, 0].numpy()
    # the first two (not absorbing: e.g. a 500-step truncation) bootstrap, the absorbing one not
    np.testing.assert_allclose(targets, [0.1 + GAMMA * C, 0.0 + GAMMA * C, 1.0], rtol=1e-15)


def test_nfac_critic_from_scratch_reinitialises_in_the_small_range():
    agent = make(NFAC, critic_from_scratch=True)
    hand_built_episode(agent)
    agent.end_episode(np.array([0]))
    agent._next_critic_iteration(np.array([0]))
    theta = agent.theta_critic[0]
    assert theta.abs().max() <= 0.025 and theta.abs().max() > 0.01


def test_nfac_full_update_ends_and_reports():
    agent = make(NFAC, critic_epochs=50, actor_epochs=50, fitted_iterations=3)
    hand_built_episode(agent)
    agent.end_episode(np.array([0]))
    for _ in range(1000):
        up = agent.advance_updates()
        if len(up.idx):
            break
    assert list(up.idx) == [0] and not agent.busy[0]
    assert 1 <= up.fitted_iterations[0] <= 3
    assert 0 < up.epochs[0] <= 50 + 3 * 50
    assert agent.buffer.length[0] == 0
    assert up.critic_error[0] == agent.critic_fit.mse[0] and np.isfinite(up.critic_error[0])


def test_cacla_updates_actor_only_when_delta_is_positive():
    for r, moves in ((1.0, True), (-1.0, False)):
        agent = make(CACLA)
        before = agent.theta_actor.clone()
        s, a = np.zeros((1, 4)) + 0.3, np.array([0.9])
        u_before = agent.actor.output(before, torch.from_numpy(s)[:, None])[0, 0, 0].item()
        agent.observe(
            np.array([0]),
            s,
            np.array([u_before]),
            a,
            np.array([r]),
            np.array([GAMMA]),
            s,
            np.array([1.0]),
        )
        u_after = agent.actor.output(agent.theta_actor, torch.from_numpy(s)[:, None])
        if moves:  # moved toward the executed action
            assert abs(u_after.item() - 0.9) < abs(u_before - 0.9)
        else:
            torch.testing.assert_close(agent.theta_actor, before, rtol=0, atol=0)
        # the critic moved toward the target r (absorbing) by one SGD step
        v = agent.critic.output(agent.theta_critic, torch.from_numpy(s)[:, None]).item()
        assert abs(v - r) < abs(C - r)


# --- NFAC's update: the delta > 0 boundary, the absorbing mask, the stopping rules --------------


def nfac_with_episode(rewards, absorbing, **kw) -> tuple[NFAC, np.ndarray, np.ndarray]:
    """NFAC (V = C everywhere) having seen one episode of ``rewards``; its u and a."""
    agent = make(NFAC, **kw)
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


# --- CACLA+Var ------------------------------------------------------------------------------


BACKENDS = ["numba", "torch"]  # CACLA's step: the compiled kernel, and torch where it is missing


def cacla_step(variance: bool, r: float, backend: str = "numba") -> tuple[CACLA, float, float]:
    """CACLA (V = 0) after one absorbing step of reward ``r`` toward a = 0.9: the agent, and its
    actor's output at s before and after."""
    agent = make(CACLA, variance=variance, beta=0.5, alpha_actor=0.01, fit_backend=backend)
    constant_critic(agent, 0.0)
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


def actor_after_updates(times: int) -> float:
    """The actor's output at s after ``times`` plain CACLA steps toward a = 0.9, by hand."""
    agent = make(CACLA, alpha_actor=0.01)
    x = torch.full((1, 1, 4), 0.3, dtype=torch.float64)
    theta = agent.theta_actor.clone()
    for _ in range(times):
        theta -= 0.01 * agent.actor.gradient(theta, x, lambda y: y - 0.9)
    return agent.actor.output(theta, x).item()


@pytest.mark.parametrize("backend", BACKENDS)
def test_cacla_var_tracks_the_variance_and_repeats_large_updates(backend):
    # delta = r - V = 3 (V = 0): var = 0.5 * 1 + 0.5 * 9 = 5; ceil(3 / sqrt 5) = 2 updates
    agent, before, after = cacla_step(True, 3.0, backend)
    assert agent.variance[0] == pytest.approx(5.0)
    plain, _, once = cacla_step(False, 3.0, backend)
    assert plain.variance[0] == 1.0  # plain CACLA leaves it alone
    assert abs(after - 0.9) < abs(once - 0.9) < abs(before - 0.9)  # twice moves further
    assert before == pytest.approx(actor_after_updates(0), abs=1e-12)
    assert once == pytest.approx(actor_after_updates(1), abs=1e-12)
    assert after == pytest.approx(actor_after_updates(2), abs=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_cacla_var_does_not_move_the_actor_on_a_negative_delta(backend):
    agent, before, after = cacla_step(True, -3.0, backend)
    assert after == before and agent.variance[0] == pytest.approx(5.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_cacla_critic_steps_toward_the_one_step_target(backend):
    """One SGD step of the critic on delta = r + gamma V(s') (1 - absorbing) - V(s)."""
    for absorbing in (0.0, 1.0):
        agent = make(CACLA, alpha_critic=0.1, fit_backend=backend)
        s, s2 = np.full((1, 4), 0.3), np.full((1, 4), -0.2)
        x, x2 = (torch.from_numpy(v)[:, None] for v in (s, s2))
        theta = agent.theta_critic.clone()
        delta = 1.0 + GAMMA * C * (1 - absorbing) - C
        want = theta - 0.1 * agent.critic.gradient(
            theta, x, lambda v, d=delta: -d * torch.ones_like(v)
        )
        agent.observe(np.array([0]), s, np.array([0.0]), np.array([0.5]), np.array([1.0]),
                      np.array([GAMMA]), s2, np.array([absorbing]))  # fmt: skip
        torch.testing.assert_close(agent.theta_critic, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_cacla_reports_the_mean_squared_delta_of_its_episode(backend):
    agent, _, _ = cacla_step(False, 3.0, backend)  # one decision, delta = 3 - V(s) = 3 (V = 0)
    agent.end_episode(np.array([0]))
    up = agent.advance_updates()
    assert up.idx.tolist() == [0] and up.critic_error[0] == pytest.approx(9.0)
    assert agent.sq_delta[0] == 0.0 and agent.decisions[0] == 0  # reset for the next episode


# --- critic_selection=best: the lowest-error iterate, and when the loop gives up -------------


def test_best_critic_selection_stops_after_more_than_10_iterations_without_improvement():
    agent = make(NFAC, critic_selection="best", iteration_tolerance=0.0)
    idx = np.array([0])
    agent.iteration[0] = 5  # past the first iterations: only the patience rule can stop it
    assert not agent._keep_best(idx, np.array([1.0]))[0]  # the best so far
    stops = [bool(agent._keep_best(idx, np.array([2.0]))[0]) for _ in range(11)]
    assert stops == [False] * 10 + [True]  # the 11th non-improving iteration is one too many
    assert agent.best_error[0] == 1.0
    assert not agent._keep_best(idx, np.array([1.0]))[0]  # a tie counts as the best again
    assert agent.non_improving[0] == 0


def test_best_critic_selection_stops_below_the_tolerance_from_the_third_iteration():
    agent = make(NFAC, critic_selection="best", iteration_tolerance=0.5)
    idx = np.array([0])
    for iteration, stop in ((1, False), (2, False), (3, True)):
        agent.iteration[0] = iteration
        assert bool(agent._keep_best(idx, np.array([0.1]))[0]) is stop


def test_best_critic_selection_ends_the_update_on_the_lowest_error_critic():
    # the setting as a user gives it, on the command line (not a literal of this file)
    # two epochs from scratch: iterates of uneven error, the best of them not the last
    settings = ["critic_selection=best", f"gamma={GAMMA}", "critic_epochs=2", "actor_epochs=5"]
    cfg = compose(
        "nfac", "cartpole", *(f"agent.{s}" for s in settings), "agent.fitted_iterations=4"
    )
    rngs = [np.random.default_rng(0)], [np.random.default_rng(1)]
    agent = NFAC(cfg.agent, AgentSpec(4, 10, explorer("epsilon_greedy", 0.0, 0.3), *rngs))
    constant_critic(agent, C)
    hand_built_episode(agent)
    agent.end_episode(np.array([0]))
    errors, critics = [], []
    fit_epoch = agent.critic_fit.epoch

    def record(theta, *args):  # every fitted iteration's critic and error, as it ends
        done, bad = fit_epoch(theta, *args)
        if len(done):
            errors.append(agent.critic_fit.mse[0])
            critics.append(theta[0].clone())
        return done, bad

    agent.critic_fit.epoch = record
    while not len((up := agent.advance_updates()).idx):
        pass
    best = int(np.argmin(errors))
    assert len(errors) == 4 and best < 3 and up.critic_error[0] == errors[best]
    torch.testing.assert_close(agent.theta_critic[0], critics[best], rtol=0, atol=0)


# --- the random baseline ---------------------------------------------------------------------


def test_the_random_agent_acts_uniformly_in_minus_one_to_one():
    cfg = agent_config("random")
    rngs = [np.random.default_rng(0)], [np.random.default_rng(1)]
    spec = AgentSpec(4, 10, explorer("epsilon_greedy", 0.0, 0.3), *rngs)
    agent = Random(cfg, spec)
    actions = np.concatenate([agent.act(np.array([0]), np.zeros((1, 4)))[1] for _ in range(2000)])
    assert actions.min() >= -1.0 and actions.max() < 1.0
    counts, _ = np.histogram(actions, bins=4, range=(-1.0, 1.0))
    assert counts.min() > 400  # about 500 in each quarter


def test_targets_toward_pi_s_are_the_actors_own_outputs_on_the_torch_path():
    """A greedy episode (a = u) whose deltas are all negative: every target is pi(s) itself, and
    the fit takes it from its own forward pass, not from the u stored while acting (which here
    differs from the actor's output): its first epoch starts at zero error."""
    agent = make(NFAC, fit_backend="torch", actor_epochs=5, critic_epochs=5)
    s = np.arange(12, dtype=float).reshape(3, 4) / 10
    u = np.array([0.2, 0.3, -0.1])  # not what the actor outputs at s
    for t in range(3):
        agent.observe(np.array([0]), s[t : t + 1], u[t : t + 1], u[t : t + 1], np.array([0.0]),
                      np.array([GAMMA]), s[t : t + 1] + 1, np.array([1.0]))  # fmt: skip
    pi = agent.actor.output(agent.theta_actor, torch.from_numpy(s)[None]).clone()
    agent.end_episode(np.array([0]))  # deltas 0 - 0.5 < 0: targets pi(s)
    agent.advance_updates()
    assert agent.actor_fit.epochs[0] == 1 and agent.actor_fit.mse[0] == 0.0
    torch.testing.assert_close(agent.actor_fit.y[0, :3], pi[0], rtol=0, atol=0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_cacla_reports_the_mean_over_every_decision_of_the_episode(backend):
    agent = make(CACLA, fit_backend=backend)
    constant_critic(agent, 0.0)
    s = np.full((1, 4), 0.3)
    x = torch.from_numpy(s)[:, None]
    deltas = []
    for r in (3.0, -1.0, 0.5):  # absorbing steps: delta = r - V(s), V as the critic is then
        deltas.append(r - agent.critic.output(agent.theta_critic, x).item())
        agent.observe(np.array([0]), s, np.array([0.0]), np.array([0.9]), np.array([r]),
                      np.array([GAMMA]), s, np.array([1.0]))  # fmt: skip
    agent.end_episode(np.array([0]))
    up = agent.advance_updates()
    assert up.critic_error[0] == pytest.approx(np.mean(np.square(deltas)), rel=1e-12)
