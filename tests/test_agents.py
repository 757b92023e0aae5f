"""NFAC's and CACLA's update rules on hand-built data."""

import numpy as np
import torch

from nfac.config import agent_config
from nfac.engine.agents.cacla import CACLA
from nfac.engine.agents.common import AgentSpec
from nfac.engine.agents.nfac import NFAC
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
