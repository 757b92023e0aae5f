"""nfac-tune: an Optuna study of one agent's meta-parameters on one world (README: tuning).

Objective. Every trial trains the same tuning seeds (common random numbers: two trials differ only
in their meta-parameters, not in their luck) as one population for N episodes, and is scored as
Figure 2 reads: the mean over episodes of its median and quartile curves over seeds of
best-so-far steps (the area under them, normalised by episodes): minimised on Acrobot,
maximised on Cartpole.

Pruning. The score of episodes 1..m is reported every ``report_every`` episodes and Optuna's
``MedianPruner`` stops a trial whose partial score is worse than the median of the completed
trials' at the same episode. Every trial reports at the same episodes on the same seeds, so the
comparison is like for like. Not ``WilcoxonPruner``: it tests per-instance values arriving one
instance at a time, while a population trains all its seeds at once (per-seed values are final
only at the end), and with the few seeds a study can afford its signed-rank test cannot reach
significance (with 4 seeds the smallest two-sided p is 0.125). Not successive halving or
Hyperband: their rungs need far more trials than the dozen an RL study here can pay for.

Storage. ``sqlite`` (default, embedded: ``<out>/study.db``) for one process; ``journal``
(``<out>/journal.log``, Optuna's JournalStorage) for local worker processes; any RDB URL
(PostgreSQL) for several machines. The same study name on the same storage resumes the study.

Budget. ``trials`` counts every started trial of the study: earlier sessions', other workers'
running ones, pruned and failed ones (queued trials count once taken). A worker checks it before
asking for a trial, and a trial that lost the race for the last slot is not run. Interrupted
trials (Ctrl-C, a dead worker) are marked void, do not count, and their parameters are queued to
be tried again first.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import multiprocessing
import os
import socket
import sys
import threading
import time
import traceback
import typing
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import pandas as pd
from optuna.trial import TrialState

from envs.tasks import MAX_STEPS, TASKS
from nfac.config import ConfigError, TrainConfig, from_dict
from nfac.engine.population import PopulationRun
from nfac.progress import Progress as Bar
from nfac.search_space import SearchSpace, load_space

log = logging.getLogger("nfac.tune")

FINISHED = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)
QUARTILES = (0.25, 0.5, 0.75)  # Figure 2's curves (numpy's linear interpolation, as analysis/)
OBJECTIVE = "mean over episodes of the quartile and median curves of best-so-far steps"
VOID = "void"  # user attr of a FAIL trial that does not count (interrupted, or over the budget)


class TuneError(ConfigError):
    """A study that cannot run as asked; the message is one line."""


@dataclass
class SamplerConfig:
    startup_trials: int = 5  # random trials before TPE models the results
    seed: int | None = None  # makes a one-worker study repeatable


@dataclass
class PrunerConfig:
    name: str = "median"  # median | none
    startup_trials: int = 3  # completed trials before any pruning
    warmup_episodes: int = 10  # no pruning before this episode


@dataclass
class ReevaluateConfig:
    top: int = 3  # the best trials re-run on fresh seeds; the best of them is exported
    seed: int = 1000  # fresh seeds seed .. seed + population - 1
    population: int = 8


@dataclass
class TuneConfig:
    """A study: the base run (world, agent defaults and fixed settings, tuning seeds, episodes),
    the space its trials sample, where it is stored and what it writes."""

    train: TrainConfig
    space: SearchSpace
    study: str = "study"
    out: Path = Path("runs/tune/study")
    storage: str = "sqlite"
    trials: int = 12
    workers: int = 1
    report_every: int = 10
    fixed: dict[str, Any] = field(default_factory=dict)  # agent settings held fixed (exported)
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    pruner: PrunerConfig = field(default_factory=PrunerConfig)
    reevaluate: ReevaluateConfig = field(default_factory=ReevaluateConfig)
    export: str | None = "out"  # out: <out>/<agent>-<world>.yaml; a .yaml path; None: no file
    storage_timeout: int = 30  # seconds: an RDB server's connect and statement timeout
    baseline: bool = True  # the first trial runs the agent's defaults (plus the fixed settings)
    progress: bool = True

    def validate(self) -> TuneConfig:
        self.train.validate()
        self.out = Path(self.out)
        for name in ("trials", "workers"):
            if getattr(self, name) < 1:
                raise TuneError(f"invalid {name}={getattr(self, name)}: must be an integer >= 1")
        if self.report_every < 0:
            raise TuneError(f"invalid report_every={self.report_every}: must be >= 0")
        for name, value in (
            ("sampler.startup_trials", self.sampler.startup_trials),
            ("pruner.startup_trials", self.pruner.startup_trials),
            ("pruner.warmup_episodes", self.pruner.warmup_episodes),
        ):
            if value < 0:
                raise TuneError(f"invalid {name}={value}: must be >= 0")
        if self.pruner.name not in ("median", "none"):
            raise TuneError(f"invalid pruner.name={self.pruner.name!r}: must be median or none")
        r = self.reevaluate
        if r.top < 0 or r.population < 1 or r.seed < 0:
            raise TuneError("invalid reevaluate: needs top >= 0, population >= 1, seed >= 0")
        self._check_resources()
        first, last = self.train.seed, self.train.seed + self.train.population - 1
        if r.seed <= last and first <= r.seed + r.population - 1:  # ranges: no seed lists yet
            raise TuneError(
                f"fresh seeds {r.seed}..{r.seed + r.population - 1} overlap the tuning seeds "
                f"{first}..{last}: set reevaluate.seed beyond them"
            )
        self._check_files()
        if self.workers > 1 and storage_url(self.storage, self.out).startswith("sqlite"):
            raise TuneError(
                f"workers={self.workers} cannot share a SQLite file (Optuna's FAQ): "
                "use storage=journal, or an RDB URL such as postgresql://user@host/db"
            )
        if not self.space.params:
            raise TuneError(f"nothing to tune: every parameter of {self.space.source} is fixed")
        return self

    def _check_resources(self) -> None:
        """The tuning and the fresh populations fit in memory (before any seed list is made)."""
        from nfac import checks

        checks.train_fits(self.train)
        fresh = dataclasses.replace(self.train, population=self.reevaluate.population)
        checks.train_fits(fresh, "reevaluate.population")

    def _check_files(self) -> None:
        """Everything the study will write can be written, checked before any trial runs; and
        a storage path names an existing directory (no directories made without a word)."""
        from nfac import checks

        if self.export not in (None, "out") and not str(self.export).endswith(".yaml"):
            raise TuneError(
                f"invalid export={self.export!r}: use out (the study's directory), a .yaml path, "
                "or null; a run uses a tuned file only when asked: nfac-train tuned=<file>"
            )
        if self.storage_timeout < 1:
            raise TuneError(f"invalid storage_timeout={self.storage_timeout}: must be >= 1")
        checks.writable_dir(self.out, "out")
        if self.export not in (None, "out"):
            checks.writable_file(self.export, "export")
        url = storage_url(self.storage, self.out)
        if self.storage not in ("sqlite", "journal"):  # the defaults live in out=, made for them
            if url.startswith("sqlite:///"):
                checks.writable_file(url.removeprefix("sqlite:///"), "storage", create_dirs=False)
            elif url.startswith("journal:"):
                checks.writable_file(url.removeprefix("journal:"), "storage", create_dirs=False)

    @property
    def world(self) -> str:
        return self.train.env.name

    @property
    def seeds(self) -> list[int]:
        return self.train.seeds

    @property
    def fresh_seeds(self) -> list[int]:
        r = self.reevaluate
        return list(range(r.seed, r.seed + r.population))

    @property
    def milestones(self) -> list[int]:
        """The episodes at which a trial reports its partial score (the last is the final one)."""
        n, k = self.train.episodes, self.report_every
        return [m for m in range(k, n, k)] + [n] if k else [n]

    @property
    def direction(self) -> str:
        return "minimize" if TASKS[self.world].lower_is_better else "maximize"

    def setup(self) -> dict[str, Any]:
        """What gives a trial's score its meaning; a resumed study must match it."""
        return _plain(
            {
                "agent": dataclasses.asdict(self.train.agent),
                "env": dataclasses.asdict(self.train.env),
                "seeds": self.seeds,
                "episodes": self.train.episodes,
                "space": self.space.as_dict(),
                "objective": OBJECTIVE,
            }
        )


