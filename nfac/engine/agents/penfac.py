"""PeNFAC (Zimmer & Weng 2019), batched over a population (read nfac/reference/penfac.py first).

Each agent collects ``batch_episodes`` episodes with its current actor, then updates on them
(on-policy) and forgets them:
  1. critic first: ``fitted_iterations`` times, lambda-returns G from the current critic
     (computed backward within each episode, G_t = y_t + g_t lambda (G_{t+1} - V(s_{t+1})), y_t
     the one-step target), then ``critic_steps`` full-batch Adam steps on 1/2 mean (V - G)^2;
  2. actor: advantages by GAE(lambda) with the fitted critic; ``actor_steps`` full-batch Adam
     steps on  sum_{A > 0} A 1/2 (a - pi(s))^2  +  beta sum 1/2 (pi_old(s) - pi(s))^2,
     pi_old(s) the greedy actions the batch was collected with. Before every step but the first,
     beta adapts to the RMS distance d between pi_old and pi: halved if d < target / 1.5,
     doubled if d > 1.5 target, then clipped to [0.01, 20] (``beta_start`` at the first update,
     then carried over with ``conserve_beta``). An agent with no positive advantage in its batch
     leaves its actor as it is (the original's rule).
Adam's moments and step counts are each agent's own and persist across updates, as the
original's solver kept them. Episodes between updates report no fit. Acting is batched over the
population; an update runs agent by agent (an update is some 40 small steps, once per batch).
"""

from __future__ import annotations

import numpy as np
import torch

from nfac.config import PenfacConfig
from nfac.engine.adam import Adam
from nfac.engine.agents.common import AgentSpec, Learners, Updates, index_tensor
from nfac.engine.episodes import EpisodeBatch, EpisodeStore
from nfac.engine.fit import NO_AGENTS
from nfac.engine.traces import lambda_returns

BETA_RANGE = (0.01, 20.0)  # the original's clip of the penalty's weight
BETA_BAND = 1.5  # beta adapts when the distance leaves [target / 1.5, 1.5 target]


class PeNFAC(Learners):
    def __init__(self, cfg: PenfacConfig, spec: AgentSpec):
        super().__init__(cfg, spec)
        n = len(self.busy)
        self.store = EpisodeStore(n, cfg.batch_episodes, spec.capacity, spec.obs_dim)
        betas = (cfg.adam_beta1, cfg.adam_beta2)
        self.actor_adam = Adam(n, self.actor.size, cfg.alpha_actor, betas, cfg.adam_epsilon)
        self.critic_adam = Adam(n, self.critic.size, cfg.alpha_critic, betas, cfg.adam_epsilon)
        self.beta = np.full(n, cfg.beta_start)

    def observe(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        self.store.add(idx, s, u, a, r, discount, s2, absorbing, np.ones(len(idx)))

    def advance_updates(self) -> Updates:
        """Agents whose episode ended: those with a full batch update now, the others wait."""
        idx, self._ended = self._ended, NO_AGENTS
        if len(idx) == 0:
            return Updates.without_fit(NO_AGENTS)
        full = self.store.count(idx) >= self.cfg.batch_episodes
        self.store.keep(idx[~full])
        parts = [Updates.without_fit(idx[~full])]
        # agent by agent, on its own unpadded batch: batched matrix products round differently
        # with the batch's size and width, and an agent must not depend on the others
        parts += [self._update(np.array([i])) for i in idx[full]]
        return Updates.concat(parts)

    def _returns(self, d: EpisodeBatch, y: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
        laid = [d.layout(x) for x in (y, v, d["discount"], d["valid"])]
        g = lambda_returns(laid[0], laid[1], laid[2], np.ones_like(laid[0]), laid[3], self.cfg.lam)
        return d.flat(g)

    def _targets(self, critic: torch.Tensor, d: EpisodeBatch) -> tuple[torch.Tensor, torch.Tensor]:
        """One-step targets and V(s) with the critic rows ``critic``."""
        v2 = self.critic.output(critic, d["s2"])
        y = d["r"] + d["discount"] * v2 * (1 - d["absorbing"])
        return y, self.critic.output(critic, d["s"])

    def _update(self, idx: np.ndarray) -> Updates:
        c, d, t = self.cfg, self.store.batch(idx), index_tensor(idx)
        valid = d["valid"]
        size = valid.sum(dim=(1, 2), keepdim=True)

        # 1. the critic: fitted iterations on lambda-returns, Adam steps on 1/2 mean (V - G)^2
        critic, error = self.theta_critic[t], np.full(len(idx), np.nan)
        for _ in range(c.fitted_iterations):
            y, v = self._targets(critic, d)
            g = self._returns(d, y, v)
            error = (((v - g) ** 2 * valid).sum(dim=(1, 2)) / size[:, 0, 0]).numpy()
            for _ in range(c.critic_steps):
                grad = self.critic.gradient(
                    critic, d["s"], lambda out, g=g: (out - g) * valid / size
                )
                critic = self.critic_adam.step(critic, idx, grad)
        self.theta_critic[t] = critic

        # 2. the actor: GAE(lambda) with the fitted critic, the penalised sign-of-advantage loss
        y, v = self._targets(critic, d)
        advantage = self._returns(d, y, v) - v
        positive = (advantage > 0) & (valid > 0)
        learn = positive.any(dim=2).any(dim=1).numpy()
        steps = np.zeros(len(idx), dtype=np.int64)
        if learn.any():
            steps[learn] = c.actor_steps
            self._fit_actor(idx[learn], d, advantage, positive, np.flatnonzero(learn))

        finite = torch.isfinite(self.theta_actor[t]).all(1) & torch.isfinite(critic).all(1)
        self.diverged[idx] |= ~finite.numpy() | ~np.isfinite(error)
        self.store.drop(idx)
        iterations = np.full(len(idx), c.fitted_iterations, dtype=np.int64)
        epochs = c.fitted_iterations * c.critic_steps + steps
        return Updates(idx, error, iterations, epochs)

    def _fit_actor(self, idx, d: EpisodeBatch, advantage, positive, rows: np.ndarray) -> None:
        """``actor_steps`` Adam steps for agents ``idx`` (rows ``rows`` of the batch ``d``)."""
        c, t, r = self.cfg, index_tensor(idx), torch.from_numpy(rows)
        s, a, u, valid = (d[name][r] for name in ("s", "a", "u", "valid"))
        weight = torch.where(positive[r], advantage[r], torch.zeros_like(advantage[r]))
        size = valid.sum(dim=(1, 2))
        beta = self.beta[idx].copy() if c.conserve_beta else np.full(len(idx), c.beta_start)
        actor = self.theta_actor[t]
        for step in range(c.actor_steps):
            w = self.actor.unpack(actor)
            out, cache = self.actor.forward(w, s)
            if step > 0 and c.trust_region:  # adapt beta to how far pi has moved from pi_old
                distance = (((u - out) ** 2 * valid).sum(dim=(1, 2)) / size).sqrt().numpy()
                beta = np.where(distance < c.beta_target / BETA_BAND, beta / 2, beta)
                beta = np.where(distance > c.beta_target * BETA_BAND, beta * 2, beta)
                beta = np.clip(beta, *BETA_RANGE)
            penalty = torch.from_numpy(beta if c.trust_region else np.zeros(len(idx)))
            grad_y = (weight * (out - a) + penalty[:, None, None] * (out - u)) * valid
            grad = torch.empty_like(actor)
            self.actor.backward(w, cache, grad_y, self.actor.unpack(grad))
            actor = self.actor_adam.step(actor, idx, grad)
        self.theta_actor[t] = actor
        self.beta[idx] = beta
