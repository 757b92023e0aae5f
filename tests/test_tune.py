"""``nfac-tune`` on real storages (SQLite, a journal shared by worker processes, a PostgreSQL
server), with real (tiny) population runs: scores, pruning, failures, budget, resume, export."""

import contextlib
import json
import os
import subprocess
import sys
import uuid
import warnings
from pathlib import Path

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf
from optuna.trial import TrialState

import nfac.cli.tune  # noqa: F401  (registers conf/tune.yaml's root schema)
from nfac.cli.train import compose_train
from nfac.config import ConfigError
from nfac.tune import (
    VOID,
    TuneError,
    counted,
    fail_interrupted,
    open_study,
    run_worker,
    score,
    tune,
    tune_config,
    with_agent,
)
from nfac.tune.space import SpaceError, load_space, parse_space

TUNE = [sys.executable, "-c", "from nfac.cli.tune import main; main()"]
# CACLA on Cartpole is the cheap pair. alpha_critic 1e6 makes every critic blow up in episode 2;
# gamma 1.5 is outside the space (enqueued by hand) and invalid: the trial fails.
SPACE = {
    "gamma": {"type": "float", "low": 0.9, "high": 0.999},
    "alpha_critic": {"type": "float", "low": 1.0e-3, "high": 1.0e6, "log": True},
    "variance": {"type": "categorical", "choices": [False, True]},
}
GOOD = {"gamma": 0.99, "alpha_critic": 0.01, "variance": False}
DIVERGES = {**GOOD, "alpha_critic": 1.0e6}
INVALID = {**GOOD, "gamma": 1.5}


@pytest.fixture(autouse=True)
def _quiet():
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # overflow in the diverging critic, Optuna's notes
        yield


def config(tmp_path: Path, *overrides: str, space: dict | None = SPACE, name: str = "t"):
    """A study config composed as the CLI does (conf/tune.yaml), with tiny settings."""
    path = tmp_path / "space.yaml"
    path.write_text(yaml.safe_dump(space))
    args = [
        "agent=cacla",
        "env=cartpole",
        f"study={name}",
        f"space={path}",
        f"out={tmp_path / 'tune'}",
        f"export={tmp_path / 'conf' / 'tuned' / 'cacla-cartpole.yaml'}",
        "population=2",
        "episodes=6",
        "report_every=2",
        "trials=5",
        "pruner.startup_trials=2",
        "pruner.warmup_episodes=0",
        "reevaluate.top=2",
        "reevaluate.population=2",
        "progress=false",
        "baseline=false",
        *overrides,
    ]
    with initialize_config_module("conf", version_base="1.3"):
        plain = OmegaConf.to_container(compose("tune", overrides=args), resolve=True)
    fixed = [a.split("=")[0].removeprefix("agent.") for a in overrides if a.startswith("agent.")]
    return tune_config(plain, fixed)


# --- search spaces ------------------------------------------------------------------------------


@pytest.mark.parametrize("agent", ["nfac", "cacla"])
@pytest.mark.parametrize("world", ["acrobot", "cartpole"])
def test_shipped_spaces_cover_the_papers_meta_parameters(agent, world):
    names = {p.name for p in load_space(f"{agent}-{world}").params}
    assert {"gamma", "decision_each", "discount", "critic_hidden"} <= names
    assert ("sigma" in names) == (world == "cartpole")  # the world's exploration, its noise
    assert ("epsilon" in names) == (world == "acrobot")
    # the switches the ablation found within noise are held at the preset, not tuned
    assert not {"rprop", "fann_convergence", "persist_actor_rprop", "clip_derivative"} & names
    if agent == "nfac":
        assert {
            "actor_on_nonpositive",
            "critic_from_scratch",
            "actor_epochs",
            "critic_epochs",
        } <= names
        assert {"actor_tolerance", "critic_tolerance"} <= names
    else:
        assert {"alpha_actor", "alpha_critic", "variance"} <= names


