"""P worlds stepped at once: one MjModel, P physics-state vectors, one C call per step.

MuJoCo's ``rollout`` steps a batch of states in C, so the per-world cost of a batched step is the
physics itself rather than Python call overhead. A world's state is MuJoCo's full physics state
(time, qpos, qvel, act, ...), which is all ``mj_step`` reads for these contact-free worlds; stepping
state vectors is bit-for-bit stepping P separate ``MjData`` (tested).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout
from numpy.typing import ArrayLike

from envs.tasks import TASKS
from envs.worlds import load_model

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS

Seed = int | np.random.SeedSequence | np.random.Generator


def checked_actions(actions: ArrayLike, finished: np.ndarray, action_dim: int) -> np.ndarray:
    """The actions for the worlds about to step, as float64 ``[n, action_dim]``; refused (one
    line) if any is NaN or infinite, or if one of those worlds (``finished``: theirs) has
    ended its episode. Every batched world checks its step through this."""
    actions = np.asarray(actions, dtype=np.float64).reshape(len(finished), action_dim)
    if not np.all(np.isfinite(actions)):
        raise ValueError("actions must be finite numbers; got NaN or infinity")
    if finished.any():
        raise RuntimeError("a world was stepped after its episode ended; call reset() first")
    return actions


def as_generator(seed: Seed) -> np.random.Generator:
    """A world's own RNG from an int seed, a SeedSequence or an existing Generator."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


@dataclass(frozen=True)
class Step:
    """What a batched step returns, for the worlds that were stepped (in the order given)."""

    obs: np.ndarray  # [n, 4]
    reward: np.ndarray  # [n]
    terminated: np.ndarray  # [n] bool: absorbing (goal or failure)
    truncated: np.ndarray  # [n] bool: time limit, not absorbing


class BatchedWorlds:
    """``n`` independent copies of one world, each reset from its own RNG.

    ``reset`` and ``step`` take an optional index array so a caller can advance any subset of the
    worlds (agents that are still acting) while the others wait.
    """

    def __init__(self, world: str, n: int, integrator: str = "euler"):
        if world not in TASKS:
            raise ValueError(f"unknown world {world!r}; choose one of {', '.join(TASKS)}")
        if n < 1:
            raise ValueError(f"the number of worlds must be >= 1, got {n}")
        self.world = world
        self.n = n
        self.model = load_model(world, integrator)
        self.task = TASKS[world](self.model)
        self._scratch = [mujoco.MjData(self.model)]
        self._rollout = rollout.Rollout(nthread=0)
        self._models = [self.model] * n
        self._qpos = mujoco.mj_stateSize(self.model, mujoco.mjtState.mjSTATE_TIME)
        self._qvel = self._qpos + self.model.nq
        self.state = np.zeros((n, mujoco.mj_stateSize(self.model, STATE_SPEC)))
        self.steps = np.zeros(n, dtype=np.int64)
        self.memory = self.task.initial_memory(n)
        self.finished = np.ones(n, dtype=bool)  # a world must be reset before it is stepped
        self.rngs = [np.random.default_rng(i) for i in range(n)]
        self.obs_dim = 4
        self.action_dim = self.model.nu

    def __getstate__(self) -> dict:
        """Picklable (for checkpoints): the C rollout engine is rebuilt on load."""
        state = self.__dict__.copy()
        del state["_rollout"], state["_scratch"], state["_models"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._scratch = [mujoco.MjData(self.model)]
        self._rollout = rollout.Rollout(nthread=0)
        self._models = [self.model] * self.n

    def seed(self, seeds: Sequence[Seed]) -> None:
        """Give world i its own RNG stream (int, SeedSequence or Generator)."""
        if len(seeds) != self.n:
            raise ValueError(f"need {self.n} seeds, got {len(seeds)}")
        self.rngs = [as_generator(s) for s in seeds]

    def _index(self, idx: np.ndarray | None) -> np.ndarray:
        return np.arange(self.n) if idx is None else np.asarray(idx, dtype=np.int64)

    def _advance(self, states: np.ndarray, control: np.ndarray) -> np.ndarray:
        """Step each state through its controls ``[n, nstep, nu]``; return the final states."""
        n, nstep = control.shape[:2]
        out = np.empty((n, nstep, states.shape[1]))
        self._rollout.rollout(
            self._models[:n],
            self._scratch,
            np.ascontiguousarray(states),
            np.ascontiguousarray(control),
            control_spec=mujoco.mjtState.mjSTATE_CTRL,
            nstep=nstep,
            state=out,
            sensordata=np.empty((n, nstep, 0)),
            skip_checks=True,
        )
        return out[:, -1]

    def observe(self, idx: np.ndarray | None = None) -> np.ndarray:
        idx = self._index(idx)
        s = self.state[idx]
        return self.task.observe(self._qpos_of(s), self._qvel_of(s))

    def _qpos_of(self, s: np.ndarray) -> np.ndarray:
        return s[:, self._qpos : self._qpos + self.model.nq]

    def _qvel_of(self, s: np.ndarray) -> np.ndarray:
        return s[:, self._qvel : self._qvel + self.model.nv]

    def reset(self, idx: np.ndarray | None = None) -> np.ndarray:
        """Start a new episode in the given worlds (all by default); return their observations."""
        idx = self._index(idx)
        qpos, qvel, warmup = self.task.start(
            [self.rngs[i] for i in idx], self.model.nq, self.model.nv
        )
        s = np.zeros((len(idx), self.state.shape[1]))
        s[:, self._qpos : self._qpos + self.model.nq] = qpos
        s[:, self._qvel : self._qvel + self.model.nv] = qvel
        if warmup.shape[1]:  # steps before the episode starts (the cartpole's push)
            s = self._advance(s, warmup)
        self.state[idx] = s
        self.steps[idx] = 0
        self.memory[idx] = self.task.initial_memory(len(idx))
        self.finished[idx] = False
        return self.observe(idx)

    def step(self, actions: np.ndarray, idx: np.ndarray | None = None) -> Step:
        """Apply actions in [-1, 1] (clipped) for one physics step of the given worlds."""
        idx = self._index(idx)
        actions = checked_actions(actions, self.finished[idx], self.action_dim)
        control = np.clip(actions, -1.0, 1.0)[:, None, :]
        s = self._advance(self.state[idx], control)
        self.state[idx] = s
        self.steps[idx] += 1
        qpos = self._qpos_of(s)
        outcome = self.task.judge(qpos, self.steps[idx], self.memory[idx])
        self.memory[idx] = outcome.memory
        self.finished[idx] = outcome.terminated | outcome.truncated
        obs = self.task.observe(qpos, self._qvel_of(s))
        return Step(obs, outcome.reward, outcome.terminated, outcome.truncated)
