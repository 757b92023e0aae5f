"""The study's workers: each asks for a trial, trains and scores it (reporting to the pruner),
and tells the result, until the budget is used; in this process or in spawned processes that
share the storage. ``watch`` is the bar that follows them all through the storage."""

from __future__ import annotations

import logging
import multiprocessing
import os
import sys
import time
import traceback

import optuna
import pandas as pd
from optuna.trial import TrialState

from nfac.engine.fit import warm_up
from nfac.engine.threads import limit_threads
from nfac.progress import PolledBar
from nfac.tune.config import TuneConfig
from nfac.tune.objective import cpu_per_episode, evaluate, outcome, score, with_agent
from nfac.tune.study import FINISHED, counted, machine, open_storage, open_study, void

log = logging.getLogger("nfac.tune")


def objective(cfg: TuneConfig, trial: optuna.Trial) -> float:
    """A trial's score: its sampled settings trained on the tuning seeds, reported at each
    milestone (the pruner may stop it there), and stopped wherever it costs more CPU per
    agent-episode than the study's cap (``pruner.max_cpu_per_episode``)."""
    train = with_agent(cfg.train, cfg.space.suggest(trial))
    facts, cap = cfg.train.env.facts(), cfg.pruner.max_cpu_per_episode

    def report(value: float, episode: int, df: pd.DataFrame) -> None:
        for key, item in outcome(df, facts, cfg.seeds).items():
            trial.set_user_attr(key, item)
        trial.report(value, episode)
        if episode < cfg.train.episodes and trial.should_prune():
            raise optuna.TrialPruned(f"score {value:g} at episode {episode}")

    def check(episode: int, df: pd.DataFrame) -> None:
        rate = cpu_per_episode(df)
        if cap is None or rate <= cap or episode >= cfg.train.episodes:
            return
        for key, item in outcome(df, facts, cfg.seeds).items():
            trial.set_user_attr(key, item)
        reason = f"{rate:.3g} CPU-s per agent-episode at episode {episode}, over the cap {cap:g}"
        trial.set_user_attr("over_cap", reason)
        trial.report(score(df, facts, episode, cfg.seeds), episode)  # TPE ranks it by its depth
        raise optuna.TrialPruned(reason)

    every = cfg.pruner.checks_every if cap is not None else 0
    return evaluate(train, cfg.seeds, cfg.milestones, report, check, every)[0]


def run_worker(cfg: TuneConfig, worker: int = 0, deadline: float | None = None) -> int:
    """Ask, evaluate and tell trials until the study's budget is used, or (``deadline``, a
    ``time.time()``) until the session's time is up; returns how many ran."""
    study = open_study(cfg, worker)
    warm_up()  # compiled (or loaded) before any trial's CPU counts (pruner.max_cpu_per_episode)
    ran = 0
    while len(counted(study)) < cfg.trials and (deadline is None or time.time() < deadline):
        trial = study.ask()
        ahead = sum(1 for t in counted(study) if t.number < trial.number)
        if ahead >= cfg.trials:  # another worker took the last slot between check and ask
            void(study, trial, "over the budget: another worker took the last slot", retry=False)
            break
        tags = {"worker": worker, **machine(), "pid": os.getpid()}
        for key, value in tags.items():  # who runs it: a dead worker's trial can be recovered
            trial.set_user_attr(key, value)
        started = time.perf_counter()
        try:
            value = objective(cfg, trial)
        except optuna.TrialPruned:
            trial.set_user_attr("seconds", time.perf_counter() - started)
            study.tell(trial, state=TrialState.PRUNED)
        except KeyboardInterrupt:
            void(study, trial, "interrupted", retry=True)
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


def _worker_process(cfg: TuneConfig, worker: int, deadline: float | None) -> None:
    """A spawned worker: one thread (workers share the cores), one-line errors."""
    limit_threads()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        run_worker(cfg, worker, deadline)
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as e:
        print(f"nfac-tune: worker {worker}: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)


def run_workers(cfg: TuneConfig) -> list[str]:
    """Run the study's trials: in this process, or in ``cfg.workers`` spawned processes.
    Returns the workers that failed (``worker 1 exit code 1``); each said why on stderr."""
    deadline = None if cfg.timeout is None else time.time() + cfg.timeout
    if cfg.workers == 1:
        run_worker(cfg, 0, deadline)
        return []
    ctx = multiprocessing.get_context("spawn")  # no forked torch/MuJoCo state
    procs = [
        ctx.Process(target=_worker_process, args=(cfg, i, deadline)) for i in range(cfg.workers)
    ]
    for p in procs:
        p.start()
    try:
        for p in procs:
            p.join()
    except KeyboardInterrupt:
        for p in procs:  # they got the same Ctrl-C: let them void their trials and stop
            p.join(timeout=30)
        raise
    return [f"worker {i} exit code {p.exitcode}" for i, p in enumerate(procs) if p.exitcode]


def watch(cfg: TuneConfig, every: float = 2.0) -> PolledBar:
    """A bar of the study's finished trials, read from the storage every ``every`` seconds (so
    it counts every worker's trials, in any process); a failed trial is logged once."""
    study: optuna.Study | None = None  # loaded at the first poll: never when the bar is off
    told: set[int] = set()

    def poll() -> tuple[int, str]:
        nonlocal study
        if study is None:
            storage = open_storage(cfg.storage, cfg.out, cfg.storage_timeout)
            study = optuna.load_study(study_name=cfg.study, storage=storage)
        trials = counted(study)
        done = [t for t in trials if t.state in FINISHED]
        for t in done:
            if t.state == TrialState.FAIL and t.number not in told:
                told.add(t.number)
                log.warning("trial %d failed: %s", t.number, t.user_attrs.get("error", "?"))
        complete = [t for t in done if t.state == TrialState.COMPLETE]
        parts = [f"{sum(t.state == TrialState.RUNNING for t in trials)} running"]
        parts.append(f"{sum(t.state == TrialState.PRUNED for t in done)} pruned")
        if complete:
            best = (min if cfg.direction == "minimize" else max)(complete, key=_value)
            parts.insert(0, f"best {best.value:.4g} (#{best.number})")
        return len(done), ", ".join(parts)

    # a bar on a terminal; piped or under SLURM, a log line a minute (nfac.progress)
    desc = f"{cfg.study}: {cfg.train.agent.name} on {cfg.world}"
    return PolledBar(cfg.trials, desc, poll, cfg.progress, log, every, "trial", "trials")


def _value(t: optuna.trial.FrozenTrial) -> float:
    return float(t.value)
