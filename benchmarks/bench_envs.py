"""Microseconds per agent-step: Gymnasium env, batched stepper at P = 1, 16, 150, bare mj_step.

Run: python benchmarks/bench_envs.py [--steps N] [--rounds R]
All variants run interleaved in one process, R rounds, and the median is printed, so the ratios
compare like with like on a noisy shared machine. Episodes that end are reset, as in training.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import mujoco
import numpy as np

import envs  # noqa: F401  (registers the Gymnasium ids)
from envs import BatchedWorlds, load_model


def bare_mj_step(world: str, steps: int) -> float:
    model = load_model(world)
    data = mujoco.MjData(model)
    actions = np.random.default_rng(0).uniform(-1, 1, steps)
    start = time.perf_counter()
    for i, a in enumerate(actions):
        if i % 500 == 0:  # episodes of 500 steps, as in the batched variants
            mujoco.mj_resetData(model, data)
        data.ctrl[0] = a
        mujoco.mj_step(model, data)
    return (time.perf_counter() - start) / steps * 1e6


def gym_env(world: str, steps: int) -> float:
    env = gym.make(f"nfac/{world.title()}-v0")
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 1))
    start = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return (time.perf_counter() - start) / steps * 1e6


def batched(world: str, steps: int, population: int) -> float:
    worlds = BatchedWorlds(world, population)
    worlds.seed(list(range(population)))
    worlds.reset()
    rounds = max(1, steps // population)
    actions = np.random.default_rng(0).uniform(-1, 1, (rounds, population))
    start = time.perf_counter()
    for a in actions:
        out = worlds.step(a)
        ended = np.flatnonzero(out.terminated | out.truncated)
        if len(ended):
            worlds.reset(ended)
    return (time.perf_counter() - start) / (rounds * population) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30_000, help="agent-steps per measurement")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved repetitions")
    args = parser.parse_args()
    variants = {
        "bare mj_step loop": lambda w: bare_mj_step(w, args.steps),
        "gymnasium env": lambda w: gym_env(w, args.steps),
        "batched P=1": lambda w: batched(w, args.steps // 10, 1),
        "batched P=16": lambda w: batched(w, args.steps, 16),
        "batched P=150": lambda w: batched(w, args.steps, 150),
    }
    for world in ("acrobot", "cartpole"):
        samples: dict[str, list[float]] = {name: [] for name in variants}
        for _ in range(args.rounds):
            for name, run in variants.items():
                samples[name].append(run(world))
        base = statistics.median(samples["bare mj_step loop"])
        print(f"\n{world}: microseconds per agent-step (median of {args.rounds} rounds)")
        print(f"  {'variant':<20} {'us/step':>9} {'x bare mj_step':>15}")
        for name, values in samples.items():
            us = statistics.median(values)
            print(f"  {name:<20} {us:9.2f} {us / base:15.2f}")
    print("\ntarget: batched P=150 at most 1.5x the bare mj_step loop per agent-step")


if __name__ == "__main__":
    main()
