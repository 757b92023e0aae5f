"""Neural Fitted Actor-Critic (Zimmer, Boniface, Dutech 2016), batched over a population.

After each episode, on that episode's transitions only (on-policy):
  1. actor first: delta = r + gamma V(s') (1 - absorbing) - V(s) with the critic *before* this
     update; fit the actor by iRprop- toward the executed action a where delta > 0 and toward its
     own output u where delta <= 0 (eq. 5; the second term can be switched off);
  2. critic second, fitted V iteration: targets r + gamma V_k(s') (1 - absorbing), fit V_{k+1} by
     iRprop- (optionally from a fresh initialisation), until the fit error settles twice in a row
     or the iteration cap. The critic kept is the last iterate, or (``critic_selection=best``,
     the original's ``min_stochastic`` rule) the lowest-error one, the loop then also stopping
     after more than 10 non-improving iterations or once the error is below the tolerance.
Agents advance through these stages independently: every call of ``advance_updates`` runs one
Rprop epoch (torch path), or every epoch of the current fit (numba path: one fitted iteration per
call), for every agent fitting its actor and for every agent fitting its critic, whatever
iteration it is in, so nobody waits for the population's slowest fit.
"""

from __future__ import annotations

import numpy as np
import torch

from nfac.config import NfacConfig
from nfac.engine.agents.common import AgentSpec, Learners, Updates, index_tensor, stacked_init
from nfac.engine.buffer import EpisodeBuffer
from nfac.engine.fit import NO_AGENTS, Fitting, outputs

CRITIC_RESTART_SCALE = 0.025  # "from scratch": critic weights uniform in [-0.025, 0.025]
PATIENCE = 10  # critic_selection=best: stop after more than this many non-improving iterations


