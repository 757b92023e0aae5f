"""Training throughput of the population engine, updates included, at P = 1, 16 and 150.

Run: python benchmarks/bench_train.py [--episodes 2] [--worlds cartpole acrobot]
For each agent and world, trains P seeds for a few episodes with the default meta-parameters and
prints agent-steps/s and agent-episodes/s with the ratio to P = 1 (same process, same machine,
one torch thread). Then measures the Rprop fits' achieved GFLOP/s (matmul flops of forward and
backward) beside a large matmul's on the same core: how close the fits are to the machine's limit.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from nfac.cli import compose_train
from nfac.fit import Fitting
from nfac.loop import PopulationRun
from nfac.nets import MLP


def throughput(agent: str, world: str, population: int, episodes: int) -> tuple[float, float]:
    """Default settings as nfac-train composes them (per-world defaults included)."""
    overrides = [
        f"env={world}",
        f"agent={agent}",
        "seed=1000",
        f"population={population}",
        f"episodes={episodes}",
        "progress=false",
    ]
    cfg, _ = compose_train(overrides)
    run = PopulationRun(cfg)
    start = time.perf_counter()
    df = run.run()
    wall = time.perf_counter() - start
    # physics steps actually simulated (a failing cartpole step counts; the 5 warm-up do not)
    steps = df.steps.sum() + (0 if world == "acrobot" else (~df.goal).sum())
    return steps / wall, len(df) / wall


def fit_gflops(agents: int, samples: int, hidden: int, epochs: int) -> float:
    """Achieved GFLOP/s of batched critic fits that never stop early."""
    net = MLP(4, hidden, 1, squash_output=False)
    rng = np.random.default_rng(0)
    theta = torch.stack([net.init(rng, 0.1) for _ in range(agents)])
    fit = Fitting(net, agents, samples, tolerance=0.0, max_epochs=epochs + 1)
    x = torch.from_numpy(rng.normal(size=(agents, samples, 4)))
    y = torch.from_numpy(rng.normal(size=(agents, samples, 1)))
    fit.start(
        np.arange(agents),
        x,
        y,
        torch.ones(agents, samples, 1, dtype=torch.float64),
        np.full(agents, samples),
    )
    fit.epoch(theta)  # build the working set outside the timing
    start = time.perf_counter()
    for _ in range(epochs):
        fit.epoch(theta)
    wall = time.perf_counter() - start
    flops = 2 * samples * hidden * (2 * 4 + 3 * 1)  # forward 2NH(in+out), backward 2NH(in+2out)
    return agents * epochs * flops / wall / 1e9


def matmul_gflops(size: int = 1024, repeats: int = 10) -> float:
    a = torch.rand(size, size, dtype=torch.float64)
    b = torch.rand(size, size, dtype=torch.float64)
    a @ b
    start = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * size**3 * repeats / (time.perf_counter() - start) / 1e9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--worlds", nargs="+", default=["cartpole", "acrobot"])
    parser.add_argument("--populations", nargs="+", type=int, default=[1, 16, 150])
    args = parser.parse_args()
    torch.set_num_threads(1)
    for world in args.worlds:
        for agent in ("nfac", "cacla"):
            print(f"\n{agent} on {world}, {args.episodes} episodes per agent, default settings")
            print(f"  {'P':>4} {'agent-steps/s':>14} {'agent-episodes/s':>17} {'x P=1':>7}")
            base = None
            for p in args.populations:
                steps, episodes = throughput(agent, world, p, args.episodes)
                base = base or episodes
                print(f"  {p:>4} {steps:>14.0f} {episodes:>17.3f} {episodes / base:>7.1f}")
    print("\nRprop critic fits (H=25), one thread, float64:")
    for agents, samples in ((1, 500), (150, 32), (150, 500)):
        print(
            f"  P={agents:>3} N={samples:>3}: {fit_gflops(agents, samples, 25, 200):6.2f} GFLOP/s"
        )
    print(f"  large matmul (1024^2, float64): {matmul_gflops():6.2f} GFLOP/s")
    print("\ntarget: NFAC at P=150 at least 20x the throughput of P=1")


if __name__ == "__main__":
    main()
