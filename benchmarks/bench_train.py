"""Training throughput of the population engine, updates included, at P = 1, 16 and 150.

Run: python benchmarks/bench_train.py [--episodes 2] [--worlds cartpole acrobot]
     [--preset original] [--agents nfac cacla] [--backends numba torch] [--alone 4]
     [--compare <git revision> [--rounds 3]]
For each agent, world and fit path, trains P seeds for a few episodes (as ``nfac-train``
composes them, with ``--preset``) and prints agent-steps and agent-episodes per CPU-second of
this process (a shared machine's wall clock counts the others' turns) with the ratio to P = 1;
P = 1 is the total over ``--alone`` seeds trained one at a time (the first seeds of the
population), so both sides train the same seeds. Then the Rprop fits' achieved GFLOP/s (matmul
flops of forward and backward, per CPU-second) on both paths, beside a large matmul's on the same
core in the same dtype (float64): how close the fits are to the machine's limit; the numba
kernel's two layouts (samples or hidden units in the SIMD lanes) side by side on short datasets,
plain and as preset=original fits them; and the fits' wall-time speed-up from 2 threads (agents'
fits split across the cores, numba path).

``--compare``: instead, NFAC's training on the numba path with an earlier git revision's fit
kernel (its ``fit_agents``, compiled from its own source, swapped into ``nfac.engine.kernel``)
and with the current one, alternating for ``--rounds`` rounds, best CPU time kept; the printout
says whether both trained the same episodes (every result column equal).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from nfac.config import compose
from nfac.engine import kernel
from nfac.engine.fit import Fitting, warm_up
from nfac.engine.nets import MLP
from nfac.engine.population import COLUMNS, TIMES, PopulationRun


def throughput(
    agent: str,
    world: str,
    population: int,
    episodes: int,
    preset: str,
    backend: str,
    alone: int,
    frames: list | None = None,
) -> tuple[float, float]:
    """agent-steps and agent-episodes per CPU-second, as nfac-train composes the run (each
    run's results appended to ``frames`` if given)."""
    seeds = (
        [[1000 + k] for k in range(alone)]
        if population == 1
        else [list(range(1000, 1000 + population))]
    )
    steps = rows = cpu = 0.0
    for group in seeds:
        overrides = [
            f"seed={group[0]}",
            f"population={len(group)}",
            f"episodes={episodes}",
            "progress=false",
            f"preset={preset}",
        ]
        if agent == "nfac":
            overrides.append(f"agent.fit_backend={backend}")
        cfg = compose(agent, world, *overrides)
        run = PopulationRun(cfg)
        start = time.process_time()
        df = run.run()
        cpu += time.process_time() - start
        # physics steps simulated (a failing cartpole step counts; the 5 warm-up do not)
        steps += df.steps.sum() + (0 if world == "acrobot" else (~df.goal).sum())
        rows += len(df)
        if frames is not None:
            frames.append(df[[c for c in COLUMNS if c not in TIMES]])
    return steps / cpu, rows / cpu


def compare_kernels(rev: str, args: argparse.Namespace) -> None:
    """NFAC's agent-episodes per CPU-second with revision ``rev``'s fit kernel and the current
    one, alternating (``--compare``)."""
    from bench_kernel import load_kernel  # this directory's

    now = kernel.fit_agents
    with tempfile.TemporaryDirectory() as tmp:
        kernels = {rev: load_kernel(rev, Path(tmp)), "now": now}
        kernel.fit_agents = kernels[rev]
        try:
            warm_up()  # compile the earlier kernel outside the timing too
        finally:
            kernel.fit_agents = now
        for world in args.worlds:
            for p in args.populations:
                best, frames = dict.fromkeys(kernels, 0.0), {}
                for _ in range(args.rounds):
                    for name, fit_agents in kernels.items():
                        kernel.fit_agents, frames[name] = fit_agents, []  # read by run_fits
                        try:
                            _, rate = throughput(
                                "nfac", world, p, args.episodes, args.preset, "numba", args.alone,
                                frames[name],
                            )  # fmt: skip
                        finally:
                            kernel.fit_agents = now
                        best[name] = max(best[name], rate)
                same = all(a.equals(b) for a, b in zip(*frames.values(), strict=True))
                print(
                    f"nfac on {world}, P={p}, {args.episodes} episodes, preset={args.preset}: "
                    f"agent-episodes per CPU-second {rev} {best[rev]:.3f}, now {best['now']:.3f} "
                    f"({best['now'] / best[rev]:.2f}x); same episodes: {'yes' if same else 'NO'}",
                    flush=True,
                )


def fit_gflops(
    agents: int,
    samples: int,
    hidden: int,
    epochs: int,
    backend: str,
    threads: int = 1,
    lanes_below: int | None = None,
    original: bool = False,
) -> tuple[float, float]:
    """Achieved GFLOP/s (per CPU-second, and per wall-second) of batched critic fits that never
    stop early: epoch by epoch (torch) or whole fits in one call (numba, with the hidden-unit
    layout below ``lanes_below`` samples if given, else the kernel's default). ``original``: the
    critic as preset=original fits it (LeCun units, clipped derivative, FANN's tanh error and
    Rprop) instead of a plain one."""
    net = MLP(4, hidden, 1, squash_output=False, lecun=original, clip_derivative=original)
    rng = np.random.default_rng(0)
    theta = torch.stack([net.init(rng, 0.1) for _ in range(agents)])
    rules = {"error": "tanh", "rprop": "fann", "fann_convergence": True} if original else {}
    fit = Fitting(
        net, agents, samples, tolerance=0.0, max_epochs=epochs + 1, backend=backend, **rules
    )
    x = torch.from_numpy(rng.normal(size=(agents, samples, 4)))
    y = torch.from_numpy(rng.normal(size=(agents, samples, 1)))
    fit.start(
        np.arange(agents),
        x,
        y,
        torch.ones(agents, samples, 1, dtype=torch.float64),
        np.full(agents, samples),
    )
    if backend == "torch":
        fit.epoch(theta)  # build the working set outside the timing
    default = kernel.LANES_BELOW
    kernel.LANES_BELOW = default if lanes_below is None else lanes_below
    try:
        cpu, wall = time.process_time(), time.perf_counter()
        if backend == "torch":
            for _ in range(epochs):
                fit.epoch(theta)
        else:
            fit.epoch(theta, threads=threads)  # every epoch (one more than torch's: negligible)
        cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    finally:
        kernel.LANES_BELOW = default
    flops = 2 * samples * hidden * (2 * 4 + 3 * 1)  # forward 2NH(in+out), backward 2NH(in+2out)
    total = agents * epochs * flops / 1e9
    return total / cpu, total / wall


def matmul_gflops(size: int = 1024, repeats: int = 10) -> float:
    """float64 matmul GFLOP/s per CPU-second on one thread."""
    a = torch.rand(size, size, dtype=torch.float64)
    b = torch.rand(size, size, dtype=torch.float64)
    a @ b
    start = time.process_time()
    for _ in range(repeats):
        a @ b
    return 2 * size**3 * repeats / (time.process_time() - start) / 1e9


# (hidden units, samples, as preset=original fits): NFAC Cartpole's critic (20 units) on its
# datasets (15-22 decisions), Acrobot's (25 units, ~36 decisions), and the plain N=32 case
LAYOUT_CASES = [(20, 15, True), (20, 22, True), (20, 30, True), (25, 36, True), (25, 16, False),
                (25, 24, False), (25, 32, False), (25, 500, False)]  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--worlds", nargs="+", default=["cartpole", "acrobot"])
    parser.add_argument("--agents", nargs="+", default=["nfac", "cacla"])
    parser.add_argument("--populations", nargs="+", type=int, default=[1, 16, 150])
    parser.add_argument("--preset", default="original")
    parser.add_argument("--backends", nargs="+", default=["numba", "torch"])
    parser.add_argument("--alone", type=int, default=4, help="seeds trained alone for P = 1")
    parser.add_argument("--skip-training", action="store_true")
    parser.add_argument("--compare", help="NFAC's training with this git revision's fit kernel")
    parser.add_argument("--rounds", type=int, default=3, help="--compare's alternating rounds")
    args = parser.parse_args()
    torch.set_num_threads(1)
    warm_up()  # compile (or load) the fit kernel outside every timing
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    if args.compare:
        compare_kernels(args.compare, args)
        print(f"load average {os.getloadavg()[0]:.2f} at the end")
        return
    if not args.skip_training:
        for world in args.worlds:
            for agent in args.agents:
                for backend in args.backends if agent == "nfac" else ["-"]:
                    print(
                        f"\n{agent} on {world}, fits on {backend}, {args.episodes} episodes per "
                        f"agent, preset={args.preset}; per CPU-second"
                    )
                    print(f"  {'P':>4} {'agent-steps/s':>14} {'agent-episodes/s':>17} {'x P=1':>7}")
                    base = None
                    for p in args.populations:
                        steps, episodes = throughput(
                            agent, world, p, args.episodes, args.preset, backend, args.alone
                        )
                        base = base or episodes
                        print(
                            f"  {p:>4} {steps:>14.0f} {episodes:>17.3f} {episodes / base:>7.1f}",
                            flush=True,
                        )
    mm = matmul_gflops()
    print("\nRprop critic fits (H=25), float64, GFLOP/s per CPU-second (% of the matmul's):")
    for agents, samples in ((1, 500), (1, 32), (150, 32), (150, 500)):
        shown = []
        for backend in args.backends:
            rate, _ = fit_gflops(agents, samples, 25, 200, backend)
            shown.append(f"{backend} {rate:6.2f} ({100 * rate / mm:4.1f}%)")
        print(f"  P={agents:>3} N={samples:>3}: " + ",  ".join(shown), flush=True)
    print(f"  large matmul (1024^2, float64, one thread): {mm:6.2f} GFLOP/s")
    if "numba" in args.backends:
        print(
            "\nnumba layouts, P=1 (CPU time, best of 3; % of the matmul's): samples in the SIMD "
            "lanes, hidden units in them, and the default (units below "
            f"{kernel.LANES_BELOW} samples)"
        )
        for hidden, samples, original in LAYOUT_CASES:
            rates = [
                max(fit_gflops(1, samples, hidden, 2000, "numba", 1, below, original)[0]
                    for _ in range(3))
                for below in (0, 10**6, None)
            ]  # fmt: skip
            kind = "original critic" if original else "plain critic"
            print(
                f"  {kind:15s} H={hidden} N={samples:>3}: "
                + ",  ".join(f"{r:5.2f} ({100 * r / mm:4.1f}%)" for r in rates)
                + f";  units / samples {rates[1] / rates[0]:4.2f}x",
                flush=True,
            )
    if "numba" in args.backends:
        one = fit_gflops(150, 500, 25, 100, "numba", threads=1)[1]
        two = fit_gflops(150, 500, 25, 100, "numba", threads=2)[1]
        print(f"  numba, P=150 N=500, wall-clock GFLOP/s: 1 thread {one:.2f}, 2 threads {two:.2f}")
        print(f"  ({two / one:.2f}x; the other jobs on this machine share the 2 cores)")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
