"""The fit kernel against an earlier revision's, side by side in one process.

Run: python benchmarks/bench_kernel.py [--compare 7913d16] [--epochs 2000] [--rounds 7]

The compiled fits of git revision ``--compare`` (``nfac/engine/compiled.py``, or before it
existed ``kernel_epochs.py`` with ``kernel.py``'s ``fit_agents``) are loaded from git into a
temporary module, and both kernels fit the same data from the same parameters: the critic as
``preset=original`` fits it (LeCun units, clipped derivative, FANN's tanh error and Rprop) on the
datasets NFAC Cartpole and Acrobot fit (13-36 samples), a longer one, and the actor. Each case is
timed ``--rounds`` times alternating the two kernels, 4 agents x ``--epochs`` epochs (no stopping
rule: every epoch runs), best time kept; then both fit 300 epochs with the tolerance in force,
and the printout says whether the parameters came out bitwise equal and how far the MSEs are.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from nfac.engine import compiled, kernel

ROOT = Path(__file__).resolve().parents[1]
PRESET = compiled.LECUN | compiled.CLIPPED | compiled.TANH_ERROR | compiled.FANN_RULE
CASES = [(n, 20, PRESET) for n in (8, 13, 17, 22, 30)]  # Cartpole's critic: 20 units
CASES += [(36, 25, PRESET), (100, 25, PRESET), (22, 5, PRESET | compiled.SQUASH)]


def git_show(rev: str, path: str) -> str | None:
    done = subprocess.run(["git", "show", f"{rev}:{path}"], cwd=ROOT, capture_output=True)
    return done.stdout.decode() if done.returncode == 0 else None


def load_kernel(rev: str, where: Path):
    """``fit_agents`` of revision ``rev``, compiled from its own source."""
    source = git_show(rev, "nfac/engine/compiled.py")
    if source is None:  # before the compiled code moved to one module
        epochs, driver = (
            git_show(rev, "nfac/engine/kernel_epochs.py"),
            git_show(rev, "nfac/engine/kernel.py"),
        )
        if epochs is None or driver is None:
            sys.exit(f"bench_kernel: revision {rev} has no numba fit kernel to compare with")
        body = driver[driver.index("if AVAILABLE:\n\n    @njit") : driver.index("_POOLS")]
        source = epochs + "\n\n" + body.replace("    from nfac.engine.kernel_epochs import", "#")
    path = where / f"kernel_{rev}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.fit_agents


def fit(fit_agents, n, hidden, opts, epochs, tolerance=0.0, agents=4, seed=0):
    """Seconds to fit ``agents`` agents, and their parameters and MSE after it."""
    rng = np.random.default_rng(seed)
    ni, cap = 4, max(64, n)
    d = ni * hidden + 2 * hidden + 1
    x = rng.normal(size=(agents, cap, ni))
    y = rng.normal(size=(agents, cap, 1)) * (0.5 if opts & compiled.SQUASH else 0.3)
    mask = np.zeros((agents, cap, 1))
    mask[:, :n] = 1
    theta = rng.uniform(-0.1, 0.1, size=(agents, d))
    step, prev = np.full((agents, d), 0.1), np.zeros((agents, d))
    mse = np.full(agents, np.nan)
    lanes = kernel.LANES_BELOW if hidden >= kernel.LANES_MIN_UNITS else 0
    start = time.perf_counter()
    fit_agents(
        np.arange(agents), x, y, mask, np.full(agents, n), np.full(agents, n), theta, step, prev,
        np.zeros(agents, np.int64), mse, np.zeros(agents, np.int64), np.zeros(agents, bool),
        ni, hidden, 1, opts, 1.0, tolerance, 0, epochs, lanes,
    )  # fmt: skip
    return time.perf_counter() - start, theta, mse


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--compare", default="7913d16", help="the git revision to compare with")
    p.add_argument("--epochs", type=int, default=2000)
    p.add_argument("--rounds", type=int, default=7)
    args = p.parse_args()
    if not compiled.AVAILABLE:
        sys.exit("bench_kernel: numba is not installed")
    with tempfile.TemporaryDirectory() as tmp:
        old = load_kernel(args.compare, Path(tmp))
        kernels = {args.compare: old, "now": compiled.fit_agents}
        for f in kernels.values():  # compile outside the timing
            fit(f, 13, 20, PRESET, 2)
            fit(f, 100, 25, PRESET, 2)
            fit(f, 22, 5, PRESET | compiled.SQUASH, 2)
        print(f"CPU us per agent-epoch, best of {args.rounds}; {args.compare} vs now")
        print(
            f"{'network':>8} {'samples':>7} {args.compare:>9} {'now':>9} {'speed-up':>9}  same fit?"
        )
        for n, hidden, opts in CASES:
            best = dict.fromkeys(kernels, np.inf)
            for _ in range(args.rounds):
                for name, f in kernels.items():
                    best[name] = min(best[name], fit(f, n, hidden, opts, args.epochs)[0])
            per = {k: v / (4 * args.epochs) * 1e6 for k, v in best.items()}
            _, th_old, mse_old = fit(old, n, hidden, opts, 300, tolerance=1e-9)
            _, th_new, mse_new = fit(compiled.fit_agents, n, hidden, opts, 300, tolerance=1e-9)
            same = "params bitwise equal" if np.array_equal(th_old, th_new) else "params differ"
            rel = float(np.max(np.abs(mse_old - mse_new) / np.abs(mse_old)))
            net = "actor" if opts & compiled.SQUASH else "critic"
            print(
                f"{net + ' ' + str(hidden):>8} {n:>7} {per[args.compare]:9.3f} {per['now']:9.3f} "
                f"{per[args.compare] / per['now']:8.2f}x  {same}, MSE within {rel:.1e}"
            )


if __name__ == "__main__":
    main()