@pytest.mark.parametrize("preset", ["default", "original"])
@pytest.mark.parametrize("agent", ["nfac", "cacla"])
@pytest.mark.parametrize("world", ["acrobot", "cartpole"])
def test_each_presets_defaults_lie_inside_the_shipped_space(agent, world, preset):
    """The baseline trial runs the preset's values: each must be one the space can sample."""
    train, _ = compose_train([f"agent={agent}", f"env={world}", f"preset={preset}"])
    for p in load_space(f"{agent}-{world}").params:
        value = getattr(train.agent, p.name)
        if p.kind == "categorical":
            assert value in p.choices, (p.name, value)
        else:
            assert p.low <= value <= p.high, (p.name, value, p.low, p.high)


@pytest.mark.parametrize(
    "spec,message",
    [
        ({"gamma": {"type": "uniform", "low": 0.9, "high": 0.99}}, "unknown type 'uniform'"),
        ({"gamma": {"type": "float", "low": 0.99, "high": 0.9}}, "low (0.99) must be below high"),
        ({"gamma": {"type": "float", "low": 0.9, "high": 0.9}}, "must be below high"),
        (
            {"sigma": {"type": "float", "low": 0.0, "high": 1.0, "log": True}},
            "log scale needs low > 0",
        ),
        (
            {"alpha": {"type": "float", "low": 0.1, "high": 1.0}},
            "alpha: not a tunable agent setting",
        ),
        ({"name": {"type": "categorical", "choices": ["nfac"]}}, "not a tunable agent setting"),
        ({"gamma": {"type": "float", "low": 0.9, "high": 1.5}}, "invalid agent.gamma=1.5"),
        ({"critic_hidden": {"type": "int", "low": 5, "high": 50.5}}, "high must be an integer"),
        ({"critic_hidden": {"type": "float", "low": 5, "high": 50}}, "must be an integer"),
        (
            {"critic_hidden": {"type": "int", "low": 5, "high": 50, "step": 0}},
            "step must be a positive",
        ),
        ({"gamma": {"type": "float", "low": 0.9, "high": 0.99, "stp": 0.01}}, "unknown key 'stp'"),
        ({"variance": {"type": "categorical", "choices": []}}, "choices must be a non-empty list"),
        ({"variance": {"type": "categorical", "choices": ["yes"]}}, "invalid agent.variance='yes'"),
        ({"gamma": 0.99}, "gamma: must be a mapping"),
        ([1, 2], "must be a non-empty mapping"),
    ],
)
def test_a_malformed_space_is_a_one_line_error(spec, message):
    with pytest.raises(SpaceError) as e:
        parse_space(spec, "bad.yaml")
    text = str(e.value)
    assert "\n" not in text and message in text and text.startswith("search space bad.yaml")


