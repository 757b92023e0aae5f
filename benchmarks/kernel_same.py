"""Whether the fit kernel fits exactly as an earlier revision's does, bit for bit, on random fits.

Run: python benchmarks/kernel_same.py [--against main] [--fits 40] [--seed 0]

For every combination of the five option bits (tanh output, LeCun units, clipped derivative,
tanh error, FANN's rule) and both layouts (``lanes_below`` 0 and ``nfac.engine.kernel``'s), the
revision's ``fit_agents`` (compiled from its own ``nfac/engine/compiled.py``, as
``benchmarks/bench_kernel.py`` loads it) and the current one fit ``--fits`` random populations:
1-8 inputs, 1-25 hidden units, 1-80 samples per agent, 0/1 sample weights, FANN's stopping rule
in force (random tolerances and caps, so fits end at different epochs). Every output (parameters,
Rprop steps and gradients, epochs, MSE, calm epochs, divergence) is compared byte for byte; the
printout counts the fits and names the first that differ. Exit 1 if any does.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from itertools import product
from pathlib import Path

import numpy as np
from bench_kernel import load_kernel  # this directory's: the script runs as benchmarks/...

from nfac.engine import compiled, kernel

BITS = (compiled.SQUASH, compiled.LECUN, compiled.CLIPPED, compiled.TANH_ERROR, compiled.FANN_RULE)


def population(rng: np.random.Generator, opts: int):
    """A random population's arrays and sizes, as ``fit_agents`` takes them."""
    agents = int(rng.integers(1, 5))
    ni, nh = int(rng.integers(1, 9)), int(rng.choice([1, 2, 3, 4, 5, 7, 8, 12, 16, 20, 25]))
    cap = int(rng.integers(1, 81))
    d = ni * nh + 2 * nh + 1
    x = rng.normal(size=(agents, cap, ni)) * rng.uniform(0.1, 2.0, ni)
    squash = bool(opts & compiled.SQUASH)
    y = rng.uniform(-1, 1, (agents, cap, 1)) if squash else rng.uniform(-1, 39, (agents, cap, 1))
    mask = (rng.random((agents, cap, 1)) < 0.9).astype(float)
    length = rng.integers(1, cap + 1, agents)
    mask[np.arange(cap)[None, :] >= length[:, None]] = 0.0
    size = np.maximum(mask[:, :, 0].sum(axis=1), 1).astype(np.int64)
    theta = rng.uniform(-0.3, 0.3, (agents, d))
    step = np.full((agents, d), float(np.float32(0.1)))
    prev = np.zeros((agents, d))
    state = [np.zeros(agents, np.int64), np.full(agents, np.nan), np.zeros(agents, np.int64)]
    state.append(np.zeros(agents, bool))
    rule = (10.0 ** rng.uniform(-6, -2), int(rng.integers(0, 50)), int(rng.integers(1, 400)))
    return [x, y, mask, length, size, theta, step, prev, *state], (ni, nh, opts, rule)


def fit(fit_agents, arrays, ni, nh, opts, rule, lanes) -> list[np.ndarray]:
    out = [a.copy() for a in arrays]
    tolerance, min_epochs_below, cap = rule
    fit_agents(np.arange(len(out[0])), *out, ni, nh, 1, opts, 1.0, tolerance, min_epochs_below,
               cap, lanes)  # fmt: skip
    return out[5:]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--against", default="main", help="the git revision to compare with")
    p.add_argument("--fits", type=int, default=40, help="populations per switch and layout")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    if not compiled.AVAILABLE:
        sys.exit("kernel_same: numba is not installed")
    rng = np.random.default_rng(args.seed)
    fits = differ = 0
    with tempfile.TemporaryDirectory() as tmp:
        old = load_kernel(args.against, Path(tmp))
        for flags, lanes in product(product((0, 1), repeat=5), (0, kernel.LANES_BELOW)):
            opts = sum(b * f for b, f in zip(BITS, flags, strict=True))
            for _ in range(args.fits):
                arrays, (ni, nh, opts, rule) = population(rng, opts)
                want = fit(old, arrays, ni, nh, opts, rule, lanes)
                got = fit(compiled.fit_agents, arrays, ni, nh, opts, rule, lanes)
                fits += len(arrays[0])
                if any(a.tobytes() != b.tobytes() for a, b in zip(want, got, strict=True)):
                    differ += 1
                    if differ <= 5:
                        print(f"differ: opts {opts} lanes {lanes} ni {ni} nh {nh} rule {rule}")
    print(f"{fits} fits against {args.against}: {differ} populations differ")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