# --- the objective ------------------------------------------------------------------------------


def score(df: pd.DataFrame, world: str, episodes: int, seeds: Sequence[int]) -> float:
    """Figure 2 as one number: the mean over episodes 1..``episodes`` of its three curves, the
    quartiles and median over seeds of best-so-far steps (the area under them, normalised).

    Quartiles, not only the median: the paper's claims are quartiles (the episode at which 75% of
    runs reach the Acrobot goal, or 25% hold the pole), and with a few seeds the median alone is
    flat until half of them succeed, leaving the sampler nothing to follow. A diverged agent's
    rows stop where its numbers became NaN; it counts as failing from then on (500 steps on
    Acrobot, 0 on Cartpole), so a setting is never rewarded for blowing up after a lucky start."""
    worst = MAX_STEPS if TASKS[world].lower_is_better else 0
    best = df.pivot(index="episode", columns="seed", values="best").astype(float)
    best = best.reindex(index=range(1, episodes + 1), columns=list(seeds)).fillna(worst)
    return float(np.quantile(best.to_numpy(), QUARTILES, axis=1).mean())


def outcome(df: pd.DataFrame, world: str, seeds: Sequence[int]) -> dict[str, Any]:
    """Per-seed facts of a run, kept with its trial: final best, goal reached, divergence."""
    last = df.groupby("seed").last()
    lower = TASKS[world].lower_is_better
    reached = (last.best < MAX_STEPS) if lower else (last.best >= MAX_STEPS)
    return {
        "trained_episodes": int(last.episode.max()) if len(last) else 0,
        "final_best": [int(last.best[s]) if s in last.index else None for s in seeds],
        "reached_goal": int(reached.sum()),
        "diverged_seeds": [int(s) for s in last.index[last.diverged.astype(bool)]],
    }


