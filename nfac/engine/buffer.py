"""Each agent's transitions of its current episode, padded to the longest possible episode."""

from __future__ import annotations

import numpy as np
import torch


class EpisodeBuffer:
    """``(s, u, a, r, discount, s', absorbing)`` per agent and decision step.

    ``discount`` is gamma to the number of physics steps the decision lasted (action repeat), so
    a target is ``r + discount * V(s') * (1 - absorbing)``.
    """

    def __init__(self, n: int, capacity: int, obs_dim: int):
        self.s = np.zeros((n, capacity, obs_dim))
        self.s2 = np.zeros((n, capacity, obs_dim))
        self.u = np.zeros((n, capacity, 1))
        self.a = np.zeros((n, capacity, 1))
        self.r = np.zeros((n, capacity, 1))
        self.discount = np.zeros((n, capacity, 1))
        self.absorbing = np.zeros((n, capacity, 1))
        self.length = np.zeros(n, dtype=np.int64)

    def add(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        t = self.length[idx]
        self.s[idx, t], self.s2[idx, t] = s, s2
        self.u[idx, t, 0], self.a[idx, t, 0] = u, a
        self.r[idx, t, 0], self.discount[idx, t, 0] = r, discount
        self.absorbing[idx, t, 0] = absorbing
        self.length[idx] += 1

    def batch(self, idx: np.ndarray) -> dict[str, torch.Tensor]:
        """The agents' episodes as tensors ``[k, N, ...]``, N the longest among them, plus
        ``valid`` (1 inside an agent's episode, 0 in the padding)."""
        width = int(self.length[idx].max())
        out = {
            name: torch.from_numpy(getattr(self, name)[idx, :width])
            for name in ("s", "s2", "u", "a", "r", "discount", "absorbing")
        }
        valid = np.arange(width)[None, :] < self.length[idx, None]
        out["valid"] = torch.from_numpy(valid[..., None].astype(np.float64))
        return out

    def clear(self, idx: np.ndarray) -> None:
        self.length[idx] = 0
