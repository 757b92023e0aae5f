"""Gymnasium tasks as worlds (``env=gym env.id=<id>``): what each task is measured by, in one
table, and the check that the engine can serve it (flat Box observations, Box actions).

A task's conventions are declared once, in ``CONVENTIONS``: its measure (the episode's return),
its direction (higher is better), its episode limit (the ``TimeLimit`` Gymnasium registers) and
its solved threshold where one is conventional (Gymnasium's ``spec.reward_threshold``;
``tests/test_gym_world.py`` holds the table to the specs). A Box/Box task not in the table gets
the defaults: the return, higher is better, the spec's ``max_episode_steps`` and
``reward_threshold``. The paper's worlds keep their own measures (``envs/tasks.py``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from envs.tasks import MEASURES, RETURN

GYM = "gym"  # env.name of a Gymnasium task; env.id names the task


@dataclass(frozen=True)
class Conventions:
    """How a task is judged: ``measure`` per episode, which direction is better, the episode
    limit (steps; ``None``: the spec's) and the solved threshold (``None``: none conventional)."""

    threshold: float | None
    episode_limit: int | None = None
    measure: str = RETURN
    lower_is_better: bool = False

    def __post_init__(self) -> None:
        if self.measure not in MEASURES:  # a table entry no reader of the results knows
            raise ValueError(f"measure={self.measure!r}: must be one of {', '.join(MEASURES)}")


# The standard tasks: thresholds and limits as Gymnasium 1.x registers them.
CONVENTIONS: dict[str, Conventions] = {
    "Pendulum-v1": Conventions(threshold=None, episode_limit=200),
    "MountainCarContinuous-v0": Conventions(threshold=90.0, episode_limit=999),
    "InvertedPendulum-v5": Conventions(threshold=950.0, episode_limit=1000),
    "InvertedDoublePendulum-v5": Conventions(threshold=9100.0, episode_limit=1000),
}


class GymTaskError(ValueError):
    """A task the engine cannot serve; the message is one line naming the problem and the fix."""


@dataclass(frozen=True)
class GymTask:
    """A served Gymnasium task: its conventions and the shapes and bounds of its spaces."""

    id: str
    measure: str
    lower_is_better: bool
    episode_limit: int
    threshold: float | None
    obs_dim: int
    action_dim: int
    action_low: tuple[float, ...]
    action_high: tuple[float, ...]

    def facts(self) -> dict:
        """What the results' readers need (the manifest's ``world``): no Gymnasium to read it."""
        return {
            "name": self.id,
            "measure": self.measure,
            "lower_is_better": self.lower_is_better,
            "episode_limit": self.episode_limit,
            "threshold": self.threshold,
        }


FIX = "choose a task with Box observations and Box actions, e.g. env.id=Pendulum-v1"


@functools.cache
def gym_task(env_id: str) -> GymTask:
    """The task ``env_id`` as the engine serves it, or ``GymTaskError`` (one line) saying why
    it cannot be: an unknown id, a task that cannot be made, discrete actions, image or dict
    observations, unbounded actions, no episode limit."""
    import gymnasium as gym

    from envs.registration import register

    register()  # the paper's worlds' ids (nfac/Acrobot-v0, ...) are tasks too

    if not env_id:
        raise GymTaskError(
            "env=gym needs a task: add env.id=<Gymnasium id>, e.g. env.id=Pendulum-v1"
        )
    try:
        spec = gym.spec(env_id)
    except gym.error.Error as e:
        raise GymTaskError(
            f"invalid env.id={env_id!r}: Gymnasium has no such task ({_first_line(e)}); "
            "give a registered id, e.g. env.id=Pendulum-v1"
        ) from None
    try:
        env = gym.make(env_id)
    except Exception as e:  # a missing extra (Box2D, MuJoCo's assets), a broken entry point
        raise GymTaskError(
            f"invalid env.id={env_id!r}: the task cannot be made ({type(e).__name__}: "
            f"{_first_line(e)}); install what it needs or choose another task"
        ) from None
    try:
        obs, act = env.observation_space, env.action_space
    finally:
        env.close()
    if not isinstance(act, gym.spaces.Box):
        raise GymTaskError(
            f"invalid env.id={env_id!r}: its actions are {act}, not a Box (continuous); {FIX}"
        )
    if not isinstance(obs, gym.spaces.Box) or len(obs.shape) != 1:
        raise GymTaskError(
            f"invalid env.id={env_id!r}: its observations are {obs}, not a flat Box (images and "
            f"dicts are not served); {FIX}"
        )
    if len(act.shape) != 1 or not (np.all(np.isfinite(act.low)) and np.all(np.isfinite(act.high))):
        raise GymTaskError(
            f"invalid env.id={env_id!r}: its actions {act} are not a bounded vector; {FIX}"
        )
    rules = CONVENTIONS.get(spec.id) or Conventions(threshold=spec.reward_threshold)
    limit = rules.episode_limit or spec.max_episode_steps
    if not limit:
        raise GymTaskError(
            f"invalid env.id={env_id!r}: the task declares no episode limit (max_episode_steps); "
            "register it with one, or choose another task"
        )
    return GymTask(
        id=spec.id,
        measure=rules.measure,
        lower_is_better=rules.lower_is_better,
        episode_limit=int(limit),
        threshold=None if rules.threshold is None else float(rules.threshold),
        obs_dim=int(obs.shape[0]),
        action_dim=int(act.shape[0]),
        action_low=tuple(float(v) for v in act.low),
        action_high=tuple(float(v) for v in act.high),
    )


def _first_line(e: BaseException) -> str:
    return (str(e).strip().splitlines() or [""])[0].rstrip(".")
