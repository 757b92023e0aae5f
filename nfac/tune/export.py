"""What a finished study leaves behind: its best trials re-evaluated on fresh seeds, the winner as
a YAML file of agent settings (``<out>/<agent>-<world>.yaml`` by default; ``nfac-train
tuned=<file>`` uses it, never by itself), Optuna's plots and ``tuning_summary.json``.

The analysis report (``nfac-report``) reads ``tuning_summary.json`` and ``plots/*.png`` from the
study's output directory.
"""

from __future__ import annotations

import dataclasses
import logging
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from datetime import datetime
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import optuna
import yaml
from optuna.trial import FrozenTrial, TrialState

from nfac.config import TrainConfig
from nfac.store.results import provenance, write_json, write_text
from nfac.tune.config import TuneConfig, storage_text
from nfac.tune.objective import OBJECTIVE, evaluate, outcome, with_agent
from nfac.tune.study import VOID, counted

log = logging.getLogger("nfac.tune")
PLOTS = ("optimization_history", "param_importances", "parallel_coordinate", "intermediate_values")


def finish(
    cfg: TuneConfig, study: optuna.Study, started: float, failed_workers: list[str] | None = None
) -> dict[str, Any]:
    """Re-evaluate, export, plot and summarise; returns the summary. ``started``: the session's
    ``time.perf_counter()`` at its start (its wall time includes the re-evaluation);
    ``failed_workers``: this session's worker processes that died (``worker 1 exit code 1``),
    recorded in the summary."""
    unfinished = len(counted(study)) < cfg.trials  # timeout= ended the session early
    results = [] if unfinished else reevaluate(cfg, study)
    chosen = None if unfinished else _choose(cfg, study, results)
    exported: dict[str, Any] = {}
    if chosen is not None:
        trial, fresh = chosen
        path = export_path(cfg)
        if path is not None:  # export=null: no file
            write_text(tuned_yaml(cfg, study, trial, fresh), path)
        exported = {
            "trial": trial.number,
            "tuning_score": trial.value,
            "fresh_score": fresh,
            "path": str(path) if path else None,
            "settings": tuned_settings(cfg, trial),
        }
        # the platform's choice, in the study itself: Optuna's best_trial (and the dashboard's)
        # is the best tuning score, biased upwards by selection; this one won on fresh seeds
        study.set_user_attr("exported", {k: v for k, v in exported.items() if k != "settings"})
    plots = save_plots(study, cfg.out / "plots")
    summary = _summary(cfg, study, results, exported, plots, time.perf_counter() - started)
    summary["failed_workers"] = list(failed_workers or [])
    summary["finished"] = not unfinished  # else no re-evaluation and no export: rerun to resume
    write_json(summary, cfg.out / "tuning_summary.json")
    return summary


# --- re-evaluation on fresh seeds ---------------------------------------------------------------


def top_trials(cfg: TuneConfig, study: optuna.Study, k: int) -> list[FrozenTrial]:
    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    return sorted(complete, key=lambda t: t.value, reverse=cfg.direction == "maximize")[:k]


def baseline(study: optuna.Study) -> FrozenTrial | None:
    """The completed trial of the agent's defaults, if the study ran one."""
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        if t.user_attrs.get("baseline"):
            return t
    return None


def _fresh_run(train: TrainConfig, seeds: list[int]) -> dict[str, Any]:
    value, df = evaluate(train, seeds)
    return {"fresh_score": value, **outcome(df, train.env.facts(), seeds)}


def reevaluate(cfg: TuneConfig, study: optuna.Study) -> list[dict[str, Any]]:
    """The top trials trained on the fresh seeds for the same episodes (the tuning score of the
    best of many trials is biased upwards by selection; fresh seeds are not). Results are kept
    in the study, so a rerun of a finished study does not train them again."""
    seeds, episodes = cfg.fresh_seeds, cfg.train.episodes
    cache = dict(study.user_attrs.get("reevaluated", {}))
    top = top_trials(cfg, study, cfg.reevaluate.top)
    base = baseline(study)
    if top and base is not None and base.number not in {t.number for t in top}:
        top.append(base)  # the yardstick: do the winners beat the defaults on fresh seeds too?

    def cached(t: FrozenTrial) -> dict[str, Any] | None:
        hit = cache.get(str(t.number))
        return hit if hit and hit["fresh_seeds"] == seeds and hit["episodes"] == episodes else None

    todo = [t for t in top if cached(t) is None]
    jobs = [(with_agent(cfg.train, t.params), seeds) for t in todo]
    if todo:
        log.info(
            "re-evaluating trials %s on fresh seeds %d-%d, %d episodes each (%d at a time)",
            ", ".join(str(t.number) for t in todo),
            seeds[0],
            seeds[-1],
            episodes,
            min(cfg.workers, len(jobs)),
        )

    def record(t: FrozenTrial, run: dict[str, Any]) -> None:
        # stored as each one ends: a re-evaluation of hours stopped midway keeps what it finished
        cache[str(t.number)] = {**run, "fresh_seeds": seeds, "episodes": episodes}
        study.set_user_attr("reevaluated", cache)
        log.info(
            "trial %d: %.4g on tuning seeds, %.4g on fresh seeds (%d of %d at the goal)",
            t.number,
            t.value,
            run["fresh_score"],
            run["reached_goal"],
            len(seeds),
        )

    if cfg.workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(
            min(cfg.workers, len(jobs)), mp_context=get_context("spawn")
        ) as ex:
            for t, run in zip(todo, ex.map(_fresh_run, *zip(*jobs, strict=True)), strict=True):
                record(t, run)
    else:
        for t, job in zip(todo, jobs, strict=True):
            record(t, _fresh_run(*job))
    return [
        {
            "trial": t.number,
            "baseline": bool(t.user_attrs.get("baseline")),
            "tuning_score": t.value,
            **cached(t),
            "params": t.params,
        }
        for t in top
    ]


