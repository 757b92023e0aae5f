"""The numpy-level statistics against known values, and the checkpoint tables built on them."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from analysis.load import check_frame
from analysis.stats import a12, bootstrap_ci, holm, mann_whitney, wilson_interval
from analysis.tables import checkpoint_table, checkpoints, comparison_table, health_table
from tests.helpers.synthetic import run_frame


def test_a12_identical_and_separated() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0])
    assert a12(x, x) == 0.5
    assert a12(x + 10, x) == 1.0
    assert a12(x, x + 10) == 0.0
    assert a12([1, 2], [2]) == 0.25  # one loss, one tie
    assert np.isnan(a12([], x))


def test_mann_whitney_matches_scipy_and_handles_ties() -> None:
    x, y = [1, 2, 3, 4], [5, 6, 7, 8]
    u, p = mann_whitney(x, y)
    assert (u, p) == (0.0, stats.mannwhitneyu(x, y, alternative="two-sided").pvalue)
    assert mann_whitney([5, 5, 5], [5, 5, 5])[1] == 1.0


def test_holm_known_example() -> None:
    # Sorted 0.005 0.01 0.03 0.04 -> x4 x3 x2 x1 = 0.02 0.03 0.06 0.04, then running max.
    adjusted = holm([0.01, 0.04, 0.03, 0.005])
    np.testing.assert_allclose(adjusted, [0.03, 0.06, 0.06, 0.02])
    np.testing.assert_allclose(holm([0.5, np.nan, 0.9]), [1.0, np.nan, 1.0])


def test_wilson_known_example() -> None:
    lo, hi = wilson_interval(5, 10)
    assert (float(lo), float(hi)) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    lo, hi = wilson_interval(np.array([0, 7]), np.array([4, 9]))
    for k, n, low, high in zip([0, 7], [4, 9], lo, hi, strict=True):
        ci = stats.binomtest(k, n).proportion_ci(method="wilson")
        assert (low, high) == pytest.approx((ci.low, ci.high))


def test_bootstrap_is_seeded_and_brackets_the_median() -> None:
    x = np.arange(20.0)
    lo, hi = bootstrap_ci(x, n_resamples=500, seed=3)
    assert lo <= np.median(x) <= hi
    assert bootstrap_ci(x, n_resamples=500, seed=3) == (lo, hi)
    assert bootstrap_ci([7, 7, 7]) == (7.0, 7.0)
    assert all(np.isnan(bootstrap_ci([7])))


def test_checkpoints() -> None:
    assert checkpoints(300) == [50, 100, 200, 300]
    assert checkpoints(120) == [50, 100, 120]
    assert checkpoints(5000) == [50, 100, 200, 300, 500, 1000, 2000, 3000, 5000]


def test_tables_over_runs() -> None:
    nfac = [run_frame("nfac", "acrobot", s, [500] * 49 + [100 + s] * 51) for s in range(4)]
    cacla = [run_frame("cacla", "acrobot", s, [500] * 100) for s in range(3)]
    broken = run_frame("cacla", "acrobot", 3, [500] * 60, diverged_from=40)
    frame = check_frame(pd.concat([*nfac, *cacla, broken]))

    cp = checkpoint_table(frame, n_resamples=200).set_index(["agent", "episode"])
    assert cp.loc[("nfac", 50), "median"] == 101.5 and cp.loc[("nfac", 50), "rate"] == 1.0
    assert cp.loc[("cacla", 50), "n"] == 4 and cp.loc[("cacla", 100), "n"] == 3

    cmp = comparison_table(frame).set_index("episode")
    assert cmp.loc[50, "a12_better"] == 1.0  # every NFAC run needs fewer steps
    assert cmp.loc[100, ["n_a", "n_b"]].tolist() == [4, 3]
    np.testing.assert_allclose(cmp["p_holm"], holm(cmp["p"]))

    health = health_table(frame).set_index("agent")
    assert health.loc["cacla", ["runs", "diverged", "first_divergence"]].tolist() == [4, 1, 40]
    assert health.loc["cacla", ["never_reached_goal", "shorter_than_longest"]].tolist() == [4, 1]
    assert health.loc["nfac", ["diverged", "never_reached_goal"]].tolist() == [0, 0]


def test_bootstrap_defaults_are_scipys_percentile_interval_of_the_median() -> None:
    x = np.random.default_rng(0).exponential(size=15)
    want = stats.bootstrap(
        (x,), np.median, confidence_level=0.95, n_resamples=2000, method="percentile",
        vectorized=True, rng=np.random.default_rng(5),
    ).confidence_interval  # fmt: skip
    assert bootstrap_ci(x, seed=5) == (want.low, want.high)
    narrow = bootstrap_ci(x, confidence=0.5, seed=5)
    assert want.low < narrow[0] < narrow[1] < want.high


def test_a12_counts_ties_as_half_over_every_pair() -> None:
    # pairs (x, y): 3 wins, 2 ties, 1 loss of 6 -> (3 + 0.5 * 2) / 6
    assert a12([1, 2, 3], [1, 2]) == pytest.approx((3 + 0.5 * 2) / 6)
    assert a12([2.0], [1.0, 2.0, 3.0]) == pytest.approx(0.5)
