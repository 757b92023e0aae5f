"""Off-policy NFAC(lambda)-V, batched over a population (read nfac/reference/offnfac.py first).

NFAC (nfac/engine/agents/nfac.py) with two changes, both in what its fits see:
  - a store of each agent's last K whole episodes (``buffer_episodes``), every transition with
    the density mu(a|s) of the exploration that chose its action (nfac/engine/traces.py);
  - the critic's fitted iterations fit lambda-returns computed backward in each stored episode
    with the current critic V_k, their traces cut by kappa (``trace``) w.r.t. the actor as it is
    after this update's actor fit: G_t = y_t + g_t lambda kappa_{t+1} (G_{t+1} - V_k(s_{t+1})).
The actor fit is NFAC's, with the advantage G_t - V(s_t) (critic before the update) in place of
delta: on the last episode with plain lambda (``actor_data=last``), or on the whole buffer
(``buffer``) with the traces cut by kappa and each sample's advantage weighted by its own kappa
(kappa w.r.t. the actor that collected the last episode); only its sign is used. Where it is not
positive the actor is fitted toward its own current output; where it is, toward the executed
action. Everything else (fits, stopping rules, fidelity switches) is NFAC's.

At K = 1, trace=one, lam=0 every fit sees exactly NFAC's data and targets: the same run, bit for
bit (tests/test_nfac_family.py).
"""

from __future__ import annotations

import numpy as np
import torch

from nfac.config import OffnfacConfig
from nfac.engine.agents.common import AgentSpec, index_tensor
from nfac.engine.agents.nfac import NFAC
from nfac.engine.episodes import EpisodeBatch, EpisodeStore
from nfac.engine.fit import outputs
from nfac.engine.traces import behaviour_density, lambda_returns, trace_coefficients


class OffNFAC(NFAC):
    def __init__(self, cfg: OffnfacConfig, spec: AgentSpec):
        self.exploration = spec.exploration
        super().__init__(cfg, spec, episodes=cfg.buffer_episodes)
        self.acted = torch.zeros_like(self.theta_actor)  # the actor that collected the episode

    def _new_buffer(self, n: int, spec: AgentSpec) -> EpisodeStore:
        return EpisodeStore(n, self.cfg.buffer_episodes, spec.capacity, spec.obs_dim)

    def observe(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        mu = behaviour_density(self.exploration, a, u, self.cfg.epsilon, self.cfg.sigma)
        self.buffer.add(idx, s, u, a, r, discount, s2, absorbing, mu)

    def _actor_batch(self, idx: np.ndarray):
        d = self.buffer.batch(idx, newest_only=self.cfg.actor_data == "last")
        return d, d.lengths

    def _critic_batch(self, idx: np.ndarray):
        d = self.buffer.batch(idx)
        return d, d.lengths

    def _kappa(self, idx: np.ndarray, d: EpisodeBatch) -> np.ndarray:
        """Each sample's trace coefficient w.r.t. the current actor ``[k, W]``."""
        pi = outputs(self.actor, self.theta_actor, idx, d["s"], self._backend)
        t = index_tensor(idx)
        unchanged = (self.theta_actor[t] == self.acted[t]).all(dim=1).numpy()
        same = d["newest"].numpy()[..., 0] & unchanged[:, None]  # chosen by this very actor
        c = self.cfg
        column = lambda name: d[name].numpy()[..., 0]  # noqa: E731
        return trace_coefficients(
            c.trace, self.exploration, column("a"), column("u"), column("mu"),
            pi.numpy()[..., 0], same, c.epsilon, c.sigma,
        )  # fmt: skip

    def end_episode(self, idx: np.ndarray) -> None:
        if len(idx):
            self.acted[index_tensor(idx)] = self.theta_actor[index_tensor(idx)]
        super().end_episode(idx)

    def _returns(self, d: EpisodeBatch, y, v, kappa: np.ndarray) -> torch.Tensor:
        """Lambda-returns ``[k, W, 1]`` from one-step targets ``y`` and values ``v``."""
        g = lambda_returns(
            d.layout(y), d.layout(v), d.layout(d["discount"]), d.layout(kappa),
            d.layout(d["valid"]), self.cfg.lam,
        )  # fmt: skip
        return d.flat(g)

    def _advantages(self, idx: np.ndarray, d: EpisodeBatch) -> torch.Tensor:
        y, v = self._one_step(idx, d), self._values(idx, d["s"])
        if self.cfg.actor_data == "last":  # on-policy: plain lambda
            return self._returns(d, y, v, np.ones(d.episode.shape)) - v
        kappa = self._kappa(idx, d)
        return (self._returns(d, y, v, kappa) - v) * torch.from_numpy(kappa)[..., None]

    def _own_outputs(self, idx: np.ndarray, d: EpisodeBatch) -> torch.Tensor:
        if self.cfg.actor_data == "last":
            return d["u"]
        return outputs(
            self.actor, self.theta_actor, idx, d["s"], self._backend
        )  # older: now's pi(s)

    def _greedy(self, d: EpisodeBatch) -> torch.Tensor:
        return (d["a"] == d["u"]) & d["newest"]  # older greedy actions are an older actor's

    def _critic_targets(self, idx: np.ndarray, d: EpisodeBatch) -> torch.Tensor:
        y = self._one_step(idx, d)
        if self.cfg.lam == 0:
            return y
        return self._returns(d, y, self._values(idx, d["s"]), self._kappa(idx, d))

    def _forget(self, idx: np.ndarray) -> None:
        self.buffer.keep(idx)  # the episode joins the store; the oldest leaves beyond K
