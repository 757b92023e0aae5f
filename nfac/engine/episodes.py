"""Each agent's last few whole episodes (a ring of K of them), for the NFAC family's off-policy
and batched agents: the episode being collected and up to K - 1 whole ones before it.

A transition is ``(s, u, a, r, discount, s', absorbing, mu)``: u the greedy action the actor gave,
a the executed one, mu the density of the exploration that chose a (nfac/engine/traces.py).
``batch`` concatenates an agent's episodes oldest first into one dataset (what the fits see) and
remembers where each sample sits in its episode (what lambda-returns run backward over).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

FIELDS = ("u", "a", "r", "discount", "absorbing", "mu")


@dataclass
class EpisodeBatch:
    """Agents' episodes as one padded dataset each: ``data`` tensors ``[k, W, ...]`` (W the
    longest dataset among them), ``valid`` (1 inside a dataset), ``newest`` (the episode just
    ended), ``lengths`` (dataset sizes), and each sample's episode and step, for ``layout``."""

    data: dict[str, torch.Tensor]
    lengths: np.ndarray
    episode: np.ndarray  # [k, W]: the sample's episode among the agent's (0: the oldest)
    step: np.ndarray  # [k, W]: its step in that episode
    shape: tuple[int, int]  # (episodes, steps) of the layout

    def __getitem__(self, name: str) -> torch.Tensor:
        return self.data[name]

    def layout(self, x: torch.Tensor | np.ndarray) -> np.ndarray:
        """``x [k, W(, 1)]`` laid out by episode ``[k, episodes, steps]`` (0 outside episodes)."""
        x = np.asarray(x).reshape(self.episode.shape)
        out = np.zeros((len(x), *self.shape))
        valid = self.data["valid"].numpy()[..., 0] > 0
        rows = np.nonzero(valid)[0]
        out[rows, self.episode[valid], self.step[valid]] = x[valid]
        return out

    def flat(self, laid: np.ndarray) -> torch.Tensor:
        """The inverse of ``layout``: ``[k, episodes, steps]`` back to ``[k, W, 1]``."""
        rows = np.arange(len(laid))[:, None]
        return torch.from_numpy(laid[rows, self.episode, self.step][..., None])


class EpisodeStore:
    def __init__(self, n: int, episodes: int, capacity: int, obs_dim: int):
        self.episodes = episodes
        shape = (n, episodes, capacity)
        self.s = np.zeros((*shape, obs_dim))
        self.s2 = np.zeros((*shape, obs_dim))
        for name in FIELDS:
            setattr(self, name, np.zeros(shape))
        self.length = np.zeros((n, episodes), dtype=np.int64)
        self.head = np.zeros(n, dtype=np.int64)  # the slot of the episode being collected
        self.older = np.zeros(n, dtype=np.int64)  # whole episodes kept before it (<= K - 1)

    def add(self, idx, s, u, a, r, discount, s2, absorbing, mu) -> None:
        h = self.head[idx]
        t = self.length[idx, h]
        self.s[idx, h, t], self.s2[idx, h, t] = s, s2
        for name, value in zip(FIELDS, (u, a, r, discount, absorbing, mu), strict=True):
            getattr(self, name)[idx, h, t] = value
        self.length[idx, h] += 1

    def _slots(self, i: int, newest_only: bool) -> np.ndarray:
        """Agent i's slots, oldest first, the episode being collected last."""
        if newest_only:
            return self.head[i : i + 1]
        return (self.head[i] - self.older[i] + np.arange(self.older[i] + 1)) % self.episodes

    def batch(self, idx: np.ndarray, newest_only: bool = False) -> EpisodeBatch:
        """Agents ``idx``'s episodes (or only the newest) concatenated, oldest first."""
        slots = [self._slots(i, newest_only) for i in idx]
        lengths = [self.length[i, sl] for i, sl in zip(idx, slots, strict=True)]
        total = np.array([int(ls.sum()) for ls in lengths], dtype=np.int64)
        width = max(int(total.max()), 1)
        k = len(idx)
        episode, step = np.zeros((k, width), np.int64), np.zeros((k, width), np.int64)
        slot = np.zeros((k, width), np.int64)
        for row, (sl, ls) in enumerate(zip(slots, lengths, strict=True)):
            n = total[row]
            episode[row, :n] = np.repeat(np.arange(len(sl)), ls)
            step[row, :n] = np.concatenate([np.arange(m) for m in ls])
            slot[row, :n] = sl[episode[row, :n]]
        agents = np.asarray(idx)[:, None]
        valid = np.arange(width)[None, :] < total[:, None]
        data = {
            name: torch.from_numpy(getattr(self, name)[agents, slot, step]) for name in ("s", "s2")
        }
        for name in FIELDS:
            data[name] = torch.from_numpy(getattr(self, name)[agents, slot, step][..., None])
        data["valid"] = torch.from_numpy(valid[..., None].astype(np.float64))
        newest = episode == np.array([len(sl) - 1 for sl in slots])[:, None]
        data["newest"] = torch.from_numpy((newest & valid)[..., None])
        steps = max(int(max(ls.max() for ls in lengths)), 1)
        shape = (max(len(sl) for sl in slots), steps)
        return EpisodeBatch(data, total, episode, step, shape)

    def count(self, idx: np.ndarray) -> np.ndarray:
        """Episodes held, the one being collected included."""
        return self.older[idx] + 1

    def keep(self, idx: np.ndarray) -> None:
        """The episode being collected becomes a whole one; the next one starts in the oldest's
        slot once K are held."""
        self.older[idx] = np.minimum(self.older[idx] + 1, self.episodes - 1)
        self.head[idx] = (self.head[idx] + 1) % self.episodes
        self.length[idx, self.head[idx]] = 0

    def drop(self, idx: np.ndarray) -> None:
        """Forget every episode of agents ``idx``."""
        self.older[idx] = 0
        self.length[idx] = 0
