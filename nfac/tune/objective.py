"""What a trial is scored by: Figure 2 read as one number (docs/tuning.md), from a population of
tuning seeds trained together."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from envs.tasks import MAX_STEPS, TASKS
from nfac.config import SB3_AGENTS, TrainConfig, from_dict
from nfac.engine.baselines import make_run

QUARTILES = (0.25, 0.5, 0.75)  # Figure 2's curves (numpy's linear interpolation, as analysis/)
OBJECTIVE = "mean over episodes of the quartile and median curves of best-so-far steps"


def judged(world: str | dict[str, Any]) -> dict[str, Any]:
    """How a world is judged (``EnvConfig.facts``): a paper world by name, or the facts."""
    if isinstance(world, dict):
        return world
    return {"measure": "steps", "lower_is_better": TASKS[world].lower_is_better}


def _worst(df: pd.DataFrame, facts: dict[str, Any]) -> float:
    """What a missing episode (a diverged agent's) counts as: failing. Steps: the limit's worst;
    a return: the worst best-so-far any seed had."""
    if facts["measure"] == "steps":
        return MAX_STEPS if facts["lower_is_better"] else 0
    best = df["best"].astype(float)
    return float(best.max() if facts["lower_is_better"] else best.min())


def score(
    df: pd.DataFrame, world: str | dict[str, Any], episodes: int, seeds: Sequence[int]
) -> float:
    """Figure 2 as one number: the mean over episodes 1..``episodes`` of its three curves, the
    quartiles and median over seeds of best-so-far steps (the area under them, normalised).

    Quartiles, not only the median: the paper's claims are quartiles (the episode at which 75% of
    runs reach the Acrobot goal, or 25% hold the pole), and with a few seeds the median alone is
    flat until half of them succeed, leaving the sampler nothing to follow. A diverged agent's
    rows stop where its numbers became NaN; it counts as failing from then on (500 steps on
    Acrobot, 0 on Cartpole), so a setting is never rewarded for blowing up after a lucky start."""
    worst = _worst(df, judged(world))
    best = df.pivot(index="episode", columns="seed", values="best").astype(float)
    best = best.reindex(index=range(1, episodes + 1), columns=list(seeds)).fillna(worst)
    return float(np.quantile(best.to_numpy(), QUARTILES, axis=1).mean())


def outcome(df: pd.DataFrame, world: str | dict[str, Any], seeds: Sequence[int]) -> dict[str, Any]:
    """Per-seed facts of a run, kept with its trial: final best, goal reached, divergence."""
    last = df.groupby("seed").last()
    facts = judged(world)
    if facts["measure"] == "steps":
        lower = facts["lower_is_better"]
        reached = (last.best < MAX_STEPS) if lower else (last.best >= MAX_STEPS)
        kind = int
    else:  # a Gymnasium task: solved by its threshold, if it has one
        reached, kind = df.groupby("seed").goal.any(), float
    return {
        "trained_episodes": int(last.episode.max()) if len(last) else 0,
        "final_best": [kind(last.best[s]) if s in last.index else None for s in seeds],
        "reached_goal": int(reached.sum()),
        "diverged_seeds": [int(s) for s in last.index[last.diverged.astype(bool)]],
    }


def with_agent(train: TrainConfig, settings: dict[str, Any]) -> TrainConfig:
    """``train`` with some agent settings replaced, validated."""
    plain = dataclasses.asdict(train)
    plain["agent"].update(settings)
    return from_dict(plain)


def evaluate(
    train: TrainConfig,
    seeds: Sequence[int],
    milestones: Sequence[int] | None = None,
    report: Callable[[float, int, pd.DataFrame], None] | None = None,
    check: Callable[[int, pd.DataFrame], None] | None = None,
    check_every: int = 0,
) -> tuple[float, pd.DataFrame]:
    """Train ``seeds`` as one population and score it; ``report(score, episode, frame)`` is called
    at each milestone (it may raise ``optuna.TrialPruned`` to stop), and ``check(episode, frame)``
    every ``check_every`` episodes between them (it may raise too). SB3's models train to the end
    at once: their only milestone is the last."""
    run = make_run(train, seeds=list(seeds))
    value, df = float("nan"), None
    milestones = list(milestones or [train.episodes])
    if train.agent.name in SB3_AGENTS:
        milestones, check = [train.episodes], None
    stops = set(milestones)
    if check is not None and check_every > 0:
        stops |= set(range(check_every, train.episodes, check_every))
    for m in sorted(stops):
        df = run.run(until=m)
        if check is not None:
            check(m, df)
        if m in milestones:
            value = score(df, train.env.facts(), m, seeds)
            if report is not None:
                report(value, m, df)
    return value, df


def cpu_per_episode(df: pd.DataFrame) -> float:
    """CPU-seconds per agent-episode so far: ``cpu_time`` is the population's process CPU when
    each episode ended, so its latest value over the agent-episodes recorded."""
    return float(df["cpu_time"].max()) / len(df) if len(df) else 0.0
