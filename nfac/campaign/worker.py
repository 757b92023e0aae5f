"""The worker side of a campaign: one job trains one chunk (a population of seeds) to the end.

A job is self-contained so that any joblib backend can run it (loky processes that are reused,
Dask workers on other machines): it builds its ``PopulationRun`` from the chunk's own config and
seeds (every RNG stream comes from the seeds, none from global state) and trains it through
``nfac.store.training.train_into``, as ``nfac-train`` does: checkpointed every
``checkpoint_every`` episodes (``nfac.store.checkpoint``: arrays and JSON, never a pickle), then
its seeds' final actors (``nfac.store.policy``, for ``nfac-video``), then the chunk's Parquet with
its config hash and seeds in the file's metadata, and only then the checkpoint dropped. Files go
straight to the campaign directory, which the workers must share.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from envs.gym_tasks import GYM
from nfac.config import from_dict
from nfac.engine.threads import limit_threads
from nfac.store import policy
from nfac.store.results import atomic_write, config_hash, write_json
from nfac.store.training import resume, train_into

META = b"nfac.chunk"  # the Parquet metadata key of a chunk's config hash and seeds
PROGRESS_EVERY = 2.0  # seconds between progress notes: cheap, and enough for a live bar


@dataclass(frozen=True)
class Chunk:
    """A population of seeds of one (agent, world) run; ``name`` is its files' stem."""

    name: str
    config: dict  # the run's TrainConfig as a plain dict
    seeds: tuple[int, ...]

    @property
    def run(self) -> str:
        return f"{self.config['agent']['name']}-{self.config['env']['name']}"

    @property
    def agent_episodes(self) -> int:
        return len(self.seeds) * self.config["episodes"]


@dataclass
class ChunkResult:
    """What a job reports back: enough for the log line, or the error if it failed."""

    name: str
    seeds: tuple[int, ...]
    error: str | None = None
    details: str = ""  # the traceback of a failure, for the log file
    resumed_at: int = 0  # episodes every agent had finished at the checkpoint resumed from
    agent_episodes: int = 0  # trained in this session
    seconds: float = 0.0  # wall time of this session
    cpu_seconds: float = 0.0  # CPU time of this session: below the wall time on a shared machine
    at_goal: int = 0  # runs whose best-so-far reached the goal
    diverged: int = 0
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.error is None


def seed_text(seeds: tuple[int, ...]) -> str:
    lo, hi = seeds[0], seeds[-1]
    return f"seed {lo}" if lo == hi else f"seeds {lo}-{hi}"


class ChunkFiles(NamedTuple):
    """A chunk's files in the campaign directory."""

    results: Path  # chunks/<name>.parquet: the chunk is done once this exists
    checkpoint: Path  # checkpoints/<name>.npz, while it runs
    progress: Path  # checkpoints/<name>.progress.json: its agent-episodes, for the parent's bar
    policy: Path  # policies/<name>.npz: its seeds' final actors (none for random), written
    # before the results, so that a finished chunk has them (nfac-video <campaign dir>)


def paths(root: Path, name: str) -> ChunkFiles:
    """A chunk's results, checkpoint and progress files."""
    return ChunkFiles(
        root / "chunks" / f"{name}.parquet",
        root / "checkpoints" / f"{name}.npz",
        root / "checkpoints" / f"{name}.progress.json",
        root / "policies" / f"{name}.npz",
    )


def run_chunk(
    chunk: Chunk, root: str, checkpoint_every: int, parent: int | None = None
) -> ChunkResult:
    """Train a chunk to the end (from its checkpoint if there is one) and write its Parquet.

    Never raises: a failure comes back as a result with the error, so the other chunks go on.
    ``parent``: the campaign's pid, for a worker process to stop when the campaign is killed."""
    started, cpu = time.perf_counter(), time.process_time()
    result = ChunkResult(chunk.name, chunk.seeds)
    try:
        limit_threads()
        if parent == os.getpid():  # joblib runs a single job (n_jobs=1) in the campaign itself
            parent = None
        files = paths(Path(root), chunk.name)
        run = resume(from_dict(chunk.config), list(chunk.seeds), files.checkpoint, result.notes)
        done = int(run.episodes.sum())
        result.resumed_at = int(run.episodes.min())
        progress = _Progress(files.progress, done, parent)

        def saved() -> None:  # after each checkpoint
            if _orphaned(parent):  # the campaign was killed: a rerun resumes from here
                os._exit(1)

        df = train_into(_ChunkDestination(files, chunk), run, checkpoint_every, progress, saved)
        files.progress.unlink(missing_ok=True)
        result.agent_episodes = int(run.episodes.sum()) - done
        result.at_goal = int(df.groupby("seed").goal.any().sum())
        result.diverged = int(df.groupby("seed").diverged.any().sum())
    except Exception as e:  # reported with the chunk's seeds; the campaign goes on
        result.error = " ".join(f"{type(e).__name__}: {e}".split())
        result.details = traceback.format_exc()
    result.seconds = time.perf_counter() - started
    result.cpu_seconds = time.process_time() - cpu
    if _orphaned(parent):
        # the campaign was killed while this chunk ran (fast chunks can end before a progress
        # note sees it): nobody will read the result, and an idle orphan would linger; the
        # chunk's Parquet (if it got that far) lets a rerun skip it
        os._exit(1)
    return result