class NFAC(Learners):
    def __init__(self, cfg: NfacConfig, spec: AgentSpec, episodes: int = 1):
        """``episodes``: how many whole episodes a fit may hold (1: NFAC's own, on-policy)."""
        super().__init__(cfg, spec)  # busy: from an episode's end to its update's end
        n, capacity = len(self.busy), spec.capacity * episodes
        self.init_rngs = spec.init_rngs  # the critic's restarts draw from them too
        self.buffer = self._new_buffer(n, spec)
        rules = {
            "error": cfg.error_function,
            "rprop": cfg.rprop,
            "fann_convergence": cfg.fann_convergence,
        }
        self.actor_fit = Fitting(
            self.actor, n, capacity, cfg.actor_tolerance, cfg.actor_epochs, **rules
        )
        self.critic_fit = Fitting(
            self.critic, n, capacity, cfg.critic_tolerance, cfg.critic_epochs, **rules
        )
        # critic_selection=best: each agent's lowest-error iterate of the current update, and the
        # iterations since it (more than PATIENCE of them end the update)
        self.best_critic = torch.zeros_like(self.theta_critic)
        self.best_error = np.full(n, np.inf)
        self.non_improving = np.zeros(n, dtype=np.int64)
        self.iteration = np.zeros(n, dtype=np.int64)
        self.iteration_error = np.full(n, np.nan)
        self.iteration_calm = np.zeros(n, dtype=np.int64)
        self.epochs = np.zeros(n, dtype=np.int64)

    # -- acting (Learners.act), and the episode's transitions into the buffer ----------------
    def _new_buffer(self, n: int, spec: AgentSpec):
        return EpisodeBuffer(n, spec.capacity, spec.obs_dim)

    def observe(self, idx, s, u, a, r, discount, s2, absorbing) -> None:
        self.buffer.add(idx, s, u, a, r, discount, s2, absorbing)

    # -- what the fits see (the off-policy variant, nfac/engine/agents/offnfac.py, changes these)
    def _actor_batch(self, idx: np.ndarray):
        """The actor's data: the episode's transitions, and each agent's dataset length."""
        return self.buffer.batch(idx), self.buffer.length[idx]

    def _critic_batch(self, idx: np.ndarray):
        return self.buffer.batch(idx), self.buffer.length[idx]

    def _one_step(self, idx: np.ndarray, d) -> torch.Tensor:
        """r + gamma V(s') (1 - absorbing) with the current critic."""
        return d["r"] + d["discount"] * self._values(idx, d["s2"]) * (1 - d["absorbing"])

    def _advantages(self, idx: np.ndarray, d) -> torch.Tensor:
        """delta, with the critic before this update: its sign decides the actor's targets."""
        return self._one_step(idx, d) - self._values(idx, d["s"])

    def _own_outputs(self, idx: np.ndarray, d) -> torch.Tensor:
        """pi(s) as the actor gives it now: the greedy actions it took in this episode."""
        return d["u"]

    def _greedy(self, d) -> torch.Tensor:
        """Where the executed action is the current actor's own output."""
        return d["a"] == d["u"]

    def _critic_targets(self, idx: np.ndarray, d) -> torch.Tensor:
        return self._one_step(idx, d)

    def _forget(self, idx: np.ndarray) -> None:
        """The update of agents ``idx`` ended: their next episode starts afresh."""
        self.buffer.clear(idx)

    # -- updating ----------------------------------------------------------------------------
    def end_episode(self, idx: np.ndarray) -> None:
        """Start the update of agents ``idx``: build the actor's targets and start its fit."""
        if len(idx) == 0:
            return
        self.busy[idx] = True
        self.epochs[idx] = 0
        d, lengths = self._actor_batch(idx)
        improved = self._advantages(idx, d) > 0
        y = torch.where(improved, d["a"], self._own_outputs(idx, d))
        use = improved | torch.tensor(self.cfg.actor_on_nonpositive)
        self.actor_fit.start(
            idx,
            d["s"],
            y,
            d["valid"] * use,
            lengths,
            keep_rprop=self.cfg.persist_actor_rprop,
            own=~improved | self._greedy(d),  # toward pi(s) itself: delta <= 0, or greedy
        )
        self.iteration[idx] = 0
        self.iteration_error[idx] = np.nan
        self.iteration_calm[idx] = 0
        self.best_error[idx] = np.inf
        self.non_improving[idx] = 0

    def _values(self, idx: np.ndarray, s: torch.Tensor) -> torch.Tensor:
        return outputs(self.critic, self.theta_critic, idx, s, self._backend)

    def _next_critic_iteration(self, idx: np.ndarray) -> None:
        """Targets from the current critic V_k, then (optionally) a fresh critic to fit V_{k+1}."""
        if len(idx) == 0:
            return
        d, lengths = self._critic_batch(idx)
        target = self._critic_targets(idx, d)
        if self.cfg.critic_from_scratch:
            self.theta_critic[index_tensor(idx)] = stacked_init(
                self.critic, [self.init_rngs[i] for i in idx], CRITIC_RESTART_SCALE
            )
        self.iteration[idx] += 1
        self.critic_fit.start(idx, d["s"], target, d["valid"], lengths)

    def advance_updates(self) -> Updates:
        """One Rprop epoch for every fitting agent; returns the agents whose update ended."""
        finished = []
        threads = torch.get_num_threads()
        done, bad = self.actor_fit.epoch(self.theta_actor, self._backend, threads)
        if len(done):
            finished.append(self._stop(done[bad], diverged=True))
            done = done[~bad]
            self.epochs[done] += self.actor_fit.epochs[done]
            self._next_critic_iteration(done)

        done, bad = self.critic_fit.epoch(self.theta_critic, self._backend, threads)
        if len(done):
            finished.append(self._stop(done[bad], diverged=True))
            done = done[~bad]
            self.epochs[done] += self.critic_fit.epochs[done]
            error = self.critic_fit.mse[done]
            settled = np.abs(error - self.iteration_error[done]) < self.cfg.iteration_tolerance
            self.iteration_calm[done] = np.where(settled, self.iteration_calm[done] + 1, 0)
            self.iteration_error[done] = error
            last = (self.iteration_calm[done] >= 2) | (
                self.iteration[done] >= self.cfg.fitted_iterations
            )
            if self.cfg.critic_selection == "best":
                last |= self._keep_best(done, error)
            self._next_critic_iteration(done[~last])
            finished.append(self._stop(done[last]))
        return Updates.concat(finished) if finished else Updates.without_fit(NO_AGENTS)

    def _keep_best(self, idx: np.ndarray, error: np.ndarray) -> np.ndarray:
        """The original's ``min_stochastic`` bookkeeping after a fitted iteration of agents
        ``idx``: remember the iterate if its error is the lowest so far (ties included), count
        the others; returns where it stops the loop (more than 10 non-improving iterations, or
        the error below the tolerance from the third iteration on)."""
        better = error <= self.best_error[idx]
        self.best_critic[index_tensor(idx[better])] = self.theta_critic[index_tensor(idx[better])]
        self.best_error[idx] = np.where(better, error, self.best_error[idx])
        self.non_improving[idx] = np.where(better, 0, self.non_improving[idx] + 1)
        below = (error < self.cfg.iteration_tolerance) & (self.iteration[idx] >= 3)
        return (self.non_improving[idx] > PATIENCE) | below

    def _stop(self, idx: np.ndarray, diverged: bool = False) -> Updates:
        """End the update of agents ``idx`` (finished, or diverged and frozen from now on)."""
        if self.cfg.critic_selection == "best" and not diverged and len(idx):
            self.theta_critic[index_tensor(idx)] = self.best_critic[index_tensor(idx)]
            self.iteration_error[idx] = self.best_error[idx]
        self.diverged[idx] |= diverged
        self.busy[idx] = False
        self._forget(idx)
        return Updates(
            idx,
            self.iteration_error[idx].copy(),
            self.iteration[idx].copy(),
            self.epochs[idx].copy(),
        )
