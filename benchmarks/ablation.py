"""Ablation of the original code's switches: the preset, and the preset with one switch flipped.

    .venv/bin/python benchmarks/ablation.py [--seeds 16] [--acrobot 150] [--cartpole 500]
        [--agents nfac] [--variants preset discount ...] [--jobs 2] [--out runs/ablation]

Each variant is one population run per world (seeds 0..seeds-1), composed as ``nfac-train
preset=original`` composes it plus the variant's overrides. Results are stored in ``--out`` and
reused, so a killed ablation resumes where it stopped. The table gives, per variant and world:
the share of runs that reached the goal (Acrobot) or held the pole 500 steps (Cartpole), the
median best-so-far at checkpoint episodes, Rprop epochs per update and CPU-seconds per
agent-episode. NFAC's Cartpole fits are capped as in the quick campaign unless ``--uncapped``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from nfac.config import compose
from nfac.engine.population import PopulationRun
from nfac.store.results import write_parquet

# variant -> overrides on top of preset=original: each flips one switch to this platform's
# default behaviour (or, for lecun, to the other choice)
VARIANTS = {
    "nfac": {
        "preset": [],
        "decision_each=1": ["agent.decision_each=1"],
        "discount=per_step": ["agent.discount=per_step"],
        "actor_on_nonpositive": ["agent.actor_on_nonpositive=true"],
        "tolerances=1e-6": ["agent.actor_tolerance=1e-6", "agent.critic_tolerance=1e-6"],
        "fann_convergence=off": ["agent.fann_convergence=false"],
        "persist_actor_rprop=off": ["agent.persist_actor_rprop=false"],
        "rprop=irprop-": ["agent.rprop=irprop-"],
        "error=squared": ["agent.error_function=squared"],
        "clip_derivative=off": ["agent.clip_derivative=false"],
        "lecun=flipped": ["LECUN"],
        "critic_selection=last": ["agent.critic_selection=last"],
    },
    "cacla": {
        "preset": [],
        "decision_each=1": ["agent.decision_each=1"],
        "discount=per_step": ["agent.discount=per_step"],
        "alpha_per_connection=off": ["agent.alpha_per_connection=false"],
        "standard_score=flipped": ["STANDARD_SCORE"],
        "time_input=flipped": ["TIME_INPUT"],
        "clip_derivative=off": ["agent.clip_derivative=false"],
    },
}
FLIPS = {"LECUN": "lecun", "STANDARD_SCORE": "standard_score", "TIME_INPUT": "time_input"}
CHECKPOINTS = {"acrobot": (25, 50, 100, 150), "cartpole": (50, 100, 150, 300, 500)}


# NFAC's Cartpole fits as the quick campaign caps them (sweeps/campaign/quick.yaml): uncapped,
# the original's fits cost over 2 CPU-s per agent-episode, beyond an ablation's budget here
CARTPOLE_CAPS = ["agent.actor_epochs=300", "agent.critic_epochs=300", "agent.fitted_iterations=5"]


def overrides(
    agent: str, world: str, variant: str, seeds: int, episodes: int, capped: bool = True
) -> list[str]:
    base = ["preset=original", f"population={seeds}", f"episodes={episodes}", "progress=false"]
    if agent == "nfac" and world == "cartpole" and capped:
        base += CARTPOLE_CAPS
    out = []
    for o in VARIANTS[agent][variant]:
        if o in FLIPS:  # flip whatever the preset sets for this world
            name = FLIPS[o]
            now = getattr(compose(agent, world, *base).agent, name)
            o = f"agent.{name}={str(not now).lower()}"
        out.append(o)
    return base + out


def run_variant(
    agent: str, world: str, variant: str, seeds: int, episodes: int, out: Path, capped: bool
):
    path = out / f"{agent}-{world}-{variant}.parquet"
    if path.exists():
        return pd.read_parquet(path)
    cfg = compose(agent, world, *overrides(agent, world, variant, seeds, episodes, capped))
    started = time.process_time()
    df = PopulationRun(cfg).run()
    df["cpu_seconds"] = time.process_time() - started  # the whole run's, one thread
    df["variant"] = variant
    write_parquet(df, path)
    return df


def summary(df: pd.DataFrame, world: str, episodes: int) -> dict[str, str]:
    """One variant's row. A run that diverged stops early; it counts in every column with its
    best-so-far frozen where it stopped (as the report counts it), never dropped."""
    lower = world == "acrobot"
    best = df.pivot(index="episode", columns="seed", values="best").reindex(range(1, episodes + 1))
    best = best.ffill()  # diverged runs keep their last best-so-far
    final = best.iloc[-1]
    success = (final < 500) if lower else (final >= 500)
    diverged = int(df.groupby("seed").diverged.any().sum())
    row = {"runs at goal": f"{int(success.sum())}/{len(final)}", "diverged": str(diverged)}
    for e in (*(c for c in CHECKPOINTS[world] if c < episodes), episodes):
        row[f"median best @{e}"] = f"{np.median(best.loc[e]):g}"
    if lower:
        late = df[df.episode > episodes - 50]
        row["goal rate, last 50 ep."] = f"{late.goal.mean():.2f}"
    updates = df[df.epochs > 0]
    row["epochs / update"] = f"{updates.epochs.mean():.0f}" if len(updates) else "0"
    row["CPU-s / agent-episode"] = f"{df.cpu_seconds.iloc[0] / len(df):.3f}"
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=16)
    parser.add_argument("--acrobot", type=int, default=150, help="episodes (0: skip the world)")
    parser.add_argument("--cartpole", type=int, default=500, help="episodes (0: skip the world)")
    parser.add_argument("--agents", nargs="*", default=["nfac", "cacla"])
    parser.add_argument("--variants", nargs="*", default=None, help="default: all")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("runs/ablation"))
    parser.add_argument("--uncapped", action="store_true", help="NFAC Cartpole without caps")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    worlds = {w: n for w, n in (("acrobot", args.acrobot), ("cartpole", args.cartpole)) if n}
    jobs = [
        (agent, world, variant)
        for agent in args.agents
        for world in worlds
        for variant in VARIANTS[agent]
        if args.variants is None or variant in args.variants
    ]
    frames = Parallel(n_jobs=args.jobs, verbose=5)(
        delayed(run_variant)(a, w, v, args.seeds, worlds[w], args.out, not args.uncapped)
        for a, w, v in jobs
    )
    for world in worlds:
        rows = [
            {"agent": a, "variant": v, **summary(df, w, worlds[w])}
            for (a, w, v), df in zip(jobs, frames, strict=True)
            if w == world
        ]
        print(f"\n### {world}: {args.seeds} seeds, {worlds[world]} episodes\n")
        print(pd.DataFrame(rows).to_markdown(index=False))


if __name__ == "__main__":
    main()