@dataclass(frozen=True)
class _ChunkDestination:
    """A chunk's files as ``train_into`` writes them: its checkpoint while it trains, then its
    seeds' final actors, then its Parquet (what marks the chunk done)."""

    files: ChunkFiles
    chunk: Chunk

    @property
    def checkpoint(self) -> Path:
        return self.files.checkpoint

    def write(self, run, frame: pd.DataFrame) -> None:
        actors = policy.arrays(run.agent, run.cfg, run.seeds)
        if actors is not None:
            atomic_write(self.files.policy, lambda tmp: policy.write(tmp, actors))
        write_chunk(frame, self.files.results, self.chunk)


def write_chunk(df: pd.DataFrame, path: Path, chunk: Chunk) -> None:
    """A chunk's results, atomically, with its config hash and seeds in the file's metadata
    (what a resumed campaign checks before it skips the chunk)."""
    table = pa.Table.from_pandas(df, preserve_index=False)
    note = json.dumps({"config_hash": chunk_hash(chunk), "seeds": list(chunk.seeds)})
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), META: note.encode()})
    atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def chunk_hash(chunk: Chunk) -> str:
    """The hash of what a chunk's results depend on: its run's config without the campaign's
    seed range (``seed``, ``population``), which changes when a campaign grows; the chunk's own
    seeds are recorded beside it."""
    return config_hash({k: v for k, v in chunk.config.items() if k not in ("seed", "population")})


def chunk_problem(path: Path, chunk: Chunk) -> str | None:
    """What is wrong with a chunk's results file, or None if it holds the whole chunk: every
    seed's episodes 1..N once (N the run's episodes, or fewer if the agent diverged), of this
    chunk's config and seeds."""
    try:
        file = pq.ParquetFile(path)
        df = file.read().to_pandas()
    except Exception as e:  # truncated, not Parquet, unreadable
        return f"unreadable ({type(e).__name__})"
    note = (file.schema_arrow.metadata or {}).get(META)
    if note is not None:  # files of earlier versions have none: their rows are still checked
        try:
            note = json.loads(note)
        except ValueError:
            return "of unreadable metadata"
        if note.get("config_hash") != chunk_hash(chunk):
            return "of another config"
        if note.get("seeds") != list(chunk.seeds):
            return "of other seeds"
    need = {"agent", "env", "seed", "episode", "diverged"}
    if not need <= set(df):
        return f"missing columns {sorted(need - set(df))}"
    run = chunk.config
    world = run["env"]["id"] if run["env"]["name"] == GYM else run["env"]["name"]
    if set(df.agent) != {run["agent"]["name"]} or set(df.env) != {world}:
        return "of another agent or world"
    # seeds with a budget in steps may end with fewer episodes
    step_budget = run.get("steps") is not None or run["agent"].get("steps") is not None
    if sorted(df.seed.unique().tolist()) != sorted(chunk.seeds):
        return "of other seeds"
    for _, rows in df.sort_values("episode").groupby("seed"):
        episodes = rows.episode.tolist()
        if episodes != list(range(1, len(episodes) + 1)):
            return "missing or repeating episodes"
        if len(episodes) > run["episodes"]:
            return "of more episodes than the run"
        short = len(episodes) < run["episodes"] and not step_budget
        if short and not bool(rows.diverged.iloc[-1]):
            return "short of episodes (truncated)"
    return None


def _orphaned(parent: int | None) -> bool:
    """Whether this worker process outlived the campaign that started it (``parent``)."""
    return parent is not None and os.getppid() != parent


class _Progress:
    """Notes the chunk's agent-episodes in a small file now and then, for the parent's bar
    (works with any backend whose workers share the campaign directory)."""

    def __init__(self, path: Path, done: int, parent: int | None):
        self.path, self.done, self.parent, self.last = path, done, parent, 0.0
        self._write()

    def __call__(self, finished: int, at_goal: int) -> None:
        self.done += finished
        if time.monotonic() - self.last >= PROGRESS_EVERY:
            if _orphaned(self.parent):
                # the campaign was killed: loky would let this orphan train on for hours; a
                # rerun resumes from the last checkpoint
                os._exit(1)
            self._write()

    def _write(self) -> None:
        self.last = time.monotonic()
        write_json({"agent_episodes": self.done}, self.path)
