"""Fault injection across the commands: every bad input or fault is a one-line error that names
the setting or file and the fix, exits non-zero, and leaves no partial or changed file.

The table runs the entry points in this process (``sys.argv`` set, ``SystemExit`` caught); these
faults are all refused before Hydra starts. Faults that need a running command (Ctrl-C, a resume)
have their own tests below.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import pytest

from nfac import tune
from nfac.campaign import Campaign, define, run_campaign
from nfac.campaign.worker import chunk_problem, paths
from nfac.cli import campaign as campaign_module
from nfac.cli import train as cli
from nfac.cli import tune as tune_cli
from nfac.config import ConfigError, EnvConfig, TrainConfig, agent_config
from nfac.engine.population import TIMES
from nfac.store.results import umask, write_json

ROOT = Path(__file__).resolve().parents[1]
MAINS = {"nfac-train": cli.main, "nfac-campaign": campaign_module.main, "nfac-tune": tune_cli.main}
TINY_CAMPAIGN = [
    "campaign.agents=[random]",
    "campaign.worlds=[cartpole]",
    "campaign.episodes.cartpole=3",
    "campaign.seeds=2",
    "backend=sequential",
    "progress=false",
]


@dataclass
class Case:
    """A fault: the command, its arguments (``{tmp}`` is the test's directory), what to set up,
    the exit code, the words the one-line message must hold, and the paths (relative to
    ``{tmp}``) that must not exist afterwards."""

    id: str
    command: str
    args: list[str]
    words: list[str]
    code: int = 2
    setup: Callable[[Path], None] | None = None
    absent: list[str] = field(default_factory=lambda: ["run", "out/.hydra"])


def _file(name: str, text: str = "x") -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_text(text)

    return setup


def _campaign_dir(manifest: str | None) -> Callable[[Path], None]:
    """A finished tiny campaign in ``{tmp}/out`` with Hydra's record; ``manifest``: replace its
    manifest.json by this text."""

    def setup(tmp: Path) -> None:
        from hydra import compose, initialize_config_module
        from omegaconf import OmegaConf

        with initialize_config_module("conf", version_base="1.3"):
            spec = compose("campaign", overrides=TINY_CAMPAIGN).campaign
            campaign = define(OmegaConf.to_container(spec, resolve=True))
        failures = run_campaign(campaign, tmp / "out", backend_name="sequential", progress=False)
        assert failures == []
        _file("out/.hydra/config.yaml", "the first session's record\n")(tmp)
        if manifest is not None:
            (tmp / "out" / "manifest.json").write_text(manifest)

    return setup


RUN = "hydra.run.dir={tmp}/run"
CASES = [
    # nfac-train: values that would hang, overflow or exhaust memory
    Case("sigma-inf", "nfac-train", ["agent.sigma=inf", RUN], ["agent.sigma=inf", "finite"]),
    Case("sigma-nan", "nfac-train", ["agent.sigma=nan", RUN], ["agent.sigma=nan"]),
    Case("gamma-range", "nfac-train", ["agent.gamma=1.5", RUN], ["agent.gamma=1.5", "(0, 1]"]),
    Case("seed-2**64", "nfac-train", [f"seed={2**64}", RUN], [f"seed={2**64}", "2**63"]),
    Case(
        "population-1e9",
        "nfac-train",
        [f"population={10**9}", RUN],
        ["population=1000000000 cannot fit in memory", "smaller population"],
    ),
    Case("unknown-world", "nfac-train", ["env=pendulum", RUN], ["choose one of acrobot, cartpole"]),
    Case("unknown-setting", "nfac-train", ["+agent.alpha=3", RUN], ["unknown setting agent.alpha"]),
    Case(
        "run-dir-is-a-file",
        "nfac-train",
        ["hydra.run.dir={tmp}/taken"],
        ["taken is a file, not a directory", "choose another hydra.run.dir"],
        setup=_file("taken"),
        absent=[],
    ),
    Case(
        "run-dir-read-only",  # /proc refuses new files even to root
        "nfac-train",
        ["hydra.run.dir=/proc/nfac-run"],
        ["cannot write in /proc", "choose another hydra.run.dir"],
        absent=[],
    ),
    Case(
        "run-dir-holds-a-run",
        "nfac-train",
        [RUN],
        ["holds another run's results", "choose another hydra.run.dir"],
        setup=lambda tmp: [
            _file("run/results.parquet", "another run's")(tmp),
            _file("run/manifest.json", "{}")(tmp),  # written last: the run is complete
        ],
        absent=["run/.hydra"],
    ),
    Case(
        "tuned-file-missing",
        "nfac-train",
        ["tuned={tmp}/nope.yaml", RUN],
        ["tuned=", "nope.yaml: cannot read it", "give the .yaml file nfac-tune wrote"],
    ),
    Case(
        "tuned-file-unknown-key",
        "nfac-train",
        ["tuned={tmp}/t.yaml", RUN],
        ["unknown setting agent.alpha"],
        setup=_file("t.yaml", "alpha: 1\n"),
    ),
    # nfac-campaign
    Case(
        "campaign-out-is-a-file",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "out={tmp}/taken"],
        ["out=", "taken is a file, not a directory", "choose another out"],
        setup=_file("taken"),
    ),
    Case(
        "campaign-out-read-only",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "out=/proc/nfac-campaign"],
        ["cannot write in /proc", "choose another out"],
    ),
    Case(
        "campaign-unknown-name-with-a-list",
        "nfac-campaign",
        ["campaign=nope", "campaign.agents=[nfac,cacla]", "out={tmp}/out"],
        [
            "campaign",
            "choose one of "  # every shipped definition, sorted
            + ", ".join(sorted(p.stem for p in (ROOT / "sweeps" / "campaign").glob("*.yaml"))),
        ],
        absent=["out"],
    ),
    Case(
        "campaign-bad-seed",
        "nfac-campaign",
        [*TINY_CAMPAIGN, f"campaign.seed={2**64}", "out={tmp}/out"],
        [f"seed={2**64}", "2**63"],
        absent=["out"],
    ),
    Case(
        "campaign-chunk-cannot-fit",
        "nfac-campaign",
        [
            *TINY_CAMPAIGN[1:],
            "campaign.agents=[nfac]",
            f"campaign.seeds={10**9}",
            f"campaign.chunk_size={10**9}",
            "out={tmp}/out",
        ],
        ["campaign.chunk_size=1000000000 cannot fit in memory"],
        absent=["out"],
    ),
    Case(
        "campaign-bad-backend",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "backend=spark", "out={tmp}/out"],
        ["invalid backend='spark'", "loky"],
        absent=["out"],
    ),
    Case(
        "campaign-manifest-damaged",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "out={tmp}/out"],
        ["manifest.json is damaged", "fresh=true"],
        setup=_campaign_dir('{"config_hash": "trunc'),
        absent=[],
    ),
    Case(
        "campaign-changed-config",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "campaign.episodes.cartpole=4", "out={tmp}/out"],  # more seeds: growth
        ["different config", "campaign.episodes.cartpole changed from 3 to 4", "fresh=true"],
        setup=_campaign_dir(None),
        absent=[],
    ),
    Case(
        "campaign-override-of-no-run",  # dropped silently before: the campaign was "complete"
        "nfac-campaign",
        [*TINY_CAMPAIGN, "+campaign.overrides.nfac-acrobot.agent.gamma=0.9", "out={tmp}/out"],
        ["campaign.overrides.nfac-acrobot matches no run", "its runs: random-cartpole"],
        absent=["out"],
    ),
    Case(
        "campaign-override-of-a-misspelt-run",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "campaign.overrides.random-cartpol.env.exploration=gaussian"],
        ["invalid campaign.overrides key='random-cartpol'", "random-cartpole"],
        absent=["out", "runs"],
    ),
    Case(
        "campaign-unknown-key",
        "nfac-campaign",
        [*TINY_CAMPAIGN, "campaign.seedz=3", "out={tmp}/out"],
        ["unknown setting campaign.seedz", "known: agents, chunk_size, env, episodes, name"],
        absent=["out"],
    ),
    Case(
        "campaign-sweep-point-refused-before-any-runs",
        "nfac-campaign",
        ["-m", *TINY_CAMPAIGN, "campaign.seeds=1,0", "hydra.sweep.dir={tmp}/sweep"],
        ["sweep point campaign.seeds=0", "invalid campaign.seeds=0"],
        absent=["sweep", "runs"],
    ),
    Case(
        "campaign-estimate-under-multirun",
        "nfac-campaign",
        ["-m", *TINY_CAMPAIGN, "campaign.seeds=1,2", "estimate=true", "hydra.sweep.dir={tmp}/s"],
        ["estimate=true estimates one campaign", "without -m"],
        absent=["s", "runs"],
    ),
    # nfac-tune
    Case(
        "tune-sweep-point-refused-before-any-study",
        "nfac-tune",
        ["-m", "population=2,0", "out={tmp}/tune", "hydra.sweep.dir={tmp}/sweep"],
        ["sweep point population=0", "invalid population=0"],
        absent=["sweep", "tune", "multirun"],
    ),
    Case(
        "tune-estimate-under-multirun",
        "nfac-tune",
        ["-m", "population=2,3", "estimate=true", "hydra.sweep.dir={tmp}/sweep"],
        ["estimate=true estimates one study", "without -m"],
        absent=["sweep", "runs", "multirun"],
    ),
    Case(
        "tune-export-unwritable",
        "nfac-tune",
        ["out={tmp}/tune", "export={tmp}/taken/x.yaml"],
        ["export=", "taken is a file, not a directory"],
        setup=_file("taken"),
        absent=["tune"],
    ),
    Case(
        "tune-export-into-the-package-refused",
        "nfac-tune",
        ["out={tmp}/tune", "export=tuned"],
        ["invalid export='tuned'", "nfac-train tuned=<file>"],
        absent=["tune"],
    ),
    Case(
        "tune-sqlite-dir-missing",
        "nfac-tune",
        ["out={tmp}/tune", "storage=sqlite:///{tmp}/no/such/dir/study.db"],
        ["storage=", "does not exist: create it first"],
        absent=["tune", "no"],
    ),
    Case(
        "tune-journal-dir-missing",
        "nfac-tune",
        ["out={tmp}/tune", "storage={tmp}/no/such/journal.log"],
        ["storage=", "does not exist: create it first"],
        absent=["tune", "no"],
    ),
    Case(
        "tune-out-is-a-file",
        "nfac-tune",
        ["out={tmp}/taken"],
        ["out=", "taken is a file, not a directory"],
        setup=_file("taken"),
        absent=[],
    ),
    Case(
        "tune-sigma-inf",
        "nfac-tune",
        ["out={tmp}/tune", "agent.sigma=inf"],
        ["agent.sigma=inf", "finite"],
        absent=["tune"],
    ),
    Case(
        "tune-population-1e9",
        "nfac-tune",
        ["out={tmp}/tune", f"population={10**9}"],
        ["population=1000000000 cannot fit in memory"],
        absent=["tune"],
    ),
]


def snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def invoke(command: str, args: list[str], monkeypatch, capsys) -> tuple[int, list[str]]:
    """The command's exit code (0 when it returns) and its stderr's lines."""
    monkeypatch.setattr(sys, "argv", [command, *args])
    capsys.readouterr()
    try:
        MAINS[command]()
        code = 0
    except SystemExit as exit_:
        code = exit_.code if exit_.code is not None else 0
    return code, capsys.readouterr().err.strip().splitlines()


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_a_fault_is_a_one_line_error_and_changes_nothing(case, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    if case.setup:
        case.setup(tmp_path)
    before = snapshot(tmp_path)
    args = [a.replace("{tmp}", str(tmp_path)) for a in case.args]
    code, lines = invoke(case.command, args, monkeypatch, capsys)
    assert code == case.code
    assert len(lines) == 1 and lines[0].startswith(f"{case.command}: error: "), lines
    for word in case.words:
        assert word in lines[0], lines[0]
    assert snapshot(tmp_path) == before  # nothing written, nothing changed
    for path in case.absent:
        assert not (tmp_path / path).exists(), path
    assert not list(tmp_path.rglob("*.tmp"))


def test_the_full_traceback_on_request(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("HYDRA_FULL_ERROR", "1")
    monkeypatch.setattr(sys, "argv", ["nfac-train", "agent.sigma=inf", f"hydra.run.dir={tmp_path}"])
    with pytest.raises(ConfigError, match="agent.sigma=inf"):
        cli.main()


@pytest.mark.parametrize("damage", ["missing", "damaged"])
def test_a_missing_or_damaged_world_file_is_a_one_line_error(damage, tmp_path, monkeypatch, capsys):
    import envs.worlds

    bad = tmp_path / "cartpole.xml"
    if damage == "damaged":
        bad.write_text("<mujoco><worldbody><body")
    real = envs.worlds.mjcf_path
    fake = lambda world: bad if world == "cartpole" else real(world)  # noqa: E731
    monkeypatch.setattr(envs.worlds, "mjcf_path", fake)
    monkeypatch.setattr(envs, "mjcf_path", fake)
    code, lines = invoke("nfac-train", [f"hydra.run.dir={tmp_path}/run"], monkeypatch, capsys)
    assert code == 2 and len(lines) == 1, lines
    assert f"cannot load the cartpole world from {bad}" in lines[0]
    assert "restore the file" in lines[0]
    assert not (tmp_path / "run").exists()


# --- faults of a running command ----------------------------------------------------------------


def test_a_world_edited_since_the_campaign_started_is_refused_on_resume(
    tmp_path, monkeypatch, capsys
):
    """The config hash does not cover the MJCF: a resume would train the rest on another world."""
    import envs.worlds

    _campaign_dir(None)(tmp_path)
    edited = tmp_path / "cartpole.xml"  # the same world with the pole 1 cm longer
    text = envs.worlds.mjcf_path("cartpole").read_text()
    edited.write_text(text.replace("<mujoco", "<!-- edited -->\n<mujoco", 1))
    real = envs.worlds.mjcf_path
    fake = lambda world: edited if world == "cartpole" else real(world)  # noqa: E731
    monkeypatch.setattr(envs.worlds, "mjcf_path", fake)
    monkeypatch.setattr(envs, "mjcf_path", fake)
    before = snapshot(tmp_path)
    args = [*TINY_CAMPAIGN, f"out={tmp_path}/out"]
    code, lines = invoke("nfac-campaign", args, monkeypatch, capsys)
    assert code == 2 and len(lines) == 1, lines
    assert f"the cartpole world's MJCF ({edited}) changed since the campaign" in lines[0]
    assert "restore the file to resume" in lines[0] and "fresh=true" in lines[0]
    assert snapshot(tmp_path) == before
    code, lines = invoke("nfac-campaign", [*args, "fresh=true"], monkeypatch, capsys)
    assert code == 0, lines  # started again on the world as it is now
    record = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert record["mjcf_hashes"]["cartpole"] == envs.mjcf_hashes()["cartpole"]


def test_a_full_disk_leaves_no_half_written_run_and_a_rerun_works(tmp_path):
    """A file size limit (RLIMIT_FSIZE) makes the results' write fail as a full disk does: one
    line, exit 1, neither results.parquet nor manifest.json left, and the same command then runs."""
    import resource

    run = tmp_path / "run"
    args = [
        sys.executable,
        "-c",
        "from nfac.cli.train import main; main()",
        "env=cartpole",
        "agent=random",
        "population=8",
        "episodes=200",
        "progress=false",
        f"hydra.run.dir={run}",
    ]

    def limit() -> None:  # Hydra's record (about 5 kB) and log fit; the results (25 kB) do not
        resource.setrlimit(resource.RLIMIT_FSIZE, (12_000, 12_000))

    proc = subprocess.run(args, capture_output=True, text=True, timeout=300, preexec_fn=limit)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr
    assert (
        lines[0].startswith("nfac-train: cannot write the run's files in")
        and "File too large" in lines[0]
    )
    assert "nothing of the run was kept" in lines[0] and "run again" in lines[0]
    assert not (run / "results.parquet").exists() and not (run / "manifest.json").exists()
    assert not list(tmp_path.rglob(".writing-*"))
    again = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert (run / "results.parquet").is_file() and (run / "manifest.json").is_file()


def test_a_run_is_written_as_one_manifest_last(tmp_path, monkeypatch):
    """A failure (or Ctrl-C) anywhere in writing a run leaves none of its files in place; results
    without a manifest are no run, and a rerun replaces them."""
    import os as os_module

    from nfac.store import results as store

    files = {
        "results.parquet": lambda tmp: Path(tmp).write_text("rows"),
        store.MANIFEST: lambda tmp: Path(tmp).write_text("{}"),
    }
    real = os_module.replace

    def interrupted(src, dst):
        if Path(dst).name == store.MANIFEST:
            raise KeyboardInterrupt  # Ctrl-C between the two renames
        real(src, dst)

    monkeypatch.setattr(store.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        store.write_run(tmp_path / "run", files)
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == []
    monkeypatch.setattr(store.os, "replace", real)

    def full(tmp):
        raise OSError(28, "No space left on device")

    with pytest.raises(store.RunNotWritten, match="No space left on device"):
        store.write_run(tmp_path / "run", {**files, store.MANIFEST: full})
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == []
    (tmp_path / "run" / "results.parquet").write_text("what a kill left")
    assert not store.complete_run(tmp_path / "run")
    cli._refuse_used(tmp_path / "run")  # not another run's results: replaced by a rerun
    store.write_run(tmp_path / "run", files)
    assert store.complete_run(tmp_path / "run")
    assert (tmp_path / "run" / "results.parquet").read_text() == "rows"


def test_ctrl_c_in_nfac_train_is_one_line_and_leaves_no_run_directory(tmp_path):
    run = tmp_path / "run"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "from nfac.cli.train import main; main()",
            "env=cartpole",
            "population=2",
            "episodes=100000",
            "progress=false",
            f"hydra.run.dir={run}",
        ],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
        text=True,
        # a shell's background job (`make test &`) ignores SIGINT, and Python then never raises
        # KeyboardInterrupt: the child gets the default disposition that Ctrl-C meets
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # generous bounds, never the test's subject: on a loaded machine the kernel's first
    # compilation (LLVM, which Python's signal handler waits for) can take minutes
    deadline = time.monotonic() + 600
    while not (run / ".hydra").is_dir():  # Hydra set up: the run is training
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=900)
    assert proc.returncode == 130
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "nfac-train: interrupted; nothing was written" in lines[0], err
    assert not run.exists()


def test_two_runs_never_share_a_run_directory():
    """The default run directory is named to the microsecond."""
    from hydra import compose, initialize_config_module
    from omegaconf import OmegaConf

    with initialize_config_module("conf", version_base="1.3"):
        dirs = {
            OmegaConf.select(compose("train", return_hydra_config=True), "hydra.run.dir")
            for _ in range(3)
        }
    assert len(dirs) == 3


def test_resume_redoes_a_truncated_or_foreign_chunk_and_says_so(tmp_path, caplog):
    cfg = TrainConfig(EnvConfig("cartpole"), agent_config("random"), 0, 4, 3, progress=False)
    campaign = Campaign.of("t", [cfg], chunk_size=2)
    out = tmp_path / "c"
    assert run_campaign(campaign, out, backend_name="sequential", progress=False) == []
    first, second = (paths(out, c.name)[0] for c in campaign.chunks())
    want = {p.name: pd.read_parquet(p) for p in (first, second)}
    assert chunk_problem(first, campaign.chunks()[0]) is None
    data = first.read_bytes()
    first.write_bytes(data[: len(data) // 2])  # a truncated file
    rows = want[second.name]
    rows[rows.episode < 3].to_parquet(second)  # a readable file short of its last episode
    assert chunk_problem(first, campaign.chunks()[0]) == "unreadable (ArrowInvalid)"
    assert chunk_problem(second, campaign.chunks()[1]) == "short of episodes (truncated)"
    with caplog.at_level("WARNING", logger="nfac.campaign"):
        assert run_campaign(campaign, out, backend_name="sequential", progress=False) == []
    notes = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert any("random-cartpole-000-001" in n and "unreadable" in n for n in notes), notes
    assert any("random-cartpole-002-003" in n and "short of episodes" in n for n in notes), notes
    cols = [c for c in want[first.name] if c not in TIMES]
    for p in (first, second):
        pd.testing.assert_frame_equal(pd.read_parquet(p)[cols], want[p.name][cols])


def test_a_chunk_of_another_config_is_not_taken_for_this_one(tmp_path):
    cfg = TrainConfig(EnvConfig("cartpole"), agent_config("random"), 0, 2, 3, progress=False)
    out = tmp_path / "c"
    assert (
        run_campaign(Campaign.of("t", [cfg]), out, backend_name="sequential", progress=False) == []
    )
    other = Campaign.of(
        "t",
        [
            TrainConfig(
                EnvConfig("cartpole"),
                agent_config("random", decision_each=3),
                0,
                2,
                3,
                progress=False,
            )
        ],
    ).chunks()[0]
    assert chunk_problem(paths(out, other.name)[0], other) == "of another config"


def test_a_postgresql_server_that_never_answers_is_an_error_not_a_hang(tmp_path):
    with socket.socket() as server:  # accepts connections (the kernel's backlog), never answers
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        port = server.getsockname()[1]

        def hung(*_):  # without the timeout the connection waits for ever: fail, do not hang
            raise AssertionError("open_storage waited 300 s for a server that never answers")

        previous = signal.signal(signal.SIGALRM, hung)
        signal.alarm(300)
        try:
            with pytest.raises(tune.TuneError, match="cannot open storage postgresql"):
                tune.open_storage(f"postgresql://u:pw@127.0.0.1:{port}/db", tmp_path, timeout=2)
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, previous)


def test_results_respect_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_json({}, tmp_path / "a.json")
        os.umask(0o077)
        assert umask() == 0o077
        write_json({}, tmp_path / "b.json")
    finally:
        os.umask(old)
    assert (tmp_path / "a.json").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "b.json").stat().st_mode & 0o777 == 0o600


def test_a_manifest_records_the_tuned_file_it_used(tmp_path):
    tuned = tmp_path / "t.yaml"
    tuned.write_text("alpha_critic: 0.02\n")
    _, plain = cli.compose_train(["agent=cacla", "env=cartpole", f"tuned={tuned}"])
    cfg, plain, record = cli.check_train(
        {**plain, "tuned": str(tuned)}, ["agent=cacla", "agent.alpha_actor=0.03"]
    )
    assert cfg.agent.alpha_critic == 0.02
    import hashlib

    assert record == {"path": str(tuned), "sha256": hashlib.sha256(tuned.read_bytes()).hexdigest()}
    out = tmp_path / "run"
    cli.run_population(TrainConfig(cfg.env, cfg.agent, 0, 1, 1, progress=False), out, plain, record)
    assert json.loads((out / "manifest.json").read_text())["tuned"] == record


def test_a_command_line_agent_setting_wins_over_the_tuned_file(tmp_path):
    tuned = tmp_path / "t.yaml"
    tuned.write_text("alpha_critic: 0.02\nalpha_actor: 0.5\n")
    cfg, _ = cli.compose_train(["agent=cacla", f"tuned={tuned}", "agent.alpha_actor=0.03"])
    assert (cfg.agent.alpha_critic, cfg.agent.alpha_actor) == (0.02, 0.03)
    # no tuned file named: the defaults, whatever files exist
    assert (
        cli.compose_train(["agent=cacla"])[0].agent.alpha_critic
        == agent_config("cacla").alpha_critic
    )


def tiny_study(tmp_path: Path, *overrides: str) -> tune.TuneConfig:
    from hydra import compose, initialize_config_module
    from omegaconf import OmegaConf

    args = [
        "agent=cacla",
        "env=cartpole",
        f"out={tmp_path / 'tune'}",
        "population=1",
        "episodes=2",
        "report_every=0",
        "trials=1",
        "reevaluate.top=0",
        "progress=false",
        *overrides,
    ]
    with initialize_config_module("conf", version_base="1.3"):
        plain = OmegaConf.to_container(compose("tune", overrides=args), resolve=True)
    return tune.tune_config(plain)


def package_conf() -> dict[str, bytes]:
    from importlib import resources

    return snapshot(Path(str(resources.files("conf"))))


def test_a_study_exports_into_its_own_directory_and_never_into_the_package(tmp_path):
    conf = package_conf()
    summary = tune.tune(tiny_study(tmp_path))
    exported = tmp_path / "tune" / "cacla-cartpole.yaml"
    assert summary["exported"]["path"] == str(exported) and exported.is_file()
    assert "tuned=<this file>" in exported.read_text()
    assert package_conf() == conf


def test_export_null_writes_no_tuned_file(tmp_path):
    conf = package_conf()
    summary = tune.tune(tiny_study(tmp_path, "export=null"))
    assert summary["exported"]["path"] is None
    assert not list((tmp_path / "tune").rglob("*.yaml"))
    assert package_conf() == conf


@pytest.mark.parametrize(
    "arg,setup,words",
    [
        ("{tmp}/nope", None, ["nope: no such file or directory", "check the path"]),
        ("{tmp}/bad.parquet", _file("bad.parquet", "garbage"), ["bad.parquet", "re-run"]),
    ],
    ids=["report-missing-path", "report-corrupt-parquet"],
)
def test_nfac_report_faults_hold(arg, setup, words, tmp_path, capsys):
    """Cases that held before: nfac-report's bad inputs are one-line errors too."""
    from analysis.cli import main as report

    if setup:
        setup(tmp_path)
    before = snapshot(tmp_path)
    code = report([arg.replace("{tmp}", str(tmp_path)), "-o", str(tmp_path / "report")])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("nfac-report: error: ")
    assert all(w in lines[0] for w in words), lines[0]
    assert snapshot(tmp_path) == before and not (tmp_path / "report").exists()


def test_a_campaign_uses_a_tuned_file_only_where_named_and_records_it(tmp_path):
    import hashlib

    tuned = tmp_path / "t.yaml"
    tuned.write_text("alpha_critic: 0.02\nalpha_actor: 0.5\n")
    spec = {
        "name": "t",
        "seeds": 2,
        "agents": ["cacla"],
        "worlds": ["acrobot", "cartpole"],
        "episodes": {"acrobot": 2, "cartpole": 2},
        "overrides": {"cacla-cartpole": {"tuned": str(tuned), "agent": {"alpha_actor": 0.03}}},
    }
    campaign = define(spec)
    agent = campaign.runs["cacla-cartpole"]["agent"]
    assert (agent["alpha_critic"], agent["alpha_actor"]) == (0.02, 0.03)  # the override wins
    assert (
        campaign.runs["cacla-acrobot"]["agent"]["alpha_critic"]
        == agent_config("cacla").alpha_critic
    )
    sha = hashlib.sha256(tuned.read_bytes()).hexdigest()
    assert campaign.tuned == {"cacla-cartpole": {"path": str(tuned), "sha256": sha}}
    assert campaign.config()["tuned"] == campaign.tuned  # in the manifest and its hash
