"""The population run: P agents, one seed each, trained in lockstep-free rounds in one process.

Every round, the agents that are acting take one decision step together (one batched forward, one
batched physics step per repeated action), and the agents that are updating advance one epoch in
whatever stage of their update they are in. An agent whose update ends starts its next episode in
the next round without waiting for the others. Agent p's trajectory depends only on its seed:
its three RNG streams (world, exploration, initialisation) come from ``SeedSequence(seed)``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import pandas as pd
import torch

from envs import MAX_STEPS, BatchedWorlds
from envs.gym_tasks import GYM
from nfac.config import TrainConfig
from nfac.engine.agents import AGENT_CLASSES
from nfac.engine.agents.common import AgentSpec
from nfac.engine.explore import explorer
from nfac.engine.inputs import Inputs

COLUMNS = [
    "agent",
    "env",
    "seed",
    "episode",
    "steps",
    "measure",
    "return",
    "goal",
    "best",
    "critic_error",
    "fitted_iterations",
    "epochs",
    "wall_time",
    "cpu_time",
    "diverged",
]
TIMES = ("wall_time", "cpu_time")  # the columns that differ between two runs of one seed


def make_worlds(cfg: TrainConfig, n: int):
    """``n`` copies of the run's world: the paper's batched MuJoCo worlds, or a Gymnasium task
    stepped in lockstep (``envs.GymWorlds``)."""
    if cfg.env.name == GYM:
        from envs.gym_world import GymWorlds

        return GymWorlds(cfg.env.id, n)
    return BatchedWorlds(cfg.env.name, n, cfg.env.integrator)


def seed_streams(seed: int) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    """An agent's own world, exploration and initialisation RNGs."""
    world, explore, init = np.random.SeedSequence(seed).spawn(3)
    return np.random.default_rng(world), np.random.default_rng(explore), np.random.default_rng(init)