def _choose(
    cfg: TuneConfig, study: optuna.Study, results: list[dict[str, Any]]
) -> tuple[FrozenTrial, float | None] | None:
    """The trial to export: the best on fresh seeds (ties: the better tuning score), or the best
    tuning score when nothing was re-evaluated."""
    if results:
        sign = 1 if cfg.direction == "minimize" else -1
        best = min(results, key=lambda r: sign * r["fresh_score"])  # first of ties: tuning order
        return study.trials[best["trial"]], best["fresh_score"]
    top = top_trials(cfg, study, 1)
    return (top[0], None) if top else None


# --- the tuned config ---------------------------------------------------------------------------


def export_path(cfg: TuneConfig) -> Path | None:
    """``out``: ``<out>/<agent>-<world>.yaml``; a ``.yaml`` path; ``None``: nothing. Never the
    installed package: a study does not change anyone's defaults."""
    if cfg.export is None:
        return None
    if cfg.export == "out":
        return cfg.out / f"{cfg.train.agent.name}-{cfg.world}.yaml"
    return Path(cfg.export)


def tuned_settings(cfg: TuneConfig, trial: FrozenTrial) -> dict[str, Any]:
    """The agent settings that, on top of the defaults, give the trial's agent: the study's fixed
    settings and the trial's sampled ones, in the order of the agent's config class."""
    settings = {**cfg.fixed, **trial.params}
    fields = dataclasses.fields(type(cfg.train.agent))
    return {f.name: settings[f.name] for f in fields if f.name in settings}


def tuned_yaml(
    cfg: TuneConfig, study: optuna.Study, trial: FrozenTrial, fresh: float | None
) -> str:
    """The exported file: where it belongs (``tuned_for``), where it came from (``provenance``)
    and the agent settings (``nfac/tuned.py`` reads it). No absolute path: the file travels."""
    p = provenance()
    v = p["versions"]
    sense = "lower is better" if cfg.direction == "minimize" else "higher is better"
    task = f" env.id={cfg.train.env.id}" if cfg.train.env.id else ""
    lines = [
        f"# {cfg.train.agent.name} on {cfg.world} (preset={cfg.train.preset}), tuned by "
        f"nfac-tune ({datetime.now().astimezone().isoformat(timespec='seconds')}).",
        f"# score: {OBJECTIVE}, {sense}.",
        f"# versions: nfac-platform {v.get('nfac-platform')}, optuna {v.get('optuna')}, "
        f"torch {v.get('torch')}, mujoco {v.get('mujoco')}, python {v.get('python')}; "
        f"git {p['git_commit'] or 'unknown'}{' (dirty)' if p['git_dirty'] else ''}.",
        f"# use: nfac-train env={cfg.world}{task} agent={cfg.train.agent.name} "
        f"preset={cfg.train.preset} tuned=<this file> (its agent settings replace the "
        "defaults; the manifest records the file's hash).",
    ]
    if cfg.fixed:
        lines.append(f"# held fixed during the study: {', '.join(sorted(cfg.fixed))}.")
    if trial.user_attrs.get("baseline"):
        lines.append(
            "# the baseline trial (the defaults) won: nothing tried beat it on fresh seeds."
        )
    seeds, fresh_seeds = cfg.seeds, cfg.fresh_seeds
    content = {
        "tuned_for": {"agent": cfg.train.agent.name, "env": cfg.world, "preset": cfg.train.preset},
        "provenance": {
            "study": study.study_name,
            "storage": _portable(storage_text(cfg.storage, cfg.out)),
            "trial": trial.number,
            "trials": len(counted(study)),
            "baseline": bool(trial.user_attrs.get("baseline")),
            "episodes": cfg.train.episodes,
            "tuning_score": trial.value,
            "tuning_seeds": [seeds[0], seeds[-1]],
            "fresh_score": fresh,
            "fresh_seeds": [fresh_seeds[0], fresh_seeds[-1]] if fresh is not None else None,
        },
        "agent": tuned_settings(cfg, trial),
    }
    body = yaml.safe_dump(content, sort_keys=False, default_flow_style=None, width=100)
    return "\n".join(lines) + "\n" + body


