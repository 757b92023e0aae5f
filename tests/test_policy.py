"""A run's trained actors as a plain-array file (nfac/store/policy.py): written, read back from a
file or a run directory, acting as the run's own actors, combined over chunks, and refused with
one line when unusable."""

import dataclasses

import numpy as np
import pytest
import torch

from nfac.engine.population import PopulationRun
from nfac.store import policy
from nfac.store.policy import FILE, FORMAT, PolicyError, combine, load, save
from tests.conftest import train_config


@pytest.fixture(scope="module")
def trained():
    cfg = train_config("cacla", "cartpole", seed=4, population=3, episodes=2)
    run = PopulationRun(cfg)
    run.run()
    return cfg, run


def test_a_saved_policy_acts_as_the_runs_own_actors(trained, tmp_path):
    cfg, run = trained
    assert save(tmp_path / FILE, run.agent, cfg, np.array(cfg.seeds))
    for where in (tmp_path, tmp_path / FILE):  # a run directory, or the file itself
        p = load(where)
        assert (p.agent, p.world, p.decision_each) == ("cacla", "cartpole", cfg.agent.decision_each)
        assert p.seeds.tolist() == [4, 5, 6] and p.net == run.agent.actor
    obs = np.array([0.01, -0.2, 0.03, 0.4])
    for row, seed in enumerate([4, 5, 6]):
        want = run.agent.actor.output(run.agent.theta_actor[row : row + 1],
                                      torch.from_numpy(obs).view(1, 1, -1))  # fmt: skip
        got = p.act(seed, obs)
        assert got.shape == (1,) and got[0] == want.item()
    with pytest.raises(PolicyError, match="seed 9 is not in this run; its seeds are 4-6"):
        p.act(9, obs)


def test_the_random_agent_has_no_policy(tmp_path):
    cfg = train_config("random")
    assert not save(tmp_path / FILE, PopulationRun(cfg).agent, cfg, np.array([0]))
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(PolicyError, match=f"no {FILE} in {tmp_path}"):
        load(tmp_path)


def test_chunks_combine_in_seed_order_and_other_runs_are_refused(trained, tmp_path):
    cfg, run = trained
    save(tmp_path / FILE, run.agent, cfg, np.array(cfg.seeds))
    whole = load(tmp_path)
    late = dataclasses.replace(whole, seeds=whole.seeds[2:], theta=whole.theta[2:])
    early = dataclasses.replace(whole, seeds=whole.seeds[:2], theta=whole.theta[:2])
    both = combine([late, early])
    assert both.seeds.tolist() == [4, 5, 6]
    np.testing.assert_array_equal(both.theta, whole.theta)
    other = dataclasses.replace(early, world="acrobot")
    with pytest.raises(PolicyError, match="different runs"):
        combine([late, other])


def rewritten(tmp_path, trained, **changes):
    cfg, run = trained
    data = {**policy.arrays(run.agent, cfg, np.array(cfg.seeds)), **changes}
    policy.write(tmp_path / FILE, data)
    return tmp_path / FILE


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"format": np.int64(FORMAT + 1)}, f"has format {FORMAT + 1}; this version reads {FORMAT}"),
        ({"theta_actor": np.zeros((3, 5))}, "theta_actor has shape (3, 5), not [seeds, "),
        ({"seeds": np.arange(2)}, "theta_actor has shape"),
    ],
)
def test_an_unusable_policy_file_is_a_one_line_error(tmp_path, trained, changes, message):
    path = rewritten(tmp_path, trained, **changes)
    with pytest.raises(PolicyError) as e:
        load(path)
    assert message in str(e.value) and "\n" not in str(e.value)


def test_a_file_that_is_not_a_policy_is_a_one_line_error(tmp_path):
    (tmp_path / FILE).write_bytes(b"not a zip file")
    with pytest.raises(PolicyError, match="is not a readable policy file"):
        load(tmp_path / FILE)
    np.savez(tmp_path / "other.npz", x=np.zeros(2))
    with pytest.raises(PolicyError, match="KeyError"):
        load(tmp_path / "other.npz")