class PopulationRun:
    """Trains ``cfg.population`` agents (seeds ``cfg.seeds``) for ``cfg.episodes`` episodes each,
    or until an agent has taken ``cfg.steps`` environment steps (its decision that reaches them
    is its last, and an episode it cuts short is not recorded)."""

    def __init__(self, cfg: TrainConfig, seeds: list[int] | None = None):
        self.cfg = cfg
        self.seeds = np.array(cfg.seeds if seeds is None else seeds, dtype=np.int64)
        n = len(self.seeds)
        world_rngs, explore_rngs, init_rngs = zip(
            *(seed_streams(int(s)) for s in self.seeds), strict=True
        )
        self.worlds = make_worlds(cfg, n)
        self.worlds.seed(list(world_rngs))
        self.gym = cfg.env.name == GYM
        horizon = self.worlds.task.episode_limit if self.gym else MAX_STEPS
        a = cfg.agent
        self.inputs = Inputs(n, self.worlds.obs_dim, a.standard_score, a.time_input, horizon)
        spec = AgentSpec(
            self.inputs.dim,
            math.ceil(horizon / a.decision_each),
            explorer(cfg.env.exploration, a.epsilon, a.sigma),
            list(init_rngs),
            list(explore_rngs),
            cfg.env.exploration,
        )
        self.agent = AGENT_CLASSES[a.name](a, spec)
        everyone = np.arange(n)
        self.obs = self.inputs.see(everyone, self.worlds.reset(), self.worlds.steps)
        self.done = np.zeros(n, dtype=bool)
        self.episodes = np.zeros(n, dtype=np.int64)  # completed episodes
        self.used = np.zeros(n, dtype=np.int64)  # environment steps of the ended episodes
        self.returns = np.zeros(n)
        self.length = np.zeros(n, dtype=np.int64)  # steps of the episode that ended
        self.measure = np.zeros(n)  # the world's measure of it (envs/tasks.py, envs/gym_tasks.py)
        self.goal = np.zeros(n, dtype=bool)
        self.reached = np.zeros(n, dtype=bool)  # the goal, in any episode so far
        lower = self.worlds.task.lower_is_better
        if self.gym:  # the return: any real number
            self.best = np.full(n, np.inf if lower else -np.inf)
        else:  # steps: whole numbers within the episode limit
            self.best = np.full(n, MAX_STEPS if lower else -1, dtype=np.int64)
        self._better = np.minimum if lower else np.maximum
        self.elapsed = 0.0
        self.cpu_elapsed = 0.0
        self._rows: list[dict[str, np.ndarray]] = []

    def _decide(self, target: int) -> None:
        """One decision step of every acting agent (the action repeated ``decision_each`` times);
        agents that have finished ``target`` episodes wait.

        The stored reward is the repeat's discounted sum; the bootstrap's discount is gamma^k
        over the k steps the decision lasted (``discount=per_step``, the semi-MDP form), or gamma
        whatever k (``per_decision``, the original code)."""
        idx = np.flatnonzero(~self.done & ~self.agent.busy & (self.episodes < target))
        if len(idx) == 0:
            return
        s = self.obs[idx]
        u, a = self.agent.act(idx, s)
        reward, discount = np.zeros(len(idx)), np.ones(len(idx))
        absorbing, truncated = np.zeros(len(idx), bool), np.zeros(len(idx), bool)
        over = np.zeros(len(idx), bool)
        for _ in range(self.cfg.agent.decision_each):
            live = np.flatnonzero(~over)
            if len(live) == 0:
                break
            out = self.worlds.step(a[live], idx[live])
            reward[live] += discount[live] * out.reward
            discount[live] *= self.cfg.agent.gamma
            self.returns[idx[live]] += out.reward
            absorbing[live], truncated[live] = out.terminated, out.truncated
            over[live] = out.terminated | out.truncated
        if self.cfg.agent.discount == "per_decision":
            discount = np.full(len(idx), self.cfg.agent.gamma)
        s2 = self.inputs.see(idx, self.worlds.observe(idx), self.worlds.steps[idx])
        self.agent.observe(idx, s, u, a, reward, discount, s2, absorbing)
        self.obs[idx] = s2
        over |= self.agent.diverged[idx]  # a diverged agent is frozen: its episode ends here
        if self.cfg.steps is not None:  # out of steps mid-episode: stop, the episode unrecorded
            spent = ~over & (self.used[idx] + self.worlds.steps[idx] >= self.cfg.steps)
            self.done[idx[spent]] = True
        ended = idx[over]
        if len(ended):
            w = self.worlds
            self.used[ended] += w.steps[ended]
            self.length[ended] = w.steps[ended]
            if self.gym:  # the episode's return, and the task's solved threshold if it has one
                measure = self.returns[ended]
                threshold = w.task_info.threshold
                goal = np.zeros(len(ended), bool) if threshold is None else measure >= threshold
            else:
                measure, goal = w.task.measure(w.steps[ended], absorbing[over], truncated[over])
                self.length[ended] = measure  # the paper's worlds: `steps` is their measure
            self.measure[ended], self.goal[ended] = measure, goal
            self.reached[ended] |= goal
            self.best[ended] = self._better(self.best[ended], measure)
            self.agent.end_episode(ended)

    def _finish_updates(self) -> int:
        """Record the episodes whose update just ended; start their agents' next episode."""
        up = self.agent.advance_updates()
        idx = up.idx
        if len(idx) == 0:
            return 0
        self.episodes[idx] += 1
        k = len(idx)
        self._rows.append(
            {
                "seed": self.seeds[idx],
                "episode": self.episodes[idx].copy(),
                "steps": self.length[idx].copy(),
                "measure": self.measure[idx].copy(),
                "return": self.returns[idx].copy(),
                "goal": self.goal[idx].copy(),
                "best": self.best[idx].copy(),
                "critic_error": up.critic_error,
                "fitted_iterations": up.fitted_iterations,
                "epochs": up.epochs,
                "wall_time": np.full(k, self.elapsed + self._clock()),
                "cpu_time": np.full(k, self.cpu_elapsed + self._cpu_clock()),
                "diverged": self.agent.diverged[idx].copy(),
            }
        )
        self.done[idx] |= self.agent.diverged[idx] | (self.episodes[idx] >= self.cfg.episodes)
        if self.cfg.steps is not None:
            self.done[idx] |= self.used[idx] >= self.cfg.steps
        again = idx[~self.done[idx]]
        if len(again):
            self.obs[again] = self.inputs.see(
                again, self.worlds.reset(again), self.worlds.steps[again]
            )
        self.returns[idx] = 0.0
        return k

    def _clock(self) -> float:
        return time.perf_counter() - self._started

    def _cpu_clock(self) -> float:
        """This process's CPU seconds since ``run`` started (all agents' together)."""
        return time.process_time() - self._cpu_started

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("_started", None)
        state.pop("_cpu_started", None)
        return state

    pausable = True  # run(until=) stops every agent at an episode and goes on from there

    @property
    def resumable(self) -> bool:
        """Whether a checkpoint can hold the run: the paper's worlds' state is arrays; a
        Gymnasium task's lives inside its envs, which no checkpoint can restore."""
        return not self.gym

    @property
    def finished(self) -> bool:
        return bool((self.done | (self.episodes >= self.cfg.episodes)).all())

    def run(
        self, progress: Callable[[int, int], None] | None = None, until: int | None = None
    ) -> pd.DataFrame:
        """Train until every agent has finished ``until`` episodes (all of them by default).

        ``progress(agent_episodes_done, agents_at_goal)`` is called after each round. A run can
        be stopped at any ``until``, saved (``nfac.store.checkpoint``, no pickle), and continued:
        each agent's results do not depend on where the run was cut, because no agent depends on
        another.
        """
        torch.set_num_threads(self.cfg.threads)
        target = self.cfg.episodes if until is None else min(until, self.cfg.episodes)
        self._started, self._cpu_started = time.perf_counter(), time.process_time()
        while not (self.done | (self.episodes >= target)).all():
            self._decide(target)
            finished = self._finish_updates()
            if progress is not None and finished:
                progress(finished, int(self.reached.sum()))
        self.elapsed += self._clock()
        self.cpu_elapsed += self._cpu_clock()
        return self.frame()

    def frame(self) -> pd.DataFrame:
        """The tidy results so far: one row per (agent, episode), sorted by seed and episode."""
        if not self._rows:
            return pd.DataFrame(columns=COLUMNS)
        # one block from now on: a checkpoint (every 50 episodes of a campaign) then saves a few
        # arrays, not a few per round since the start (saving those made cheap runs 6x slower)
        self._rows = [{k: np.concatenate([r[k] for r in self._rows]) for k in self._rows[0]}]
        df = pd.DataFrame(self._rows[0])
        df.insert(0, "env", self.cfg.env.world)
        df.insert(0, "agent", self.cfg.agent.name)
        return df[COLUMNS].sort_values(["seed", "episode"], ignore_index=True)
