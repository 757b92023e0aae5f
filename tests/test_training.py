"""``nfac.store.training``: the one way a run is trained into its files (nfac-train, the campaign
workers, benchmarks/learning.py). Checkpoints change nothing of what is learned; the files are
written whole, the checkpoint dropped only after them; a checkpoint that cannot be used is noted
and the run starts again. (Every engine agent killed and resumed: tests/test_extending.py.)"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest

from nfac.config import compose
from nfac.engine.population import COLUMNS, TIMES, PopulationRun
from nfac.store import checkpoint, policy
from nfac.store.results import MANIFEST, complete_run
from nfac.store.training import CHECKPOINT, RESULTS, RunDirectory, resume, train_into

COLS = [c for c in COLUMNS if c not in TIMES]


def config(*overrides: str, world: str = "cartpole"):
    cfg = compose("cacla", world, "seed=7", "population=3", "episodes=5", *overrides)
    return dataclasses.replace(cfg, progress=False)


def test_a_run_directory_holds_what_the_run_learned_and_its_provenance(tmp_path):
    cfg = config()
    plain = dataclasses.asdict(cfg)
    reports: list[tuple[int, int]] = []
    df = train_into(
        RunDirectory(tmp_path, plain, tuned=None, variant=None),
        resume(cfg),
        progress=lambda done, at_goal: reports.append((done, at_goal)),
    )
    pd.testing.assert_frame_equal(df[COLS], PopulationRun(cfg).run()[COLS])  # what one go gives
    assert sum(done for done, _ in reports) == 3 * 5
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / RESULTS)[COLS], df[COLS])
    record = json.loads((tmp_path / MANIFEST).read_text())
    assert record["config"] == plain and record["seeds"] == [7, 8, 9]
    assert record["tuned"] is None and record["worlds"]["cartpole"]["measure"] == "steps"
    assert policy.load(tmp_path / policy.FILE).seeds.tolist() == [7, 8, 9]
    assert not (tmp_path / CHECKPOINT).exists()


def test_checkpoints_every_episode_change_nothing_and_are_dropped_after_the_files(tmp_path):
    cfg = config()
    into = RunDirectory(tmp_path, dataclasses.asdict(cfg), checkpoints=True)
    seen: list[bool] = []
    df = train_into(
        into, resume(cfg), every=1, saved=lambda: seen.append(into.checkpoint.is_file())
    )
    assert seen == [True] * 4  # after episodes 1-4; none after the last
    pd.testing.assert_frame_equal(df[COLS], PopulationRun(cfg).run()[COLS])
    assert complete_run(tmp_path) and not into.checkpoint.exists()


def test_a_run_whose_files_cannot_be_written_keeps_its_checkpoint(tmp_path):
    cfg = config()
    into = RunDirectory(tmp_path, dataclasses.asdict(cfg), checkpoints=True)
    run = resume(cfg)
    run.run(until=2)

    class Full(RunDirectory):
        def write(self, run, frame):
            raise OSError("no space left on device")

    full = Full(tmp_path, into.plain, checkpoints=True)
    checkpoint.save(run, into.checkpoint)
    with pytest.raises(OSError, match="no space"):
        train_into(full, resume(cfg, path=into.checkpoint), every=2)
    assert into.checkpoint.is_file() and not complete_run(tmp_path)  # a rerun resumes from it
    again = resume(cfg, path=into.checkpoint)
    assert int(again.episodes.min()) == 4  # the last checkpoint, at episode 4 of 5


def test_a_checkpoint_that_cannot_be_used_is_noted_and_the_run_starts_again(tmp_path):
    cfg = config()
    damaged = tmp_path / CHECKPOINT
    damaged.write_bytes(b"not a checkpoint")
    notes: list[str] = []
    run = resume(cfg, path=damaged, notes=notes)
    assert int(run.episodes.sum()) == 0 and len(notes) == 1 and "checkpoint refused" in notes[0]
    other = tmp_path / "other.npz"  # a checkpoint of another run (other settings)
    cut = resume(config("agent.alpha_actor=0.5"))
    cut.run(until=1)
    checkpoint.save(cut, other)
    assert int(resume(cfg, path=other, notes=notes).episodes.sum()) == 0
    assert "another run" in notes[1]
    assert int(resume(cfg, path=tmp_path / "none.npz").episodes.sum()) == 0  # none: a new run


def test_a_run_no_checkpoint_can_hold_trains_in_one_go(tmp_path):
    # a Gymnasium task's state lives inside its envs: asked for checkpoints, none is written
    cfg = compose("cacla", "gym", "env.id=Pendulum-v1", "seed=0", "population=2", "episodes=2")
    cfg = dataclasses.replace(cfg, progress=False)
    into = RunDirectory(tmp_path, dataclasses.asdict(cfg), checkpoints=True)
    saved: list[int] = []
    df = train_into(into, resume(cfg, path=into.checkpoint), every=1, saved=lambda: saved.append(1))
    assert saved == [] and complete_run(tmp_path) and not into.checkpoint.exists()
    assert sorted(df.seed.unique()) == [0, 1] and np.all(df.groupby("seed").episode.max() == 2)
