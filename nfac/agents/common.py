"""What every agent of a population shares: its RNG streams and how it reports an update."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from nfac.nets import MLP

INIT_SCALE = 0.1  # weights uniform in [-0.1, 0.1] (the original code)


def stacked_init(net: MLP, rngs: list[np.random.Generator], scale: float = INIT_SCALE):
    """Parameters ``[n, D]``, row p drawn from agent p's own init RNG."""
    return torch.stack([net.init(r, scale) for r in rngs])


def rows(idx: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.asarray(idx, dtype=np.int64))


@dataclass
class Updates:
    """Agents whose update after an episode finished this round, with its statistics."""

    idx: np.ndarray
    critic_error: np.ndarray
    fitted_iterations: np.ndarray
    epochs: np.ndarray

    @classmethod
    def trivial(cls, idx: np.ndarray) -> Updates:
        k = len(idx)
        return cls(idx, np.full(k, np.nan), np.zeros(k, np.int64), np.zeros(k, np.int64))

    @classmethod
    def concat(cls, parts: list[Updates]) -> Updates:
        return cls(
            *(
                np.concatenate([getattr(p, f) for p in parts])
                for f in ("idx", "critic_error", "fitted_iterations", "epochs")
            )
        )
