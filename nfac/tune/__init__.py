"""Tuning: an Optuna study of one agent's meta-parameters on one world, run by ``tune(cfg)``.

Every trial trains the same tuning seeds as one population and is scored as Figure 2 reads; a
median pruner stops poor trials early; the study lives in SQLite, a journal file or an RDB
server, and resumes there; its best trials are re-evaluated on fresh seeds and the winner is
exported as a tuned file. Why each of these choices: docs/tuning.md. No Hydra here: ``nfac-tune``
is :mod:`nfac.cli.tune`.

Each module imports only those above it:

- :mod:`nfac.tune.space`: declarative search spaces (``sweeps/spaces/*.yaml``)
- :mod:`nfac.tune.objective`: the score of a population run (``score``, ``evaluate``)
- :mod:`nfac.tune.config`: ``TuneConfig`` and its parts, ``tune_config``, the storage's URL
- :mod:`nfac.tune.study`: the study in its storage: open or resume, budget, dead workers' trials
- :mod:`nfac.tune.worker`: the trial objective, worker processes, the bar that watches them
- :mod:`nfac.tune.export`: re-evaluation, the tuned YAML file, plots and the summary
"""

from __future__ import annotations

import time
from typing import Any

from nfac.tune.config import (
    PrunerConfig,
    ReevaluateConfig,
    SamplerConfig,
    TuneConfig,
    TuneError,
    storage_text,
    storage_url,
    tune_config,
)
from nfac.tune.export import finish
from nfac.tune.objective import OBJECTIVE, evaluate, outcome, score, with_agent
from nfac.tune.space import Param, SearchSpace, SpaceError, load_space, parse_space
from nfac.tune.study import FINISHED, VOID, counted, fail_interrupted, open_storage, open_study
from nfac.tune.worker import objective, run_worker, run_workers, watch


def tune(cfg: TuneConfig) -> dict[str, Any]:
    """Run (or resume) the study to its budget, then re-evaluate, export, plot and summarise.
    Returns the summary written to ``<out>/tuning_summary.json``."""
    cfg.validate()
    cfg.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    study = open_study(cfg)
    fail_interrupted(study, journal=storage_url(cfg.storage, cfg.out).startswith("journal:"))
    with watch(cfg):
        failed = run_workers(cfg)
    return finish(cfg, open_study(cfg), started, failed)


__all__ = [
    "FINISHED",
    "OBJECTIVE",
    "VOID",
    "Param",
    "PrunerConfig",
    "ReevaluateConfig",
    "SamplerConfig",
    "SearchSpace",
    "SpaceError",
    "TuneConfig",
    "TuneError",
    "counted",
    "evaluate",
    "fail_interrupted",
    "finish",
    "load_space",
    "objective",
    "open_storage",
    "open_study",
    "outcome",
    "parse_space",
    "run_worker",
    "run_workers",
    "score",
    "storage_text",
    "storage_url",
    "tune",
    "tune_config",
    "watch",
    "with_agent",
]
