"""Results in the store's format built from hand-written step sequences, for the tests.

A run is given by its per-episode `steps`; everything else (goal, best-so-far, return, ...) is
derived the way the training code defines it, so known inputs give known statistics.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.spec import ENVS, HORIZON


def run_frame(
    agent: str,
    env: str,
    seed: int,
    steps: Sequence[int] | np.ndarray,
    diverged_from: int | None = None,
    label: str | None = None,
) -> pd.DataFrame:
    """One run in the tidy long format, episodes numbered from 1.

    Goal: Acrobot reached it when steps < 500; Cartpole when the pole stayed up all 500 steps.
    `diverged_from` marks that episode and all later ones as diverged.
    """
    steps = np.asarray(steps, dtype=np.int64)
    episode = np.arange(1, steps.size + 1, dtype=np.int64)
    lower = ENVS[env].lower_is_better
    goal = steps < HORIZON if lower else steps >= HORIZON
    best = np.minimum.accumulate(steps) if lower else np.maximum.accumulate(steps)
    # Rewards as the worlds pay them: Acrobot +1 at the goal (else about the max height, 0.5
    # here); Cartpole +1 per step and -1 at a failure.
    ret = np.where(goal, 1.0, 0.5) if lower else np.where(goal, steps, steps - 2.0)
    frame = pd.DataFrame(
        {
            "agent": agent,
            "env": env,
            "seed": np.int64(seed),
            "episode": episode,
            "steps": steps,
            "return": ret.astype(float),
            "goal": goal,
            "best": best,
            "critic_error": np.nan,
            "fitted_iterations": np.zeros_like(episode),
            "epochs": np.zeros_like(episode),
            "wall_time": np.zeros(steps.size),
            "diverged": episode >= diverged_from if diverged_from else np.zeros(steps.size, bool),
        }
    )
    if label is not None:
        frame["label"] = label
    return frame


def first_success_steps(
    n_episodes: int, first: int, value: int, env: str, other: int | None = None
) -> np.ndarray:
    """Steps of a run that first succeeds at episode `first` with `value` steps.

    Before `first` every episode scores `other` (default: 500 on Acrobot, 10 on Cartpole); after it
    the run alternates between `value` and a worse score, so best-so-far stays at `value`.
    """
    lower = ENVS[env].lower_is_better
    miss = other if other is not None else (HORIZON if lower else 10)
    steps = np.full(n_episodes, miss, dtype=np.int64)
    if 1 <= first <= n_episodes:
        steps[first - 1 :: 2] = value
        steps[first::2] = min(value + 50, HORIZON) if lower else max(value - 50, 0)
    return steps


def write_run(
    directory: str | Path, frame: pd.DataFrame, manifest: dict[str, Any] | None = None
) -> Path:
    """A run directory as `nfac-train` writes it: results.parquet and manifest.json."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    frame.to_parquet(directory / "results.parquet", index=False)
    (directory / "manifest.json").write_text(json.dumps(manifest or {}, indent=2))
    return directory


def write_campaign(
    directory: str | Path, chunks: Sequence[pd.DataFrame], manifest: dict[str, Any] | None = None
) -> Path:
    """A campaign directory: manifest.json and chunks/chunk-NNN.parquet."""
    directory = Path(directory)
    (directory / "chunks").mkdir(parents=True, exist_ok=True)
    for i, chunk in enumerate(chunks):
        chunk.to_parquet(directory / "chunks" / f"chunk-{i:03d}.parquet", index=False)
    (directory / "manifest.json").write_text(json.dumps(manifest or {}, indent=2))
    return directory


# Gymnasium tasks as their manifests record them (envs/gym_tasks.py: `worlds` facts)
TASKS = {
    "Pendulum-v1": {"episode_limit": 200, "threshold": None},
    "MountainCarContinuous-v0": {"episode_limit": 999, "threshold": 90.0},
    "InvertedPendulum-v5": {"episode_limit": 1000, "threshold": 950.0},
}


def task_facts(*tasks: str) -> dict[str, dict[str, Any]]:
    """The manifest's ``worlds`` for these tasks: how each is judged."""
    return {
        t: {"name": t, "measure": "return", "lower_is_better": False, **TASKS[t]} for t in tasks
    }


def task_run(
    agent: str,
    task: str,
    seed: int,
    returns: Sequence[float] | np.ndarray,
    lengths: Sequence[int] | np.ndarray | int,
    cpu_per_step: float = 1e-3,
) -> pd.DataFrame:
    """One run on a Gymnasium task as nfac-train writes it: `measure` and `return` are the
    episode's return, `steps` its length, `cpu_time` the clock so far (`cpu_per_step` seconds
    per step)."""
    returns = np.asarray(returns, dtype=float)
    lengths = np.broadcast_to(np.asarray(lengths, dtype=np.int64), returns.shape)
    threshold = TASKS[task]["threshold"]
    goal = returns >= threshold if threshold is not None else np.zeros(returns.size, bool)
    episode = np.arange(1, returns.size + 1, dtype=np.int64)
    return pd.DataFrame(
        {
            "agent": agent,
            "env": task,
            "seed": np.int64(seed),
            "episode": episode,
            "steps": lengths,
            "measure": returns,
            "return": returns,
            "goal": goal,
            "best": np.maximum.accumulate(returns),
            "critic_error": np.nan,
            "fitted_iterations": np.zeros_like(episode),
            "epochs": np.zeros_like(episode),
            "wall_time": np.cumsum(lengths) * cpu_per_step,
            "cpu_time": np.cumsum(lengths) * cpu_per_step,
            "diverged": np.zeros(returns.size, bool),
        }
    )
