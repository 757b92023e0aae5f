"""Adam over stacked parameter rows ``[P, D]``, each agent with its own moments and step count.

One ``torch.optim.Adam`` over the stacked tensor would share one step count among agents that
update at different times, and bias-correct them wrongly; so the rule is written elementwise here,
in the order torch's Adam computes it (nfac/reference/penfac.py uses torch's and the test holds the
two together). State lives in plain tensors, so a checkpoint saves it like any other.
"""

from __future__ import annotations

import numpy as np
import torch


class Adam:
    def __init__(self, n: int, size: int, lr: float, betas: tuple[float, float], eps: float):
        self.lr, self.betas, self.eps = lr, betas, eps
        self.m = torch.zeros(n, size, dtype=torch.float64)
        self.v = torch.zeros(n, size, dtype=torch.float64)
        self.steps = np.zeros(n, dtype=np.int64)

    def step(self, params: torch.Tensor, idx: np.ndarray, grad: torch.Tensor) -> torch.Tensor:
        """Agents ``idx``'s parameter rows ``params [k, D]`` after one step along ``grad``."""
        rows = torch.from_numpy(np.asarray(idx, dtype=np.int64))
        b1, b2 = self.betas
        self.steps[idx] += 1
        t = torch.from_numpy(self.steps[idx].astype(np.float64))[:, None]
        m = self.m[rows].lerp_(grad, 1 - b1)
        v = self.v[rows].mul_(b2).addcmul_(grad, grad, value=1 - b2)
        self.m[rows], self.v[rows] = m, v
        step_size = self.lr / (1 - b1**t)
        denom = (v.sqrt() / (1 - b2**t).sqrt()).add_(self.eps)
        return params - step_size * (m / denom)
