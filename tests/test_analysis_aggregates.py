"""rliable's aggregate statistics (analysis/aggregates.py) against hand-computed cases and the
examples of rliable's own tests (google-research/rliable, tests/rliable/metrics_test.py)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from analysis.aggregates import (
    iqm,
    median,
    probability_of_improvement,
    score_distribution,
    stratified_bootstrap,
)


def columns(matrix) -> list[np.ndarray]:
    """rliable's (runs x tasks) matrix as one array of runs per task."""
    return list(np.asarray(matrix, dtype=float).T)


# rliable's metrics_test: x is 4 runs x 2 tasks, y 3 runs x 2 tasks
RLIABLE_X = columns([[1, 2], [2, 2], [1, 1], [2, 1]])
RLIABLE_Y = columns([[1, 1], [2, 2], [3, 3]])


def test_rliables_documented_examples():
    assert median(RLIABLE_X) == 1.5 and iqm(RLIABLE_X) == 1.5
    assert median(RLIABLE_Y) == 2 and iqm(RLIABLE_Y) == 2
    assert probability_of_improvement(RLIABLE_X, RLIABLE_Y) == pytest.approx(1 / 3)


def test_iqm_is_the_mean_of_the_middle_half_of_all_runs_pooled_over_tasks():
    # 8 runs over two tasks: 0..7; the middle half is 2, 3, 4, 5
    assert iqm([[0, 7, 3, 4], [1, 6, 2, 5]]) == pytest.approx(3.5)
    # an outlier does not move it
    assert iqm([[0, 700, 3, 4], [1, 6, 2, 5]]) == pytest.approx(3.5)
    # tasks of different sizes are pooled: 0, 1, 2, 3 | 10, 11, 12, 13 -> 2, 3, 10, 11
    assert iqm([[0, 1, 2, 3, 10, 11], [12, 13]]) == pytest.approx(6.5)


def test_median_is_the_median_of_the_task_means():
    # task means 1, 5, 100: the median is 5, whatever the runs inside each task
    assert median([[0, 2], [4, 6], [100, 100, 100]]) == 5
    assert median([[1.0], [3.0]]) == 2.0  # two tasks: the mean of the two


def test_score_distribution_counts_scores_strictly_above_each_threshold():
    profile = score_distribution([[0.0, 0.5], [1.0, 1.5]], [-1, 0, 1, 2])
    np.testing.assert_allclose(profile, [1.0, 0.75, 0.25, 0.0])


def test_probability_of_improvement_is_mann_whitney_u_over_nm_averaged_over_tasks():
    rng = np.random.default_rng(3)
    x = [rng.integers(0, 4, 7).astype(float), rng.normal(size=5)]  # ties in the first task
    y = [rng.integers(0, 4, 9).astype(float), rng.normal(size=6)]
    expected = np.mean(
        [stats.mannwhitneyu(a, b).statistic / (a.size * b.size) for a, b in zip(x, y, strict=True)]
    )
    assert probability_of_improvement(x, y) == pytest.approx(expected)
    assert probability_of_improvement(x, y) + probability_of_improvement(y, x) == pytest.approx(1)
    assert probability_of_improvement(x, x) == pytest.approx(0.5)
    assert probability_of_improvement([[2, 3]], [[0, 1]]) == 1.0


def test_statistics_compute_over_the_last_axis_for_the_bootstrap():
    batch = [np.array([[0.0, 1.0, 2.0, 3.0], [4.0, 4.0, 4.0, 4.0]])]  # two "resamples"
    np.testing.assert_allclose(iqm(batch), [1.5, 4.0])
    np.testing.assert_allclose(score_distribution(batch, [0.5]), [[0.75], [1.0]])


def test_bad_scores_are_refused():
    with pytest.raises(ValueError, match="at least one task"):
        iqm([])
    with pytest.raises(ValueError, match="every task at least one run"):
        median([[1.0], []])
    with pytest.raises(ValueError, match="the same tasks"):
        probability_of_improvement([[1.0]], [[1.0], [2.0]])


def test_the_bootstrap_resamples_runs_within_each_task():
    # one run per task: every stratified resample keeps one of each, so the mean is always 0.5
    # (resampling the four pooled runs instead would give anything from 0 to 1)
    point, low, high = stratified_bootstrap(lambda s: np.mean(np.stack(s, -1), -1), [[0], [1]])
    assert (point, low, high) == (0.5, 0.5, 0.5)
    # each task's resamples hold only that task's values
    seen = stratified_bootstrap(lambda s: np.stack([t.max(-1) for t in s], -1), [[0, 1], [5, 6]])
    np.testing.assert_array_equal(seen[1], [0, 5])
    np.testing.assert_array_equal(seen[2], [1, 6])


def test_a_bootstrap_interval_computed_by_hand():
    # the mean of 2 runs resampled: 0, 0.5 or 1 with chances 1/4, 1/2, 1/4, so the 2.5% and
    # 97.5% quantiles of 2000 resamples are 0 and 1
    point, low, high = stratified_bootstrap(lambda s: s[0].mean(-1), [[0.0, 1.0]], seed=1)
    assert (point, low, high) == (0.5, 0.0, 1.0)
    # X above Y in every run: P(X > Y) = 1 in every resample
    assert stratified_bootstrap(probability_of_improvement, [[5, 6]], [[1, 2, 3]]) == (1, 1, 1)


def test_the_bootstrap_is_seeded_and_brackets_its_point():
    rng = np.random.default_rng(0)
    scores = [rng.normal(size=10), rng.normal(1, 1, size=10), rng.normal(2, 1, size=10)]
    first = stratified_bootstrap(iqm, scores, seed=7)
    assert first == stratified_bootstrap(iqm, scores, seed=7)
    assert first[1] < first[0] < first[2]
    taus = np.linspace(-2, 4, 13)
    profile, low, high = stratified_bootstrap(lambda s: score_distribution(s, taus), scores)
    assert profile.shape == low.shape == high.shape == (13,)
    assert np.all(low <= profile) and np.all(profile <= high)
    assert np.all(np.diff(profile) <= 0)  # a profile never rises with tau
