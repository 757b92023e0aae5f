"""A run's files are written as one (``nfac.store.results.write_run``): whatever stops the write
(Ctrl-C between two renames, a full disk), either the whole run is in place, manifest last, or
nothing of it is."""

import os

import pytest

from nfac.store import results
from nfac.store.results import MANIFEST, RunNotWritten, complete_run, write_run


def files(text: str = "x") -> dict:
    def write(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)

    return {"results.parquet": write, "policy.npz": write, MANIFEST: write}


def test_a_whole_run_is_placed_with_its_manifest(tmp_path):
    write_run(tmp_path / "run", files())
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == sorted(files())
    assert complete_run(tmp_path / "run")


def test_ctrl_c_between_the_results_and_the_manifest_leaves_no_half_run(tmp_path, monkeypatch):
    placed = []
    real = os.replace

    def interrupted(src, dst):
        if os.path.basename(dst) == MANIFEST:  # every other file is in place: Ctrl-C now
            raise KeyboardInterrupt
        real(src, dst)
        placed.append(dst)

    monkeypatch.setattr(results.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_run(tmp_path / "run", files())
    assert len(placed) == 2  # the results and the policy were renamed into place first
    assert list((tmp_path / "run").iterdir()) == []  # and taken back: no staging, no files
    assert not complete_run(tmp_path / "run")


def test_a_full_disk_is_one_error_and_keeps_nothing(tmp_path):
    def full(tmp: str) -> None:
        raise OSError(28, "No space left on device")

    with pytest.raises(RunNotWritten, match="No space left on device") as error:
        write_run(tmp_path / "run", {**files(), "policy.npz": full})
    assert "\n" not in str(error.value) and "nothing of the run was kept" in str(error.value)
    assert list((tmp_path / "run").iterdir()) == []