def _portable(storage: str) -> str:
    """A storage as a file can carry it: a journal or SQLite file's path relative to the working
    directory when it lies below it (the repository's studies/), else its name alone; an RDB
    server's URL as it is (without password)."""
    for scheme in ("journal:", "sqlite:///"):
        if storage.startswith(scheme):
            path = Path(storage.removeprefix(scheme))
            try:
                return scheme + str(path.relative_to(Path.cwd()))
            except ValueError:
                return scheme + path.name
    return storage


# --- plots and summary --------------------------------------------------------------------------


def save_plots(study: optuna.Study, folder: Path) -> dict[str, str]:
    """Optuna's matplotlib plots as PNG files; a plot that cannot be drawn yet (e.g. importances
    from fewer than two completed trials) is skipped with its reason."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.visualization import matplotlib as plots

    folder.mkdir(parents=True, exist_ok=True)
    done: dict[str, str] = {}
    for name in PLOTS:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ax = getattr(plots, f"plot_{name}")(study)
            fig = ax.figure
            fig.savefig(folder / f"{name}.png", dpi=110, bbox_inches="tight")
            plt.close(fig)
            done[name] = f"plots/{name}.png"
        except Exception as e:
            plt.close("all")
            done[name] = f"skipped: {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
    return done


def importances(study: optuna.Study) -> dict[str, float] | str:
    """Optuna's default (PED-ANOVA) parameter importances over the completed trials."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return {
                k: round(v, 4) for k, v in optuna.importance.get_param_importances(study).items()
            }
    except Exception as e:
        return f"not available: {type(e).__name__}: {e}"


def _summary(
    cfg: TuneConfig,
    study: optuna.Study,
    results: list[dict[str, Any]],
    exported: dict[str, Any],
    plots: dict[str, str],
    seconds: float,
) -> dict[str, Any]:
    trials = study.get_trials(deepcopy=False)
    real = counted(study)

    def n(state: TrialState) -> int:
        return sum(t.state == state for t in real)

    durations = [t.duration.total_seconds() for t in real if t.duration is not None]
    best = top_trials(cfg, study, 1)
    p = provenance()
    r = cfg.reevaluate
    sense = "minimised" if cfg.direction == "minimize" else "maximised"
    return {
        "study": study.study_name,
        "agent": cfg.train.agent.name,
        "env": cfg.world,
        "storage": storage_text(cfg.storage, cfg.out),
        "out": str(cfg.out),
        "objective": f"{OBJECTIVE} (Figure 2), episodes 1-{cfg.train.episodes}; {sense}",
        "tuning_seeds": cfg.seeds,
        "episodes": cfg.train.episodes,
        "fresh_seeds": cfg.fresh_seeds,
        "space": cfg.space.source,
        "fixed": cfg.fixed,
        "sampler": f"TPE, {cfg.sampler.startup_trials} random start-up trials",
        "pruner": (
            f"median: after {cfg.pruner.startup_trials} completed trials, from episode "
            f"{cfg.pruner.warmup_episodes}, reports every {cfg.report_every} episodes"
            if cfg.pruner.name == "median"
            else "none"
        ),
        "trials": {
            "budget": cfg.trials,
            "complete": n(TrialState.COMPLETE),
            "pruned": n(TrialState.PRUNED),
            "failed": n(TrialState.FAIL),
            "running": n(TrialState.RUNNING),
            "void": sum(VOID in t.user_attrs for t in trials),  # interrupted or over the budget
            "queued": sum(t.state == TrialState.WAITING for t in trials),
            "with_diverged_seeds": sum(bool(t.user_attrs.get("diverged_seeds")) for t in real),
        },
        "wall_time_s": {"session": round(seconds, 1), "trials": round(sum(durations), 1)},
        "best_trial": (
            {"number": best[0].number, "score": best[0].value, "params": best[0].params}
            if best
            else None
        ),
        "baseline": next(
            (
                {k: res[k] for k in ("trial", "tuning_score", "fresh_score")}
                for res in results
                if res["baseline"]
            ),
            None,
        ),
        "reevaluated": [
            {k: v for k, v in res.items() if k not in ("fresh_seeds", "params")} for res in results
        ],
        "reevaluate": (
            f"top {r.top} trials and the baseline (the defaults) on seeds "
            f"{r.seed}-{r.seed + r.population - 1}"
        ),
        "exported": exported,
        "importances": importances(study),
        "failures": {
            str(t.number): t.user_attrs.get("error", t.user_attrs.get(VOID, "?"))
            for t in trials
            if t.state == TrialState.FAIL
        },
        "plots": plots,
        "versions": p["versions"],
        "git_commit": p["git_commit"],
    }
