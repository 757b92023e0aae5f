"""Running a campaign: claim and prepare its directory, schedule the chunks still to do (the
expensive first), run them on the backend, log each one, keep the failures, and show one bar."""

from __future__ import annotations

import contextlib
import json
import logging
import os
import time
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from shlex import quote

import joblib

from nfac.campaign.backends import backend, check_runner
from nfac.campaign.directory import claimed, prepare
from nfac.campaign.estimate import estimate, order, workers_of
from nfac.campaign.spec import Campaign, CampaignError
from nfac.campaign.worker import Chunk, ChunkResult, chunk_problem, paths, run_chunk, seed_text
from nfac.progress import PolledBar
from nfac.store.results import provenance, write_text

log = logging.getLogger("nfac.campaign")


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
    estimate_budget: float = 0.0,
    overrides: list[str] | None = None,
) -> list[ChunkResult]:
    """Run (or resume) the campaign in ``out``; returns the failed chunks (empty if none).

    ``estimate_budget`` > 0: first project the chunks' cost from a sample of that many
    CPU-seconds (``nfac.campaign.estimate``) and log it. ``overrides``: the command line that
    defined the campaign, recorded in the manifest (``nfac-campaign out=<dir>`` resumes with
    it)."""
    check_runner(backend_name, workers, checkpoint_every)  # before touching the directory
    if any(run["agent"]["name"] == "nfac" for run in campaign.runs.values()):
        # the fit kernel compiled once here, into numba's on-disk cache, so that local workers
        # load it in a second instead of each compiling it (and missing progress notes)
        from nfac.engine.fit import warm_up

        warm_up()
    started = time.perf_counter()
    out = Path(out).resolve()  # workers may start elsewhere
    with claimed(out), backend(backend_name, workers, scheduler_address) as where:
        session = {
            "started": datetime.now(UTC).isoformat(timespec="seconds"),
            "backend": where,
            **{k: provenance()[k] for k in ("git_commit", "hostname")},
        }
        if overrides is not None:
            session["overrides"] = list(overrides)
        campaign = prepare(out, campaign, fresh, session)
        chunks = campaign.chunks()
        todo = _todo(out, chunks)
        for c in chunks:  # a kill between a chunk's Parquet and its cleanup leaves these
            if c not in todo:
                paths(out, c.name).checkpoint.unlink(missing_ok=True)
                paths(out, c.name).progress.unlink(missing_ok=True)
        resuming = sum(paths(out, c.name).checkpoint.is_file() for c in todo)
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
        if estimate_budget > 0 and todo:
            projection = estimate(todo, workers_of(backend_name, workers), estimate_budget)
            log.info("campaign %s: %s", campaign.name, projection.line())
        todo = order(todo)
        tally = _Tally(out, chunks, todo)
        total = sum(c.agent_episodes for c in chunks)
        # a bar on a terminal; piped or under SLURM, a plain log line a minute (nfac.progress)
        with PolledBar(total, "campaign", tally, progress, log) as bar:
            parent = os.getpid() if backend_name == "loky" else None  # workers are children
            failures = _execute(todo, out, checkpoint_every, parent, tally, bar)
    minutes = (time.perf_counter() - started) / 60
    if failures:
        log.error("%d of %d chunks failed; rerun to retry them", len(failures), len(chunks))
    else:
        # quoted: a sweep point's directory may hold characters a shell would expand
        log.info(
            "campaign %s complete in %.1f min: nfac-report %s",
            campaign.name,
            minutes,
            quote(str(out)),
        )
    return failures


def _todo(out: Path, chunks: list[Chunk]) -> list[Chunk]:
    """The chunks to run: those without results, and those whose results fail the check of
    their rows, seeds and config (a truncated or foreign file), which are deleted and redone."""
    todo = []
    for c in chunks:
        path = paths(out, c.name).results
        if path.is_file():
            problem = chunk_problem(path, c)
            if problem is None:
                continue
            log.warning("chunk %s: its results %s are %s; running it again", c.name, path, problem)
            path.unlink()
        todo.append(c)
    return todo


def _execute(
    todo: list[Chunk], out: Path, every: int, parent: int | None, tally: _Tally, bar: PolledBar
) -> list[ChunkResult]:
    jobs = (joblib.delayed(run_chunk)(c, str(out), every, parent) for c in todo)
    failures = []
    for i, r in enumerate(_results(jobs), 1):
        chunk = next(c for c in todo if c.name == r.name)
        if r.ok and not paths(out, r.name).results.is_file():
            r.error = f"its results are not in {out}/chunks: workers must share that directory"
        for note in r.notes:
            log.warning("chunk %s: %s", r.name, note)
        if r.ok:
            (out / "errors" / f"{r.name}.txt").unlink(missing_ok=True)  # of an earlier attempt
            _log_done(f"[{i}/{len(todo)}] {r.name} ({seed_text(chunk.seeds)})", r)
        else:
            trace = out / "errors" / f"{r.name}.txt"
            if r.details:
                write_text(r.details, trace)
                r.error += f" (traceback in {trace})"
            log.error(
                "[%d/%d] %s (%s) failed: %s", i, len(todo), r.name, seed_text(chunk.seeds), r.error
            )
            failures.append(r)
        tally.finished(chunk, r.ok)
        bar.refresh()
    return failures


def _log_done(what: str, r: ChunkResult) -> None:
    rate = r.agent_episodes / r.seconds if r.seconds else 0.0
    share = r.cpu_seconds / r.seconds if r.seconds else 1.0
    resumed = f", resumed at episode {r.resumed_at}" if r.resumed_at else ""
    log.info(
        "%s done%s: %d agent-episodes in %.0f s (%.1f/s, %.0f%% of a core); "
        "%d/%d runs reached the goal%s",
        what,
        resumed,
        r.agent_episodes,
        r.seconds,
        rate,
        100 * share,
        r.at_goal,
        len(r.seeds),
        f", {r.diverged} diverged" if r.diverged else "",
    )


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


class _Tally:
    """The campaign's agent-episodes for its bar: the finished chunks', plus what the running
    ones last noted in their progress files (loky and Dask workers cannot reach the bar)."""

    def __init__(self, out: Path, chunks: list[Chunk], todo: list[Chunk]):
        self.out, self.todo = out, {c.name: c for c in todo}
        self.runs = sum(len(c.seeds) for c in chunks)
        self.runs_done = sum(len(c.seeds) for c in chunks if c.name not in self.todo)
        self.base = sum(c.agent_episodes for c in chunks if c.name not in self.todo)
        self.failed = 0

    def finished(self, chunk: Chunk, ok: bool) -> None:
        del self.todo[chunk.name]
        if ok:
            self.base += chunk.agent_episodes
            self.runs_done += len(chunk.seeds)
        else:
            self.failed += 1

    def __call__(self) -> tuple[int, str]:
        running = 0
        for name in list(self.todo):
            # no note yet (not started), or gone (finished meanwhile)
            with contextlib.suppress(OSError, ValueError, KeyError):
                note = paths(self.out, name).progress
                running += json.loads(note.read_text())["agent_episodes"]
        failed = f", {self.failed} chunks failed" if self.failed else ""
        return self.base + running, f"runs {self.runs_done}/{self.runs}{failed}"