def with_agent(train: TrainConfig, settings: dict[str, Any]) -> TrainConfig:
    """``train`` with some agent settings replaced, validated."""
    plain = dataclasses.asdict(train)
    plain["agent"].update(settings)
    return from_dict(plain)


def evaluate(
    train: TrainConfig,
    seeds: Sequence[int],
    milestones: Sequence[int] | None = None,
    report: Callable[[float, int, pd.DataFrame], None] | None = None,
) -> tuple[float, pd.DataFrame]:
    """Train ``seeds`` as one population and score it; ``report(score, episode, frame)`` is called
    at each milestone (it may raise ``optuna.TrialPruned`` to stop)."""
    run = PopulationRun(train, seeds=list(seeds))
    value, df = float("nan"), None
    for m in milestones or [train.episodes]:
        df = run.run(until=m)
        value = score(df, train.env.name, m, seeds)
        if report is not None:
            report(value, m, df)
    return value, df


def _objective(cfg: TuneConfig, trial: optuna.Trial) -> float:
    train = with_agent(cfg.train, cfg.space.suggest(trial))

    def report(value: float, episode: int, df: pd.DataFrame) -> None:
        for key, item in outcome(df, cfg.world, cfg.seeds).items():
            trial.set_user_attr(key, item)
        trial.report(value, episode)
        if episode < cfg.train.episodes and trial.should_prune():
            raise optuna.TrialPruned(f"score {value:g} at episode {episode}")

    return evaluate(train, cfg.seeds, cfg.milestones, report)[0]


# --- storage and study --------------------------------------------------------------------------


