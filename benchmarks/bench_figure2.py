"""The Figure 2 campaign's cost, projected from a measured sample of real learning runs.

Run: python benchmarks/bench_figure2.py [--seeds 25] [--points 0 0.05 0.2] [--window 3]
     [--agents nfac cacla random] [--worlds acrobot cartpole] [--cache DIR] [--variants ...]

For each (agent, world) of ``sweeps/campaign/figure2.yaml`` (composed as ``nfac-campaign``
composes it: ``preset=original``, per-world and tuned values read now, never hard-coded), a
population of ``--seeds`` seeds (the campaign's first seeds; by default a chunk's worth) is
trained for real up to each point (a fraction of the run's episodes, or an episode number when
>= 1), and the next ``--window`` episodes of every agent are timed there in CPU-seconds of this
process: so the datasets, fit lengths and fitted iterations are those of a learning run at that
stage. The cost of a run is
the piecewise-linear interpolation of the measured cost per agent-episode over the points, held
at the last point's value up to the run's last episode (an assumption: printed, not hidden).

The trained runs are pickled in ``--cache`` at every point, so a second invocation (or one cut
short) resumes from them; ``--variants`` times each point from the same pickled state with
several engine settings, side by side in one run, and prints their ratio to the first (which
also trains between points); ``@K`` after a variant times it only at points up to episode K
(e.g. ``--variants agent.fit_backend=numba agent.fit_backend=torch@40``: the slow path only where
it is affordable; its projection holds its last measured rate from there on). A ``kernel.NAME=v``
item sets a module setting of ``nfac.engine.kernel`` for that variant's timed windows only
(training between points keeps the defaults; e.g. ``kernel.LANES_BELOW=0``: the fit kernel's
sample-major layout for every dataset). Totals: CPU-hours
of the 150-seed campaign, and wall time on 2 and on 32 otherwise idle cores (at least the
longest chunk: a chunk is one process).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pickle
import time
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf

import nfac.cli.campaign  # noqa: F401  (registers conf/campaign.yaml's root schema)
from nfac.campaign import define
from nfac.config import from_dict
from nfac.config.composing import compose_command
from nfac.engine.population import PopulationRun

try:
    from nfac.engine import kernel
    from nfac.engine.fit import warm_up
except ImportError:  # an engine without the compiled kernel (e.g. an older checkout)
    kernel = None

    def warm_up() -> None:
        pass


def definition(name: str) -> dict:
    return compose_command("campaign", [f"campaign={name}"])["campaign"]


def with_overrides(cfg: dict, overrides: list[str]) -> dict:
    """``cfg`` with dotted ``key=value`` overrides (YAML values) applied."""
    merged = OmegaConf.create(cfg)
    for item in overrides:
        key, value = item.split("=", 1)
        if key.startswith("kernel."):  # not a run setting (time_window applies it)
            continue
        OmegaConf.update(merged, key, _yaml(value))
    return OmegaConf.to_container(merged, resolve=True)


def _yaml(value: str):
    import yaml

    return yaml.safe_load(value)


def episode_points(points: list[float], episodes: int) -> list[int]:
    out = sorted({int(round(p * episodes)) if p < 1 else int(p) for p in points})
    return [p for p in out if p < episodes]


def cache_key(cfg: dict) -> str:
    return hashlib.sha1(json.dumps(cfg, sort_keys=True).encode()).hexdigest()[:12]


class Sample:
    """A population of ``seeds`` learning seeds of one run, advanced point by point (cached)."""

    def __init__(self, cfg: dict, seeds: int, cache: Path, key: str):
        self.cfg, self.seeds, self.cache, self.key = cfg, seeds, cache, key
        self.run: PopulationRun | None = None
        self.at = 0
        self.train_cpu = 0.0  # CPU-s spent here training between points (not cached ones)

    def path(self, episode: int) -> Path:
        return self.cache / f"{self.key}-s{self.seeds}-e{episode}.pkl"

    def advance(self, episode: int) -> PopulationRun:
        """The run with every agent at ``episode`` episodes (loaded if cached)."""
        if self.path(episode).exists():
            with open(self.path(episode), "rb") as f:
                self.run, self.at = pickle.load(f), episode
            return self.run
        if self.run is None:  # the latest cached point below, or a fresh run
            below = [e for e in range(episode, -1, -1) if self.path(e).exists()]
            if below:
                with open(self.path(below[0]), "rb") as f:
                    self.run, self.at = pickle.load(f), below[0]
            else:
                self.run = PopulationRun(from_dict(self.cfg), seeds=list(range(self.seeds)))
                self.at = 0
        cpu = time.process_time()
        if episode > self.at:
            self.run.run(until=episode)
        self.train_cpu += time.process_time() - cpu
        self.at = episode
        self.cache.mkdir(parents=True, exist_ok=True)
        tmp = self.path(episode).with_suffix(".tmp")
        with open(tmp, "wb") as f:
            pickle.dump(self.run, f)
        os.replace(tmp, self.path(episode))
        return self.run


def time_window(state: bytes, overrides: list[str], window: int) -> tuple[float, dict]:
    """CPU-seconds per agent-episode of the next ``window`` episodes from a pickled run, with
    agent settings replaced by ``overrides`` (engine switches only: they must not change what
    is learned), and the window's statistics."""
    run: PopulationRun = pickle.loads(state)
    saved = {}
    for item in overrides:
        key, value = item.split("=", 1)
        if key.startswith("kernel."):  # a fit kernel's module setting, for this window only
            saved.setdefault(key[7:], getattr(kernel, key[7:]))
            setattr(kernel, key[7:], _yaml(value))
            continue
        assert key.startswith("agent."), item
        setattr(run.cfg.agent, key[6:], _yaml(value))
    start = int(run.episodes.min())
    until = min(start + window, run.cfg.episodes)
    try:
        cpu, wall = time.process_time(), time.perf_counter()
        df = run.run(until=until)
        cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    finally:
        for name, value in saved.items():
            setattr(kernel, name, value)
    new = df[df.episode > start]
    n = max(len(new), 1)
    stats = {
        "agent_episodes": len(new),
        "cpu": cpu,
        "wall": wall,
        "steps": float(new.steps.mean()) if len(new) else float("nan"),
        "epochs": float(new.epochs.mean()) if len(new) else float("nan"),
        "iterations": float(new.fitted_iterations.mean()) if len(new) else float("nan"),
    }
    return cpu / n, stats


