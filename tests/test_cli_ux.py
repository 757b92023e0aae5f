"""What a Hydra user expects of the commands: help with examples and keys, completion without
internal groups, the command's job name and its log file, and no bar frames in a piped log."""

import time
from pathlib import Path

import pytest

from nfac.cli.completion import run as run_completing
from nfac.progress import PolledBar, Progress
from nfac.store.policy import load


@pytest.mark.parametrize(
    "prog,keys",
    [
        ("nfac-train", ["population=16", "episodes=300", "agent=nfac|cacla|random", "seed=0"]),
        ("nfac-tune", ["trials=12", "storage=sqlite", "workers=1", "export=out", "pruner.name"]),
    ],
)
def test_help_has_examples_and_a_line_per_key(tmp_path, prog, keys, cli):
    proc = cli(prog, "--help", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert text.startswith(f"{prog}: ") and "powered by Hydra" not in text
    assert text.count(f"\n  {prog} ") >= 3  # examples
    for key in keys:
        assert key in text
    assert f'eval "$({prog} -sc install=bash)"' in text


def test_campaign_help_names_every_shipped_definition(tmp_path, cli):
    proc = cli("nfac-campaign", "--help", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    listed = proc.stdout.split("Campaigns (campaign=NAME):")[1].split("defined in")[0]
    names = {w.strip(",") for w in listed.split()}
    shipped = {
        p.stem for p in (Path(__file__).resolve().parents[1] / "sweeps/campaign").glob("*.yaml")
    }
    assert shipped <= names, shipped - names


@pytest.mark.parametrize("prog", ["nfac-train", "nfac-campaign"])
def test_completion_offers_no_internal_groups(tmp_path, prog, cli):
    env = {"COMP_LINE": f"{prog} ", "PATH": "/usr/bin:/bin"}
    proc = cli(prog, "-sc", "query=bash", cwd=tmp_path, env=env)
    words = proc.stdout.split()
    assert proc.returncode == 0 and words, proc.stderr
    assert not [w for w in words if w.startswith(("per_world", "preset_agent"))], words
    if prog == "nfac-train":
        assert {"agent=", "env=", "population=", "tuned=", "tuned_anyway="} <= set(words)


def test_completion_filter_leaves_other_commands_alone(capsys):
    run_completing(lambda: print("agent= per_world= tuned= env="), ["-sc", "query=bash"])
    assert capsys.readouterr().out.split() == ["agent=", "tuned=", "env="]
    run_completing(lambda: print("per_world= stays"), ["env=cartpole"])
    assert capsys.readouterr().out.split() == ["per_world=", "stays"]


def test_piped_train_has_no_bar_frames_and_its_log_file_holds_the_summary(tmp_path, cli):
    out = tmp_path / "run"
    proc = cli(
        "nfac-train",
        "env=cartpole",
        "agent=cacla",
        "population=2",
        "episodes=30",
        f"hydra.run.dir={out}",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert "\r" not in proc.stderr and "ep/s" not in proc.stderr  # no tqdm frames in a pipe
    log = (out / "nfac-train.log").read_text()
    assert "cacla on cartpole: best-so-far after 30 episodes" in log
    assert not (out / "cli.log").exists()
    policy = load(out)  # the final actors, for nfac-video
    assert (policy.agent, list(policy.seeds)) == ("cacla", [0, 1])


def test_without_a_terminal_progress_is_a_log_line_a_while(caplog):
    caplog.set_level("INFO")
    bar = Progress(100, "cacla on cartpole, 4 seeds", enabled=True, every=0.0)
    assert bar.bar.disable  # pytest captures stderr: no terminal, so no bar
    bar.note("at goal 1/4")
    bar.update(25)
    bar.close()
    lines = [r.getMessage() for r in caplog.records]
    assert any("cacla on cartpole, 4 seeds: 25/100 agent-episodes (25%)" in m for m in lines)
    assert any("at goal 1/4" in m for m in lines)
    caplog.clear()
    quiet = Progress(100, "x", enabled=False, every=0.0)
    quiet.update(50)
    assert not caplog.records  # progress=false: neither a bar nor lines


def test_a_polled_bar_starts_at_what_was_done_and_polls_nothing_when_off():
    polls = []

    def poll():
        polls.append(len(polls))
        return 10 * len(polls), f"runs {len(polls)}/8"

    with PolledBar(100, "campaign", poll, enabled=True, every=0.01) as bar:
        assert bar.bar.initial == 10  # done before this session: the start, not this rate
        deadline = time.monotonic() + 60  # a busy machine may run the poller late, not never
        while len(polls) < 3 and time.monotonic() < deadline:
            time.sleep(0.01)
    assert len(polls) >= 3 and bar.bar.n == 10 * len(polls)
    assert bar.bar.text == f"runs {len(polls)}/8"
    polls.clear()
    with PolledBar(100, "campaign", poll, enabled=False, every=0.01) as off:
        time.sleep(0.05)
        off.refresh()
    assert polls == []  # progress=false: no poll (a study's storage may be remote)
