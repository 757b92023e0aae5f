"""CACLA (Van Hasselt & Wiering 2007), online, batched over a population.

At every decision step, with the critic before its update:
  delta = r + gamma V(s') (1 - absorbing) - V(s)
  critic: one SGD step on (V(s) - target)^2 / 2 with rate alpha_critic;
  actor:  if delta > 0, one SGD step on (pi(s) - a)^2 / 2 toward the executed action a with rate
          alpha_actor; CACLA+Var makes that ceil(delta / sqrt(var)) steps, with the running
          variance var <- (1 - beta) var + beta delta^2 (initially 1).
With ``alpha_per_connection`` the rates are the original code's: each divided by the number of
weights of its network, and the actor's halved again, because FANN halves the error of a tanh
output (its range is 2) before back-propagating it.

On the numba path (``fit_backend``) a decision's whole update runs compiled, agent by agent
(``nfac.engine.compiled.cacla_steps``); on the torch path in batched tensor operations. The two
compute the same steps in another order, so they agree to the last bits only.
"""

from __future__ import annotations

import numpy as np
import torch

from nfac.config import CaclaConfig
from nfac.engine import kernel
from nfac.engine.agents.common import AgentSpec, Learners, Updates, index_tensor
from nfac.engine.fit import compiled_or_torch


class CACLA(Learners):
    def __init__(self, cfg: CaclaConfig, spec: AgentSpec):
        super().__init__(cfg, spec)  # online: never busy, an episode's end needs no extra work
        n = len(self.busy)
        per = cfg.alpha_per_connection
        self.alpha_actor = cfg.alpha_actor / (2 * self.actor.size if per else 1)
        self.alpha_critic = cfg.alpha_critic / (self.critic.size if per else 1)
        self.variance = np.ones(n)
        self.sq_delta = np.zeros(n)  # this episode's sum of delta^2: reported as critic error
        self.decisions = np.zeros(n, dtype=np.int64)

    def observe(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        compiled = lambda: self._compiled(idx, s, a, r, discount, s2, absorbing)  # noqa: E731
        if compiled_or_torch(self._backend, compiled):
            return
        t = index_tensor(idx)
        x, x2 = torch.from_numpy(s)[:, None, :], torch.from_numpy(s2)[:, None, :]
        col = lambda v: torch.from_numpy(np.asarray(v, dtype=np.float64))[:, None, None]  # noqa: E731

        # one pass over (s, s'): V(s) and V(s') before the update, and the gradient at s
        critic = self.theta_critic[t]
        w = self.critic.unpack(critic)
        values, cache = self.critic.forward(w, torch.cat([x, x2], dim=1))
        v, v2 = values[:, :1], values[:, 1:]
        delta = col(r) + col(discount) * v2 * (1 - col(absorbing)) - v
        grad = torch.empty_like(critic)
        self.critic.backward(
            w, cache, torch.cat([-delta, torch.zeros_like(delta)], dim=1), self.critic.unpack(grad)
        )
        critic -= self.alpha_critic * grad
        self.theta_critic[t] = critic

        delta_np = delta[:, 0, 0].numpy()
        if self.cfg.variance:
            var = (1 - self.cfg.beta) * self.variance[idx] + self.cfg.beta * delta_np**2
            self.variance[idx] = var
            times = np.where(delta_np > 0, np.ceil(delta_np / np.sqrt(var)), 0)
        else:
            times = (delta_np > 0).astype(np.float64)
        actor, target_a = self.theta_actor[t], col(a)
        for k in range(int(np.nan_to_num(times, nan=0.0).max(initial=0))):
            chosen = col(times > k)
            step = self.actor.gradient(actor, x, lambda y, c=chosen: (y - target_a) * c)
            actor -= self.alpha_actor * step
        self.theta_actor[t] = actor

        finite = np.isfinite(delta_np) & torch.isfinite(actor).all(1).numpy()
        self._account(idx, delta_np, finite & torch.isfinite(critic).all(1).numpy())

    def _compiled(self, idx, s, a, r, discount, s2, absorbing) -> None:
        """``observe`` on the numba path."""
        f64 = lambda v: np.ascontiguousarray(v, dtype=np.float64)  # noqa: E731
        delta, finite = np.empty(len(idx)), np.empty(len(idx), dtype=bool)
        kernel.cacla_steps(
            np.asarray(idx, dtype=np.int64), f64(s), f64(s2), f64(a), f64(r), f64(discount),
            f64(absorbing), self.theta_critic.numpy(), self.theta_actor.numpy(), self.variance,
            delta, finite, self.critic.inputs, self.critic.hidden, self.actor.hidden,
            kernel.options(self.critic, "squared", "irprop-"),
            kernel.options(self.actor, "squared", "irprop-"), self.alpha_critic,
            self.alpha_actor, self.cfg.beta, self.cfg.variance,
        )  # fmt: skip
        self._account(idx, delta, finite)

    def _account(self, idx: np.ndarray, delta: np.ndarray, finite: np.ndarray) -> None:
        """This decision's delta into the episode's statistics; agents whose numbers are not
        all ``finite`` any more diverged."""
        self.sq_delta[idx] += delta**2
        self.decisions[idx] += 1
        self.diverged[idx] |= ~finite

    def advance_updates(self) -> Updates:
        out = super().advance_updates()
        idx = out.idx
        out.critic_error = self.sq_delta[idx] / np.maximum(self.decisions[idx], 1)
        self.sq_delta[idx], self.decisions[idx] = 0.0, 0
        return out
