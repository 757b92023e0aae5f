"""The results store's writers and records (nfac/store/results.py): atomic files with the umask's
permissions, a run's files placed as one with the manifest last, the manifest's hash, variant
label and provenance."""

import hashlib
import json
import os
import platform
import subprocess
from pathlib import Path

import pytest

from envs import mjcf_hashes
from nfac.store import results
from nfac.store.results import (
    MANIFEST,
    RunNotWritten,
    atomic_write,
    complete_run,
    config_changes,
    config_hash,
    json_text,
    manifest,
    provenance,
    umask,
    variant,
    worlds,
    write_json,
    write_run,
)
from tests.conftest import train_config


def listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def mask_027():
    """The process's umask set to 027 for the test (a group-readable, world-closed setup)."""
    old = os.umask(0o027)
    yield 0o027
    os.umask(old)


def test_the_umask_is_read_without_changing_it(mask_027):
    assert umask() == 0o027
    assert os.umask(0o027) == 0o027  # still what it was


def test_an_atomic_write_leaves_the_file_with_the_umasks_permissions_and_no_temporary(
    tmp_path, mask_027
):
    path = tmp_path / "deep" / "er" / "a.json"
    write_json({"b": 1, "a": [1, 2]}, path)
    assert json.loads(path.read_text()) == {"a": [1, 2], "b": 1}
    assert path.stat().st_mode & 0o777 == 0o640
    assert listing(tmp_path) == ["deep", "deep/er", "deep/er/a.json"]


