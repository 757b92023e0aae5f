"""The random baseline: uniform actions in [-1, 1], no learning (the paper's third curve)."""

from __future__ import annotations

import numpy as np

from nfac.config import RandomConfig
from nfac.engine.agents.common import Updates
from nfac.engine.explore import Streams


class Random:
    def __init__(
        self,
        cfg: RandomConfig,
        obs_dim: int,
        capacity: int,
        explore,
        init_rngs: list[np.random.Generator],
        explore_rngs: list[np.random.Generator],
    ):
        n = len(explore_rngs)
        self.streams = Streams(explore_rngs)
        self.busy = np.zeros(n, dtype=bool)
        self.diverged = np.zeros(n, dtype=bool)
        self._ended = np.zeros(0, dtype=np.int64)

    def act(self, idx: np.ndarray, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a = 2.0 * self.streams.uniform(idx) - 1.0
        return a, a

    def observe(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        pass

    def end_episode(self, idx: np.ndarray) -> None:
        self._ended = np.concatenate([self._ended, idx])

    def work(self) -> Updates:
        idx, self._ended = self._ended, np.zeros(0, dtype=np.int64)
        return Updates.trivial(idx)
