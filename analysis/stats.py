"""Statistics as small numpy-in, numpy-out functions (in the spirit of rliable).

Each sample is one value per run: runs are the unit of replication, never episodes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats


def a12(x: ArrayLike, y: ArrayLike) -> float:
    """Vargha-Delaney A12 = P(X > Y) + 0.5 P(X = Y) for one draw from each sample.

    0.5 means no effect; 1 means every x exceeds every y; 0 the reverse. NaN if a sample is empty.
    """
    x, y = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if x.size == 0 or y.size == 0:
        return float("nan")
    greater = (x[:, None] > y[None, :]).sum()
    ties = (x[:, None] == y[None, :]).sum()
    return float((greater + 0.5 * ties) / (x.size * y.size))


def mann_whitney(x: ArrayLike, y: ArrayLike) -> tuple[float, float]:
    """Two-sided Mann-Whitney U test: (U of x, p-value). NaN, NaN if a sample is empty.

    scipy picks the exact distribution for small tie-free samples, the normal approximation
    otherwise; samples that are all one value give p = 1.
    """
    x, y = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if x.size == 0 or y.size == 0:
        return float("nan"), float("nan")
    result = stats.mannwhitneyu(x, y, alternative="two-sided")
    return float(result.statistic), float(result.pvalue)


def holm(p: ArrayLike) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (step-down; controls the family-wise error rate).

    The i-th smallest of m p-values becomes max over j <= i of min(1, (m - j + 1) p_(j)).
    NaN entries are left NaN and not counted in m.
    """
    p = np.asarray(p, dtype=float)
    flat = p.ravel()
    out = np.full(flat.shape, np.nan)
    valid = np.flatnonzero(~np.isnan(flat))
    order = valid[np.argsort(flat[valid], kind="stable")]
    m = order.size
    scaled = (m - np.arange(m)) * flat[order]
    out[order] = np.minimum(1.0, np.maximum.accumulate(scaled))
    return out.reshape(p.shape)


def wilson_interval(
    successes: ArrayLike, n: ArrayLike, confidence: float = 0.95
) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval for a binomial proportion (no continuity correction).

    Same as ``scipy.stats.binomtest(k, n).proportion_ci(method="wilson")``, but vectorised.
    NaN where n == 0.
    """
    k, n = np.asarray(successes, dtype=float), np.asarray(n, dtype=float)
    z = stats.norm.ppf(0.5 + confidence / 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        phat = k / n
        denom = 1 + z**2 / n
        center = (phat + z**2 / (2 * n)) / denom
        half = z * np.sqrt(phat * (1 - phat) / n + z**2 / (4 * n**2)) / denom
    return np.clip(center - half, 0.0, 1.0), np.clip(center + half, 0.0, 1.0)


def bootstrap_ci(
    x: ArrayLike,
    statistic: Callable[..., np.ndarray] = np.median,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
    method: str = "percentile",
) -> tuple[float, float]:
    """Bootstrap confidence interval of `statistic` over runs (scipy.stats.bootstrap, seeded).

    Percentile by default: BCa is undefined for the heavily tied best-so-far values (many runs at
    exactly 500). A constant sample gives (value, value); fewer than 2 runs give (NaN, NaN).
    `statistic` must accept an ``axis`` keyword (it is called vectorised).
    """
    x = np.asarray(x, dtype=float).ravel()
    if x.size < 2:
        return float("nan"), float("nan")
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    result = stats.bootstrap(
        (x,),
        statistic,
        confidence_level=confidence,
        n_resamples=n_resamples,
        method=method,
        vectorized=True,
        rng=np.random.default_rng(seed),
    )
    ci = result.confidence_interval
    return float(ci.low), float(ci.high)
