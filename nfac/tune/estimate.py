"""What a study costs: what its finished trials took (read from its storage, never written), and
what the rest of its budget and the re-evaluation will take (``nfac-tune ... estimate=true``).

A trial's cost is measured where the study has one: the mean time of its finished trials, pruned
ones included, so that the projection carries the study's own pruning rate. A new study has none:
a sample of its baseline trial (the agent's defaults, the trial's seeds as one population) is
trained for a few CPU-seconds (``nfac.engine.cost``) and projected to the trial's episodes; that
is a trial that is never pruned, so the projection is an upper bound where pruning works. The
re-evaluation re-runs the best ``top`` trials and the baseline, whole, on the fresh seeds.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from pathlib import Path

import optuna
from optuna.trial import FrozenTrial, TrialState

from nfac.engine.cost import assumption, hours, measure, wall
from nfac.tune.config import TuneConfig, storage_url
from nfac.tune.study import counted

MEASURED = 3  # finished trials needed before their mean stands for a trial


@dataclass
class StudyCost:
    """The trials a study has finished and what they took (``seconds``: each trial's wall time,
    recorded by its worker, which trains on one thread)."""

    budget: int
    complete: list[float] = field(default_factory=list)
    pruned: list[float] = field(default_factory=list)
    failed: int = 0
    running: int = 0

    @property
    def finished(self) -> int:
        return len(self.complete) + len(self.pruned)

    def per_trial(self) -> float | None:
        """Mean seconds per finished trial (pruned included), or None below ``MEASURED``."""
        times = self.complete + self.pruned
        return statistics.fmean(times) if len(times) >= MEASURED else None

    def summary(self) -> str:
        """``41 of 80 trials: 27 complete (median 0.61 min), 12 pruned, 1 failed, 1 running;
        their trials took 0.42 h``."""
        parts = [f"{len(self.complete)} complete"]
        if self.complete:
            parts[0] += f" (median {wall(statistics.median(self.complete))})"
        parts.append(f"{len(self.pruned)} pruned")
        if self.pruned:
            parts[-1] += f" (median {wall(statistics.median(self.pruned))})"
        parts += [f"{self.failed} failed"] if self.failed else []
        parts += [f"{self.running} running"] if self.running else []
        spent = sum(self.complete) + sum(self.pruned)
        return (
            f"{self.finished + self.failed + self.running} of {self.budget} trials: "
            f"{', '.join(parts)}; their trials took {wall(spent)} of one worker"
        )


def study_cost(trials: list[FrozenTrial], budget: int) -> StudyCost:
    """What ``trials`` (the ones counted against the budget) took."""
    cost = StudyCost(budget)
    for t in trials:
        seconds = t.user_attrs.get("seconds")
        if t.state == TrialState.COMPLETE and seconds is not None:
            cost.complete.append(float(seconds))
        elif t.state == TrialState.PRUNED and seconds is not None:
            cost.pruned.append(float(seconds))
        elif t.state == TrialState.FAIL:
            cost.failed += 1
        elif t.state == TrialState.RUNNING:
            cost.running += 1
    return cost


def stored_trials(cfg: TuneConfig) -> list[FrozenTrial] | None:
    """The study's counted trials where its storage is a file that exists, read without writing;
    None for a new study (or an RDB server, which an estimate does not connect to)."""
    url = storage_url(cfg.storage, cfg.out)
    if url.startswith("journal:"):
        path = Path(url.removeprefix("journal:"))
        if not path.is_file():
            return None
        from optuna.storages.journal import JournalFileBackend

        storage = optuna.storages.JournalStorage(JournalFileBackend(str(path)))
    elif url.startswith("sqlite:///") and Path(url.removeprefix("sqlite:///")).is_file():
        storage = optuna.storages.RDBStorage(url)
    else:
        return None
    names = {s.study_name for s in optuna.get_all_study_summaries(storage)}
    if cfg.study not in names:
        return None
    return counted(optuna.load_study(study_name=cfg.study, storage=storage))


def estimate(cfg: TuneConfig, budget: float) -> list[str]:
    """The study's projected cost, line by line: what is done, what the rest of the budget and
    the re-evaluation will take in one worker's hours and on ``cfg.workers`` workers."""
    trials = stored_trials(cfg)
    cost = study_cost(trials or [], cfg.trials)
    left = max(0, cfg.trials - cost.finished - cost.failed - cost.running)
    lines = [f"done: {cost.summary()}"] if trials else ["a new study: no trial has run"]
    per_trial, whole = cost.per_trial(), None
    if per_trial is not None:
        basis = f"the mean of its {cost.finished} finished trials, pruned ones included"
        if len(cost.complete) >= MEASURED:
            whole = statistics.fmean(cost.complete)
    if per_trial is None or whole is None:
        sample = measure({"baseline": cfg.train}, budget, seeds=cfg.train.population)["baseline"]
        sampled = sample.per_seed() * cfg.train.population
        lines.append(f"sampled: {sample.summary()} ({assumption({'baseline': sample})})")
        if per_trial is None:
            per_trial = sampled
            basis = f"a sample of the baseline trial ({hours(sampled)}), never pruned"
        whole = sampled
    scale = cfg.reevaluate.population / cfg.train.population
    reevaluations = min(cfg.reevaluate.top, cfg.trials) + int(cfg.baseline)
    rest, again = left * per_trial, reevaluations * whole * scale
    lines += [
        f"to run: {left} trial(s) x {hours(per_trial)} ({basis}) = {hours(rest)}",
        f"re-evaluation: {reevaluations} trial(s) on {cfg.reevaluate.population} fresh seeds "
        f"= {hours(again)}",
        f"projected {hours(rest + again)}, about {wall((rest + again) / cfg.workers)} on "
        f"{cfg.workers} worker(s)",
    ]
    return lines