def storage_url(spec: str, out: Path) -> str:
    """The storage as a URL-like text: sqlite:///..., journal:..., or the RDB URL given."""
    if spec == "sqlite":
        return f"sqlite:///{(Path(out) / 'study.db').resolve()}"
    if spec == "journal":
        return f"journal:{(Path(out) / 'journal.log').resolve()}"
    if "://" in spec:
        return _driver(spec)
    if spec.endswith(".log"):
        return f"journal:{Path(spec).resolve()}"
    raise TuneError(
        f"invalid storage={spec!r}: use sqlite, journal, a journal file path ending in .log, "
        "or an RDB URL (sqlite:///study.db, postgresql://user:password@host/db)"
    )


def _driver(url: str) -> str:
    """SQLAlchemy 2.1 reads ``postgresql://`` as psycopg 3; the project ships psycopg2."""
    from importlib.util import find_spec

    if url.startswith("postgresql://") and not find_spec("psycopg") and find_spec("psycopg2"):
        return "postgresql+psycopg2://" + url.removeprefix("postgresql://")
    return url


def storage_text(spec: str, out: Path) -> str:
    """The storage for people and files: an RDB URL without its password."""
    url = storage_url(spec, out)
    if url.startswith("journal:"):
        return url
    from sqlalchemy.engine import make_url

    return make_url(url).render_as_string(hide_password=True)


def open_storage(spec: str, out: Path, timeout: int = 30) -> optuna.storages.BaseStorage:
    """The study's storage. A PostgreSQL server gets ``timeout`` seconds to connect and to
    answer each statement: a server that accepts connections but never answers is an error,
    not a hang."""
    url = storage_url(spec, out)
    if spec in ("sqlite", "journal"):  # the default storages live in the study's own out=
        Path(out).mkdir(parents=True, exist_ok=True)
    try:
        if url.startswith("journal:"):
            from optuna.storages.journal import JournalFileBackend

            return optuna.storages.JournalStorage(JournalFileBackend(url.removeprefix("journal:")))
        kwargs = {}
        if url.startswith("postgresql"):
            options = f"-c statement_timeout={timeout * 1000}"
            kwargs = {"connect_args": {"connect_timeout": timeout, "options": options}}
        return optuna.storages.RDBStorage(url, engine_kwargs=kwargs)
    except Exception as e:  # bad URL, server down, missing driver, wrong password...
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise TuneError(f"cannot open storage {storage_text(spec, out)}: {first}") from None


def open_study(cfg: TuneConfig, worker: int = 0) -> optuna.Study:
    """Create the study or load it to resume; refuse one made with different settings."""
    storage = open_storage(cfg.storage, cfg.out, cfg.storage_timeout)
    pruner = (
        optuna.pruners.MedianPruner(
            n_startup_trials=cfg.pruner.startup_trials, n_warmup_steps=cfg.pruner.warmup_episodes
        )
        if cfg.pruner.name == "median"
        else optuna.pruners.NopPruner()
    )
    study = optuna.create_study(
        storage=storage,
        study_name=cfg.study,
        direction=cfg.direction,
        pruner=pruner,
        load_if_exists=True,
    )
    if study.direction.name.lower() != cfg.direction:
        raise TuneError(f"study {cfg.study!r} was created to {study.direction.name.lower()}")
    setup, stored = cfg.setup(), study.user_attrs.get("setup")
    if stored is None:
        study.set_user_attr("setup", setup)
        if cfg.baseline:  # the defaults go first: a study never exports worse than them unseen
            agent, params = cfg.train.agent, cfg.space.params
            defaults = {p.name: getattr(agent, p.name) for p in params}
            defaults = {  # a categorical default that is not a choice is left to the sampler
                p.name: defaults[p.name]
                for p in params
                if p.kind != "categorical" or defaults[p.name] in p.choices
            }
            study.enqueue_trial(defaults, user_attrs={"baseline": True}, skip_if_exists=True)
    elif stored != setup:
        raise TuneError(
            f"study {cfg.study!r} in {storage_text(cfg.storage, cfg.out)} was made with "
            f"{_first_difference(stored, setup)}: rerun with its settings, or name a new study"
        )
    # A seed per (seed, worker, session): resumed sessions and parallel workers do not replay
    # the same random start-up suggestions.
    seed = cfg.sampler.seed
    if seed is not None:
        seed = int(np.random.SeedSequence([seed, worker, len(study.trials)]).generate_state(1)[0])
    study.sampler = optuna.samplers.TPESampler(
        n_startup_trials=cfg.sampler.startup_trials, seed=seed
    )
    return study


