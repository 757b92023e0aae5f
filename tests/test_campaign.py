"""Campaigns: chunked runs on joblib workers equal plain population runs, survive SIGKILL, refuse
a changed config, report failing chunks, and run the same on Dask as on loky."""

import contextlib
import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest
from hydra import compose, initialize_config_module

import nfac.cli.campaign  # noqa: F401  (registers conf/campaign.yaml's root schema)
from analysis.load import load_store
from nfac.campaign import Campaign, CampaignError, define, run_campaign
from nfac.campaign import worker as workers
from nfac.config import AGENTS, TrainConfig, from_dict
from nfac.engine.population import PopulationRun
from tests.conftest import same_results, train_config

CAMPAIGN = [sys.executable, "-c", "from nfac.cli.campaign import main; main()"]
KEY = ["agent", "env", "seed", "episode"]  # a campaign's rows come in any order
DEFINITIONS = Path(__file__).resolve().parents[1] / "sweeps" / "campaign"
SMALL_NFAC = dict(actor_epochs=100, critic_epochs=100, fitted_iterations=3)
# the quick campaign's own overrides replaced by small NFAC caps
NFAC_CAPS = [
    "~campaign.overrides",
    *(f"+campaign.overrides.nfac.agent.{k}={v}" for k, v in SMALL_NFAC.items()),
]
# a tiny campaign on the command line: NFAC (small fits) and CACLA on Cartpole, seeds 0-3
TINY = [
    "campaign.agents=[nfac,cacla]",
    "campaign.worlds=[cartpole]",
    "campaign.episodes.cartpole=6",
    "campaign.seeds=4",
    "campaign.chunk_size=2",
    "progress=false",
    *NFAC_CAPS,
]


def still_running(procs: list[psutil.Process], timeout: float) -> list[psutil.Process]:
    """The processes still running after up to ``timeout`` s. A zombie counts as stopped: this
    machine's init does not reap orphans, so a worker that exited may stay a zombie for ever."""

    def running(p: psutil.Process) -> bool:
        try:
            return p.status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False

    deadline = time.monotonic() + timeout
    while (alive := [p for p in procs if running(p)]) and time.monotonic() < deadline:
        time.sleep(0.1)
    return alive


def cfg(agent, episodes, seeds=4, **kw) -> TrainConfig:
    agent_kw = SMALL_NFAC if agent == "nfac" else {}
    return train_config(agent, population=seeds, episodes=episodes, **{**agent_kw, **kw})


def reference(*configs: TrainConfig) -> pd.DataFrame:
    """Each (agent, world) as one uninterrupted population of all its seeds."""
    return pd.concat([PopulationRun(c).run() for c in configs], ignore_index=True)


def manifest_reference(out) -> pd.DataFrame:
    """The reference for the runs a campaign directory's manifest resolved (tuned configs or
    per-world defaults in conf/ may differ from the dataclass defaults)."""
    runs = json.loads((out / "manifest.json").read_text())["config"]["runs"]
    return reference(*(from_dict(run) for run in runs.values()))


def results(out) -> pd.DataFrame:
    return pd.concat([pd.read_parquet(p) for p in sorted((out / "chunks").glob("*.parquet"))])


def test_chunks_cover_every_seed_once_and_seed_zero():
    campaign = Campaign.of("t", [cfg("random", 3, seeds=7), cfg("cacla", 3, seeds=7)], 3)
    chunks = campaign.chunks()
    assert [c.name for c in chunks[:3]] == [
        "random-cartpole-000-002",
        "random-cartpole-003-005",
        "random-cartpole-006-006",
    ]
    for key in ("random", "cacla"):
        seeds = [s for c in chunks if c.name.startswith(key) for s in c.seeds]
        assert seeds == list(range(7))


