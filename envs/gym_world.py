"""P copies of a Gymnasium task stepped in lockstep, with the batched stepper's interface
(``envs.batched.BatchedWorlds``), so that the population engine trains on any Box/Box task.

The copies are a plain list of ``gym.make(id)`` envs, each with Gymnasium's ``TimeLimit``: copy
p is stepped only with agent p's actions and reset from its own seed (``reset(seed=...)`` once,
with a seed drawn from agent p's world stream; later episodes go on from the env's own
generator), so a seed alone gives the same episodes as inside any population. Agents act in
[-1, 1]; actions are clipped there and scaled to the task's Box bounds.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from envs.batched import Seed, Step, as_generator, checked_actions
from envs.gym_tasks import gym_task


class GymTaskRules:
    """What the engine reads of a world's rules: the direction of better and the time limit."""

    def __init__(self, task):
        self.task = task
        self.lower_is_better = task.lower_is_better
        self.episode_limit = task.episode_limit


def scale_actions(actions: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Actions in [-1, 1] (clipped) mapped linearly onto the Box [low, high]."""
    a = np.clip(actions, -1.0, 1.0)
    return low + (a + 1.0) * 0.5 * (high - low)


class GymWorlds:
    """``n`` copies of the Gymnasium task ``env_id``; ``reset`` and ``step`` take an optional
    index array, as ``BatchedWorlds`` does."""

    def __init__(self, env_id: str, n: int):
        if n < 1:
            raise ValueError(f"the number of worlds must be >= 1, got {n}")
        self.task_info = gym_task(env_id)
        self.world, self.n = self.task_info.id, n
        self.envs = [gym.make(env_id) for _ in range(n)]
        self.task = GymTaskRules(self.task_info)
        self.obs_dim = self.task_info.obs_dim
        self.action_dim = self.task_info.action_dim
        self.low = np.asarray(self.task_info.action_low)
        self.high = np.asarray(self.task_info.action_high)
        self._dtype = self.envs[0].action_space.dtype
        self.steps = np.zeros(n, dtype=np.int64)
        self.finished = np.ones(n, dtype=bool)  # a world must be reset before it is stepped
        self._obs = np.zeros((n, self.obs_dim))
        self._first_seed: list[int | None] = list(range(n))

    def seed(self, seeds: Sequence[Seed]) -> None:
        """World i's first ``reset(seed=...)`` takes a seed drawn from its own stream."""
        if len(seeds) != self.n:
            raise ValueError(f"need {self.n} seeds, got {len(seeds)}")
        self._first_seed = [int(as_generator(s).integers(2**32)) for s in seeds]

    def _index(self, idx: np.ndarray | None) -> np.ndarray:
        return np.arange(self.n) if idx is None else np.asarray(idx, dtype=np.int64)

    def observe(self, idx: np.ndarray | None = None) -> np.ndarray:
        return self._obs[self._index(idx)].copy()

    def reset(self, idx: np.ndarray | None = None) -> np.ndarray:
        """Start a new episode in the given worlds (all by default); return their observations."""
        idx = self._index(idx)
        for i in idx:
            seed, self._first_seed[i] = self._first_seed[i], None
            obs, _ = self.envs[i].reset(seed=seed)
            self._obs[i] = obs
        self.steps[idx] = 0
        self.finished[idx] = False
        return self.observe(idx)

    def step(self, actions: np.ndarray, idx: np.ndarray | None = None) -> Step:
        """Apply actions in [-1, 1] (clipped, then scaled to the task's bounds) to the worlds."""
        idx = self._index(idx)
        actions = checked_actions(actions, self.finished[idx], self.action_dim)
        scaled = scale_actions(actions, self.low, self.high).astype(self._dtype)
        k = len(idx)
        reward, terminated, truncated = np.zeros(k), np.zeros(k, bool), np.zeros(k, bool)
        for j, i in enumerate(idx):
            obs, reward[j], terminated[j], truncated[j], _ = self.envs[i].step(scaled[j])
            self._obs[i] = obs
        self.steps[idx] += 1
        self.finished[idx] = terminated | truncated
        return Step(self._obs[idx].copy(), reward, terminated, truncated)

    def close(self) -> None:
        for env in self.envs:
            env.close()
