"""What training costs, measured before a campaign or a study commits to it.

A sample of a few seeds of each run trains for real to a few milestones of the run (1%, 2%, 5%,
... of its episodes), every milestone's window timed in CPU-seconds of this process. NFAC's cost
per episode is not the first episodes': its episodes lengthen and its fits grow as it learns, so
a sample of the start alone would underestimate. The milestones go as far as the budget allows
(every run to the same fraction), and the projection says how far that was: beyond the last
milestone each run's cost per agent-episode is held at its last window's, which the caller
prints with the numbers (``Sample.assumption``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

from nfac.config import TrainConfig
from nfac.engine.baselines import make_run, step_budget
from nfac.engine.threads import limit_threads

MILESTONES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)  # fractions of a run's episodes
SAMPLE_SEEDS = 4  # seeds per run in the sample (the run's first ones), unless told
SHARE = 0.05  # the sample stops once it has cost this share of what it projects


@dataclass
class Window:
    """Episodes ``start+1 .. end`` of the sample, timed."""

    start: int
    end: int
    cpu: float  # CPU-seconds of the window
    agent_episodes: int
    steps: float  # mean episode length in the window

    @property
    def rate(self) -> float:
        """CPU-seconds per agent-episode."""
        return self.cpu / max(self.agent_episodes, 1)


@dataclass
class Sample:
    """One run's measured cost: its windows, and its projection per seed. A run with a budget
    in environment steps (``budget``) is projected per step: its milestones are fractions of
    the episodes the budget holds at the task's longest episodes (``episodes``), and beyond
    the sample each seed's remaining steps cost the last window's CPU-seconds per step."""

    name: str
    episodes: int  # the run's (with a step budget: at most the budget's longest episodes)
    seeds: int  # in the sample
    windows: list[Window] = field(default_factory=list)
    budget: int | None = None  # environment steps per seed, if the run has a step budget
    finished: bool = False  # the sample trained to its end (every seed out of episodes or steps)

    @property
    def reached(self) -> int:
        return self.windows[-1].end if self.windows else 0

    def per_seed(self) -> float:
        """CPU-seconds of one seed's whole run: the windows as measured, then the last window's
        rate held to the run's last episode (or, with a step budget, to its last step)."""
        if not self.windows:
            return math.nan
        if self.budget is None:
            measured = sum(w.rate * (w.end - w.start) for w in self.windows)
            return measured + self.windows[-1].rate * (self.episodes - self.reached)
        measured = sum(w.cpu for w in self.windows) / self.seeds
        if self.finished:
            return measured
        return measured + self.per_step() * max(0.0, self.budget - self.taken())

    def taken(self) -> float:
        """Environment steps per seed in the sample."""
        return sum(w.agent_episodes * w.steps for w in self.windows) / self.seeds

    def per_step(self) -> float:
        """CPU-seconds per environment step in the last window (over the whole sample where
        the last window measured nothing: a run trained afresh to it may come out cheaper than
        the windows before, its difference clipped to 0)."""
        last = self.windows[-1]
        if last.cpu > 0 and last.agent_episodes * last.steps > 0:
            return last.cpu / (last.agent_episodes * last.steps)
        return sum(w.cpu for w in self.windows) / max(self.taken() * self.seeds, 1.0)

    def summary(self) -> str:
        """``nfac-cartpole: episodes 1-600 of 3000 sampled, 21.0 -> 30.5 ms per agent-episode,
        31 -> 44 steps``; with a step budget, also the last window's cost per step."""
        first, last = self.windows[0], self.windows[-1]
        of = f"{self.episodes}" if self.budget is None else f"{self.budget} steps"
        text = (
            f"{self.name}: episodes 1-{self.reached} of {of} sampled, "
            f"{1000 * first.rate:.3g} -> {1000 * last.rate:.3g} ms per agent-episode, "
            f"{first.steps:.0f} -> {last.steps:.0f} steps per episode"
        )
        if self.budget is not None:
            text += f", {1000 * self.per_step():.3g} ms per step"
        return text


def budget_episodes(cfg: TrainConfig) -> tuple[int, int | None]:
    """The episodes a run's sample takes its milestones from, and its step budget: ``episodes``
    alone, or (with ``steps``) the episodes that many steps hold when every episode runs to the
    task's limit, at most ``episodes``."""
    steps = step_budget(cfg)
    if steps is None:
        return cfg.episodes, None
    limit = int(cfg.env.facts()["episode_limit"])
    return min(cfg.episodes, max(1, math.ceil(steps / limit))), steps


