"""Sample efficiency and cost side by side: what each run earns against the environment steps it
has taken, and against the CPU-seconds it has cost, as quantiles over runs on each curve's grid.

At a grid point x a run's value is its score so far: the mean measure of its last
``FINAL_EPISODES`` episodes that ended by x (the same definition as its final score,
:mod:`analysis.scores`); none before its first episode ends, nor past its last one. Steps are
the run's environment steps (the sum of its episodes' ``steps``: on a Gymnasium task each
episode's length). CPU-seconds are the run's own: a Stable-Baselines3 seed times itself
(``cpu_time``), while the engine's seeds train together in one process whose clock they share,
so each is given the population's CPU time divided by its seeds (``population``), an even share.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.load import CURVE, RUN
from analysis.scores import FINAL_EPISODES
from analysis.spec import ENVS, OWN_CLOCK

POINTS = 100  # grid points per curve, up to its longest run's end
AXES = {"steps": "environment steps", "cpu": "CPU-seconds per run"}


def with_axes(frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` (sorted by run and episode) with each row's ``env_steps`` and ``cpu_seconds``
    (the run's so far; NaN where the results have no ``cpu_time``) and ``recent`` (its score
    so far)."""
    frame = frame.sort_values(RUN + ["episode"], ignore_index=True)
    runs = frame.groupby(RUN, sort=False)
    measure = _measure(frame)
    out = frame.assign(
        env_steps=runs["steps"].cumsum().astype(float),
        recent=measure.groupby([frame[c] for c in RUN], sort=False)
        .rolling(FINAL_EPISODES, min_periods=1)
        .mean()
        .reset_index(level=list(range(len(RUN))), drop=True),
    )
    if "cpu_time" in frame:
        share = frame["population"].where(~frame["agent"].isin(OWN_CLOCK), 1)
        out["cpu_seconds"] = frame["cpu_time"].astype(float) / share
    else:
        out["cpu_seconds"] = np.nan
    return out


def _measure(frame: pd.DataFrame) -> pd.Series:
    """Each row's measure: a task's ``measure`` column, the paper's worlds' ``steps``."""
    values = frame["steps"].astype(float)
    if "measure" in frame:
        tasks = frame["env"].map(lambda e: e in ENVS and ENVS[e].measure == "measure")
        values = values.where(~tasks.astype(bool), frame["measure"].astype(float))
    return values


def efficiency_curves(frame: pd.DataFrame, axis: str, points: int = POINTS) -> pd.DataFrame:
    """Median and quartiles over runs of the score so far at ``points`` grid points of ``axis``
    (``"steps"`` or ``"cpu"``), per task and curve (each curve on its own grid). Columns: env,
    agent, label, x, n (runs present at x), runs (the curve's), q25, median, q75. Only points
    where at least half of a curve's runs are present are kept; curves without CPU times are
    left out of ``"cpu"``."""
    column = {"steps": "env_steps", "cpu": "cpu_seconds"}[axis]
    data = with_axes(frame)
    out = []
    for env, rows in data.groupby("env", sort=False):
        timed = rows[rows[column].notna()]
        for (agent, label), curve in timed.groupby(["agent", "label"], sort=False):
            grid = _grid(curve, column, points, log=axis == "cpu")
            values = np.stack(
                [
                    _at(run[column].to_numpy(), run["recent"].to_numpy(), grid)
                    for _, run in curve.groupby("seed", sort=True)
                ]
            )
            n = np.isfinite(values).sum(axis=0)
            keep = 2 * n >= len(values)
            if not keep.any():
                continue
            with np.errstate(all="ignore"):
                q25, med, q75 = np.nanquantile(values[:, keep], [0.25, 0.5, 0.75], axis=0)
            out.append(
                pd.DataFrame(
                    {
                        "env": env,
                        "agent": agent,
                        "label": label,
                        "x": grid[keep],
                        "n": n[keep],
                        "runs": len(values),
                        "q25": q25,
                        "median": med,
                        "q75": q75,
                    }
                )
            )
    columns = [*CURVE, "x", "n", "runs", "q25", "median", "q75"]
    return pd.concat(out, ignore_index=True)[columns] if out else pd.DataFrame(columns=columns)


def _grid(rows: pd.DataFrame, column: str, points: int, log: bool) -> np.ndarray:
    """A curve's ``points``: from 0 to its longest run's end (steps), or, for costs that differ
    by orders of magnitude between agents, evenly on a logarithmic scale from its earliest first
    episode's end to its costliest run's end."""
    high = float(rows[column].max())
    if not log:
        return np.linspace(0, high, points + 1)[1:]
    first = rows.groupby(RUN, sort=False)[column].min()
    low = float(first[first > 0].min()) if (first > 0).any() else high
    return np.unique(np.geomspace(low, max(high, low), points))  # one point if low == high


def _at(xs: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A run's value at each grid point: that of its last episode ended by the point; NaN
    before its first episode ends and past its last."""
    i = np.searchsorted(xs, grid, side="right") - 1
    out = np.where(i >= 0, values[np.clip(i, 0, None)], np.nan)
    return np.where(grid <= xs[-1], out, np.nan)