def test_nfac_tune_reports_a_malformed_space_in_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("gamma: {type: float, low: 0.9, high: 0.99, log: sometimes}\n")
    proc = subprocess.run(
        [*TUNE, f"space={bad}", f"out={tmp_path / 'out'}"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert lines[0] == f"nfac-tune: error: search space {bad}: gamma: log must be true or false"
    assert not (tmp_path / "out" / "study.db").exists()
    with pytest.raises(SpaceError, match="no search space 'nope' in .*; known: cacla-acrobot"):
        load_space("nope")


def test_nfac_tune_exits_1_when_a_worker_process_died(tmp_path):
    fake = (  # the study ran, but worker 1 died: the summary says so, the exit code too
        "import nfac.cli.tune as command; command.tune = lambda cfg: {'study': 's', "
        "'trials': {'complete': 0, 'pruned': 0, 'failed': 0, 'budget': 1}, 'best_trial': None, "
        "'failed_workers': ['worker 1 exit code -9'], 'finished': True}; command.main()"
    )
    proc = subprocess.run(
        [sys.executable, "-c", fake, f"out={tmp_path / 'out'}", "progress=false"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "nfac-tune: worker 1 exit code -9; rerun the same command to resume"
    ]


# --- the score ----------------------------------------------------------------------------------


def frame(best: dict[int, list[int]], diverged: dict[int, int] | None = None) -> pd.DataFrame:
    rows = []
    for seed, values in best.items():
        for episode, value in enumerate(values, 1):
            stop = (diverged or {}).get(seed)
            rows.append(
                {"seed": seed, "episode": episode, "best": value, "diverged": stop == episode}
            )
    return pd.DataFrame(rows)


def quartile_mean(*values: float) -> float:
    """Mean of the linear quartiles and median of three values: (a + 4b + c) / 6, sorted."""
    a, b, c = sorted(values)
    return (a + 4 * b + c) / 6


def test_score_is_the_area_under_figure_2s_curves_and_divergence_counts_as_failure():
    df = frame({0: [500, 300, 200], 1: [500, 500, 400], 2: [500, 400, 100]})
    episodes = [
        quartile_mean(500, 500, 500),
        quartile_mean(300, 500, 400),
        quartile_mean(200, 400, 100),
    ]
    assert score(df, "acrobot", 3, [0, 1, 2]) == pytest.approx(np.mean(episodes))
    assert score(df, "acrobot", 2, [0, 1, 2]) == pytest.approx(np.mean(episodes[:2]))  # a milestone
    # seed 2 diverged in episode 2: it counts as 500 steps (not reached) from episode 3 on
    dead = frame({0: [500, 300, 200], 1: [500, 500, 400], 2: [500, 100]}, diverged={2: 2})
    expected = [500, quartile_mean(300, 500, 100), quartile_mean(200, 400, 500)]
    assert score(dead, "acrobot", 3, [0, 1, 2]) == pytest.approx(np.mean(expected))
    # Cartpole: higher is better, a diverged seed counts as 0 steps held
    pole = frame({0: [20, 40, 500], 1: [30, 30], 2: [10, 60, 60]}, diverged={1: 2})
    expected = [quartile_mean(20, 30, 10), quartile_mean(40, 30, 60), quartile_mean(500, 0, 60)]
    assert score(pole, "cartpole", 3, [0, 1, 2]) == pytest.approx(np.mean(expected))
    # one seed of four at the goal: the median is still 500, the score already moves
    first = frame({0: [100], 1: [500], 2: [500], 3: [500]})
    assert score(first, "acrobot", 1, [0, 1, 2, 3]) == pytest.approx((400 + 500 + 500) / 3)


# --- studies on real storages -------------------------------------------------------------------


def test_a_small_sqlite_study_prunes_records_failures_exports_and_plots(tmp_path):
    cfg = config(tmp_path)
    study = open_study(cfg)
    for params in (GOOD, GOOD, DIVERGES, INVALID):
        study.enqueue_trial(params)
    summary = tune(cfg)

    trials = optuna.load_study(study_name="t", storage=f"sqlite:///{cfg.out}/study.db").trials
    assert [t.state for t in trials[:4]] == [
        TrialState.COMPLETE,
        TrialState.COMPLETE,
        TrialState.PRUNED,  # its agents diverged: worse than the median at episode 2
        TrialState.FAIL,
    ]
    assert len(trials) == 5 and trials[4].state in (TrialState.COMPLETE, TrialState.PRUNED)
    good, twin, diverged, failed = trials[:4]
    assert good.value == twin.value  # common random numbers: same settings, same seeds, same score
    assert (
        good.intermediate_values.keys() == {2, 4, 6} and good.value == good.intermediate_values[6]
    )
    assert good.user_attrs["final_best"] and good.user_attrs["diverged_seeds"] == []
    assert diverged.intermediate_values.keys() == {2} and diverged.user_attrs["diverged_seeds"] == [
        0,
        1,
    ]
    assert (
        "invalid agent.gamma=1.5" in failed.user_attrs["error"]
        and "\n" not in failed.user_attrs["error"]
    )

    counts = summary["trials"]
    assert (counts["budget"], counts["failed"], counts["void"], counts["running"]) == (5, 1, 0, 0)
    assert counts["with_diverged_seeds"] >= 1
    assert summary["tuning_seeds"] == [0, 1] and summary["fresh_seeds"] == [1000, 1001]
    complete = sorted(
        (t for t in trials if t.value is not None and t.state == TrialState.COMPLETE),
        key=lambda t: -t.value,
    )
    assert [r["trial"] for r in summary["reevaluated"]] == [t.number for t in complete[:2]]
    assert summary["exported"]["trial"] in [t.number for t in complete[:2]]
    on_disk = json.loads((cfg.out / "tuning_summary.json").read_text())
    assert on_disk["exported"]["trial"] == summary["exported"]["trial"]
    for name in ("optimization_history", "param_importances", "parallel_coordinate"):
        assert (cfg.out / "plots" / f"{name}.png").stat().st_size > 1000, summary["plots"]
    assert Path(cfg.export).is_file()
    assert not (cfg.out / "cacla-cartpole.yaml").exists()  # one file, where export= says


def test_the_exported_config_composes_to_its_trials_agent(tmp_path):
    cfg = config(tmp_path, "agent.critic_hidden=7")  # held fixed: dropped from the space
    assert "critic_hidden" not in {p.name for p in cfg.space.params}
    study = open_study(cfg)
    study.enqueue_trial({"gamma": 0.95, "alpha_critic": 0.0123456789, "variance": True})
    cfg.trials, cfg.reevaluate.top = 1, 1
    summary = tune(cfg)
    trial = study.trials[summary["exported"]["trial"]]

    text = Path(cfg.export).read_text()
    content = yaml.safe_load(text)
    assert content["tuned_for"] == {"agent": "cacla", "env": "cartpole", "preset": "default"}
    made = content["provenance"]
    assert (made["study"], made["trial"], made["trials"]) == ("t", 0, 1)
    assert made["tuning_score"] == trial.value and made["tuning_seeds"] == [0, 1]
    assert made["fresh_score"] == summary["exported"]["fresh_score"]
    assert made["fresh_seeds"] == [1000, 1001] and made["episodes"] == 6
    assert str(tmp_path) not in text  # no absolute path: the file travels with a repository
    assert "optuna 5" in text and "git " in text
    assert "held fixed during the study: critic_hidden" in text
    # the platform's choice is in the study too, beside Optuna's selection-biased best_trial
    chosen = study.user_attrs["exported"]
    assert chosen["trial"] == trial.number and chosen["fresh_score"] == made["fresh_score"]
    # nfac-train composes it over agent/cacla.yaml only when asked (tuned=<file>)
    train, _ = compose_train(["agent=cacla", "env=cartpole", f"tuned={cfg.export}"])
    assert train.agent == with_agent(cfg.train, trial.params).agent
    assert compose_train(["agent=cacla", "env=cartpole"])[0].agent != train.agent
    assert train.agent.critic_hidden == 7 and train.agent.alpha_critic == 0.0123456789
    assert train.agent.variance is True


def test_a_rerun_resumes_the_study_and_a_changed_one_is_refused(tmp_path):
    cfg = config(tmp_path, "trials=3", "reevaluate.top=1", "baseline=true")
    tune(cfg)
    storage = f"sqlite:///{cfg.out}/study.db"
    before = optuna.load_study(study_name="t", storage=storage)
    defaults = cfg.train.agent  # CaclaConfig's defaults: the baseline trial comes first
    assert before.trials[0].user_attrs["baseline"] is True
    assert before.trials[0].params == {k: getattr(defaults, k) for k in SPACE}
    first = [(t.number, t.params, t.state, t.value) for t in before.trials]
    reevaluated = before.user_attrs["reevaluated"]

    tune(config(tmp_path, "trials=5", "reevaluate.top=1"))
    after = optuna.load_study(study_name="t", storage=storage)
    assert len(after.trials) == 5
    assert [(t.number, t.params, t.state, t.value) for t in after.trials[:3]] == first
    # a trial re-evaluated in the first session (the baseline always is) is not run again
    again = after.user_attrs["reevaluated"]
    assert "0" in reevaluated
    assert all(again[k] == v for k, v in reevaluated.items() if k in again) and "0" in again

    with pytest.raises(TuneError, match=r"was made with episodes=6 \(this run: 8\)"):
        tune(config(tmp_path, "trials=6", "episodes=8"))


def test_a_study_made_before_a_setting_existed_resumes_while_it_holds_its_default(tmp_path):
    # a study whose setup predates a setting (env.id came with Gymnasium tasks) resumes at the
    # setting's default, the behaviour it was made with; at any other value it is refused
    cfg = config(tmp_path)
    study = open_study(cfg)
    older = study.user_attrs["setup"]
    del older["env"]["id"], older["agent"]["time_input"]
    study.set_user_attr("setup", older)
    assert len(open_study(config(tmp_path)).trials) == len(study.trials)  # resumed, nothing added
    with pytest.raises(TuneError, match=r"was made with agent.time_input=null \(this run: true\)"):
        open_study(config(tmp_path, "agent.time_input=true"))


def test_a_stopped_reevaluation_keeps_the_trials_it_finished(tmp_path, monkeypatch):
    from nfac.tune import export

    cfg = config(tmp_path, "trials=3", "reevaluate.top=2", "baseline=true", "workers=1")
    study = open_study(cfg)
    run_worker(cfg)  # the three trials, then a re-evaluation that stops in its second trial
    real, calls = export._fresh_run, []

    def stopped_in_the_second(*job):
        calls.append(job)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*job)

    monkeypatch.setattr(export, "_fresh_run", stopped_in_the_second)
    with pytest.raises(KeyboardInterrupt):
        export.reevaluate(cfg, study)
    kept = optuna.load_study(study_name="t", storage=f"sqlite:///{cfg.out}/study.db")
    assert len(kept.user_attrs["reevaluated"]) == 1  # the first is stored, not run again
    monkeypatch.setattr(export, "_fresh_run", real)
    done = export.reevaluate(cfg, kept)
    assert len(done) >= 2 and all(r["fresh_score"] is not None for r in done)


def test_interrupted_trials_are_void_and_retried_first(tmp_path):
    cfg = config(tmp_path)
    study = open_study(cfg)
    trial = study.ask()
    cfg.space.suggest(trial)
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    trial.set_user_attr("host", os.uname().nodename)
    trial.set_user_attr("pid", gone.pid)
    assert fail_interrupted(study) == 1
    frozen = study.trials
    assert frozen[0].state == TrialState.FAIL and VOID in frozen[0].user_attrs
    assert frozen[1].state == TrialState.WAITING
    assert counted(study) == []  # the void trial does not use the budget; the retry will
    retry = study.ask()  # the next trial any worker takes
    assert cfg.space.suggest(retry) == frozen[0].params and retry.number == 1


def _running(study, cfg, **tags):
    trial = study.ask()
    cfg.space.suggest(trial)
    for key, value in tags.items():
        trial.set_user_attr(key, value)
    return trial.number


def test_a_journal_brought_from_another_machine_gives_back_its_running_trials(tmp_path):
    """A journal committed mid-study and resumed on a fresh clone: the other machine's running
    trials will never finish there, so they are void and retried; on a server shared by several
    machines (here SQLite standing in for one) they are left alone."""
    here = os.uname().nodename
    boot = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    for storage, journal in (("journal", True), ("sqlite", False)):
        (tmp_path / storage).mkdir()
        cfg = config(tmp_path / storage, f"storage={storage}")
        study = open_study(cfg)
        alive = _running(study, cfg, host=here, boot=boot, pid=os.getpid())
        old_boot = _running(study, cfg, host=here, boot="an-earlier-boot", pid=os.getpid())
        elsewhere = _running(study, cfg, host="another-machine", boot="b", pid=os.getpid())
        voided = {old_boot, elsewhere} if journal else {old_boot}
        assert fail_interrupted(study, journal=journal) == len(voided)
        states = {t.number: t.state for t in study.trials}
        assert {n for n in (alive, old_boot, elsewhere) if states[n] == TrialState.FAIL} == voided
        assert states[alive] == TrialState.RUNNING
        reasons = {t.user_attrs.get(VOID) for t in study.trials if t.number in voided}
        assert "interrupted: worker pid" in " ".join(reasons)
        assert sum(t.state == TrialState.WAITING for t in study.trials) == len(voided)  # retried


def test_timeout_ends_the_session_early_and_exports_nothing_until_the_budget_is_used(tmp_path):
    cfg = config(tmp_path, "trials=50", "timeout=0.001")
    summary = tune(cfg)
    assert summary["finished"] is False and summary["exported"] == {}
    assert summary["trials"]["complete"] + summary["trials"]["pruned"] < 50
    assert not Path(cfg.export).exists()
    done = len(counted(open_study(cfg)))
    summary = tune(config(tmp_path, f"trials={done + 1}"))  # the rerun resumes to the budget
    assert summary["finished"] is True and Path(cfg.export).is_file()
    assert len(counted(open_study(cfg))) == done + 1


def test_a_worker_never_exceeds_the_budget(tmp_path):
    cfg = config(tmp_path, "trials=2")
    study = open_study(cfg)
    other = study.ask()  # another worker's running trial counts
    cfg.space.suggest(other)
    assert run_worker(cfg) == 1
    assert run_worker(cfg) == 0
    assert len(study.trials) == 2


def _two_workers(tmp_path, storage: str, name: str = "t"):
    """Two worker processes share one study. What the budget promises, however the two are
    scheduled: exactly ``trials`` trials count, each ran once in a worker process and finished,
    and a trial a worker asked for after the last slot was taken (a race the loser can lose at
    any trial) is void, failed and never run. Which worker ran which trial is the scheduler's
    business, not the promise: one worker may take them all while the other is starting."""
    cfg = config(
        tmp_path,
        "workers=2",
        f"storage={storage}",
        "trials=4",
        "episodes=12",
        "reevaluate.top=1",
        name=name,
    )
    summary = tune(cfg)
    study = optuna.load_study(study_name=name, storage=_storage(cfg))
    assert summary["trials"]["budget"] == 4 and summary["failed_workers"] == []
    kept = counted(study)
    assert [t.number for t in kept] == sorted(t.number for t in kept) and len(kept) == 4
    assert all(t.state in (TrialState.COMPLETE, TrialState.PRUNED) for t in kept)
    assert all(t.user_attrs["worker"] in (0, 1) for t in kept)
    assert all(t.user_attrs["pid"] != os.getpid() for t in kept)  # ran in spawned workers
    numbers = {t.number for t in kept}
    for t in study.trials:  # anything else lost the race for a slot: void, and never trained
        if t.number not in numbers:
            assert t.state == TrialState.FAIL and "over the budget" in t.user_attrs[VOID]
            assert "reached_goal" not in t.user_attrs
    assert not study.get_trials(states=(TrialState.WAITING, TrialState.RUNNING))
    return study


def _storage(cfg):
    from nfac.tune import open_storage

    return open_storage(cfg.storage, cfg.out)


def test_two_worker_processes_share_a_journal_study(tmp_path):
    _two_workers(tmp_path, "journal")
    assert (tmp_path / "tune" / "journal.log").is_file()


POSTGRES = os.environ.get("NFAC_TEST_POSTGRES_URL")


@pytest.mark.skipif(
    not POSTGRES,
    reason="no PostgreSQL server: NFAC_TEST_POSTGRES_URL is not set (.ci/run installs and starts "
    "one where it runs as root with apt-get, and sets it)",
)
def test_two_worker_processes_share_a_study_on_a_postgresql_server(tmp_path):
    name = f"test-{uuid.uuid4().hex[:8]}"
    try:
        study = _two_workers(tmp_path, POSTGRES, name=name)
        assert np.isfinite([t.value for t in study.trials if t.value is not None]).all()
    finally:
        with contextlib.suppress(KeyError):  # the server keeps no test studies
            optuna.delete_study(
                study_name=name, storage=_storage(config(tmp_path, f"storage={POSTGRES}"))
            )


@pytest.mark.skipif(
    not POSTGRES,
    reason="no PostgreSQL server: NFAC_TEST_POSTGRES_URL is not set (.ci/run installs and starts "
    "one where it runs as root with apt-get, and sets it)",
)
def test_a_statement_a_real_postgresql_server_never_answers_times_out(tmp_path):
    """Another session holds an exclusive lock on Optuna's studies table, so the server takes
    the study's statements and never answers them: storage_timeout makes that an error. The lock
    is released after 120 s whatever happens, so a broken timeout fails the test, not the suite."""
    import threading

    import sqlalchemy

    from nfac.tune.config import storage_url
    from nfac.tune.study import open_storage

    name = f"test-{uuid.uuid4().hex[:8]}"
    storage = open_storage(POSTGRES, tmp_path)
    optuna.create_study(storage=storage, study_name=name)  # Optuna's tables exist
    blocker = sqlalchemy.create_engine(storage_url(POSTGRES, tmp_path))
    conn = blocker.connect()
    transaction = conn.begin()
    conn.execute(sqlalchemy.text("LOCK TABLE studies IN ACCESS EXCLUSIVE MODE"))
    release = threading.Timer(120, transaction.rollback)
    release.start()
    try:
        with pytest.raises(Exception) as error:
            optuna.load_study(study_name=name, storage=open_storage(POSTGRES, tmp_path, timeout=1))
        chain, e = [], error.value
        while e is not None:
            chain.append(str(e))
            e = e.__cause__ or e.__context__
        assert any("statement timeout" in text for text in chain), chain
        assert release.is_alive()  # the error came from the timeout, not from the lock's end
    finally:
        release.cancel()
        transaction.rollback()
        conn.close()
        blocker.dispose()
        optuna.delete_study(study_name=name, storage=storage)


# --- tuned files say where they belong ------------------------------------------------------


def _tuned_file(tmp_path: Path, agent="cacla", env="cartpole", preset="default") -> Path:
    path = tmp_path / f"{agent}-{env}-{preset}.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "tuned_for": {"agent": agent, "env": env, "preset": preset},
                "provenance": {"study": "s", "trial": 3},
                "agent": {"alpha_critic": 0.02, "decision_each": 3},
            }
        )
    )
    return path


