"""A study's settings: ``TuneConfig`` and its parts, checked before any trial runs, and where its
storage is (``storage_url``). ``tune_config`` builds one from plain data such as a resolved
``conf/tune.yaml``."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nfac import checks
from nfac.config import ConfigError, TrainConfig, from_dict, require, to_config
from nfac.tune.objective import OBJECTIVE
from nfac.tune.space import SearchSpace, load_space

RUN_KEYS = ("env", "agent", "preset", "seed", "population", "episodes", "threads")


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
    # CPU-seconds per agent-episode (the trial's mean so far) above which a trial is pruned, checked
    # every checks_every episodes from the first: a setting whose campaign nobody could afford is
    # not worth finishing (docs/tuning.md). None: no cap
    max_cpu_per_episode: float | None = None
    checks_every: int = 10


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
    timeout: float | None = None  # seconds: this session's workers start no trial after them
    report_every: int = 10
    fixed: dict[str, Any] = field(default_factory=dict)  # agent settings held fixed (exported)
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    pruner: PrunerConfig = field(default_factory=PrunerConfig)
    reevaluate: ReevaluateConfig = field(default_factory=ReevaluateConfig)
    export: str | None = "out"  # out: <out>/<agent>-<world>.yaml; a .yaml path; None: no file
    storage_timeout: int = 30  # seconds: an RDB server's connect and statement timeout
    baseline: bool = True  # the first trial runs the agent's defaults (plus the fixed settings)
    progress: bool = True
    estimate: bool = False  # nfac-tune prints the study's projected cost and exits (estimate.py)
    estimate_budget: float = 30.0  # CPU-seconds of that sample, for a study with no trial yet

    def validate(self) -> TuneConfig:
        self.train.validate()
        self.out = Path(self.out)
        for name in ("trials", "workers"):
            value = getattr(self, name)
            require(value >= 1, name, value, "an integer >= 1", TuneError)
        require(self.report_every >= 0, "report_every", self.report_every, ">= 0", TuneError)
        budget = self.estimate_budget
        require(budget >= 0, "estimate_budget", budget, ">= 0 CPU-seconds", TuneError)
        if self.timeout is not None:
            require(self.timeout > 0, "timeout", self.timeout, "> 0 seconds, or null", TuneError)
        for name, value in (
            ("sampler.startup_trials", self.sampler.startup_trials),
            ("pruner.startup_trials", self.pruner.startup_trials),
            ("pruner.warmup_episodes", self.pruner.warmup_episodes),
        ):
            require(value >= 0, name, value, ">= 0", TuneError)
        cap = self.pruner.max_cpu_per_episode
        if cap is not None:
            rule = "> 0 CPU-seconds, or null"
            require(cap > 0, "pruner.max_cpu_per_episode", cap, rule, TuneError)
        every = self.pruner.checks_every
        require(every >= 1, "pruner.checks_every", every, "an integer >= 1", TuneError)
        pruner = self.pruner.name
        require(pruner in ("median", "none"), "pruner.name", pruner, "median or none", TuneError)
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
        checks.train_fits(self.train)
        fresh = dataclasses.replace(self.train, population=self.reevaluate.population)
        checks.train_fits(fresh, "reevaluate.population")

    def _check_files(self) -> None:
        """Everything the study will write can be written, checked before any trial runs; and
        a storage path names an existing directory (no directories made without a word)."""
        if self.export not in (None, "out") and not str(self.export).endswith(".yaml"):
            raise TuneError(
                f"invalid export={self.export!r}: use out (the study's directory), a .yaml path, "
                "or null; a run uses a tuned file only when asked: nfac-train tuned=<file>"
            )
        timeout = self.storage_timeout
        require(timeout >= 1, "storage_timeout", timeout, ">= 1", TuneError)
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
        return "minimize" if self.train.env.facts()["lower_is_better"] else "maximize"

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


def _plain(obj: Any) -> Any:
    """JSON-shaped data (tuples to lists), as storages give it back."""
    return json.loads(json.dumps(obj))


def tune_config(plain: dict[str, Any], fixed: Sequence[str] = ()) -> TuneConfig:
    """A validated ``TuneConfig`` from plain data shaped as ``conf/tune.yaml`` (the run's ``env``,
    ``agent``, seeds and episodes, ``space`` and the study's own settings).

    ``fixed`` names the agent settings held fixed for the study: they keep the values ``plain``
    gives them, leave the search space, and are written into the exported file with the tuned
    ones (the baseline trial runs them too). ``nfac-tune`` passes the agent settings given on its
    command line (``agent.actor_epochs=300``); from Python, name them here."""
    plain = dict(plain)
    train = from_dict({k: plain.pop(k) for k in RUN_KEYS if k in plain})
    held = {n: getattr(train.agent, n) for n in fixed}
    space = load_space(str(plain.pop("space", f"{train.agent.name}-{train.env.name}")))
    space = SearchSpace(tuple(p for p in space.params if p.name not in held), space.source)
    cfg = to_config(TuneConfig, plain, error=TuneError, train=train, space=space, fixed=held)
    return cfg.validate()


# --- where the study is stored ------------------------------------------------------------------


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
