"""Campaign scaling, and the projected wall time of a full campaign (Figure 2) on this machine.

Run: python benchmarks/bench_campaign.py [--campaign figure2] [--budget 30] [--workers 2]
     python benchmarks/bench_campaign.py --compare acda061 [--seeds 4] [--episodes 30 40]

0. ``--compare REF``: the quick campaign (``make run``'s, cut to ``--seeds`` seeds and
   ``--episodes`` Acrobot and Cartpole episodes, or whole with ``--seeds 0``) run by
   ``nfac-campaign`` from a checkout of REF (a git worktree in a temporary directory) and from
   this one, alternated ``--rounds`` times in one run, same workers: wall and CPU time (the
   campaign process and its workers) and their ratios. Both use this environment's packages.

1. Scaling: one small campaign (NFAC on Acrobot with the quick campaign's fit caps, 4 chunks of 4
   seeds, 12 episodes) run with 1 and with 2 loky workers, alternated; the best wall times (worker
   start-up included; joblib runs a single worker's jobs in the campaign process) and their ratio.
2. Throughput and projection: each (agent, world) of the campaign, with its resolved config
   (tuned or default meta-parameters) as one population of the campaign's chunk size, in this
   process on one torch thread, trained episode by episode for about ``--budget`` seconds. From
   agent-episodes and agent-steps per CPU-second (the wall clock of a shared machine also counts
   other processes' turns) it projects the campaign's CPU time, and its wall time on
   ``--workers`` otherwise idle cores. Early episodes are not typical of a whole run: Cartpole
   episodes grow from ~20 to 500 steps as agents learn, Acrobot episodes shrink from 500 once
   the goal is found. So two projections are printed: at the measured episode lengths (a lower
   bound where episodes grow), and at 500 steps per episode with the cost scaled per agent-step
   (a loose upper estimate for NFAC, whose cost is mostly per Rprop epoch).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import nfac.cli.campaign  # noqa: F401  (registers conf/campaign.yaml's root schema)
from nfac.campaign import Campaign, define, run_campaign
from nfac.config import from_dict
from nfac.config.composing import compose_command
from nfac.engine.population import PopulationRun
from nfac.engine.threads import limit_threads

MAX_STEPS = 500


def definition(name: str) -> dict:
    return compose_command("campaign", [f"campaign={name}"])["campaign"]


def scaling(rounds: int = 2) -> None:
    spec = definition("quick")
    spec.update(agents=["nfac"], worlds=["acrobot"], seeds=16, episodes={"acrobot": 12})
    campaign = define({**spec, "chunk_size": 4})
    print(
        "1. Scaling: NFAC on Acrobot (quick caps), 16 seeds in 4 chunks of 4, 12 episodes; "
        f"1 and 2 workers alternated, best of {rounds}"
    )
    walls: dict[int, list[float]] = {1: [], 2: []}
    for workers in [1, 2, 2, 1] * (rounds // 2) + [1, 2] * (rounds % 2):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            failures = run_campaign(campaign, out, workers=workers, progress=False)
            walls[workers].append(time.perf_counter() - start)
            assert not failures, failures
    for workers, times in walls.items():
        shown = ", ".join(f"{t:.1f}" for t in times)
        print(f"   {workers} worker(s): {min(times):6.1f} s  (all: {shown})")
    print(f"   ratio 1 worker / 2 workers: {min(walls[1]) / min(walls[2]):.2f} (ideal 2.00)")


def throughput(campaign: Campaign, budget: float) -> list[tuple[str, int, int, float, float]]:
    """(run, seeds, episodes, agent-episodes/s, agent-steps/s) of each run of the campaign, per
    CPU-second of this (single-threaded) process: on a shared machine the wall clock also counts
    the other processes' turns."""
    rows = []
    for key, run_cfg in campaign.runs.items():
        cfg = from_dict(run_cfg)
        population = min(campaign.chunk_size, cfg.population)
        run = PopulationRun(cfg, seeds=list(range(population)))
        start, cpu, until = time.perf_counter(), time.process_time(), 0
        while time.perf_counter() - start < budget and not run.finished:
            until += 1
            df = run.run(until=until)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        # physics steps simulated (a failing Cartpole step counts)
        steps = int(df.steps.sum() + (0 if cfg.env.name == "acrobot" else (~df.goal).sum()))
        rows.append((key, cfg.population, cfg.episodes, len(df) / cpu, steps / cpu))
        print(
            f"   {key:16s} {population:3d} seeds x {until:3d} episodes, {cpu:5.1f} CPU-s "
            f"({wall:5.1f} s wall): {len(df) / cpu:8.2f} agent-episodes/s, "
            f"{steps / cpu:9.0f} agent-steps/s, {steps / len(df):5.0f} steps/episode"
        )
    return rows


