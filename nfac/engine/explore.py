"""Each agent's own stream of random numbers, and the paper's two exploration rules.

Drawing from P generators one call at a time costs a Python call per agent per step, so each
agent's generator fills a block of draws at once and agents consume their own blocks. What agent
p receives depends only on its own generator and on how many draws it made, never on which other
agents share the population.
"""

from __future__ import annotations

from functools import partial

import numpy as np


class Streams:
    """Per-agent buffered uniform [0, 1) and standard normal draws."""

    def __init__(self, rngs: list[np.random.Generator], block: int = 512):
        self.rngs, self.block = rngs, block
        n = len(rngs)
        self._uniform = np.empty((n, block))
        self._normal = np.empty((n, block))
        self._next_u = np.full(n, block)  # exhausted: filled at first use
        self._next_n = np.full(n, block)

    def _draw(self, idx: np.ndarray, buffer: np.ndarray, nxt: np.ndarray, fill) -> np.ndarray:
        for i in idx[nxt[idx] >= self.block]:
            buffer[i] = fill(self.rngs[i])
            nxt[i] = 0
        values = buffer[idx, nxt[idx]]
        nxt[idx] += 1
        return values

    def uniform(self, idx: np.ndarray) -> np.ndarray:
        return self._draw(idx, self._uniform, self._next_u, lambda r: r.random(self.block))

    def normal(self, idx: np.ndarray) -> np.ndarray:
        return self._draw(idx, self._normal, self._next_n, lambda r: r.standard_normal(self.block))


def epsilon_greedy(u: np.ndarray, idx: np.ndarray, streams: Streams, epsilon: float) -> np.ndarray:
    """With probability epsilon replace the action by a uniform one in [-1, 1]."""
    explore = streams.uniform(idx) < epsilon
    replacement = 2.0 * streams.uniform(idx) - 1.0
    return np.where(explore, replacement, u)


def truncated_gaussian(
    u: np.ndarray, idx: np.ndarray, streams: Streams, sigma: float
) -> np.ndarray:
    """N(u, sigma) truncated to [-1, 1] by resampling."""
    a = u + sigma * streams.normal(idx)
    outside = np.abs(a) > 1.0
    while outside.any():
        a[outside] = u[outside] + sigma * streams.normal(idx[outside])
        outside = np.abs(a) > 1.0
    return a


def explorer(kind: str, epsilon: float, sigma: float):
    """The exploration rule of a world: ``(u, idx, streams) -> executed actions``."""
    if kind == "epsilon_greedy":
        return partial(epsilon_greedy, epsilon=epsilon)
    if kind == "gaussian":
        return partial(truncated_gaussian, sigma=sigma)
    raise ValueError(f"unknown exploration {kind!r}; choose epsilon_greedy or gaussian")
