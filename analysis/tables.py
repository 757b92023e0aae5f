"""Statistics tables over runs at checkpoint episodes, and the health of the runs.

These apply the numpy functions of :mod:`analysis.stats` to the tidy frame: one value per run at
each checkpoint, never pooled episodes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.curves import curve_pairs, curve_rows, reached_so_far, run_summary
from analysis.load import CURVE
from analysis.spec import ENVS
from analysis.stats import a12, bootstrap_ci, holm, mann_whitney, wilson_interval

CHECKPOINTS = (50, 100, 200, 300, 500, 1000, 2000, 3000)


def checkpoints(last_episode: int) -> list[int]:
    """The standard checkpoints the data reaches, plus the data's last episode."""
    chosen = [c for c in CHECKPOINTS if c <= last_episode]
    return chosen if last_episode in chosen else [*chosen, last_episode]


def _at_checkpoints(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows at each environment's checkpoints, with the goal-reached-so-far flag."""
    frame = frame.assign(reached=reached_so_far(frame))
    parts = [
        rows[rows["episode"].isin(checkpoints(int(rows["episode"].max())))]
        for _, rows in frame.groupby("env", sort=True)
    ]
    return pd.concat(parts, ignore_index=True)


def checkpoint_table(
    frame: pd.DataFrame, confidence: float = 0.95, n_resamples: int = 2000, seed: int = 0
) -> pd.DataFrame:
    """Per curve and checkpoint: median best-so-far with a bootstrap CI, quartiles, success rate.

    Columns: env, agent, label, episode, n, median, ci_lo, ci_hi, q25, q75, successes, rate,
    rate_lo, rate_hi (Wilson). The bootstrap is seeded per cell, so the table is reproducible.
    """
    rows = []
    for (env, agent, label, episode), runs in _at_checkpoints(frame).groupby(
        CURVE + ["episode"], sort=True
    ):
        best = runs["best"].to_numpy(dtype=float)
        lo, hi = bootstrap_ci(best, np.median, confidence, n_resamples, seed)
        k, n = int(runs["reached"].sum()), len(runs)
        rate_lo, rate_hi = wilson_interval(k, n, confidence)
        rows.append(
            {
                "env": env,
                "agent": agent,
                "label": label,
                "episode": episode,
                "n": n,
                "median": float(np.median(best)),
                "ci_lo": lo,
                "ci_hi": hi,
                "q25": float(np.quantile(best, 0.25)),
                "q75": float(np.quantile(best, 0.75)),
                "successes": k,
                "rate": k / n,
                "rate_lo": float(rate_lo),
                "rate_hi": float(rate_hi),
            }
        )
    return _ordered(pd.DataFrame(rows))


Pair = tuple[str, str]  # (agent, label): one curve


def agent_pairs(frame: pd.DataFrame, a: str = "nfac", b: str = "cacla") -> list[tuple[Pair, Pair]]:
    """The curves of agent `a` against those of agent `b`: each variant against the same variant
    of the other agent where both have it (tuned NFAC vs tuned CACLA), every pair otherwise."""
    curves = frame[["agent", "label", "variant"]].drop_duplicates()
    left = curves[curves["agent"] == a].sort_values("label").itertuples(index=False)
    right = list(curves[curves["agent"] == b].sort_values("label").itertuples(index=False))
    every = [
        ((x.agent, x.label), (y.agent, y.label), x.variant == y.variant)
        for x in left
        for y in right
    ]
    same = [(x, y) for x, y, matched in every if matched]
    return same if same else [(x, y) for x, y, _ in every]


def variant_pairs(frame: pd.DataFrame) -> list[tuple[Pair, Pair]]:
    """Every pair of variants of one agent, in the figures' order."""
    order = curve_pairs(frame)
    return [(x, y) for i, x in enumerate(order) for y in order[i + 1 :] if x[0] == y[0]]


def comparison_table(frame: pd.DataFrame, a: str = "nfac", b: str = "cacla") -> pd.DataFrame:
    """Agent `a` vs agent `b` at each checkpoint (:func:`agent_pairs`): Mann-Whitney U,
    Holm-adjusted p, A12 (:func:`pair_tests`)."""
    return pair_tests(frame, lambda runs: agent_pairs(runs, a, b))


def variant_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Each pair of variants of one agent at each checkpoint (:func:`variant_pairs`); empty when
    no agent has several."""
    return pair_tests(frame, variant_pairs)


def pair_tests(frame: pd.DataFrame, pairs) -> pd.DataFrame:
    """Curve vs curve at each checkpoint, for the ``pairs(runs)`` of each world and checkpoint:
    Mann-Whitney U, Holm-adjusted p, A12.

    `a12_better` is the probability that a random run of curve `a` beats a random run of `b`
    (ties count half), "beats" meaning fewer steps on Acrobot and more on Cartpole. The Holm
    family is every test in the table.
    """
    at = _at_checkpoints(frame)
    rows = []
    for (env, episode), runs in at.groupby(["env", "episode"], sort=True):
        for (agent_a, la), (agent_b, lb) in pairs(runs):
            x = curve_rows(runs, agent_a, la)["best"].to_numpy()
            y = curve_rows(runs, agent_b, lb)["best"].to_numpy()
            u, p = mann_whitney(x, y)
            better = a12(y, x) if ENVS[env].lower_is_better else a12(x, y)
            rows.append(
                {
                    "env": env,
                    "episode": episode,
                    "a": la,
                    "b": lb,
                    "n_a": x.size,
                    "n_b": y.size,
                    "median_a": float(np.median(x)),
                    "median_b": float(np.median(y)),
                    "U": u,
                    "p": p,
                    "a12_better": better,
                }
            )
    columns = ["env", "episode", "a", "b", "n_a", "n_b", "median_a", "median_b", "U", "p"]
    table = pd.DataFrame(rows, columns=[*columns, "a12_better"])
    table.insert(len(columns), "p_holm", holm(table["p"].to_numpy()))
    return table


def health_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Per curve: runs, episode range, diverged runs, runs that never reached the goal, and runs
    shorter than the longest run of their environment. Nothing is dropped from the statistics;
    this table says what is inside them."""
    runs = run_summary(frame)
    longest = runs.groupby("env")["episodes"].transform("max")
    runs = runs.assign(
        diverged=runs["diverged_at"].notna(),
        never=runs["first_goal"].isna(),
        short=runs["episodes"] < longest,
    )
    table = (
        runs.groupby(CURVE, sort=True)
        .agg(
            runs=("seed", "size"),
            min_episodes=("episodes", "min"),
            max_episodes=("episodes", "max"),
            diverged=("diverged", "sum"),
            first_divergence=("diverged_at", "min"),
            never_reached_goal=("never", "sum"),
            shorter_than_longest=("short", "sum"),
        )
        .reset_index()
    )
    return _ordered(table)


def _ordered(table: pd.DataFrame) -> pd.DataFrame:
    """Rows by env, then NFAC, CACLA, random, others (the figures' order)."""
    if table.empty:
        return table
    order = {pair: i for i, pair in enumerate(curve_pairs(table))}
    rank = [order[(a, lab)] for a, lab in zip(table["agent"], table["label"], strict=True)]
    sort_cols = ["env", "_rank"] + (["episode"] if "episode" in table else [])
    return (
        table.assign(_rank=rank).sort_values(sort_cols).drop(columns="_rank").reset_index(drop=True)
    )
