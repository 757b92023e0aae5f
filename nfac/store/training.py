"""A run trained into its files: the one place that trains a run to its end with checkpoints,
writes what it produced, and only then drops its checkpoint. ``nfac-train`` (a run directory),
the campaign's workers (a chunk's files in the campaign directory) and
``benchmarks/learning.py`` (run directories that resume) all train through ``train_into``.

Where the files go is a ``Destination``: its checkpoint path (``None``: the run trains in one
go, never checkpointed) and how it writes a finished run, the file that marks it complete last.
``RunDirectory`` is ``nfac-train``'s layout; ``nfac.campaign.worker`` has the chunk's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import pandas as pd

from nfac.config import TrainConfig
from nfac.engine.baselines import make_run, resumable
from nfac.store import checkpoint, policy
from nfac.store.models import model_files
from nfac.store.results import MANIFEST, atomic_write, json_text, manifest, worlds, write_run

if TYPE_CHECKING:
    from nfac.engine.baselines import BaselineRun
    from nfac.engine.population import PopulationRun

    Run = PopulationRun | BaselineRun

RESULTS = "results.parquet"  # a run directory's results
CHECKPOINT = "checkpoint.npz"  # a run directory's checkpoint while it trains

# what a run reports after its episodes: (episodes just finished, agents that reached the goal)
Report = Callable[[int, int], None]


class Destination(Protocol):
    """Where a run's files go."""

    @property
    def checkpoint(self) -> Path | None:
        """The run's checkpoint while it trains; ``None``: never checkpointed."""

    def write(self, run: Run, frame: pd.DataFrame) -> None:
        """The finished run's files, the one that marks it complete last."""


@dataclass(frozen=True)
class RunDirectory:
    """A run directory (``nfac-train``'s): ``results.parquet``, ``policy.npz`` (the final actors,
    for ``nfac-video``), SB3's final models, and ``manifest.json`` last, written as one
    (``write_run``: never half a run); ``checkpoint.npz`` while it trains, if ``checkpoints``.

    ``plain``: the run's resolved config; ``tuned``: the record of the tuned file it read;
    ``variant``: what distinguishes the run (none: the plain defaults)."""

    path: Path
    plain: dict
    tuned: dict | None = None
    variant: dict | None = None
    checkpoints: bool = False

    @property
    def checkpoint(self) -> Path | None:
        return self.path / CHECKPOINT if self.checkpoints else None

    def write(self, run: Run, frame: pd.DataFrame) -> None:
        cfg = run.cfg
        record = {**manifest(self.plain, cfg.seeds, self.variant, worlds(cfg)), "tuned": self.tuned}
        files = {
            RESULTS: lambda tmp: frame.to_parquet(tmp, index=False),
            MANIFEST: lambda tmp: Path(tmp).write_text(json_text(record)),
        }
        actors = policy.arrays(run.agent, cfg, run.seeds)
        if actors is not None:
            files[policy.FILE] = lambda tmp: policy.write(tmp, actors)
        files.update(model_files(run))  # SB3's final models
        write_run(self.path, files)  # the manifest last: a run without one is no run


def resume(
    cfg: TrainConfig,
    seeds: list[int] | None = None,
    path: Path | None = None,
    notes: list[str] | None = None,
) -> Run:
    """The run of ``cfg`` for ``seeds`` (``cfg.seeds`` by default): from its checkpoint at
    ``path`` if there is one and a checkpoint can hold the run, else a new one. A checkpoint
    that is damaged, of another run, or holds a pickle (never loaded) is noted in ``notes`` and
    the run starts again."""
    seeds = list(cfg.seeds if seeds is None else seeds)
    if path is not None and path.is_file() and resumable(cfg):
        try:
            return checkpoint.load(cfg, seeds, path)
        except checkpoint.CheckpointError as e:
            if notes is not None:
                notes.append(f"checkpoint refused ({e}); started again")
    return make_run(cfg, seeds=seeds)


def train_into(
    into: Destination,
    run: Run,
    every: int | None = None,
    progress: Report | None = None,
    saved: Callable[[], None] = lambda: None,
) -> pd.DataFrame:
    """Train ``run`` (new, or from ``resume``) to its end, then write its files ``into`` their
    destination and drop the checkpoint; return its results.

    With a checkpoint path and ``every``, every agent stops at the next multiple of ``every``
    episodes, the run is saved there (atomically) and ``saved()`` is called (a worker checks
    that its campaign still lives); otherwise, and for a run no checkpoint can hold (SB3's
    models, a Gymnasium task's envs), the run trains in one go. Where it stops changes nothing
    of what it learns: a seed's trajectory depends on its seed only."""
    path = into.checkpoint
    if path is None or every is None or not run.resumable:
        run.run(progress)
    while not run.finished:
        low = int(run.episodes[~run.done].min())
        run.run(progress, until=(low // every + 1) * every)
        if not run.finished:
            atomic_write(path, lambda tmp: checkpoint.save(run, tmp))
            saved()
    frame = run.frame()
    into.write(run, frame)
    if path is not None:
        path.unlink(missing_ok=True)
    return frame
