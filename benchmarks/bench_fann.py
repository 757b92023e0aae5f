"""The engine's compiled fits against FANN 2.2.0's (``libdoublefann``), one thread, side by side.

Run: python benchmarks/bench_fann.py [--epochs 2000] [--rounds 5] [--compare <git revision>]

Per case, FANN (``benchmarks/libfann.py``: ``fann_train_epoch`` in FANN's C loop,
``fann_train_on_data``) and the kernel (``nfac.engine.compiled.fit_agents``, the one agent's whole
fit in one call, with the layout ``nfac.engine.kernel`` picks for it) fit the same net from the
same weights on the same data, as ``preset=original`` fits without LeCun units (FANN has none):
FANN's Rprop, the tanh error function, hidden units tanh(x / 2) with the +-0.98 derivative clip,
a linear critic of 20 units or a tanh actor of 5, on datasets of 8, 13, 36 and 100 samples
(Cartpole's fit sizes) of 4 inputs (both worlds' NFAC nets) and 6 (the kernel's general-input
loops). No stopping rule: every one of ``--epochs`` epochs runs. Each is timed ``--rounds``
times, alternating, in CPU time of this process; the best is kept. ``--compare`` also times an
earlier git revision's kernel (compiled from its own ``nfac/engine/compiled.py``) in the same
rounds. After timing, the printout says whether every kernel's weights equal FANN's bit for bit.

Measured (2026-12-24, ``--compare main --rounds 9``; the table in benchmarks/RESULTS.md): the
kernel 5.7-12.0x FANN per epoch, slowest the 5-unit actor at 8 samples (6.7x at 4 inputs, 5.7x
at 6), the 20-unit critic 7.4-11.3x; main's kernel 2.3-7.8x; every kernel's weights equal to
FANN's. Over far more epochs (``--epochs 10000``) a few fits part from FANN's in the last bits
(an Rprop comparison flips: the kernels' sums are not FANN's), main's and the current kernel's
alike; ``benchmarks/kernel_same.py`` holds the kernel to an earlier revision's bit for bit.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import libfann  # this directory's: the script runs as benchmarks/bench_fann.py
import numpy as np
from bench_kernel import load_kernel

from nfac.engine import compiled, kernel

OPTS = compiled.CLIPPED | compiled.TANH_ERROR | compiled.FANN_RULE  # preset=original, no LeCun
NETS = {"critic": (20, False), "actor": (5, True)}  # (hidden units, tanh output)
CASES = [(net, ni, n) for ni in (4, 6) for net in NETS for n in (8, 13, 36, 100)]


def data(ni: int, n: int, squash: bool, seed: int = 0):
    """Weights U[-0.1, 0.1] (the original's), inputs like Cartpole's states, targets like the
    fits' (actions in [-1, 1], values up to 39)."""
    hidden = NETS["actor" if squash else "critic"][0]
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-0.1, 0.1, (ni + 1) * hidden + hidden + 1)
    x = rng.normal(size=(n, ni)) * ([0.2, 1.0, 0.1, 1.0] + [0.5] * (ni - 4))
    y = rng.uniform(-1, 1, n) if squash else rng.uniform(-1, 39, n)
    return theta, x, y


def fann_fit(ni, hidden, squash, theta, x, y, epochs) -> tuple[float, np.ndarray]:
    """CPU seconds of ``epochs`` FANN epochs, and the weights after them."""
    ann = libfann.Net(ni, hidden, squash, "tanh")
    ann.weights = theta
    d = libfann.Data(x, y)
    start = time.process_time()
    ann.train(d, epochs)
    return time.process_time() - start, ann.weights


def kernel_fit(fit_agents, ni, hidden, squash, theta, x, y, epochs) -> tuple[float, np.ndarray]:
    """CPU seconds of ``epochs`` kernel epochs of one agent, and its weights after them."""
    n, d = len(x), len(theta)
    th = theta[None].copy()
    step = np.full((1, d), float(np.float32(0.1)))  # FANN's initial step, 0.1f
    opts = OPTS | compiled.SQUASH * squash
    lanes = kernel.LANES_BELOW if hidden >= kernel.LANES_MIN_UNITS else 0
    args = (x[None].copy(), y[None, :, None].copy(), np.ones((1, n, 1)), np.array([n]),
            np.array([n]), th, step, np.zeros((1, d)), np.zeros(1, np.int64), np.full(1, np.nan),
            np.zeros(1, np.int64), np.zeros(1, bool), ni, hidden, 1, opts, 1.0, 0.0, 0, epochs,
            lanes)  # fmt: skip
    start = time.process_time()
    fit_agents(np.array([0]), *args)
    return time.process_time() - start, th[0]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--epochs", type=int, default=2000)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--compare", help="also time this git revision's kernel")
    args = p.parse_args()
    if libfann.load() is None:
        sys.exit(
            "bench_fann: libdoublefann (FANN 2.2.0) is not installed: apt-get install libfann-dev"
        )
    if not compiled.AVAILABLE:
        sys.exit("bench_fann: numba is not installed")
    with tempfile.TemporaryDirectory() as tmp:
        kernels = {"now": compiled.fit_agents}
        if args.compare:
            kernels = {args.compare: load_kernel(args.compare, Path(tmp)), **kernels}
        for f in kernels.values():  # compile outside the timing
            for net, ni, n in CASES[:: len(CASES) // 4]:
                hidden, squash = NETS[net]
                kernel_fit(f, ni, hidden, squash, *data(ni, n, squash), 2)
        names = list(kernels)
        print(f"CPU us per epoch, one thread, best of {args.rounds} x {args.epochs} epochs")
        head = f"{'net':>9} {'inputs':>6} {'samples':>7} {'FANN':>8}"
        head += "".join(f" {k:>9} {'x FANN':>7}" for k in names)
        print(head + "  weights equal FANN's?")
        for net, ni, n in CASES:
            hidden, squash = NETS[net]
            theta, x, y = data(ni, n, squash)
            best = dict.fromkeys(["FANN", *names], np.inf)
            for _ in range(args.rounds):
                t, want = fann_fit(ni, hidden, squash, theta, x, y, args.epochs)
                best["FANN"] = min(best["FANN"], t)
                same = {}
                for k, f in kernels.items():
                    t, got = kernel_fit(f, ni, hidden, squash, theta, x, y, args.epochs)
                    best[k] = min(best[k], t)
                    same[k] = np.array_equal(got, want)
            us = {k: v / args.epochs * 1e6 for k, v in best.items()}
            row = f"{net + ' ' + str(hidden):>9} {ni:>6} {n:>7} {us['FANN']:8.2f}"
            row += "".join(f" {us[k]:9.2f} {us['FANN'] / us[k]:6.2f}x" for k in names)
            print(row + "  " + ", ".join(f"{k}: {'yes' if same[k] else 'NO'}" for k in names))


if __name__ == "__main__":
    main()
