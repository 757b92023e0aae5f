"""The random baseline: uniform actions in [-1, 1], no learning (the paper's third curve)."""

from __future__ import annotations

import numpy as np

from nfac.config import RandomConfig
from nfac.engine.agents.common import Agents, AgentSpec


class Random(Agents):
    def __init__(self, cfg: RandomConfig, spec: AgentSpec):
        super().__init__(cfg, spec)

    def act(self, idx: np.ndarray, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a = 2.0 * self.streams.uniform(idx) - 1.0
        return a, a

    def observe(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        pass