def project(name: str, budget: float, workers: int) -> None:
    campaign = define(definition(name))
    chunk_size = campaign.chunk_size
    print(
        f"2. Throughput of each run of the {name!r} campaign (populations of {chunk_size}, "
        f"one thread, ~{budget:.0f} s wall each; rates per CPU-second)"
    )
    rows = throughput(campaign, budget)
    print(f"   projected CPU time of {name!r} (runs x episodes / rate):")
    measured = at_limit = 0.0
    for key, seeds, episodes, per_episode, per_step in rows:
        a = seeds * episodes / per_episode
        b = seeds * episodes * MAX_STEPS / per_step
        measured, at_limit = measured + a, at_limit + b
        print(
            f"   {key:16s} {seeds} x {episodes}: {hours(a)} at the measured episode lengths, "
            f"{hours(b)} at 500 steps/episode"
        )
    print(
        f"   campaign wall time on {workers} workers: {hours(measured / workers)} (measured "
        f"lengths) .. {hours(at_limit / workers)} (500 steps/episode)"
    )


def campaign_once(checkout: Path, out: str, seeds: int, episodes: list[int], workers: int):
    """Wall and CPU seconds of ``nfac-campaign campaign=quick`` run from ``checkout``."""
    args = [f"out={out}", f"workers={workers}", "progress=false", "campaign=quick"]
    if seeds:
        args += [
            f"campaign.seeds={seeds}",
            f"campaign.episodes.acrobot={episodes[0]}",
            f"campaign.episodes.cartpole={episodes[1]}",
        ]
    # the command as that checkout's pyproject.toml names it (it moved between revisions)
    scripts = tomllib.loads((checkout / "pyproject.toml").read_text())["project"]["scripts"]
    module, function = scripts["nfac-campaign"].split(":")
    code = (
        "import sys, nfac.config, conf; assert nfac.config.__file__.startswith(sys.argv[1]); "
        "assert conf.__file__.startswith(sys.argv[1]); "
        f"sys.argv = ['nfac-campaign'] + sys.argv[2:]; import {module} as m; m.{function}()"
    )
    env = dict(os.environ, PYTHONPATH=str(checkout))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", code, str(checkout), *args],
        cwd=checkout,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    if done.returncode:
        raise SystemExit(f"the campaign from {checkout} failed:\n{done.stderr[-3000:]}")
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def compare(ref: str, seeds: int, episodes: list[int], workers: int, rounds: int) -> None:
    here = Path(__file__).resolve().parents[1]
    what = "whole" if not seeds else f"{seeds} seeds, {episodes[0]}/{episodes[1]} episodes"
    print(f"0. The quick campaign ({what}), {workers} workers: {ref} against this checkout")
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "ref"
        subprocess.run(
            ["git", "-C", str(here), "worktree", "add", "--detach", str(old), ref],
            check=True,
            capture_output=True,
        )
        try:
            times: dict[str, list[tuple[float, float]]] = {ref: [], "this": []}
            for _ in range(rounds):
                for name, checkout in ((ref, old), ("this", here)):
                    with tempfile.TemporaryDirectory() as out:
                        times[name].append(campaign_once(checkout, out, seeds, episodes, workers))
                        w, c = times[name][-1]
                        print(f"   {name:>8}: {w:7.1f} s wall, {c:7.1f} CPU-s", flush=True)
        finally:
            subprocess.run(
                ["git", "-C", str(here), "worktree", "remove", "--force", str(old)], check=True
            )
    best = {k: (min(w for w, _ in v), min(c for _, c in v)) for k, v in times.items()}
    print(
        f"   best: {ref} {best[ref][0]:.1f} s wall / {best[ref][1]:.1f} CPU-s, this "
        f"{best['this'][0]:.1f} s / {best['this'][1]:.1f} CPU-s: "
        f"{best[ref][0] / best['this'][0]:.2f}x faster (wall), "
        f"{best[ref][1] / best['this'][1]:.2f}x (CPU)"
    )


def hours(seconds: float) -> str:
    return f"{seconds / 3600:7.1f} h" if seconds >= 3600 else f"{seconds / 60:7.1f} min"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--campaign", default="figure2")
    p.add_argument("--budget", type=float, default=30.0, help="seconds per (agent, world)")
    p.add_argument("--workers", type=int, default=os.cpu_count())
    p.add_argument("--skip-scaling", action="store_true")
    p.add_argument("--compare", metavar="REF", help="a git ref: the quick campaign, REF vs this")
    p.add_argument("--seeds", type=int, default=4, help="--compare: seeds (0: the whole quick)")
    p.add_argument("--episodes", type=int, nargs=2, default=[30, 40], help="acrobot cartpole")
    p.add_argument("--rounds", type=int, default=1)
    args = p.parse_args()
    limit_threads()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    if args.compare:
        compare(args.compare, args.seeds, args.episodes, args.workers or 2, args.rounds)
        print(f"load average {os.getloadavg()[0]:.2f} at the end")
        return
    if not args.skip_scaling:
        scaling()
    project(args.campaign, args.budget, args.workers)
    print(f"load average {os.getloadavg()[0]:.2f} at the end (other work shares the cores)")


if __name__ == "__main__":
    main()