@pytest.mark.parametrize(
    "made_for,run,named",
    [
        ({"preset": "default"}, ["preset=original"], "cacla on cartpole with preset=default"),
        ({"env": "acrobot"}, [], "cacla on acrobot with preset=default"),
        ({"agent": "nfac"}, [], "nfac on cartpole with preset=default"),
    ],
)
def test_a_tuned_file_of_another_run_is_refused_unless_asked(tmp_path, made_for, run, named):
    path = _tuned_file(tmp_path, **made_for)
    args = ["agent=cacla", "env=cartpole", f"tuned={path}", *run]
    with pytest.raises(ConfigError, match=f"was tuned for {named}, not cacla on cartpole") as e:
        compose_train(args)
    assert "set tuned_anyway=true" in str(e.value) and "\n" not in str(e.value)
    cfg, _ = compose_train([*args, "tuned_anyway=true"])  # asked for explicitly
    assert cfg.agent.alpha_critic == 0.02 and cfg.agent.decision_each == 3


def test_a_tuned_file_of_this_run_and_a_file_of_the_first_format_are_used(tmp_path):
    cfg, _ = compose_train(["agent=cacla", "env=cartpole", f"tuned={_tuned_file(tmp_path)}"])
    assert cfg.agent.alpha_critic == 0.02 and cfg.agent.decision_each == 3
    first = tmp_path / "flat.yaml"
    first.write_text("alpha_critic: 0.03\n")  # settings alone: nothing to check them against
    cfg, _ = compose_train(["agent=cacla", "env=cartpole", "preset=original", f"tuned={first}"])
    assert cfg.agent.alpha_critic == 0.03