def project(points: list[int], rates: list[float], episodes: int) -> float:
    """CPU-seconds of one seed's run: rates (per agent-episode, at ``points``) interpolated
    linearly between points and held constant before the first and after the last."""
    e = np.arange(episodes) + 0.5
    return float(np.interp(e, np.array(points, dtype=float) + 0.5, rates).sum())


def hours(seconds: float) -> str:
    return f"{seconds / 3600:8.2f} h" if seconds >= 600 else f"{seconds / 60:8.2f} min"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--campaign", default="figure2")
    p.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="seeds in the measured sample (default: the campaign's chunk size, the population "
        "a campaign's worker trains, so that acting and bookkeeping are shared as in a campaign)",
    )
    p.add_argument(
        "--points",
        type=float,
        nargs="+",
        default=[0, 0.1, 0.5],
        help="where to time: fractions of a run's episodes, or episode numbers (>= 1)",
    )
    p.add_argument("--window", type=int, default=3, help="episodes timed at each point")
    p.add_argument("--agents", nargs="+", default=None)
    p.add_argument("--worlds", nargs="+", default=None)
    p.add_argument("--cache", default="runs/bench_figure2")
    p.add_argument(
        "--variants",
        nargs="+",
        default=[""],
        help="engine settings timed side by side from the same states, each a comma-separated "
        "list of agent.key=value ('' = as composed); the first one trains between points",
    )
    p.add_argument("--threads", type=int, default=1, help="torch (and kernel) threads")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    warm_up()  # compile (or load) the fit kernel outside every timing
    spec = definition(args.campaign)
    if args.agents:
        spec["agents"] = args.agents
    if args.worlds:
        spec["worlds"] = args.worlds
    campaign = define(spec)
    if args.seeds is None:
        args.seeds = campaign.chunk_size
    variants, upto = [], []
    for text in args.variants:
        body, _, limit = text.partition("@")
        variants.append([v for v in body.split(",") if v])
        upto.append(int(limit) if limit else None)
    names = [s or "as composed" for s in args.variants]
    print(
        f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start; "
        f"campaign {spec['name']!r}: {spec['seeds']} seeds, chunks of {campaign.chunk_size}, "
        f"preset {spec.get('preset', 'default')}; sample of {args.seeds} seeds, "
        f"{args.window} episodes timed at each point, {args.threads} thread(s)"
    )
    totals = [0.0] * len(variants)
    longest = [0.0] * len(variants)
    for key, run_cfg in campaign.runs.items():
        episodes, seeds = run_cfg["episodes"], run_cfg["population"]
        cfg = dict(run_cfg, threads=args.threads, progress=False)
        cfg = with_overrides(cfg, variants[0])
        points = episode_points(args.points, episodes)
        sample = Sample(cfg, args.seeds, Path(args.cache), f"{key}-{cache_key(cfg)}")
        print(f"\n{key}: {seeds} seeds x {episodes} episodes; points {points}")
        header = "".join(f" | {n[:28]:>28}" for n in names)
        print(f"   {'episode':>7} {'steps':>6} {'epochs':>8} {'iters':>5}{header}")
        rates: list[list[float]] = [[] for _ in variants]
        for point in points:
            run = sample.advance(point)
            state = pickle.dumps(run)
            shown = ""
            stats = None
            for v, overrides in enumerate(variants):
                if v and upto[v] is not None and point > upto[v]:
                    shown += f" | {'(not timed here)':>28}"
                    continue
                # the first variant's agent settings are already the run's (it trained)
                first = [o for o in overrides if o.startswith("kernel.")]
                rate, st = time_window(state, first if v == 0 else overrides, args.window)
                if v == 0:
                    stats = st
                rates[v].append(rate)
                ratio = f" ({rate / rates[0][-1]:5.2f}x)" if v else ""
                shown += f" | {rate * 1000:16.1f} ms/ep{ratio:>8}"
            print(
                f"   {point:>7} {stats['steps']:6.0f} {stats['epochs']:8.0f} "
                f"{stats['iterations']:5.1f}{shown}",
                flush=True,
            )
        for v in range(len(variants)):
            per_seed = project(points[: len(rates[v])], rates[v], episodes)
            totals[v] += per_seed * seeds
            longest[v] = max(longest[v], per_seed * min(campaign.chunk_size, seeds))
            print(
                f"   projected {names[v]}: {hours(per_seed)} per seed, "
                f"{hours(per_seed * seeds)} for {seeds} seeds"
            )
    print("\nFull campaign, projected (CPU time; wall time on idle cores, >= longest chunk):")
    for v, name in enumerate(names):
        print(
            f"   {name:28s} {hours(totals[v])} CPU, {hours(totals[v] / 2)} on 2 cores, "
            f"{hours(max(totals[v] / 32, longest[v]))} on 32 cores "
            f"(longest chunk {hours(longest[v])})"
            + (f", {totals[v] / totals[0]:.1f}x the first's" if v else "")
        )
    print(f"load average {os.getloadavg()[0]:.2f} at the end (other work shares the cores)")


if __name__ == "__main__":
    main()
