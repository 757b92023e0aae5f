"""What an environment step costs each agent on each benchmark task (sweeps/campaign/bench-*.yaml),
measured on a short sample: one seed trained for a few thousand steps under a step budget, its
CPU-seconds per step overall and over the sample's second half (past SAC's and TD3's
learning_starts, where the gradient steps run), one JSON line per (task, agent):

    nice -n 10 .venv/bin/python benchmarks/bench_steps.py [--steps 3000] [--agents ppo,sac]
        [--tasks Pendulum-v1,...]

docs/benchmarks/README.md projects the campaigns' CPU-hours from these numbers.
"""

from __future__ import annotations

import argparse
import json
import time

from nfac.config import compose
from nfac.engine.baselines import make_run
from nfac.engine.fit import warm_up

AGENTS = "random,cacla,nfac,ppo,td3,sac"
TASKS = "Pendulum-v1,InvertedPendulum-v5,MountainCarContinuous-v0"


def sample(agent: str, task: str, steps: int) -> dict:
    """One seed of ``agent`` on ``task`` for ``steps`` environment steps, timed."""
    cfg = compose(
        agent, "gym", f"env.id={task}", "population=1", "seed=0", "progress=false",
        f"episodes={steps}", f"steps={steps}",
    )  # fmt: skip
    started = time.process_time()
    df = make_run(cfg).run()
    cpu = time.process_time() - started
    taken = df.steps.cumsum()
    first = df[taken <= taken.iloc[-1] / 2]  # the episodes of the sample's first half
    s0, c0 = (
        (float(taken[first.index[-1]]), float(first.cpu_time.iloc[-1])) if len(first) else (0, 0)
    )
    second = (float(df.cpu_time.iloc[-1]) - c0) / max(float(taken.iloc[-1]) - s0, 1.0)
    return {
        "task": task,
        "agent": agent,
        "steps": int(taken.iloc[-1]),
        "episodes": len(df),
        "cpu_s": round(cpu, 2),
        "ms_per_step": round(1000 * float(df.cpu_time.iloc[-1]) / float(taken.iloc[-1]), 3),
        "ms_per_step_second_half": round(1000 * second, 3),
        "last_returns": round(float(df.measure.tail(5).mean()), 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--agents", default=AGENTS)
    parser.add_argument("--tasks", default=TASKS)
    args = parser.parse_args()
    warm_up()  # NFAC's compiled fits, outside the timing
    for task in args.tasks.split(","):
        for agent in args.agents.split(","):
            print(json.dumps(sample(agent, task, args.steps)), flush=True)


if __name__ == "__main__":
    main()
