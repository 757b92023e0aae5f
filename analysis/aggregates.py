"""Aggregate statistics across tasks and runs as rliable defines them (Agarwal et al., "Deep
reinforcement learning at the edge of the statistical precipice", NeurIPS 2021), written on numpy
and scipy.stats: numpy in, numpy out. rliable itself is not a dependency: docs/benchmarks/README.md
says why.

One algorithm's scores are a sequence of 1-D arrays, one per task, one (normalised) score per run:
runs are the unit of replication. With the same number of runs on every task this is rliable's
``(runs x tasks)`` matrix, and every statistic below equals rliable's; with different numbers,
pooled statistics weigh each task by its runs. Every statistic also takes arrays with leading
axes (``(..., runs)`` per task) and computes over the last one, which is how the bootstrap calls
it on all its resamples at once.

- :func:`iqm`: the interquartile mean of all runs' scores, pooled over tasks: the mean of the
  middle 50% (``rliable.metrics.aggregate_iqm``: ``scipy.stats.trim_mean(scores, 0.25)``).
- :func:`median`: the median over tasks of each task's mean score
  (``rliable.metrics.aggregate_median``).
- :func:`score_distribution`: the performance profile, the fraction of all runs whose score is
  above each threshold tau (``rliable.library.run_score_deviation``).
- :func:`probability_of_improvement`: P(X > Y), per task the Mann-Whitney U of X's runs over Y's
  divided by n m (ties count half), averaged over tasks (``rliable.metrics.
  probability_of_improvement``).
- :func:`stratified_bootstrap`: a statistic's percentile confidence interval from resampling
  the runs with replacement within each task (never across tasks), each algorithm's runs
  independently (``rliable.library.StratifiedBootstrap`` and ``StratifiedIndependentBootstrap``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

Scores = Sequence[ArrayLike]  # one array of run scores per task
IQM_CUT = 0.25  # trimmed from each end: the interquartile mean


def _tasks(scores: Scores) -> list[np.ndarray]:
    tasks = [np.asarray(t, dtype=float) for t in scores]
    if not tasks or any(t.shape[-1] == 0 for t in tasks):
        raise ValueError("scores need at least one task, and every task at least one run")
    return tasks


def iqm(scores: Scores) -> np.ndarray:
    """Interquartile mean: the 25% trimmed mean of every run's score on every task."""
    pooled = np.concatenate(_tasks(scores), axis=-1)
    return np.asarray(stats.trim_mean(pooled, IQM_CUT, axis=-1))


def median(scores: Scores) -> np.ndarray:
    """The median over tasks of the tasks' mean scores (rliable's aggregate median)."""
    means = np.stack([t.mean(axis=-1) for t in _tasks(scores)], axis=-1)
    return np.median(means, axis=-1)


def score_distribution(scores: Scores, taus: ArrayLike) -> np.ndarray:
    """The performance profile at each tau: the fraction of all runs (pooled over tasks) whose
    score is above tau (strictly, as rliable counts it). Shape ``(..., len(taus))``."""
    pooled = np.concatenate(_tasks(scores), axis=-1)
    taus = np.asarray(taus, dtype=float)
    return (pooled[..., None, :] > taus[:, None]).mean(axis=-1)


def probability_of_improvement(x: Scores, y: Scores) -> np.ndarray:
    """P(X > Y): on each task the probability that a random run of X scores above a random run
    of Y, ties counting half (the Mann-Whitney U of X divided by n m), averaged over the tasks.
    ``x`` and ``y`` hold the same tasks in the same order; their runs may differ in number."""
    xs, ys = _tasks(x), _tasks(y)
    if len(xs) != len(ys):
        raise ValueError(f"x has {len(xs)} tasks and y {len(ys)}: give both the same tasks")
    per_task = []
    for a, b in zip(xs, ys, strict=True):
        a, b = a[..., :, None], b[..., None, :]
        per_task.append((a > b).mean(axis=(-2, -1)) + 0.5 * (a == b).mean(axis=(-2, -1)))
    return np.mean(np.stack(per_task, axis=-1), axis=-1)


def stratified_bootstrap(
    statistic: Callable[..., np.ndarray],
    *samples: Scores,
    n_resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``statistic(*samples)`` and its percentile confidence interval (point, low, high).

    Each resample draws, for every sample (an algorithm's scores) and every task in it, as many
    runs as the task has, with replacement, from that task's runs alone; ``statistic`` is then
    evaluated on all resamples at once (arrays of shape ``(n_resamples, runs)`` per task). The
    interval is the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2`` quantiles of the
    resampled statistic (linear interpolation). Seeded by ``seed``."""
    rng = np.random.default_rng(seed)
    tasks = [_tasks(s) for s in samples]
    point = np.asarray(statistic(*tasks))
    resampled = [
        [t[rng.integers(0, t.shape[-1], size=(n_resamples, t.shape[-1]))] for t in sample]
        for sample in tasks
    ]
    values = np.asarray(statistic(*resampled))
    tail = (1 - confidence) / 2
    low, high = np.quantile(values, [tail, 1 - tail], axis=0)
    return point, low, high
