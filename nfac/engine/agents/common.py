"""What every agent of a population shares: its RNG streams and how it reports an update."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from nfac.engine.nets import MLP

INIT_SCALE = 0.1  # weights uniform in [-0.1, 0.1] (the original code)


def stacked_init(net: MLP, rngs: list[np.random.Generator], scale: float | None = None):
    """Parameters ``[n, D]``, row p drawn from agent p's own init RNG: uniform in
    [-scale, scale], by default the original's [-0.1, 0.1] (or its LeCun init for LeCun nets)."""
    if scale is None and net.lecun:
        return torch.stack([net.init_lecun(r) for r in rngs])
    return torch.stack([net.init(r, INIT_SCALE if scale is None else scale) for r in rngs])


def networks(cfg, obs_dim: int) -> tuple[MLP, MLP]:
    """The actor (tanh output in [-1, 1]) and the critic (linear output) of an agent."""
    shape = {"lecun": cfg.lecun, "clip_derivative": cfg.clip_derivative}
    return (
        MLP(obs_dim, cfg.actor_hidden, 1, squash_output=True, **shape),
        MLP(obs_dim, cfg.critic_hidden, 1, squash_output=False, **shape),
    )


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