def _first_difference(old: Any, new: Any, path: str = "") -> str:
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            if old.get(key) != new.get(key):
                return _first_difference(old.get(key), new.get(key), f"{path}{key}.")
    return f"{path.rstrip('.')}={json.dumps(old)} (this run: {json.dumps(new)})"


def counted(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The trials that count against the budget: started (running or finished), not void.
    Queued (waiting) trials count once a worker takes them."""
    return [
        t
        for t in study.get_trials(deepcopy=False)
        if t.state != TrialState.WAITING and VOID not in t.user_attrs
    ]


def _void(study: optuna.Study, trial: optuna.Trial, reason: str, retry: bool) -> None:
    trial.set_user_attr(VOID, reason)
    study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
    if retry and trial.params:
        study.enqueue_trial(trial.params, user_attrs={"retry_of": trial.number})


def fail_interrupted(study: optuna.Study) -> int:
    """Void the running trials whose worker on this host is gone (killed, machine restarted);
    their parameters are tried again first. Returns how many."""
    host, n = socket.gethostname(), 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        pid = t.user_attrs.get("pid")
        if t.user_attrs.get("host") == host and pid is not None and not _alive(pid):
            trial = optuna.trial.Trial(study, t._trial_id)
            _void(study, trial, f"interrupted: worker pid {pid} is gone", retry=True)
            n += 1
    return n


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# --- workers ------------------------------------------------------------------------------------


def run_worker(cfg: TuneConfig, worker: int = 0) -> int:
    """Ask, evaluate and tell trials until the study's budget is used; returns how many ran."""
    study = open_study(cfg, worker)
    ran = 0
    while len(counted(study)) < cfg.trials:
        trial = study.ask()
        ahead = sum(1 for t in counted(study) if t.number < trial.number)
        if ahead >= cfg.trials:  # another worker took the last slot between check and ask
            _void(study, trial, "over the budget: another worker took the last slot", retry=False)
            break
        tags = {"worker": worker, "host": socket.gethostname(), "pid": os.getpid()}
        for key, value in tags.items():  # who runs it: a dead worker's trial can be recovered
            trial.set_user_attr(key, value)
        started = time.perf_counter()
        try:
            value = _objective(cfg, trial)
        except optuna.TrialPruned:
            trial.set_user_attr("seconds", time.perf_counter() - started)
            study.tell(trial, state=TrialState.PRUNED)
        except KeyboardInterrupt:
            _void(study, trial, "interrupted", retry=True)
            raise
        except Exception as e:  # a failed trial is recorded as such and the study goes on
            trial.set_user_attr("error", " ".join(f"{type(e).__name__}: {e}".split())[:500])
            trial.set_user_attr("traceback", traceback.format_exc()[-4000:])
            study.tell(trial, state=TrialState.FAIL)
        else:
            trial.set_user_attr("seconds", time.perf_counter() - started)
            study.tell(trial, value)
        ran += 1
    return ran


def _worker_process(cfg: TuneConfig, worker: int) -> None:
    """A spawned worker: one thread (workers share the cores), one-line errors."""
    from nfac.workers import limit_threads

    limit_threads()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        run_worker(cfg, worker)
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as e:
        print(f"nfac-tune: worker {worker}: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)


def run_workers(cfg: TuneConfig) -> None:
    """Run the study's trials: in this process, or in ``cfg.workers`` spawned processes."""
    if cfg.workers == 1:
        run_worker(cfg, 0)
        return
    ctx = multiprocessing.get_context("spawn")  # no forked torch/MuJoCo state
    procs = [ctx.Process(target=_worker_process, args=(cfg, i)) for i in range(cfg.workers)]
    for p in procs:
        p.start()
    try:
        for p in procs:
            p.join()
    except KeyboardInterrupt:
        for p in procs:  # they got the same Ctrl-C: let them void their trials and stop
            p.join(timeout=30)
        raise
    failed = [f"worker {i} exit code {p.exitcode}" for i, p in enumerate(procs) if p.exitcode]
    if failed:
        print(f"nfac-tune: {', '.join(failed)}", file=sys.stderr)


class Progress:
    """A bar of the study's finished trials, read from the storage every few seconds (so it
    counts every worker's trials, in any process)."""

    def __init__(self, cfg: TuneConfig, every: float = 2.0):
        self.cfg, self.every = cfg, every
        self.stop = threading.Event()
        # a bar on a terminal; piped or under SLURM, a log line a minute (nfac.progress)
        desc = f"{cfg.study}: {cfg.train.agent.name} on {cfg.world}"
        self.bar = Bar(cfg.trials, desc, cfg.progress, log, unit="trial", noun="trials")
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.told: set[int] = set()

    def __enter__(self) -> Progress:
        if self.cfg.progress:
            self.study = optuna.load_study(
                study_name=self.cfg.study,
                storage=open_storage(self.cfg.storage, self.cfg.out, self.cfg.storage_timeout),
            )
            self.refresh()
            self.thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop.set()
        if self.thread.is_alive():
            self.thread.join()
            self.refresh()
        self.bar.close()

    def _loop(self) -> None:
        while not self.stop.wait(self.every):
            with contextlib.suppress(Exception):  # a busy storage: try again next time
                self.refresh()

    def refresh(self) -> None:
        trials = counted(self.study)
        done = [t for t in trials if t.state in FINISHED]
        for t in done:
            if t.state == TrialState.FAIL and t.number not in self.told:
                self.told.add(t.number)
                log.warning("trial %d failed: %s", t.number, t.user_attrs.get("error", "?"))
        self.bar.update(len(done) - self.bar.n)
        complete = [t for t in done if t.state == TrialState.COMPLETE]
        parts = [f"{sum(t.state == TrialState.RUNNING for t in trials)} running"]
        parts.append(f"{sum(t.state == TrialState.PRUNED for t in done)} pruned")
        if complete:
            best = (min if self.cfg.direction == "minimize" else max)(complete, key=_value)
            parts.insert(0, f"best {best.value:.4g} (#{best.number})")
        self.bar.note(", ".join(parts))


def _value(t: optuna.trial.FrozenTrial) -> float:
    return float(t.value)


# --- the session --------------------------------------------------------------------------------


def tune(cfg: TuneConfig) -> dict[str, Any]:
    """Run (or resume) the study to its budget, then re-evaluate, export, plot and summarise.
    Returns the summary written to ``<out>/tuning_summary.json``."""
    from nfac.tune_output import finish

    cfg.validate()
    cfg.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    study = open_study(cfg)
    fail_interrupted(study)
    with Progress(cfg):
        run_workers(cfg)
    return finish(cfg, open_study(cfg), time.perf_counter() - started)


def _plain(obj: Any) -> Any:
    """JSON-shaped data (tuples to lists), as storages give it back."""
    return json.loads(json.dumps(obj))


# --- command line -------------------------------------------------------------------------------


def tune_config(plain: dict[str, Any], fixed_names: Sequence[str] = ()) -> TuneConfig:
    """A ``TuneConfig`` from the resolved Hydra config; ``fixed_names``: agent settings set on the
    command line, held fixed for the study (and dropped from its space)."""
    plain = dict(plain)
    run_keys = ("env", "agent", "preset", "seed", "population", "episodes", "threads")
    train = from_dict({k: plain.pop(k) for k in run_keys if k in plain})
    fixed = {n: getattr(train.agent, n) for n in fixed_names}
    space = load_space(str(plain.pop("space", f"{train.agent.name}-{train.env.name}")))
    space = SearchSpace(tuple(p for p in space.params if p.name not in fixed), space.source)
    return _fill(TuneConfig, plain, train=train, space=space, fixed=fixed).validate()


def _fill(cls: type, values: dict[str, Any], prefix: str = "", **given: Any) -> Any:
    """``cls(**values)`` with each value checked against its field's type: one-line errors."""
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.name not in given]
    kwargs = dict(given)
    for key, value in values.items():
        if key not in names:
            raise TuneError(f"unknown setting {prefix}{key}; known: {', '.join(sorted(names))}")
        hint = hints[key]
        if dataclasses.is_dataclass(hint):
            kwargs[key] = _fill(hint, dict(value or {}), f"{prefix}{key}.")
            continue
        options = typing.get_args(hint) or (hint,)
        if value is None and type(None) in options:
            ok = True
        elif bool in options:
            ok = isinstance(value, bool)
        elif int in options:
            ok = isinstance(value, int) and not isinstance(value, bool)
        else:  # str or Path
            ok = isinstance(value, str | Path)
        if not ok:
            words = {int: "an integer", bool: "true or false", str: "a string", type(None): "null"}
            kind = " or ".join(words.get(o, o.__name__) for o in options)
            raise TuneError(f"invalid {prefix}{key}={value!r}: must be {kind}")
        kwargs[key] = value
    return cls(**kwargs)


def _fixed_names(overrides: Sequence[str]) -> list[str]:
    """Agent settings given on the command line (``agent.actor_epochs=300``)."""
    from nfac.tuned import agent_overrides

    return agent_overrides(list(overrides))


def _check_command(plain: dict[str, Any], args: list[str], run_dir: Path) -> None:
    """Everything ``nfac-tune`` refuses, checked before Hydra creates a directory."""
    from nfac import checks

    checks.worlds_load()
    tune_config(plain, _fixed_names(args))  # validated, resources and files included


def _main(cfg) -> None:  # the Hydra task
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import OmegaConf

    from nfac.cli.errors import fail

    prog = "nfac-tune"
    try:
        plain = OmegaConf.to_container(cfg, resolve=True)
        tune_cfg = tune_config(plain, _fixed_names(HydraConfig.get().overrides.task))
        if tune_cfg.progress:
            optuna.logging.set_verbosity(optuna.logging.WARNING)  # the bar says it
        summary = tune(tune_cfg)
    except ConfigError as e:
        fail(prog, str(e))
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; rerun the same command to resume", file=sys.stderr)
        sys.exit(130)
    log.info("%s", _closing_line(summary))  # logged: <out>/hydra/<time>/nfac-tune.log keeps it


def _closing_line(summary: dict[str, Any]) -> str:
    t, best = summary["trials"], summary.get("best_trial")
    head = (
        f"{summary['study']}: {t['complete']} complete, {t['pruned']} pruned, {t['failed']} failed "
        f"of {t['budget']} trials"
    )
    if not best:
        return f"{head}; no trial completed"
    exported, base = summary["exported"], summary["baseline"]
    fresh = exported["fresh_score"]
    notes = [f"fresh seeds {fresh:.4g}"] if fresh is not None else []
    if base:
        notes.append(f"the defaults {base['fresh_score']:.4g}")
    return (
        f"{head}; best tuning score {best['score']:.4g} (trial {best['number']}); exported "
        f"trial {exported['trial']}"
        + (f" ({'; '.join(notes)})" if notes else "")
        + (f" to {exported['path']}" if exported["path"] else "")
        + f"; summary and plots in {summary['out']}"
    )


def main() -> None:
    """``nfac-tune env=cartpole agent=nfac trials=12 population=4 episodes=40 [workers=2
    storage=journal|postgresql://...]``; rerun the same command to resume."""
    import hydra

    from nfac.cli.preflight import preflight

    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    from nfac.cli import completion

    try:
        preflight("nfac-tune", "tune", "out", _check_command)
        completion.run(
            hydra.main(version_base="1.3", config_path="pkg://conf", config_name="tune")(_main)
        )
    except KeyboardInterrupt:  # before the study started (Hydra setting up)
        print("nfac-tune: interrupted; rerun the same command to resume", file=sys.stderr)
        sys.exit(130)
