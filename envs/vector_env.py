"""The batched stepper as a Gymnasium ``VectorEnv``: ``n`` worlds, one C rollout call per step.

``gym.make_vec("nfac/Cartpole-v0", n, vectorization_mode="vector_entry_point")`` builds this. It
behaves as ``gym.make_vec(id, n, vectorization_mode="sync")`` does, bit for bit (tested), at the
cost of one batched physics step instead of ``n`` Python env steps:

* seeds: ``reset(seed=s)`` seeds world i with ``s + i`` (or a list, one per world), as the sync
  vector env does, and world i then follows the single env ``gym.make(id)`` reset with that seed;
* autoreset ``NEXT_STEP`` (Gymnasium's default): the step after a world's episode ends resets that
  world instead of stepping it (its action is ignored, reward 0, both flags false) and returns the
  first observation of the new episode. ``SAME_STEP``: the world is reset in the step that ended
  its episode; the observation is the new episode's and ``info["final_obs"]`` holds the last one;
* the time limit: ``truncated`` at ``max_episode_steps`` (500, from the registration), as
  ``gym.make``'s ``TimeLimit`` marks it, so an episode that terminates at step 500 is both.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from envs.batched import BatchedWorlds
from envs.tasks import MAX_STEPS


class NfacVectorEnv(VectorEnv):
    """``num_envs`` copies of one paper world stepped together by ``BatchedWorlds``."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        world: str,
        integrator: str = "euler",
        max_episode_steps: int = MAX_STEPS,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
    ):
        if render_mode is not None:
            raise ValueError(
                "the batched vector env does not render; use vectorization_mode='sync' to render"
            )
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        if self.autoreset_mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode must be next_step or same_step")
        self.worlds = BatchedWorlds(world, num_envs, integrator)
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (4,), dtype=np.float64)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self._obs = np.zeros((num_envs, 4))
        self._ended = np.zeros(num_envs, dtype=bool)  # NEXT_STEP: reset these on the next step
        self._seeded = np.zeros(num_envs, dtype=bool)  # unseeded worlds draw fresh entropy

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        mask = np.ones(self.num_envs, dtype=bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            if mask.shape != (self.num_envs,):
                raise ValueError(f"options['reset_mask'] must have shape ({self.num_envs},)")
        if seed is None:
            seed = [None] * self.num_envs
        elif isinstance(seed, int):
            seed = [seed + i for i in range(self.num_envs)]
        if len(seed) != self.num_envs:
            raise ValueError(f"need {self.num_envs} seeds, got {len(seed)}")
        idx = np.flatnonzero(mask)
        rngs = list(self.worlds.rngs)
        for i in idx:
            # the single env seeds its world with its np_random, made exactly so from the seed
            if seed[i] is not None or not self._seeded[i]:
                rngs[i] = seeding.np_random(seed[i])[0]
                self._seeded[i] = True
        self.worlds.seed(rngs)
        self._obs[idx] = self.worlds.reset(idx)
        self._ended[idx] = False
        return self._obs.copy(), {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 1)
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        infos: dict[str, Any] = {}
        restart = np.flatnonzero(self._ended)
        if len(restart):  # NEXT_STEP: these worlds ended last step; their actions are ignored
            self._obs[restart] = self.worlds.reset(restart)
        live = np.flatnonzero(~self._ended)
        if len(live):
            out = self.worlds.step(actions[live], live)
            self._obs[live] = out.obs
            rewards[live] = out.reward
            terminated[live] = out.terminated
            # the registration's max_episode_steps, as TimeLimit marks it (also when terminated)
            truncated[live] = out.truncated | (self.worlds.steps[live] >= self.max_episode_steps)
        ended = terminated | truncated
        self._ended[:] = False
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._ended = ended
        elif ended.any():  # SAME_STEP
            final = np.full(self.num_envs, None, dtype=object)  # Gymnasium's layout
            for i in np.flatnonzero(ended):
                final[i] = self._obs[i].copy()
            infos = {
                "final_obs": final,
                "_final_obs": ended,
                "final_info": {},
                "_final_info": ended,
            }
            self._obs[ended] = self.worlds.reset(np.flatnonzero(ended))
        return self._obs.copy(), rewards, terminated, truncated, infos
