"""The benchmark's tables: rliable's aggregates (:mod:`analysis.aggregates`) of the runs'
normalised scores (:mod:`analysis.scores`) across the tasks that have a reference.

Each curve (an agent, or an agent's variant) is one algorithm. Its aggregates are over the tasks
it ran that have a reference (``tasks`` says how many); a probability of improvement is over
the tasks both curves ran. Intervals are 95% stratified-bootstrap percentile intervals.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pandas as pd

from analysis.aggregates import (
    iqm,
    median,
    probability_of_improvement,
    score_distribution,
    stratified_bootstrap,
)
from analysis.spec import curve_order

PROFILE_STEP = 0.01  # between the thresholds tau of a performance profile


def scored(scores: pd.DataFrame) -> pd.DataFrame:
    """The runs of :func:`analysis.scores.run_scores` on tasks with a reference."""
    return scores[scores["normalised"].notna()]


def curves(scores: pd.DataFrame) -> list[tuple[str, str]]:
    """The (agent, label) curves with normalised scores, in display order."""
    pairs = scored(scores)[["agent", "label"]].drop_duplicates()
    return curve_order(list(pairs.itertuples(index=False, name=None)))


def per_task(scores: pd.DataFrame, label: str, envs: list[str] | None = None) -> list[np.ndarray]:
    """One curve's normalised scores, one array per task (``envs``' order, or its own)."""
    rows = scored(scores)[scored(scores)["label"] == label]
    envs = envs if envs is not None else sorted(rows["env"].unique())
    return [rows.loc[rows["env"] == env, "normalised"].to_numpy(float) for env in envs]


def aggregate_table(scores: pd.DataFrame, n_resamples: int = 2000, seed: int = 0) -> pd.DataFrame:
    """Per curve: tasks, runs, IQM and median of its normalised scores with their intervals."""
    rows = []
    for agent, label in curves(scores):
        tasks = per_task(scores, label)
        both = stratified_bootstrap(
            lambda s: np.stack([iqm(s), median(s)], axis=-1),
            tasks,
            n_resamples=n_resamples,
            seed=seed,
        )
        (iqm_, med), (iqm_lo, med_lo), (iqm_hi, med_hi) = both
        rows.append(
            (agent, label, len(tasks), sum(t.size for t in tasks))
            + (iqm_, iqm_lo, iqm_hi, med, med_lo, med_hi)
        )
    columns = ["agent", "label", "tasks", "runs", "iqm", "iqm_lo", "iqm_hi"]
    return pd.DataFrame(rows, columns=columns + ["median", "median_lo", "median_hi"])


def profile_taus(scores: pd.DataFrame) -> np.ndarray:
    """Thresholds every 0.01 from 0 (random) to 1 (solved), widened to the scores' range (to
    tenths)."""
    values = scored(scores)["normalised"]
    low = min(0.0, float(np.floor(values.min() * 10) / 10)) if len(values) else 0.0
    high = max(1.0, float(np.ceil(values.max() * 10) / 10)) if len(values) else 1.0
    return np.linspace(low, high, round((high - low) / PROFILE_STEP) + 1)


def profile_table(scores: pd.DataFrame, n_resamples: int = 2000, seed: int = 0) -> pd.DataFrame:
    """Per curve and threshold tau: the fraction of its runs with a normalised score above tau
    (its score distribution) and the interval."""
    taus = profile_taus(scores)
    out = []
    for agent, label in curves(scores):
        fraction, low, high = stratified_bootstrap(
            lambda s: score_distribution(s, taus),
            per_task(scores, label),
            n_resamples=n_resamples,
            seed=seed,
        )
        out.append(
            pd.DataFrame(
                {"agent": agent, "label": label, "tau": taus, "fraction": fraction}
                | {"lo": low, "hi": high}
            )
        )
    columns = ["agent", "label", "tau", "fraction", "lo", "hi"]
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame(columns=columns)


def improvement_table(scores: pd.DataFrame, n_resamples: int = 2000, seed: int = 0) -> pd.DataFrame:
    """For each pair of curves (the first before the second in display order): P(first >
    second) over the tasks both ran, and its interval (P(second > first) is one minus it)."""
    rows = []
    runs = scored(scores)
    for (agent_a, a), (agent_b, b) in combinations(curves(scores), 2):
        envs = sorted(set(runs.loc[runs.label == a, "env"]) & set(runs.loc[runs.label == b, "env"]))
        if not envs:
            continue
        p, low, high = stratified_bootstrap(
            probability_of_improvement,
            per_task(scores, a, envs),
            per_task(scores, b, envs),
            n_resamples=n_resamples,
            seed=seed,
        )
        rows.append((agent_a, a, agent_b, b, len(envs), float(p), float(low), float(high)))
    columns = ["agent_a", "a", "agent_b", "b", "tasks", "p", "lo", "hi"]
    return pd.DataFrame(rows, columns=columns)


def task_table(scores: pd.DataFrame) -> pd.DataFrame:
    """Per task and curve: runs, and the median and quartiles of the runs' scores and of their
    normalised scores (the per-task numbers behind the aggregates)."""
    groups = scores.groupby(["env", "agent", "label"], sort=True)
    out = groups.agg(
        runs=("seed", "nunique"),
        score_q25=("score", lambda s: s.quantile(0.25)),
        score_median=("score", "median"),
        score_q75=("score", lambda s: s.quantile(0.75)),
        normalised_median=("normalised", "median"),
    )
    return out.reset_index()
