"""The random baseline against the paper's: how the control period (decision_each) shapes it.

The paper's random curve (Figure 2): on Acrobot its median best-so-far drops below 500 at about
episode 660 (about one goal per 1000 random episodes); on Cartpole its median best-so-far is
about 60 at episode 150. This prints ours beside those, per control period, from real random
runs (uniform actions held for decision_each physics steps):

    .venv/bin/python benchmarks/random_baseline.py [--seeds 32]
"""

from __future__ import annotations

import argparse

import numpy as np

from nfac.config import EnvConfig, TrainConfig, agent_config
from nfac.engine.population import PopulationRun

PAPER = {"acrobot": "median below 500 at ~660, ~1e-3 goals/episode", "cartpole": "median ~60"}


def random_run(world: str, decision_each: int, seeds: int, episodes: int):
    cfg = TrainConfig(
        env=EnvConfig(world),
        agent=agent_config("random", decision_each=decision_each),
        seed=0,
        population=seeds,
        episodes=episodes,
        progress=False,
    ).validate()
    return PopulationRun(cfg).run()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=32)
    parser.add_argument("--acrobot", type=int, nargs="*", default=[5, 8, 10, 12, 13, 14, 15, 20])
    parser.add_argument("--cartpole", type=int, nargs="*", default=[1, 2, 4, 10])
    args = parser.parse_args()
    print(
        "| world | decision_each | runs x episodes | goals per episode | median best-so-far "
        "| paper |"
    )
    print("|---|---|---|---|---|---|")
    for de in args.acrobot:
        df = random_run("acrobot", de, args.seeds, 1000)
        median = df.groupby("episode").best.median()
        below = median[median < 500]
        first = int(below.index[0]) if len(below) else None
        print(
            f"| acrobot | {de} | {args.seeds} x 1000 | {df.goal.mean():.4f} "
            f"| below 500 at episode {first if first else 'never (1000)'} | {PAPER['acrobot']} |",
            flush=True,
        )
    for de in args.cartpole:
        df = random_run("cartpole", de, args.seeds, 150)
        at = df[df.episode == 150].best
        print(
            f"| cartpole | {de} | {args.seeds} x 150 | - | {np.median(at):g} at episode 150 "
            f"| {PAPER['cartpole']} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