def test_a_failed_atomic_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text("old")

    def half_then_fail(tmp: str) -> None:
        Path(tmp).write_text("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        atomic_write(path, half_then_fail)
    assert path.read_text() == "old" and listing(tmp_path) == ["a.txt"]


def writer(text: str):
    return lambda tmp: Path(tmp).write_text(text)


def test_a_run_is_placed_with_its_manifest_last_and_the_umasks_permissions(
    tmp_path, monkeypatch, mask_027
):
    order, replace = [], os.replace
    monkeypatch.setattr(
        results.os, "replace", lambda a, b: (order.append(Path(b).name), replace(a, b))
    )
    files = {MANIFEST: writer("{}"), "a.parquet": writer("a"), "z.txt": writer("z")}
    write_run(tmp_path / "run", files)
    assert order[-1] == MANIFEST and sorted(order) == sorted(files)
    assert listing(tmp_path / "run") == sorted(files)  # no staging directory left
    assert all((tmp_path / "run" / n).stat().st_mode & 0o777 == 0o640 for n in files)
    assert (tmp_path / "run" / "z.txt").read_text() == "z"
    assert complete_run(tmp_path / "run")
    (tmp_path / "run" / MANIFEST).unlink()  # a run without its manifest is no run
    assert not complete_run(tmp_path / "run") and not complete_run(tmp_path / "none")


def test_a_run_that_cannot_be_written_leaves_nothing_and_says_so_in_one_line(tmp_path):
    def full(tmp: str) -> None:
        raise OSError(28, "No space left on device")

    with pytest.raises(RunNotWritten) as e:
        write_run(tmp_path / "run", {"a.txt": writer("a"), MANIFEST: full})
    message = str(e.value)
    assert "\n" not in message and str(tmp_path / "run") in message
    assert "No space left on device" in message and "nothing of the run was kept" in message
    assert listing(tmp_path / "run") == []


def test_a_run_stopped_while_placing_takes_back_what_it_placed(tmp_path, monkeypatch):
    replace = os.replace

    def stop_at_the_manifest(a, b):
        if Path(b).name == MANIFEST:
            raise KeyboardInterrupt  # Ctrl-C between the data files and the manifest
        replace(a, b)

    monkeypatch.setattr(results.os, "replace", stop_at_the_manifest)
    with pytest.raises(KeyboardInterrupt):  # not an OSError: passed on as it is
        write_run(tmp_path / "run", {"a.txt": writer("a"), MANIFEST: writer("{}")})
    assert listing(tmp_path / "run") == []


def test_a_committed_run_is_kept_although_a_later_step_fails(tmp_path, monkeypatch):
    """Once the manifest is in place the run is whole: a failure after it takes nothing back."""
    monkeypatch.setattr(
        results.shutil, "rmtree", lambda *a, **k: (_ for _ in ()).throw(OSError("x"))
    )
    with pytest.raises(RunNotWritten):
        write_run(tmp_path / "run", {"a.txt": writer("a"), MANIFEST: writer("{}")})
    assert (tmp_path / "run" / "a.txt").read_text() == "a"
    assert (tmp_path / "run" / MANIFEST).is_file()


def test_json_text_is_sorted_indented_and_ends_with_a_newline():
    text = json_text({"b": Path("/x"), "a": {"d": 1, "c": 2}})
    assert text == '{\n  "a": {\n    "c": 2,\n    "d": 1\n  },\n  "b": "/x"\n}\n'


def test_the_config_hash_is_the_sha256_of_the_canonical_json():
    config = {"b": {"y": 1, "x": [1, 2]}, "a": "s"}
    canonical = '{"a": "s", "b": {"x": [1, 2], "y": 1}}'
    assert config_hash(config) == hashlib.sha256(canonical.encode()).hexdigest()
    assert config_hash({"a": "s", "b": {"x": [1, 2], "y": 1}}) == config_hash(config)
    assert config_hash({**config, "a": "t"}) != config_hash(config)


def test_config_changes_name_every_differing_leaf_in_sorted_order():
    a = {"agent": {"gamma": 0.9, "name": "nfac"}, "seed": 1, "z": {"only_a": 1}}
    b = {"agent": {"gamma": 0.99, "name": "nfac"}, "seed": 1, "episodes": 3, "z": 5}
    assert config_changes(a, b) == [
        ("agent.gamma", 0.9, 0.99),
        ("episodes", None, 3),
        ("z", {"only_a": 1}, 5),
    ]
    assert config_changes(a, a) == []


def test_a_variant_label_names_the_campaign_then_each_setting():
    settings = {"preset": "default", "agent.tuned": "sweeps/tuned/x.yaml", "agent.k": [1, 2],
                "agent.var": True, "agent.alpha": 0.05, "agent.none": None}  # fmt: skip
    record = variant(settings, "quick")
    assert record["label"] == (
        "quick, preset=default, agent.tuned=x.yaml, agent.k=[1,2], agent.var=true, "
        "agent.alpha=0.05, agent.none=null"
    )
    assert record["campaign"] == "quick" and record["settings"] == settings
    assert variant({"a": "b"})["label"] == "a=b"
    assert variant({}) == {"label": "", "campaign": None, "settings": {}}


def test_the_manifest_holds_the_config_its_hash_the_seeds_and_the_provenance():
    config = {"agent": {"name": "cacla"}, "seed": 3}
    record = manifest(config, [3, 4])
    assert record["config"] == config and record["config_hash"] == config_hash(config)
    assert record["seeds"] == [3, 4] and record["variant"] == variant({})
    assert "worlds" not in record
    assert record["mjcf_hashes"] == mjcf_hashes() and record["cpu"]["cores"] == os.cpu_count()
    cfgs = (train_config("cacla", "acrobot"), train_config("nfac", "cartpole"))
    facts = worlds(*cfgs)
    assert sorted(facts) == ["acrobot", "cartpole"]
    assert facts["acrobot"]["lower_is_better"] and not facts["cartpole"]["lower_is_better"]
    labelled = manifest(config, [3], variant({"x": 1}), facts)
    assert labelled["worlds"] == facts and labelled["variant"]["label"] == "x=1"


def test_provenance_names_the_versions_the_commit_and_the_machine():
    record = provenance()
    assert record["versions"]["python"] == platform.python_version()
    assert set(results.PACKAGES) <= set(record["versions"])
    assert record["versions"]["numpy"] == __import__("numpy").__version__
    assert record["hostname"] == platform.node() and record["platform"] == platform.platform()
    cpu = record["cpu"]
    assert cpu["machine"] == platform.machine() and cpu["cores"] == os.cpu_count()
    if Path("/proc/cpuinfo").is_file():
        text = Path("/proc/cpuinfo").read_text()
        if "model name" in text:
            assert cpu["model"] in text
        assert cpu["flags"] and all(flag in text for flag in cpu["flags"][:5])
    root = Path(results.__file__).resolve().parents[2]
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True)
    if head.returncode == 0:  # a checkout (not an exported tree): its commit and whether dirty
        assert record["git_commit"] == head.stdout.strip()
        assert isinstance(record["git_dirty"], bool)
    else:
        assert record["git_commit"] is None