def measure(
    runs: dict[str, TrainConfig],
    budget: float,
    seeds: int | dict[str, int] = SAMPLE_SEEDS,
    weight: dict[str, float] | None = None,
) -> dict[str, Sample]:
    """Train a sample of ``seeds`` seeds of every run (per run, or one number for all) to
    milestone after milestone while the next one fits in ``budget`` CPU-seconds (predicted from
    the rates so far), and while the sample costs under ``SHARE`` of the projection
    (``weight``: each run's seeds in the whole workload, so that a tiny campaign is not sampled
    for longer than it runs). The first milestone is always measured. Runs in this process, on
    one thread, as a campaign's worker. A population shares its per-round work among its
    agents, so the sample should be as large as the populations it stands for."""
    limit_threads()
    populations, samples = {}, {}
    for name, cfg in runs.items():
        n = min(seeds if isinstance(seeds, int) else seeds[name], cfg.population)
        populations[name] = make_run(cfg, seeds=list(range(cfg.seed, cfg.seed + n)))
        episodes, steps = budget_episodes(cfg)
        samples[name] = Sample(name, episodes, n, budget=steps)
    weight = weight or {name: cfg.population for name, cfg in runs.items()}
    spent = 0.0
    for i, fraction in enumerate(MILESTONES):
        targets = {name: max(1, math.ceil(fraction * s.episodes)) for name, s in samples.items()}
        if i:
            ahead = sum(
                s.windows[-1].rate * s.seeds * max(0, targets[name] - s.reached)
                for name, s in samples.items()
            )
            total = sum(s.per_seed() * weight[name] for name, s in samples.items())
            if spent + ahead > budget or spent + ahead > SHARE * total:
                break
        for name, s in samples.items():
            if targets[name] > s.reached and not populations[name].finished:
                spent += _advance(populations[name], s, targets[name])
                if s.budget is not None and s.taken() > 0:  # the episodes the budget holds,
                    # at the episodes' mean length so far (short early episodes hold many)
                    held = math.ceil(s.budget * s.reached / s.taken())
                    s.episodes = min(runs[name].episodes, max(s.reached, held))
            s.finished = populations[name].finished
        if all(p.finished for p in populations.values()):
            break
    return samples


def _advance(run, sample: Sample, until: int) -> float:
    """Train the sample to ``until`` episodes; its window timed. Returns the CPU-seconds. A run
    that cannot stop part-way (SB3's models) trains afresh to ``until``, and the window is
    what that cost beyond the sample's previous ones."""
    if not run.pausable:
        return _advance_afresh(run, sample, until)
    start = sample.reached
    cpu = time.process_time()
    df = run.run(until=until)
    cpu = time.process_time() - cpu
    new = df[df.episode > start]
    sample.windows.append(Window(start, until, cpu, len(new), float(new.steps.mean())))
    return cpu


def _advance_afresh(run, sample: Sample, until: int) -> float:
    cfg = dataclasses.replace(run.cfg, episodes=until)
    cpu = time.process_time()
    df = make_run(cfg, seeds=[int(s) for s in run.seeds]).run()
    cpu = time.process_time() - cpu
    start, before = sample.reached, sum(w.cpu for w in sample.windows)
    new = df[df.episode > start]
    window = Window(start, until, max(cpu - before, 0.0), len(new), float(new.steps.mean()))
    sample.windows.append(window)
    out_of_steps = step_budget(run.cfg) is not None and bool(
        (df.groupby("seed").size() < until).all()
    )
    if until >= run.cfg.episodes or out_of_steps:
        run.done[:] = True  # sampled to its end
    return cpu


def assumption(samples: dict[str, Sample]) -> str:
    """What a projection from ``samples`` assumes, in one sentence."""
    short = [s for s in samples.values() if not s.finished and _share(s) < 1]
    seeds = "/".join(str(n) for n in sorted({s.seeds for s in samples.values()}))
    base = f"a population of {seeds} seeds per run stands for all its seeds"
    if not short:
        return f"every run was sampled to its end; {base}"
    shares = sorted({round(100 * _share(s)) for s in short})
    if any(s.budget is not None for s in short):
        return (
            f"sampled to {'/'.join(f'{p}%' for p in shares)} of each run's episodes or steps; "
            "beyond that each run's cost per agent-episode, or per step under a step budget, is "
            "held at its last window's, but NFAC's grows as its episodes lengthen and its fits "
            f"grow, so a run still learning there can cost more; {base}"
        )
    return (
        f"sampled to {'/'.join(f'{p}%' for p in shares)} of each run's episodes; beyond that "
        "each run's cost per agent-episode is held at its last window's, but NFAC's grows as "
        "its episodes lengthen and its fits grow, so a run still learning there can cost more; "
        f"{base}"
    )


def _share(sample: Sample) -> float:
    """How far a sample got: a share of its run's episodes, or of its step budget."""
    if sample.budget is not None:
        return sample.taken() / sample.budget if sample.windows else 0.0
    return sample.reached / sample.episodes


def hours(seconds: float) -> str:
    """``0.76 CPU-h`` / ``12 CPU-min`` / ``40 CPU-s``."""
    if seconds >= 3600:
        return f"{seconds / 3600:.2f} CPU-h"
    if seconds >= 60:
        return f"{seconds / 60:.1f} CPU-min"
    return f"{seconds:.0f} CPU-s"


def wall(seconds: float) -> str:
    """``2.3 h`` / ``14 min`` / ``1.5 min`` / ``40 s``."""
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} h"
    if seconds >= 60:
        return f"{seconds / 60:.{0 if seconds >= 600 else 1}f} min"
    return f"{seconds:.0f} s"
