"""Learning evidence: NFAC, CACLA and random on both worlds, default meta-parameters.

Run: python benchmarks/learning.py [--seeds 16] [--episodes 300] [--out runs/learning]
Each (agent, world) is one population run, composed from the same Hydra configs as nfac-train
(per-world defaults included), checkpointed every 25 episodes and resumed if killed.
Prints the quartiles of best-so-far over seeds at episodes 50, 100, 200 and 300.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from nfac.cli.train import compose_train
from nfac.store.results import complete_run
from nfac.store.training import RESULTS, RunDirectory, resume, train_into

MARKS = (50, 100, 200, 300)  # the episodes the table shows
EVERY = 25  # episodes between checkpoints


def train(agent: str, world: str, seeds: int, episodes: int, out: Path) -> pd.DataFrame:
    """One (agent, world) run in its own run directory (``nfac-train``'s layout), resumed from
    its checkpoint if it was killed; a finished one is read back."""
    directory = out / f"{agent}-{world}"
    if complete_run(directory):
        return pd.read_parquet(directory / RESULTS)
    cfg, plain = compose_train(
        [f"env={world}", f"agent={agent}", "seed=0", f"population={seeds}", f"episodes={episodes}"]
    )
    into = RunDirectory(directory, plain, checkpoints=True)
    run = resume(cfg, path=into.checkpoint)
    done = int(run.episodes.sum())
    with tqdm(total=seeds * episodes, initial=done, desc=f"{agent} on {world}", unit="ep") as bar:
        return train_into(into, run, EVERY, lambda k, _: bar.update(k))


def quartiles(df: pd.DataFrame, episodes: tuple[int, ...]) -> str:
    cells = []
    for e in episodes:
        best = df[df.episode == e].best
        q = np.percentile(best, [25, 50, 75]) if len(best) else [np.nan] * 3
        cells.append(f"{q[0]:>4.0f} {q[1]:>4.0f} {q[2]:>4.0f}")
    return " | ".join(cells)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=16)
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--out", type=Path, default=Path("runs/learning"))
    parser.add_argument("--agents", nargs="+", default=["random", "cacla", "nfac"])
    parser.add_argument("--worlds", nargs="+", default=["acrobot", "cartpole"])
    args = parser.parse_args()
    marks = tuple(e for e in MARKS if e <= args.episodes)
    table = []
    for world in args.worlds:
        for agent in args.agents:
            df = train(agent, world, args.seeds, args.episodes, args.out)
            table.append(f"{world:<9} {agent:<7} | {quartiles(df, marks)}")
    print(f"\nbest-so-far quartiles (25% median 75%) over {args.seeds} seeds at episodes {marks}")
    print("Acrobot: steps to reach the goal (lower is better); Cartpole: steps held (higher)")
    print("\n".join(table))


if __name__ == "__main__":
    main()
