"""Campaigns: agents x worlds x seeds, trained in population chunks on joblib workers.

A campaign definition (``sweeps/campaign/*.yaml``) names agents, worlds, episodes per world, and
seeds. Each (agent, world) run is composed from the same Hydra config groups as ``nfac-train``
(and a tuned file where the definition names one), then split into chunks of seeds. A
chunk is one ``PopulationRun`` in one worker (see ``nfac.workers``); joblib runs the chunks on
loky processes, on a Dask cluster, or on Ray.

The campaign directory holds ``manifest.json`` (the resolved config, its hash and provenance),
``chunks/<chunk>.parquet`` and, while chunks run, ``checkpoints/``. A rerun skips finished chunks
and continues the others from their checkpoints; each agent's results depend only on its seed,
so the results equal an uninterrupted campaign's. A changed config is refused unless
``fresh=true``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import json
import logging
import os
import shutil
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import hydra
import joblib
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from tqdm.contrib.logging import logging_redirect_tqdm

from nfac import campaign_changes as changes
from nfac import checks
from nfac.cli import completion
from nfac.cli.errors import fail
from nfac.cli.preflight import preflight
from nfac.config import (
    AGENTS,
    PRESETS,
    WORLDS,
    ConfigError,
    TrainConfig,
    compose_plain,
    from_dict,
)
from nfac.progress import Progress
from nfac.store.results import config_hash, manifest, provenance, write_json
from nfac.tuned import apply_tuned
from nfac.workers import Chunk, ChunkResult, chunk_problem, paths, run_chunk, seed_text

log = logging.getLogger("nfac.campaign")

BACKENDS = ("loky", "dask", "ray", "sequential")
# Rough relative cost of an agent-episode (benchmarks/bench_campaign.py, early episodes), to start
# the expensive chunks first so that the cheap ones fill the gaps at the end. NFAC's Rprop fits on
# Cartpole's large values dominate; Acrobot's episodes are 500 steps from the start.
COST = {
    "nfac-cartpole": 50.0,
    "nfac-acrobot": 8.0,
    "cacla-acrobot": 8.0,
    "cacla-cartpole": 2.0,
    "random-acrobot": 1.5,
    "random-cartpole": 0.5,
}


class CampaignError(ConfigError):
    """An unusable campaign definition or directory; the message is one line."""


# --- the plan ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Campaign:
    """Named runs (``"<agent>-<world>"`` -> resolved ``TrainConfig`` as a plain dict) cut into
    chunks of ``chunk_size`` seeds. ``config()`` is what the directory's hash covers: everything
    that decides the results and their files, nothing about how they are computed."""

    name: str
    runs: dict[str, dict]
    chunk_size: int = 25
    # seed counts the campaign had before it grew: each growth's new seeds get chunks of their
    # own, so the chunks (and files) of the earlier seeds stay as they were
    segments: tuple[int, ...] = ()
    tuned: dict[str, dict] = field(default_factory=dict)  # run -> the tuned file it used

    @classmethod
    def of(cls, name: str, configs: list[TrainConfig], chunk_size: int = 25) -> Campaign:
        """A campaign from plain Python configs (one per agent and world)."""
        runs = {}
        for cfg in configs:
            cfg = dataclasses.replace(cfg, progress=False, threads=1).validate()
            runs[f"{cfg.agent.name}-{cfg.env.name}"] = dataclasses.asdict(cfg)
        return cls(name, runs, chunk_size)

    def config(self) -> dict[str, Any]:
        config = {"name": self.name, "chunk_size": self.chunk_size, "runs": self.runs}
        return {**config, "tuned": self.tuned} if self.tuned else config

    def seeds(self) -> list[int]:
        return sorted({s for run in self.runs.values() for s in _seeds(run)})

    def chunks(self) -> list[Chunk]:
        out = []
        for key, run in self.runs.items():
            seeds = _seeds(run)
            bounds = [b for b in self.segments if b < len(seeds)] + [len(seeds)]
            width = max(3, len(str(seeds[bounds[0] - 1])))  # the first size names the files
            start = 0
            for end in bounds:
                for i in range(start, end, self.chunk_size):
                    part = tuple(seeds[i : min(i + self.chunk_size, end)])
                    name = f"{key}-{part[0]:0{width}d}-{part[-1]:0{width}d}"
                    out.append(Chunk(name, run, part))
                start = end
        return out


def _seeds(run: dict) -> list[int]:
    return list(range(run["seed"], run["seed"] + run["population"]))


def define(spec: dict[str, Any]) -> Campaign:
    """A campaign from its definition (a ``sweeps/campaign/*.yaml`` as a dict).

    Each run's config: the agent's defaults, then per-world defaults, then the ``preset``'s
    settings (via Hydra's config groups, as ``nfac-train`` composes them), then a tuned file if
    the overrides name one (``tuned: <path>``), then the definition's ``overrides`` for the
    agent, then for ``<agent>-<world>``."""
    known = (
        *("name", "preset", "seed", "seeds", "agents", "worlds", "episodes", "chunk_size"),
        "overrides",
    )
    unknown = sorted(set(spec) - set(known))
    if unknown:
        raise CampaignError(f"unknown campaign setting {unknown[0]}; known: {', '.join(known)}")
    name, seed, seeds = spec.get("name"), spec.get("seed", 0), spec.get("seeds")
    agents, worlds = list(spec.get("agents") or []), list(spec.get("worlds") or [])
    episodes, overrides = dict(spec.get("episodes") or {}), dict(spec.get("overrides") or {})
    chunk_size, preset = spec.get("chunk_size", 25), spec.get("preset", "default")
    _require(preset in PRESETS, "preset", preset, f"one of {', '.join(PRESETS)}")
    _require(isinstance(name, str) and name.strip() != "", "campaign.name", name, "a name")
    _require(_is_int(seed) and seed >= 0, "campaign.seed", seed, "an integer >= 0")
    _require(_is_int(seeds) and seeds >= 1, "campaign.seeds", seeds, "an integer >= 1")
    _require(_is_int(chunk_size) and chunk_size >= 1, "campaign.chunk_size", chunk_size, ">= 1")
    _require(bool(agents), "campaign.agents", agents, f"a list of {', '.join(AGENTS)}")
    _require(bool(worlds), "campaign.worlds", worlds, f"a list of {', '.join(WORLDS)}")
    for agent in agents:
        _require(agent in AGENTS, "campaign.agents", agent, f"one of {', '.join(AGENTS)}")
    for world in worlds:
        _require(world in WORLDS, "campaign.worlds", world, f"one of {', '.join(WORLDS)}")
        n = episodes.get(world)
        _require(_is_int(n) and n >= 1, f"campaign.episodes.{world}", n, "an integer >= 1")
    # keys for agents or worlds left out of this campaign are fine (e.g. campaign.agents=[nfac])
    keys = {*AGENTS, *(f"{a}-{w}" for a in AGENTS for w in WORLDS)}
    for key in overrides:
        _require(key in keys, "campaign.overrides key", key, "an agent or <agent>-<world>")

    configs, tuned = [], {}
    for agent in agents:
        for world in worlds:
            extra = (overrides.get(agent), overrides.get(f"{agent}-{world}"))
            plain = compose_run(agent, world, *extra, preset=preset)
            plain.update(seed=seed, population=seeds, episodes=episodes[world])
            try:
                plain, record = _tuned(plain, extra)
                configs.append(from_dict(plain))
            except ConfigError as e:
                raise CampaignError(f"run {agent}-{world}: {e}") from None
            if record:
                tuned[f"{agent}-{world}"] = record
    campaign = Campaign.of(name, configs, chunk_size)
    return dataclasses.replace(campaign, tuned=tuned)


def _tuned(plain: dict, extra: tuple[dict | None, ...]) -> tuple[dict, dict | None]:
    """A run's tuned file (``overrides: {<agent>-<world>: {tuned: <path>}}``) merged in; the
    agent settings the campaign's overrides give still win."""
    keep = {k for e in extra if e for k in (e.get("agent") or {})}
    return apply_tuned(plain, keep, setting="tuned")


def compose_run(
    agent: str, world: str, *overrides: dict | None, preset: str = "default"
) -> dict[str, Any]:
    """``conf/train.yaml`` for this agent, world and preset (composed as ``nfac-train`` composes
    it), with dict overrides merged on top."""
    # merged as plain data, so that an unknown key reaches from_dict's one-line message
    merged = OmegaConf.create(compose_plain([f"agent={agent}", f"env={world}", f"preset={preset}"]))
    for extra in overrides:
        if extra:
            merged = OmegaConf.merge(merged, OmegaConf.create(extra))
    return OmegaConf.to_container(merged, resolve=True)


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _require(ok: bool, name: str, value: Any, allowed: str) -> None:
    if not ok:
        raise CampaignError(f"invalid {name}={value!r}: must be {allowed}")


# --- the directory -----------------------------------------------------------------------------


@contextlib.contextmanager
def claimed(out: Path) -> Iterator[None]:
    """Hold the campaign directory: one campaign process per directory at a time."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "w") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CampaignError(f"{out} is in use by another nfac-campaign; wait for it") from None
        yield


def check_directory(out: Path, campaign: Campaign, fresh: bool) -> dict[str, Any] | None:
    """Whether ``campaign`` can start or resume in ``out``, without changing anything there:
    refuses a directory of another config or a damaged manifest (unless ``fresh``). Returns the
    manifest to resume from, or ``None`` for a new campaign."""
    checks.writable_dir(out, "out")
    path = out / "manifest.json"
    if fresh or not out.is_dir():
        return None
    config = campaign.config()
    if path.exists():
        try:
            record = json.loads(path.read_text())
            if not isinstance(record, dict):
                raise ValueError("not a JSON object")
        except (OSError, ValueError) as e:
            raise CampaignError(
                f"{path} is damaged ({type(e).__name__}); pass fresh=true to delete the "
                "campaign's results and start again, or choose another out="
            ) from None
        old = record.get("config", {})
        old = old if isinstance(old, dict) else {}
        if record.get("config_hash") != config_hash(config) and changes.growth(old, config) is None:
            raise CampaignError(  # more seeds is growth (prepare records it); all else is refused
                f"{out} holds a campaign with a different config ({changes.explain(old, config)}); "
                "pass fresh=true to delete its results and start again, or choose another out="
            )
        return record
    if list((out / "chunks").glob("*.parquet")):
        raise CampaignError(
            f"{out}/chunks holds results but there is no manifest.json; "
            "pass fresh=true to start again, or choose another out="
        )
    return None


def prepare(out: Path, campaign: Campaign, fresh: bool, session: dict[str, Any]) -> Campaign:
    """Start, resume (same config only), grow (more seeds, nothing else changed) or restart
    (``fresh``) the campaign in ``out``; returns the campaign with its recorded growth."""
    path = out / "manifest.json"
    record = check_directory(out, campaign, fresh)
    if fresh:
        for sub in ("chunks", "checkpoints", "errors"):
            shutil.rmtree(out / sub, ignore_errors=True)
        path.unlink(missing_ok=True)
    for sub in ("chunks", "checkpoints"):  # temporaries of writes that a kill interrupted
        for tmp in (out / sub).glob(".*.tmp"):
            tmp.unlink()
    for old in (out / "checkpoints").glob("*.pkl"):  # an earlier version's: never unpickled
        log.warning("ignoring %s: pickled checkpoints are never loaded (delete it)", old)
    if record is not None:
        if record.get("config_hash") != config_hash(campaign.config()):
            _grow(out, record, campaign, session)
        _warn_provenance(record)
        campaign = dataclasses.replace(campaign, segments=tuple(record.get("seed_segments", [])))
    else:
        record = manifest(campaign.config(), campaign.seeds())
    # The manifest keeps the first session's provenance; every session is listed under it.
    record["sessions"] = [*record.get("sessions", []), session]
    write_json(record, path)
    return campaign


def _grow(out: Path, record: dict[str, Any], campaign: Campaign, session: dict) -> None:
    """Accept more seeds (recorded in the manifest); refuse any other change, in user's terms."""
    old, config = record.get("config", {}), campaign.config()
    before = changes.growth(old, config)
    if before is None:
        raise CampaignError(
            f"{out} holds a campaign with a different config ({changes.explain(old, config)}); "
            "pass fresh=true to delete its results and start again, or choose another out="
        )
    after = len(campaign.seeds())
    log.info(
        "campaign %s grows from %d to %d seeds; the old chunks are kept",
        campaign.name,
        before,
        after,
    )
    record.update(config=config, config_hash=config_hash(config), seeds=campaign.seeds())
    record["seed_segments"] = [*record.get("seed_segments", []), before]
    record["growth"] = [
        *record.get("growth", []),
        {"from_seeds": before, "to_seeds": after, "started": session["started"]},
    ]


def _warn_provenance(old: dict[str, Any]) -> None:
    """Results can differ across versions and CPUs (MuJoCo): say so when resuming elsewhere."""
    now = provenance()
    for key in ("versions", "git_commit", "mjcf_hashes"):
        if old.get(key) != now[key]:
            log.warning("resuming with different %s than the campaign started with", key)
    if old.get("cpu", {}).get("flags") != now["cpu"].get("flags"):
        log.warning("resuming on a CPU with different instruction-set flags")


# --- running -----------------------------------------------------------------------------------


def _check_backend(name: str, workers: int | None) -> None:
    if name not in BACKENDS:
        raise CampaignError(f"invalid backend={name!r}: must be one of {', '.join(BACKENDS)}")
    if workers is not None and (not _is_int(workers) or workers < 1):
        raise CampaignError(f"invalid workers={workers!r}: must be an integer >= 1 or null")


@contextlib.contextmanager
def backend(
    name: str, workers: int | None = None, scheduler_address: str | None = None
) -> Iterator[str]:
    """The joblib backend for the chunks; yields a description for the log."""
    _check_backend(name, workers)
    n = workers or os.cpu_count() or 1
    if name == "sequential":  # in this process: for debugging
        with joblib.parallel_config(backend="sequential", n_jobs=1):
            yield "in this process"
    elif name == "loky":
        # one BLAS/OpenMP thread per worker process (joblib sets the variables at spawn)
        with joblib.parallel_config(backend="loky", n_jobs=n, inner_max_num_threads=1):
            yield f"loky, {n} processes"
    elif name == "dask":
        from distributed import Client, LocalCluster

        with contextlib.ExitStack() as stack:
            if scheduler_address:
                client = stack.enter_context(Client(scheduler_address))
                where = scheduler_address
            else:  # Dask's nanny starts its workers with OMP/MKL/OpenBLAS threads at 1
                cluster = stack.enter_context(
                    LocalCluster(
                        n_workers=n,
                        threads_per_worker=1,
                        processes=True,
                        host="127.0.0.1",
                        dashboard_address=None,
                    )
                )
                client = stack.enter_context(Client(cluster))
                where = "a local cluster"
            threads = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
            stack.enter_context(joblib.parallel_config(backend="dask", n_jobs=-1))
            yield f"dask on {where}, {threads} worker threads"
    else:
        try:
            from ray.util.joblib import register_ray
        except ImportError:
            raise CampaignError("backend=ray needs Ray: pip install 'ray[default]'") from None
        register_ray()
        with joblib.parallel_config(backend="ray", n_jobs=-1):
            yield "ray"


def run_campaign(
    campaign: Campaign,
    out: str | Path,
    *,
    backend_name: str = "loky",
    workers: int | None = None,
    scheduler_address: str | None = None,
    checkpoint_every: int = 50,
    fresh: bool = False,
    progress: bool = True,
) -> list[ChunkResult]:
    """Run (or resume) the campaign in ``out``; returns the failed chunks (empty if none)."""
    if not _is_int(checkpoint_every) or checkpoint_every < 1:
        raise CampaignError(f"invalid checkpoint_every={checkpoint_every!r}: must be >= 1")
    _check_backend(backend_name, workers)  # before touching the directory
    if any(run["agent"]["name"] == "nfac" for run in campaign.runs.values()):
        # the fit kernel compiled once here, into numba's on-disk cache, so that local workers
        # load it in a second instead of each compiling it (and missing progress notes)
        from nfac.engine.kernel import warm_up

        warm_up()
    started = time.perf_counter()
    out = Path(out).resolve()  # workers may start elsewhere
    with claimed(out), backend(backend_name, workers, scheduler_address) as where:
        session = {
            "started": datetime.now(UTC).isoformat(timespec="seconds"),
            "backend": where,
            **{k: provenance()[k] for k in ("git_commit", "hostname")},
        }
        campaign = prepare(out, campaign, fresh, session)
        chunks = campaign.chunks()
        todo = _todo(out, chunks)
        for c in chunks:  # a kill between a chunk's Parquet and its cleanup leaves these
            if c not in todo:
                for leftover in paths(out, c.name)[1:]:
                    leftover.unlink(missing_ok=True)
        resuming = sum(paths(out, c.name)[1].is_file() for c in todo)
        runs = sum(len(c.seeds) for c in chunks)
        log.info(
            "campaign %s: %d runs in %d chunks (%d done, %d resuming from checkpoints) on %s; "
            "results in %s",
            campaign.name,
            runs,
            len(chunks),
            len(chunks) - len(todo),
            resuming,
            where,
            out,
        )
        todo.sort(key=lambda c: -COST.get(c.run, 1.0) * c.agent_episodes)
        with _Bar(out, chunks, todo, progress) as bar:
            parent = os.getpid() if backend_name == "loky" else None  # workers are children
            failures = _execute(todo, out, checkpoint_every, parent, bar)
    minutes = (time.perf_counter() - started) / 60
    if failures:
        log.error("%d of %d chunks failed; rerun to retry them", len(failures), len(chunks))
    else:
        log.info("campaign %s complete in %.1f min: nfac-report %s", campaign.name, minutes, out)
    return failures


def _todo(out: Path, chunks: list[Chunk]) -> list[Chunk]:
    """The chunks to run: those without results, and those whose results fail the check of
    their rows, seeds and config (a truncated or foreign file), which are deleted and redone."""
    todo = []
    for c in chunks:
        path = paths(out, c.name)[0]
        if path.is_file():
            problem = chunk_problem(path, c)
            if problem is None:
                continue
            log.warning("chunk %s: its results %s are %s; running it again", c.name, path, problem)
            path.unlink()
        todo.append(c)
    return todo


def _execute(
    todo: list[Chunk], out: Path, every: int, parent: int | None, bar: _Bar
) -> list[ChunkResult]:
    jobs = (joblib.delayed(run_chunk)(c, str(out), every, parent) for c in todo)
    failures = []
    for i, r in enumerate(_results(jobs), 1):
        chunk = next(c for c in todo if c.name == r.name)
        if r.ok and not paths(out, r.name)[0].is_file():
            r.error = f"its results are not in {out}/chunks: workers must share that directory"
        for note in r.notes:
            log.warning("chunk %s: %s", r.name, note)
        if r.ok:
            (out / "errors" / f"{r.name}.txt").unlink(missing_ok=True)  # of an earlier attempt
            rate = r.agent_episodes / r.seconds if r.seconds else 0.0
            share = r.cpu_seconds / r.seconds if r.seconds else 1.0
            resumed = f", resumed at episode {r.resumed_at}" if r.resumed_at else ""
            log.info(
                "[%d/%d] %s (%s) done%s: %d agent-episodes in %.0f s (%.1f/s, %.0f%% of a core); "
                "%d/%d runs reached the goal%s",
                i,
                len(todo),
                r.name,
                seed_text(chunk.seeds),
                resumed,
                r.agent_episodes,
                r.seconds,
                rate,
                100 * share,
                r.at_goal,
                len(r.seeds),
                f", {r.diverged} diverged" if r.diverged else "",
            )
        else:
            trace = out / "errors" / f"{r.name}.txt"
            if r.details:
                trace.parent.mkdir(exist_ok=True)
                trace.write_text(r.details)
                r.error += f" (traceback in {trace})"
            log.error(
                "[%d/%d] %s (%s) failed: %s", i, len(todo), r.name, seed_text(chunk.seeds), r.error
            )
            failures.append(r)
        bar.finished(chunk, r.ok)
    return failures


def _results(jobs) -> Iterator[ChunkResult]:
    """Chunk results as they come. Jobs catch their own errors; what reaches here is a worker
    that died (killed, out of memory) or a lost cluster, which stops the campaign."""
    try:
        yield from joblib.Parallel(return_as="generator_unordered")(jobs)
    except Exception as e:
        message = " ".join(str(e).split())[:300]
        raise CampaignError(
            f"a worker was lost ({type(e).__name__}: {message}); finished chunks and checkpoints "
            "are kept: rerun the same command to resume"
        ) from None


class _Bar:
    """One bar over the campaign's agent-episodes, fed from the chunks' progress notes (polled
    in a thread: loky and Dask workers cannot reach the parent's bar)."""

    def __init__(self, out: Path, chunks: list[Chunk], todo: list[Chunk], enabled: bool):
        self.out, self.todo = out, {c.name: c for c in todo}
        self.runs = sum(len(c.seeds) for c in chunks)
        self.runs_done = sum(len(c.seeds) for c in chunks if c.name not in self.todo)
        self.base = sum(c.agent_episodes for c in chunks if c.name not in self.todo)
        self.failed = 0
        # a bar on a terminal; piped or under SLURM, a plain log line a minute (nfac.progress)
        self.bar = Progress(
            sum(c.agent_episodes for c in chunks),
            "campaign",
            enabled,
            log,
            initial=self._count(),
        )
        self._postfix()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._poll, daemon=True)

    def __enter__(self) -> _Bar:
        self._redirect = logging_redirect_tqdm()  # log lines above the bar, not through it
        self._redirect.__enter__()
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()
        self._update()
        self.bar.close()
        self._redirect.__exit__(*exc)

    def finished(self, chunk: Chunk, ok: bool) -> None:
        del self.todo[chunk.name]
        if ok:
            self.base += chunk.agent_episodes
            self.runs_done += len(chunk.seeds)
        else:
            self.failed += 1
        self._update()

    def _count(self) -> int:
        running = 0
        for name in list(self.todo):
            # no note yet (not started), or gone (finished meanwhile)
            with contextlib.suppress(OSError, ValueError, KeyError):
                running += json.loads(paths(self.out, name)[2].read_text())["agent_episodes"]
        return self.base + running

    def _update(self) -> None:
        self._postfix()
        self.bar.update(max(0, self._count() - self.bar.n))

    def _postfix(self) -> None:
        failed = f", {self.failed} chunks failed" if self.failed else ""
        self.bar.note(f"runs {self.runs_done}/{self.runs}{failed}")

    def _poll(self) -> None:
        while not self._stop.wait(1.0):
            self._update()


# --- the command -------------------------------------------------------------------------------


@hydra.main(version_base="1.3", config_path="pkg://conf", config_name="campaign")
def _main(cfg: DictConfig) -> None:
    prog = "nfac-campaign"
    try:
        campaign = define_command(OmegaConf.to_container(cfg, resolve=True))
        failures = run_campaign(
            campaign,
            campaign_dir(cfg),
            backend_name=cfg.backend,
            workers=cfg.workers,
            scheduler_address=cfg.dask.scheduler_address,
            checkpoint_every=cfg.checkpoint_every,
            fresh=cfg.fresh,
            progress=cfg.progress,
        )
    except (CampaignError, ConfigError) as e:
        fail(prog, str(e))
        return
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; rerun the same command to resume", file=sys.stderr)
        sys.exit(130)
    if failures:
        print(f"{prog}: {len(failures)} chunk(s) failed:", file=sys.stderr)
        for r in failures:
            print(f"  {r.name} ({seed_text(r.seeds)}): {r.error}", file=sys.stderr)
        sys.exit(1)


def campaign_dir(cfg: DictConfig) -> str:
    """``out``; under ``-m``, each sweep point's own directory unless ``out`` is swept or set."""
    hc = HydraConfig.get()
    given = any(o.split("=")[0].lstrip("+~") == "out" for o in hc.overrides.task)
    if hc.mode == RunMode.MULTIRUN and not given:
        return hc.runtime.output_dir
    return cfg.out


def define_command(plain: dict[str, Any]) -> Campaign:
    """The campaign of a resolved ``nfac-campaign`` config: its definition, with the command's
    ``preset=`` (when given) winning over the definition's."""
    spec = dict(plain["campaign"])
    if plain.get("preset") is not None:
        spec["preset"] = plain["preset"]
    return define(spec)


def _check_command(plain: dict, args: list[str], run_dir: Path) -> None:
    """Everything ``nfac-campaign`` refuses, checked before Hydra writes into the directory."""
    checks.worlds_load()
    campaign = define_command(plain)
    _check_backend(plain["backend"], plain["workers"])
    every = plain["checkpoint_every"]
    if not _is_int(every) or every < 1:
        raise CampaignError(f"invalid checkpoint_every={every!r}: must be >= 1")
    check_directory(Path(plain["out"]), campaign, plain["fresh"])
    for run in campaign.runs.values():
        chunk = dict(run, population=min(run["population"], campaign.chunk_size))
        checks.train_fits(from_dict(chunk), "campaign.chunk_size")


def main() -> None:
    """``nfac-campaign campaign=quick [workers=2] [backend=dask] [fresh=true]``"""
    try:
        preflight("nfac-campaign", "campaign", "out", _check_command)
        completion.run(_main)
    except KeyboardInterrupt:  # before the campaign started (checks, Hydra setting up)
        print("nfac-campaign: interrupted; rerun the same command to resume", file=sys.stderr)
        sys.exit(130)