def test_definition_composes_defaults_and_overrides():
    campaign = define(
        {
            "name": "d",
            "seeds": 3,
            "agents": ["nfac", "cacla"],
            "worlds": ["acrobot", "cartpole"],
            "episodes": {"acrobot": 5, "cartpole": 7},
            "overrides": {"nfac": {"agent": {"critic_epochs": 9}}},
            "chunk_size": 2,
        }
    )
    runs = campaign.runs
    assert set(runs) == {"nfac-acrobot", "nfac-cartpole", "cacla-acrobot", "cacla-cartpole"}
    assert runs["cacla-cartpole"]["env"]["exploration"] == "gaussian"  # the world's (envs/tasks.py)
    assert runs["cacla-acrobot"]["agent"]["epsilon"] == 0.1  # CaclaConfig's default
    assert runs["nfac-cartpole"]["agent"]["critic_epochs"] == 9
    assert runs["nfac-cartpole"]["episodes"] == 7 and runs["nfac-cartpole"]["population"] == 3
    assert runs["nfac-acrobot"]["seed"] == 0 and runs["nfac-acrobot"]["episodes"] == 5
    # the shipped definitions compose
    with initialize_config_module("conf", version_base="1.3"):
        for name, seeds in (("figure2", 150), ("quick", None)):
            spec = compose("campaign", overrides=[f"campaign={name}"]).campaign
            assert len(define(dict(spec)).chunks()) >= 6
            assert seeds is None or spec.seeds == seeds


def test_the_tuned_figure2_campaign_runs_each_learner_on_its_studys_file(tmp_path, monkeypatch):
    """``figure2-tuned`` names sweeps/tuned/<agent>-<world>.yaml, where ``make studies`` exports;
    it refuses to start without them, and takes each file's settings once they exist."""
    monkeypatch.chdir(tmp_path)
    with initialize_config_module("conf", version_base="1.3"):
        spec = dict(compose("campaign", overrides=["campaign=figure2-tuned"]).campaign)
    with pytest.raises(CampaignError, match="sweeps/tuned/nfac-acrobot.yaml: cannot read it"):
        define(spec)
    for agent, world in itertools.product(("nfac", "cacla"), ("acrobot", "cartpole")):
        path = tmp_path / "sweeps" / "tuned" / f"{agent}-{world}.yaml"
        path.parent.mkdir(parents=True, exist_ok=True)
        belongs = {"agent": agent, "env": world, "preset": "original"}
        path.write_text(json.dumps({"tuned_for": belongs, "agent": {"gamma": 0.97}}))
    campaign = define(spec)
    assert campaign.seeds() == list(range(150))  # disjoint from the studies' seeds
    learners = {
        name: run for name, run in campaign.runs.items() if run["agent"]["name"] != "random"
    }
    assert len(learners) == 4 and all(run["agent"]["gamma"] == 0.97 for run in learners.values())


@pytest.mark.parametrize(
    "change,message",
    [
        ({"agents": ["sarsa"]}, "invalid campaign.agents='sarsa': must be one of nfac"),
        ({"worlds": ["pendulum"]}, "invalid campaign.worlds='pendulum'"),
        ({"episodes": {"acrobot": 0}}, "invalid campaign.episodes.acrobot=0"),
        ({"worlds": ["cartpole"]}, "invalid campaign.episodes.cartpole=None"),
        ({"seeds": 0}, "invalid campaign.seeds=0"),
        ({"overrides": {"cacla": {"agent": {"gamma": 2}}}}, "run cacla-acrobot: invalid agent"),
        ({"overrides": {"cacla": {"agent": {"alpha": 2}}}}, "unknown setting agent.alpha"),
        ({"population": 3}, "unknown campaign setting population"),
        # the definition sets seeds and episodes: an override of them would be dropped
        ({"overrides": {"cacla-acrobot": {"seed": 4}}}, "campaign.overrides.cacla-acrobot.seed"),
        (
            {"overrides": {"cacla-acrobt": {}}},
            f"must be one of {', '.join(AGENTS)}, nfac-acrobot",
        ),
        ({"overrides": {"cacla": 3}}, "invalid campaign.overrides.cacla=3: must be a mapping"),
    ],
)
def test_bad_definitions_are_one_line_errors(change, message):
    spec = {"name": "x", "seeds": 2, "agents": ["cacla"], "worlds": ["acrobot"], **change}
    spec["episodes"] = change.get("episodes", {"acrobot": 2})
    with pytest.raises(CampaignError) as e:
        define(spec)
    assert message in str(e.value) and "\n" not in str(e.value)


