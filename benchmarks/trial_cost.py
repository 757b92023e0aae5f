"""What a study's trials cost: each named trial's settings (from its committed journal) trained for
their first episodes on the study's tuning seeds as one population, in CPU-seconds per
agent-episode of this process (the unit of ``pruner.max_cpu_per_episode``, docs/tuning.md).

    python benchmarks/trial_cost.py nfac-acrobot 0 1 2 6 8 10 --episodes 10

Trial 0 is the baseline (the preset's defaults). The study's setup (agent, world, preset, fixed
settings, seeds) is read from the journal, so the numbers are the study's own runs, cut short.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import optuna
from optuna.storages.journal import JournalFileBackend

from nfac.config import from_dict
from nfac.engine.baselines import make_run
from nfac.tune.objective import cpu_per_episode, with_agent

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", help="a journal in studies/ (its name without .log)")
    p.add_argument("trials", type=int, nargs="+")
    p.add_argument("--episodes", type=int, default=10)
    args = p.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = optuna.storages.JournalStorage(
        JournalFileBackend(str(ROOT / "studies" / f"{args.study}.log"))
    )
    study = optuna.load_study(study_name=args.study, storage=storage)
    setup = study.user_attrs["setup"]
    base = from_dict({"agent": setup["agent"], "env": setup["env"], "episodes": args.episodes})
    print(f"{args.study}: seeds {setup['seeds'][0]}-{setup['seeds'][-1]}, {args.episodes} episodes")
    for number in args.trials:
        train = with_agent(base, study.trials[number].params)
        start = time.process_time()
        df = make_run(train, seeds=list(setup["seeds"])).run(until=args.episodes)
        took = time.process_time() - start
        print(
            f"  trial {number}: {cpu_per_episode(df):.3f} CPU-s per agent-episode "
            f"({took:.1f} CPU-s, mean episode {df['steps'].mean():.0f} steps)",
            flush=True,
        )


if __name__ == "__main__":
    main()
