"""What a campaign will cost: its chunks still to run, projected from a measured sample of each
run (``nfac.engine.cost``), in CPU-hours and in wall time on the campaign's workers; and the
order the chunks are scheduled in, which the wall time follows."""

from __future__ import annotations

import heapq
import os
from dataclasses import dataclass

from nfac.campaign.worker import Chunk
from nfac.config import AGENT_REGISTRY, from_dict
from nfac.engine.cost import assumption, hours, measure, wall

BUDGET = 60.0  # CPU-seconds of the measured sample, by default


def order(chunks: list[Chunk]) -> list[Chunk]:
    """The chunks in the order they are handed to the workers: the expensive first."""
    return sorted(chunks, key=lambda c: -cost(c) * c.agent_episodes)


def cost(chunk: Chunk) -> float:
    """The rough relative cost of one of the chunk's agent-episodes, its agent's registration
    says (``cost=`` in ``nfac/config/settings.py``, from benchmarks/bench_campaign.py)."""
    return AGENT_REGISTRY.cost(chunk.config["agent"]["name"], chunk.config["env"]["name"])


def workers_of(backend: str, workers: int | None) -> int:
    """How many chunks run at once (the backends' defaults: one per core)."""
    return 1 if backend == "sequential" else workers or os.cpu_count() or 1


@dataclass
class Projection:
    cpu: float  # CPU-seconds of the chunks to run
    wall: float  # seconds on ``workers`` idle cores, the chunks in their scheduled order
    workers: int
    chunks: int
    sampled_cpu: float  # what the sample cost
    runs: list[str]  # one summary per sampled run
    assumes: str

    def line(self) -> str:
        """The projection in one line (a campaign's first progress line)."""
        return (
            f"projected {hours(self.cpu)} for {self.chunks} chunk(s) to run, about "
            f"{wall(self.wall)} on {self.workers} worker(s) (measured sample of "
            f"{hours(self.sampled_cpu)}: {self.assumes})"
        )

    def report(self) -> list[str]:
        """The projection and what it was measured from, line by line (``estimate=true``)."""
        return [self.line().split(" (measured")[0], *self.runs, f"assumes: {self.assumes}"]


def estimate(todo: list[Chunk], workers: int, budget: float = BUDGET) -> Projection:
    """The cost of the chunks ``todo`` (chunks resuming from a checkpoint counted from their
    start), from a sample of each of their runs trained for at most ``budget`` CPU-seconds."""
    configs = {c.run: c.config for c in todo}
    weight = {run: sum(len(c.seeds) for c in todo if c.run == run) for run in configs}
    # a chunk's population: its agents share each round's work as in the campaign
    size = {run: max(len(c.seeds) for c in todo if c.run == run) for run in configs}
    runs = {run: from_dict(cfg) for run, cfg in configs.items()}
    samples = measure(runs, budget, seeds=size, weight=weight)
    per_seed = {run: s.per_seed() for run, s in samples.items()}
    costs = [per_seed[c.run] * len(c.seeds) for c in order(todo)]
    loads = [0.0] * max(1, min(workers, len(costs)))
    for cost in costs:  # each chunk to the first worker that is free, as joblib hands them out
        heapq.heapreplace(loads, loads[0] + cost)
    return Projection(
        cpu=sum(costs),
        wall=max(loads),
        workers=workers,
        chunks=len(todo),
        sampled_cpu=sum(w.cpu for s in samples.values() for w in s.windows),
        runs=[
            f"{s.summary()}: {hours(per_seed[run] * weight[run])} for {weight[run]} seeds"
            for run, s in samples.items()
        ],
        assumes=assumption(samples),
    )