def test_a_campaign_refuses_a_tuned_file_of_another_preset(tmp_path):
    from nfac.campaign import CampaignError, define

    spec = {
        "name": "c",
        "seeds": 2,
        "agents": ["cacla"],
        "worlds": ["cartpole"],
        "episodes": {"cartpole": 3},
        "preset": "original",
        "overrides": {"cacla-cartpole": {"tuned": str(_tuned_file(tmp_path))}},
    }
    with pytest.raises(CampaignError, match="run cacla-cartpole: tuned=.* was tuned for cacla on "):
        define(spec)
    spec["overrides"]["cacla-cartpole"]["tuned_anyway"] = True
    run = define(spec).runs["cacla-cartpole"]
    assert run["agent"]["alpha_critic"] == 0.02 and "tuned_anyway" not in run


def test_cfg_job_shows_the_settings_that_train(tmp_path):
    path = _tuned_file(tmp_path)
    args = ["--cfg", "job", "agent=cacla", "env=cartpole", f"tuned={path}", "agent.gamma=0.9"]
    proc = subprocess.run(
        [sys.executable, "-c", "from nfac.cli.train import main; main()", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    shown = yaml.safe_load(proc.stdout)
    want, _ = compose_train(args[2:])
    assert shown["agent"]["decision_each"] == 3 == want.agent.decision_each  # the file's
    assert shown["agent"]["gamma"] == 0.9  # the command line still wins
    assert not list(tmp_path.glob("outputs"))  # nothing run, nothing written
