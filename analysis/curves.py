"""Per-episode curves over runs: quantiles of best-so-far and the fraction of runs at the goal.

The run is the unit of replication: each statistic at episode e is taken over the runs that have an
episode e (column `n`). Nothing is interpolated; runs of unequal length simply leave fewer runs in
the later episodes, and `n` says so.
"""

from __future__ import annotations

import pandas as pd

from analysis.load import CURVE, RUN
from analysis.spec import curve_order
from analysis.stats import wilson_interval

QUANTILE_METHOD = "linear"  # numpy/pandas default (Hyndman-Fan type 7)


def curve_pairs(frame: pd.DataFrame) -> list[tuple[str, str]]:
    """The (agent, label) curves present in `frame`, in display order."""
    pairs = frame[["agent", "label"]].drop_duplicates().itertuples(index=False, name=None)
    return curve_order(list(pairs))


def curve_rows(frame: pd.DataFrame, agent: str, label: str) -> pd.DataFrame:
    """The rows of one curve: every run of `agent` under `label` (in `frame`'s order)."""
    return frame[(frame["agent"] == agent) & (frame["label"] == label)]


def quantile_curves(frame: pd.DataFrame, value: str = "best") -> pd.DataFrame:
    """Median and quartiles of `value` over runs, per (env, agent, label, episode).

    Columns: env, agent, label, episode, n, q25, median, q75. Quantiles use linear interpolation
    between order statistics (numpy's default), so with 5 runs q25/median/q75 are the 2nd/3rd/4th
    smallest values.
    """
    groups = frame.groupby(CURVE + ["episode"], sort=True)[value]
    out = pd.DataFrame(
        {
            "n": groups.size(),
            "q25": groups.quantile(0.25, interpolation=QUANTILE_METHOD),
            "median": groups.median(),
            "q75": groups.quantile(0.75, interpolation=QUANTILE_METHOD),
        }
    )
    return out.reset_index()


def reached_so_far(frame: pd.DataFrame) -> pd.Series:
    """Per row: has this run reached its goal at this episode or any earlier one?"""
    return frame.groupby(RUN, sort=False)["goal"].cummax().astype(bool)


def success_curves(frame: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """Fraction of runs that have reached the goal by each episode, with Wilson intervals.

    Acrobot: the run reached the goal at some episode <= e (equivalently best-so-far < 500);
    Cartpole: the run held the pole 500 steps at some episode <= e. Columns: env, agent, label,
    episode, n (runs present at e), successes, rate, lo, hi.
    """
    groups = (
        frame.assign(reached=reached_so_far(frame))
        .groupby(CURVE + ["episode"], sort=True)["reached"]
        .agg(n="size", successes="sum")
        .reset_index()
    )
    groups["rate"] = groups["successes"] / groups["n"]
    groups["lo"], groups["hi"] = wilson_interval(groups["successes"], groups["n"], confidence)
    return groups


def run_summary(frame: pd.DataFrame) -> pd.DataFrame:
    """One row per run: episodes, whether and when it first reached the goal, divergence."""
    first_goal = frame[frame["goal"]].groupby(RUN, sort=False)["episode"].min()
    first_div = frame[frame["diverged"]].groupby(RUN, sort=False)["episode"].min()
    runs = frame.groupby(RUN, sort=True).agg(episodes=("episode", "max"), best=("best", "last"))
    runs["first_goal"] = first_goal.reindex(runs.index).astype("Int64")
    runs["diverged_at"] = first_div.reindex(runs.index).astype("Int64")
    return runs.reset_index()