def test_tiny_campaign_end_to_end_with_two_workers(tmp_path, cli):
    out = tmp_path / "c"
    proc = cli("nfac-campaign", *TINY, "workers=2", f"out={out}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "loky, 2 processes" in proc.stdout
    chunks = ["cacla-cartpole-000-001", "cacla-cartpole-002-003", "nfac-cartpole-000-001"]
    chunks.append("nfac-cartpole-002-003")
    assert sorted(p.name for p in (out / "chunks").iterdir()) == [f"{c}.parquet" for c in chunks]
    # each chunk's final actors, for nfac-video, beside the results (chunks/ stays a dataset)
    assert sorted(p.name for p in (out / "policies").iterdir()) == [f"{c}.npz" for c in chunks]
    assert len(pd.read_parquet(out / "chunks")) == 4 * 2 * 6
    # chunks of 2 seeds == populations of 4
    same_results(results(out), manifest_reference(out), key=KEY)
    assert not list((out / "checkpoints").iterdir())  # dropped once the Parquet is written
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["seeds"] == [0, 1, 2, 3] and len(manifest["config_hash"]) == 64
    assert manifest["config"]["runs"]["nfac-cartpole"]["agent"]["critic_epochs"] == 100
    assert manifest["config"]["runs"]["nfac-cartpole"]["agent"]["fitted_iterations"] == 3
    assert manifest["versions"]["mujoco"] and manifest["cpu"] and manifest["mjcf_hashes"]
    assert len(manifest["sessions"]) == 1
    store = load_store(out)  # the analysis reads the campaign directory as it is
    assert len(store.frame) == 4 * 2 * 6 and len(store.manifests) == 1
    # a rerun skips what is complete
    again = cli("nfac-campaign", *TINY, "backend=sequential", f"out={out}", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "4 chunks (4 done, 0 resuming" in again.stdout
    assert len(json.loads((out / "manifest.json").read_text())["sessions"]) == 2


def test_sigkill_then_rerun_equals_an_uninterrupted_campaign(tmp_path, cli):
    # long enough that a chunk cannot end between its first checkpoint and the kill, however
    # busy the machine: an orphaned worker stops at its next checkpoint, leaving it to resume
    episodes = 200
    args = [
        "campaign.agents=[nfac]",
        "campaign.worlds=[cartpole]",
        f"campaign.episodes.cartpole={episodes}",
        "campaign.seeds=4",
        "campaign.chunk_size=2",
        "checkpoint_every=2",
        "workers=2",
        "progress=false",
        *NFAC_CAPS,
        f"out={tmp_path / 'c'}",
    ]
    out = tmp_path / "c"
    proc = subprocess.Popen(
        [*CAMPAIGN, *args],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group, to clean up whatever is left
    )
    try:
        deadline = time.monotonic() + 120
        while not list((out / "checkpoints").glob("*.npz")) and proc.poll() is None:
            assert time.monotonic() < deadline, "no checkpoint within 120 s"
            time.sleep(0.05)
        loky = [
            p for p in psutil.Process(proc.pid).children() if "LokyProcess" in " ".join(p.cmdline())
        ]
        os.kill(proc.pid, signal.SIGKILL)  # kill -9 of the campaign, mid-chunk
        proc.wait()
        finished = len(list((out / "chunks").glob("*.parquet")))
        alive = still_running(loky, timeout=30)  # orphaned workers stop on their own
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    assert len(loky) == 2 and not alive
    assert finished < 2  # it was killed mid-campaign
    rerun = cli("nfac-campaign", *args, cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert "resumed at episode" in rerun.stdout
    same_results(results(out), manifest_reference(out), key=KEY)
    assert not list((out / "checkpoints").iterdir())
    assert not list(out.rglob("*.tmp"))


def test_a_single_job_runs_in_the_campaign_process_and_is_not_taken_for_an_orphan(
    tmp_path, monkeypatch
):
    monkeypatch.setattr(workers, "PROGRESS_EVERY", 0.0)  # check for a dead parent every round
    chunk = Campaign.of("t", [cfg("random", 3, seeds=2)]).chunks()[0]
    result = workers.run_chunk(chunk, str(tmp_path), checkpoint_every=1, parent=os.getpid())
    assert result.ok and (tmp_path / "chunks" / f"{chunk.name}.parquet").is_file()


def test_dask_local_cluster_gives_the_same_results_as_loky(tmp_path):
    """Loky's chunks equal one uninterrupted population (end-to-end test); so do Dask's."""
    configs = [cfg("nfac", 6), cfg("cacla", 6)]
    campaign = Campaign.of("t", configs, chunk_size=2)
    failures = run_campaign(
        campaign, tmp_path / "d", backend_name="dask", workers=2, progress=False
    )
    assert failures == []
    same_results(results(tmp_path / "d"), reference(*configs), key=KEY)


def test_a_changed_config_is_refused_on_resume_unless_fresh(tmp_path, cli):
    out = tmp_path / "c"
    first = Campaign.of("t", [cfg("random", 3)], chunk_size=2)
    assert run_campaign(first, out, backend_name="sequential", progress=False) == []
    args = [
        "campaign=quick",
        "preset=default",  # the dataclass defaults the reference configs hold
        "campaign.name=t",
        "campaign.agents=[random]",
        "campaign.worlds=[cartpole]",
        "campaign.episodes.cartpole=5",
        "campaign.seeds=4",
        "campaign.chunk_size=2",
        "backend=sequential",
        f"out={out}",
    ]
    proc = cli("nfac-campaign", *args, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "different config (campaign.episodes.cartpole changed from 3 to 5)" in lines[0]
    assert "fresh=true" in lines[0]
    assert (out / "chunks" / "random-cartpole-000-001.parquet").is_file()  # left untouched
    second = Campaign.of("t", [cfg("random", 5)], chunk_size=2)
    with pytest.raises(CampaignError, match="different config"):
        run_campaign(second, out, backend_name="sequential", progress=False)
    assert run_campaign(second, out, backend_name="sequential", fresh=True, progress=False) == []
    assert set(results(out).episode) == {1, 2, 3, 4, 5}


def test_a_failing_chunk_is_reported_and_the_others_go_on(tmp_path, cli):
    out = tmp_path / "c"
    # a real failure inside one worker: its checkpoint cannot be written over a directory
    (out / "checkpoints" / "random-cartpole-000-001.npz").mkdir(parents=True)
    args = [
        "campaign.agents=[random]",
        "campaign.worlds=[cartpole]",
        "campaign.episodes.cartpole=4",
        "campaign.seeds=6",
        "campaign.chunk_size=2",
        "checkpoint_every=2",
        "backend=sequential",
        "progress=false",
        f"out={out}",
    ]
    proc = cli("nfac-campaign", *args, cwd=tmp_path)
    assert proc.returncode == 1
    assert "1 chunk(s) failed" in proc.stderr
    assert "random-cartpole-000-001 (seeds 0-1): IsADirectoryError" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert (out / "errors" / "random-cartpole-000-001.txt").read_text().startswith("Traceback")
    done = sorted(p.name for p in (out / "chunks").glob("*.parquet"))
    assert done == ["random-cartpole-002-003.parquet", "random-cartpole-004-005.parquet"]
    (out / "checkpoints" / "random-cartpole-000-001.npz").rmdir()  # fixed: a rerun retries it
    again = cli("nfac-campaign", *args, cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "3 chunks (2 done" in again.stdout
    assert not (out / "errors" / "random-cartpole-000-001.txt").exists()


def test_bad_runner_settings_are_one_line_errors(tmp_path, cli):
    campaign = Campaign.of("t", [cfg("random", 1)])
    for kw, message in (
        ({"backend_name": "spark"}, "invalid backend='spark': must be one of loky, dask"),
        ({"workers": 0}, "invalid workers=0"),
        ({"checkpoint_every": 0}, "invalid checkpoint_every=0"),
    ):
        with pytest.raises(CampaignError, match=message):
            run_campaign(campaign, tmp_path / "c", **kw)
    assert not (tmp_path / "c").exists()  # refused before touching the directory
    proc = cli("nfac-campaign", "campaign=nope", f"out={tmp_path / 'c'}", cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    shipped = ", ".join(sorted(p.stem for p in DEFINITIONS.glob("*.yaml")))  # every one, sorted
    assert len(lines) == 1 and f"choose one of {shipped}" in lines[0], proc.stderr


def test_train_multirun_on_the_joblib_launcher(tmp_path, cli):
    proc = cli(
        "nfac-train",
        "-m",
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
        "env=acrobot,cartpole",
        "agent=random",
        "population=1",
        "episodes=1",
        "progress=false",
        f"hydra.sweep.dir={tmp_path / 'm'}",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert len(list((tmp_path / "m").glob("*/results.parquet"))) == 2


def test_the_slurm_launcher_config_composes():
    with initialize_config_module("conf", version_base="1.3"):
        cfg = compose("train", overrides=["hydra/launcher=slurm"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith("SlurmLauncher")
    assert cfg.hydra.launcher.cpus_per_task == 1
