"""What every agent class of a population shares: what it is built from, its RNG streams, its
networks, and how it reports an update."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from nfac.engine.explore import Streams
from nfac.engine.fit import outputs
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


def index_tensor(idx: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.asarray(idx, dtype=np.int64))


@dataclass
class Updates:
    """Agents whose update after an episode finished this round, with its statistics."""

    idx: np.ndarray
    critic_error: np.ndarray
    fitted_iterations: np.ndarray
    epochs: np.ndarray

    @classmethod
    def without_fit(cls, idx: np.ndarray) -> Updates:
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


@dataclass
class AgentSpec:
    """What the population hands an agent class besides its config: the width of what agents
    see, the longest episode in decisions, the exploration rule, and each agent's own
    initialisation and exploration generators (one per agent, in population order); the
    exploration rule's name (``EnvConfig.exploration``), for agents that weigh samples by it."""

    obs_dim: int
    capacity: int
    explore: Callable
    init_rngs: list[np.random.Generator]
    explore_rngs: list[np.random.Generator]
    exploration: str = "gaussian"


class Agents:
    """P agents of one kind: each draws from its own streams; ``busy`` agents are updating
    between episodes, ``diverged`` ones are frozen. Agents that learn nothing after an episode
    (online ones, random) report its end at the next ``advance_updates()``."""

    def __init__(self, cfg, spec: AgentSpec):
        n = len(spec.explore_rngs)
        self.cfg, self.explore = cfg, spec.explore
        self.streams = Streams(spec.explore_rngs)
        self.busy = np.zeros(n, dtype=bool)
        self.diverged = np.zeros(n, dtype=bool)
        self._ended = np.zeros(0, dtype=np.int64)

    def end_episode(self, idx: np.ndarray) -> None:
        self._ended = np.concatenate([self._ended, idx])

    def advance_updates(self) -> Updates:
        idx, self._ended = self._ended, np.zeros(0, dtype=np.int64)
        return Updates.without_fit(idx)


class Learners(Agents):
    """Agents with an actor and a critic, each stacked ``[P, D]``, row p drawn from agent p's
    init generator (the actor first)."""

    def __init__(self, cfg, spec: AgentSpec):
        super().__init__(cfg, spec)
        self.actor, self.critic = networks(cfg, spec.obs_dim)
        self.theta_actor = stacked_init(self.actor, spec.init_rngs)
        self.theta_critic = stacked_init(self.critic, spec.init_rngs)

    @property
    def _backend(self) -> str:  # read at each call: a resumed run may switch paths
        return self.cfg.fit_backend

    def act(self, idx: np.ndarray, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Greedy actions u and executed (exploratory) actions a for agents ``idx``."""
        x = torch.from_numpy(obs)[:, None, :]
        u = outputs(self.actor, self.theta_actor, idx, x, self._backend)[:, 0, 0].numpy()
        return u, self.explore(u, idx, self.streams)
