"""Gymnasium environments ``nfac/Acrobot-v0`` and ``nfac/Cartpole-v0`` over the batched stepper.

A Gymnasium env is a batch of one world: the rules and the physics are the batched stepper's, so a
single env and world p of a batch with the same seed and actions give identical trajectories.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from envs.batched import BatchedWorlds


class NfacEnv(gym.Env):
    """One paper world. Episodes end by ``terminated`` (absorbing) or ``truncated`` (500 steps)."""

    metadata = {"render_modes": []}

    def __init__(self, world: str, integrator: str = "euler"):
        self.worlds = BatchedWorlds(world, 1, integrator)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(4,), dtype=np.float64)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None or self.worlds.rngs[0] is not self.np_random:
            self.worlds.seed([self.np_random])
        return self.worlds.reset()[0], {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (1,):
            raise ValueError(f"action must have shape (1,), got shape {action.shape}")
        out = self.worlds.step(action[None])
        return out.obs[0], float(out.reward[0]), bool(out.terminated[0]), bool(out.truncated[0]), {}


def register() -> None:
    """Register the paper's worlds with Gymnasium (idempotent)."""
    for world, env_id in (("acrobot", "nfac/Acrobot-v0"), ("cartpole", "nfac/Cartpole-v0")):
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=NfacEnv, kwargs={"world": world})
