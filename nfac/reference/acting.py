"""What both references do the same way: explore, hold an action, and measure an episode, for
one agent in one Gymnasium world."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from envs import MAX_STEPS


def explore(u: float, exploration: str, agent, rng: np.random.Generator) -> tuple[float, bool]:
    """The executed action for the greedy action ``u``, and whether it is an exploratory one.
    One draw at a time; the engine (nfac/engine/explore.py) buffers 512 at once from the same
    generator: the same numbers, as a world explores with one kind of draw only."""
    if exploration == "epsilon_greedy":  # two uniform draws at every decision
        explored = rng.random() < agent.epsilon
        replacement = 2 * rng.random() - 1
        return (replacement if explored else u), explored
    act = u + agent.sigma * rng.standard_normal()  # Gaussian, truncated to [-1, 1] by resampling
    while abs(act) > 1:
        act = u + agent.sigma * rng.standard_normal()
    return act, True


def hold(
    env: gym.Env, act: float, agent
) -> tuple[np.ndarray, float, float, int, float, bool, bool]:
    """``act`` held for ``decision_each`` physics steps: the next observation, the repeat's
    discounted reward and its bootstrap discount (gamma^k over k steps, the semi-MDP form, or
    gamma with ``discount=per_decision``), the steps taken, their raw reward, and whether the
    episode terminated or was truncated."""
    r, discount, raw, steps = 0.0, 1.0, 0.0, 0
    for _ in range(agent.decision_each):
        obs, reward, terminated, truncated, _ = env.step(np.array([act]))
        steps, raw = steps + 1, raw + reward
        r, discount = r + discount * reward, discount * agent.gamma
        if terminated or truncated:
            break
    if agent.discount == "per_decision":
        discount = agent.gamma
    return obs, r, discount, steps, raw, terminated, truncated


def measure(world: str, steps: int, terminated: bool, truncated: bool) -> tuple[int, bool]:
    """The episode's measure and whether it reached the goal: Acrobot steps to the goal (500
    without); Cartpole steps the pole stayed up (TimeLimit also marks a fall at step 500
    truncated: it is no success)."""
    if world == "acrobot":
        return (steps if terminated else MAX_STEPS), terminated
    if world == "cartpole":
        return steps - terminated, truncated and not terminated
    raise ValueError(f"the references measure no world {world!r}: write its measure here")
