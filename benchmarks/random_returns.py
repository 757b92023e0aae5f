"""The uniform random agent's expected episode return on each task with a reference score: the
normalised 0 of the report's aggregates (analysis/scores.py, REFERENCES). 100 seeds (0-99) x 10
episodes each, this platform's random agent (uniform actions over the task's bounds):

    nice -n 10 .venv/bin/python benchmarks/random_returns.py
"""

from __future__ import annotations

from nfac.config import compose
from nfac.engine.population import PopulationRun

TASKS = (
    "Pendulum-v1",
    "MountainCarContinuous-v0",
    "InvertedPendulum-v5",
    "InvertedDoublePendulum-v5",
)


def random_return(task: str, seeds: int = 100, episodes: int = 10) -> float:
    """The mean return of ``seeds`` x ``episodes`` random episodes on ``task``."""
    cfg = compose(
        "random", "gym", f"env.id={task}", f"population={seeds}", f"episodes={episodes}",
        "seed=0", "progress=false",
    )  # fmt: skip
    return float(PopulationRun(cfg).run()["measure"].mean())


if __name__ == "__main__":
    for task in TASKS:
        print(f"{task}: {random_return(task):.1f}", flush=True)
