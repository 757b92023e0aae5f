"""The study in its storage: opened (created, or resumed if its setup matches), its budget (the
trials that count), and the recovery of trials whose worker died (docs/tuning.md)."""

from __future__ import annotations

import dataclasses
import json
import os
import socket
from pathlib import Path

import numpy as np
import optuna
from optuna.trial import TrialState

from nfac.store.results import config_changes
from nfac.tune.config import TuneConfig, TuneError, storage_text, storage_url

FINISHED = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)
VOID = "void"  # user attr of a FAIL trial that does not count (interrupted, or over the budget)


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
    elif changed := [d for d in config_changes(stored, setup) if not _added_since(stored, cfg, d)]:
        key, was, now = changed[0]
        raise TuneError(
            f"study {cfg.study!r} in {storage_text(cfg.storage, cfg.out)} was made with "
            f"{key}={json.dumps(was)} (this run: {json.dumps(now)}): rerun with its settings, "
            "or name a new study"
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


def _added_since(stored: dict, cfg: TuneConfig, difference: tuple[str, object, object]) -> bool:
    """Whether a difference is only a setting the platform gained after the study was made,
    at its default (which is what trained then: e.g. ``env.id``, new with Gymnasium tasks)."""
    key, _, now = difference
    section, _, name = key.partition(".")
    if section not in ("agent", "env") or "." in name or name in stored.get(section, {}):
        return False
    settings = cfg.train.agent if section == "agent" else cfg.train.env
    field = {f.name: f for f in dataclasses.fields(settings)}.get(name)
    return field is not None and field.default is not dataclasses.MISSING and now == field.default


def counted(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The trials that count against the budget: started (running or finished), not void.
    Queued (waiting) trials count once a worker takes them."""
    return [
        t
        for t in study.get_trials(deepcopy=False)
        if t.state != TrialState.WAITING and VOID not in t.user_attrs
    ]


def void(study: optuna.Study, trial: optuna.Trial, reason: str, retry: bool) -> None:
    """Mark ``trial`` failed and not counted; ``retry``: queue its parameters to go first."""
    trial.set_user_attr(VOID, reason)
    study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
    if retry and trial.params:
        study.enqueue_trial(trial.params, user_attrs={"retry_of": trial.number})


def machine() -> dict[str, str]:
    """Who runs a trial, beside its pid: the host and its boot (a restarted or another machine
    reuses pids and, in containers, host names)."""
    try:
        boot = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:  # not Linux: the host name alone
        boot = ""
    return {"host": socket.gethostname(), "boot": boot}


def fail_interrupted(study: optuna.Study, journal: bool = False) -> int:
    """Void the running trials whose worker is gone; their parameters are tried again first.
    Returns how many.

    Gone: a worker of this machine's current boot whose pid is not alive, or of an earlier boot
    of it; and, in a ``journal`` file, a worker of any other machine. A journal file serves the
    workers of one machine (several machines share an RDB server): one that holds another
    machine's running trials is a copy brought here (a study committed with the repository and
    resumed on a fresh clone), and nobody will finish them."""
    here, n = machine(), 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        attrs, pid = t.user_attrs, t.user_attrs.get("pid")
        same_host = attrs.get("host") == here["host"]
        same_boot = same_host and attrs.get("boot", here["boot"]) == here["boot"]
        if pid is None:
            continue
        if same_boot and _alive(pid):
            continue
        if not same_host and not journal:
            continue  # another machine's worker on a shared server: it may be running
        why = "gone" if same_boot else "of an earlier boot" if same_host else "on another machine"
        trial = optuna.trial.Trial(study, t._trial_id)
        void(study, trial, f"interrupted: worker pid {pid} {why}", retry=True)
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
