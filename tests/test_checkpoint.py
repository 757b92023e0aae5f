"""Checkpoints: a run resumed from one equals an uninterrupted run exactly, state an agent gains
later is covered without naming it, and nothing in a checkpoint is ever executed."""

import pickle
import zipfile

import numpy as np
import pytest
import torch

from nfac.config import TrainConfig
from nfac.engine.population import PopulationRun
from nfac.store import checkpoint
from nfac.store.checkpoint import CheckpointError
from tests.conftest import same_results, train_config

SMALL_NFAC = dict(actor_epochs=60, critic_epochs=60, fitted_iterations=3)


def config(agent: str, world: str = "cartpole", **kw) -> TrainConfig:
    extra = SMALL_NFAC if agent == "nfac" else {}
    return train_config(agent, world, seed=3, population=3, episodes=6, **{**extra, **kw})


@pytest.mark.parametrize(
    "cfg",
    [
        config("nfac"),
        config("nfac", "acrobot", error_function="tanh", critic_from_scratch=False),
        config("cacla", variance=True),
        config("random"),
    ],
    ids=["nfac", "nfac-tanh-acrobot", "cacla-var", "random"],
)
def test_a_run_resumed_from_a_checkpoint_equals_an_uninterrupted_one(cfg, tmp_path):
    want = PopulationRun(cfg).run()
    run = PopulationRun(cfg)
    run.run(until=2)
    checkpoint.save(run, tmp_path / "a.npz")
    run = checkpoint.load(cfg, cfg.seeds, tmp_path / "a.npz")
    run.run(until=4)
    checkpoint.save(run, tmp_path / "b.npz")  # a second cut, from a resumed run
    got = checkpoint.load(cfg, cfg.seeds, tmp_path / "b.npz").run()
    same_results(got, want)


def test_state_an_agent_gains_later_is_saved_without_naming_it(tmp_path):
    """The walker names no attribute: new arrays, generators and nested objects are covered."""
    cfg = config("cacla")
    run = PopulationRun(cfg)
    run.run(until=1)
    run.agent.best_critic = run.agent.theta_critic.clone() * 2  # e.g. a best-critic copy
    run.agent.zstats = {"mean": np.arange(4.0), "count": np.int64(7), "names": ["a", "b"]}
    run.agent.spare_rng = np.random.default_rng(5)
    run.agent.spare_rng.random(3)
    checkpoint.save(run, tmp_path / "c.npz")
    # the fresh run lacks them: they are built from the checkpoint
    back = checkpoint.load(cfg, cfg.seeds, tmp_path / "c.npz")
    assert np.array_equal(back.agent.best_critic.numpy(), run.agent.best_critic.numpy())
    assert np.array_equal(back.agent.zstats["mean"], np.arange(4.0))
    assert back.agent.zstats["count"] == 7 and back.agent.zstats["count"].dtype == np.int64
    assert back.agent.zstats["names"] == ["a", "b"]
    assert back.agent.spare_rng.random() == run.agent.spare_rng.random()


def test_a_checkpoint_of_another_run_is_refused(tmp_path):
    cfg = config("random")
    run = PopulationRun(cfg)
    run.run(until=1)
    checkpoint.save(run, tmp_path / "r.npz")
    with pytest.raises(CheckpointError, match="another run"):
        checkpoint.load(config("random", decision_each=3), cfg.seeds, tmp_path / "r.npz")
    with pytest.raises(CheckpointError, match="another run"):
        checkpoint.load(cfg, [0, 1, 2], tmp_path / "r.npz")


class _Payload:
    """Unpickling this runs code: it would create the file ``marker``."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


def test_a_checkpoint_holding_a_pickle_is_refused_and_nothing_runs(tmp_path):
    marker = tmp_path / "executed"
    cfg = config("random")
    run = PopulationRun(cfg)
    checkpoint.save(run, tmp_path / "good.npz")
    # the same checkpoint with a pickled object array added beside the state
    evil = tmp_path / "evil.npz"
    with zipfile.ZipFile(tmp_path / "good.npz") as good, zipfile.ZipFile(evil, "w") as out:
        for item in good.infolist():
            out.writestr(item, good.read(item))
        payload = np.array([_Payload(marker)], dtype=object)
        with out.open("payload.npy", "w") as f:
            np.lib.format.write_array(f, payload, allow_pickle=True)
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        checkpoint.load(cfg, cfg.seeds, evil)
    # a plain pickle of the run (the old checkpoint format) is refused as well
    (tmp_path / "old.npz").write_bytes(pickle.dumps(_Payload(marker)))
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        checkpoint.load(cfg, cfg.seeds, tmp_path / "old.npz")
    assert not marker.exists()


def test_a_truncated_checkpoint_is_refused(tmp_path):
    cfg = config("random")
    checkpoint.save(PopulationRun(cfg), tmp_path / "t.npz")
    data = (tmp_path / "t.npz").read_bytes()
    (tmp_path / "t.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError):
        checkpoint.load(cfg, cfg.seeds, tmp_path / "t.npz")


class Views:
    """Two names for one tensor and for one array, as an engine object may hold them."""

    def __init__(self) -> None:
        self.theta = torch.zeros(2, 3, dtype=torch.float64)
        self.theta_too = self.theta
        self.stats = np.zeros(4)
        self.stats_too = self.stats


def test_loading_fills_the_fresh_objects_arrays_in_place_so_aliases_stay_aliases():
    saved = Views()
    saved.theta += 1.5
    saved.stats += 2.0
    saver = checkpoint._Saver()
    tree = saver.tree(saved)
    fresh = Views()
    theta, stats = fresh.theta, fresh.stats
    checkpoint._Loader(saver.arrays).into(fresh, tree)
    assert fresh.theta is theta and fresh.theta_too is theta and (theta == 1.5).all()
    assert fresh.stats is stats and fresh.stats_too is stats and (stats == 2.0).all()
