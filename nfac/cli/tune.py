"""``nfac-tune``: a study (``nfac.tune``) composed by Hydra from ``conf/tune.yaml``; the agent
settings given on the command line are held fixed. Rerun the same command to resume."""

from __future__ import annotations

import logging
import sys
import warnings
from pathlib import Path
from typing import Any

import hydra
import optuna
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from nfac import checks
from nfac.cli import completion
from nfac.cli.errors import fail, failed, user_errors
from nfac.cli.preflight import preflight
from nfac.config import ConfigError, TrainConfig
from nfac.config.composing import agent_overrides, command_schema, register_root
from nfac.tune import TuneConfig, tune, tune_config
from nfac.tune.config import storage_text
from nfac.tune.estimate import estimate

PROG = "nfac-tune"
KEPT = "rerun the same command to resume"  # the study's trials stay in its storage

log = logging.getLogger("nfac.tune")

# conf/tune.yaml's root schema: a run's settings and the study's, its space named by a string; a
# trial's budget is its episodes (a step budget, TrainConfig.steps, is not a study's setting)
register_root(
    "tune_schema",
    command_schema(
        "TuneCommand", TrainConfig, TuneConfig, skip=("train", "space", "fixed", "steps"), space=str
    ),
)


@hydra.main(version_base="1.3", config_path="pkg://conf", config_name="tune")
def _tune(cfg: DictConfig) -> None:
    with user_errors(PROG, (ConfigError,), KEPT):
        plain = OmegaConf.to_container(cfg, resolve=True)
        # held fixed: what the user set on the command line (agent.actor_epochs=300)
        tune_cfg = tune_config(plain, agent_overrides(HydraConfig.get().overrides.task))
        if tune_cfg.progress:
            optuna.logging.set_verbosity(optuna.logging.WARNING)  # the bar says it
        summary = tune(tune_cfg)
    log.info("%s", _closing_line(summary))  # logged: <out>/hydra/<time>/nfac-tune.log keeps it
    if summary["failed_workers"]:
        failed(PROG, f"{', '.join(summary['failed_workers'])}; {KEPT}")


def _closing_line(summary: dict[str, Any]) -> str:
    t, best = summary["trials"], summary.get("best_trial")
    head = (
        f"{summary['study']}: {t['complete']} complete, {t['pruned']} pruned, {t['failed']} failed "
        f"of {t['budget']} trials"
    )
    if not summary["finished"]:
        best_text = (
            f"; best tuning score {best['score']:.4g} (trial {best['number']})" if best else ""
        )
        return f"{head}{best_text}; timeout= ended this session first, nothing exported; {KEPT}"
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


def _check_command(plain: dict[str, Any], args: list[str], run_dir: Path) -> None:
    """Everything ``nfac-tune`` refuses, checked before Hydra creates a directory."""
    checks.worlds_load()
    cfg = tune_config(plain, agent_overrides(args))  # validated, resources and files included
    checks.agent_installed(cfg.train.agent.name)


def main() -> None:
    """``nfac-tune env=cartpole agent=nfac trials=12 population=4 episodes=40 [workers=2
    storage=journal|postgresql://...]``; rerun the same command to resume."""
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    with user_errors(PROG, (), KEPT):  # Ctrl-C before the study (checks, Hydra setting up)
        plain = preflight(PROG, "tune", "out", _check_command)
        if plain is not None and plain["estimate"]:
            if any(a in ("-m", "--multirun") for a in sys.argv[1:]):
                fail(PROG, "estimate=true estimates one study: run it without -m")
            with user_errors(PROG, (ConfigError,), "nothing was written"):
                cfg = tune_config(plain, agent_overrides(sys.argv[1:]))
                print(f"{PROG}: study {cfg.study} ({storage_text(cfg.storage, cfg.out)}):")
                for line in estimate(cfg, cfg.estimate_budget):
                    print(f"  {line}")
            return
        completion.run(_tune)
