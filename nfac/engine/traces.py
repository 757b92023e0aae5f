"""Lambda-returns over stored episodes, and the trace coefficients that cut them off-policy.

A transition stores the density mu(a|s) of the exploration that chose its action a around the
greedy action u the actor gave then. Its trace coefficient kappa compares that with pi(a|s), the
same exploration around the current actor's output pi(s):

- ``one``: 1 (plain lambda); ``is``: pi/mu; ``retrace``: min(1, pi/mu);
- ``distance``: 1 - |a - pi(s)| / 2 and ``distance_min``: 1 - min(|a - pi(s)|, |u - pi(s)|) / 2,
  the authors' distance-based coefficients (actions in [-1, 1], so both lie in [0, 1]).

Densities are exact for both exploration rules of nfac/engine/explore.py. Gaussian: N(u, sigma)
truncated to [-1, 1]. Epsilon-greedy: the mixture (1 - eps) [a = u] + eps U[-1, 1], whose
density w.r.t. Lebesgue measure plus its atom is 1 - eps at a greedy action (a = u) and eps / 2
at an exploratory one; so pi/mu is 1 at an exploratory action, and at a greedy one 1 if the
actor that chose it is the current one (then pi(s) = u = a), else 0: a changed actor's pi(s)
differs from a almost surely, and pi puts no mass on a point it does not choose. (Deciding
pi(s) = a by recomputing pi(s) would hang on the last bits of two computations of one number.)

The lambda-return of transition t of an episode (its one-step target y_t = r_t + g_t V(s_{t+1})
(1 - absorbing_t), g_t its bootstrap discount) is G_t = V(s_t) + sum_{n >= t} (prod_{k=t+1..n}
g_{k-1} lambda kappa_k) delta_n, computed backward as
G_t = y_t + g_t lambda kappa_{t+1} (G_{t+1} - V(s_{t+1})) (the authors' convention: the first
transition's own coefficient is not in the product). At lambda = 0 it is y_t itself.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import truncnorm


def truncated_gaussian_density(a: np.ndarray, mean: np.ndarray, sigma: float) -> np.ndarray:
    """The density at ``a`` of N(mean, sigma) truncated to [-1, 1]."""
    return truncnorm.pdf(a, (-1.0 - mean) / sigma, (1.0 - mean) / sigma, loc=mean, scale=sigma)


def behaviour_density(
    exploration: str, a: np.ndarray, u: np.ndarray, epsilon: float, sigma: float
) -> np.ndarray:
    """mu(a|s) of the exploration that chose ``a`` around the greedy action ``u``."""
    if exploration == "gaussian":
        return truncated_gaussian_density(a, u, sigma)
    return np.where(a == u, 1.0 - epsilon, epsilon / 2.0)


def policy_density(
    exploration: str,
    a: np.ndarray,
    u: np.ndarray,
    pi: np.ndarray,
    same: np.ndarray,
    epsilon: float,
    sigma: float,
) -> np.ndarray:
    """pi(a|s): the same exploration around the current actor's output ``pi`` (``u``: the greedy
    action when ``a`` was chosen, which tells a greedy action from an exploratory one; ``same``:
    where the current actor is the one that chose it)."""
    if exploration == "gaussian":
        return truncated_gaussian_density(a, pi, sigma)
    return np.where(a == u, (1.0 - epsilon) * same, epsilon / 2.0)


def trace_coefficients(
    trace: str,
    exploration: str,
    a: np.ndarray,
    u: np.ndarray,
    mu: np.ndarray,
    pi: np.ndarray,
    same: np.ndarray,
    epsilon: float,
    sigma: float,
) -> np.ndarray:
    """kappa of each transition (see the module's docstring); ``same`` marks the transitions the
    current actor chose."""
    if trace == "one":
        return np.ones_like(a)
    if trace == "distance":
        return 1.0 - np.abs(a - pi) / 2.0
    if trace == "distance_min":
        return 1.0 - np.minimum(np.abs(a - pi), np.abs(u - pi)) / 2.0
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = policy_density(exploration, a, u, pi, same, epsilon, sigma) / mu
    ratio = np.where(mu > 0, ratio, 0.0)  # padding (mu 0): never read
    if trace == "is":
        return ratio
    if trace == "retrace":
        return np.minimum(1.0, ratio)
    raise ValueError(f"unknown trace {trace!r}")


def lambda_returns(
    y: np.ndarray,
    v: np.ndarray,
    discount: np.ndarray,
    kappa: np.ndarray,
    valid: np.ndarray,
    lam: float,
) -> np.ndarray:
    """G ``[..., T]`` for episodes laid out along the last axis (``valid`` marks their
    transitions, from index 0): one-step targets ``y``, values V(s_t) ``v``, bootstrap discounts
    ``discount`` and coefficients ``kappa``. With ``lam`` = 0 the targets themselves."""
    if lam == 0:
        return y.copy()
    g = y.copy()
    # the coefficient linking t to t + 1, zero where t + 1 is outside the episode
    link = discount[..., :-1] * lam * kappa[..., 1:]
    inside = valid[..., 1:] > 0
    for t in range(y.shape[-1] - 2, -1, -1):
        tail = link[..., t] * (g[..., t + 1] - v[..., t + 1])
        g[..., t] = y[..., t] + np.where(inside[..., t], tail, 0.0)
    return g
