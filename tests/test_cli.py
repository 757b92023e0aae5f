"""``nfac-train`` end to end: results and provenance on disk, one-line errors for bad input."""

import json

import pandas as pd
import pytest

from nfac.config import ConfigError, from_dict


def test_train_writes_results_config_and_provenance(tmp_path, cli):
    out = tmp_path / "run"
    proc = cli(
        "nfac-train",
        "env=cartpole",
        "agent=cacla",
        "seed=0",
        "population=3",
        "episodes=4",
        f"hydra.run.dir={out}",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    df = pd.read_parquet(out / "results.parquet")
    assert {"agent", "env", "seed", "episode", "steps", "return", "goal", "best"} <= set(df)
    assert sorted(df.seed.unique()) == [0, 1, 2]
    assert df.groupby("seed").episode.apply(list).map(lambda e: e == [1, 2, 3, 4]).all()
    assert (df.agent == "cacla").all() and (df.env == "cartpole").all()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["agent"]["name"] == "cacla"
    assert manifest["seeds"] == [0, 1, 2]
    assert len(manifest["config_hash"]) == 64
    assert set(manifest["mjcf_hashes"]) == {"acrobot", "cartpole"}
    assert manifest["versions"]["mujoco"] and manifest["versions"]["torch"]
    assert manifest["cpu"].get("model") or manifest["cpu"]["processor"]  # a non-empty name
    assert manifest["tuned"] is None  # no tuned file was asked for
    assert (out / ".hydra" / "config.yaml").exists()
    assert not list(out.glob(".*.tmp"))  # no temporary left behind


@pytest.mark.parametrize(
    "override,message",
    [
        ("env=pendulum", "choose one of acrobot, cartpole"),
        ("agent.gamma=1.5", "invalid agent.gamma=1.5: must be in (0, 1]"),
        ("+agent.alpha=3", "unknown setting agent.alpha"),
    ],
)
def test_invalid_values_are_one_line_errors(tmp_path, override, message, cli):
    proc = cli("nfac-train", override, f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr
    assert "schema" not in lines[0]  # the schemas the YAML extends are not choices
    assert not (tmp_path / "run" / "results.parquet").exists()


@pytest.mark.parametrize(
    "values,message",
    [
        ({"env": {"name": "pendulum"}}, "invalid env.name='pendulum': must be one of acrobot"),
        ({"agent": {"name": "sarsa"}}, "invalid agent.name='sarsa': must be one of nfac, cacla"),
        ({"agent": {"gamma": 0.0}}, "invalid agent.gamma=0.0: must be in (0, 1]"),
        ({"agent": {"epsilon": -0.1}}, "invalid agent.epsilon=-0.1: must be in [0, 1]"),
        ({"agent": {"decision_each": 0}}, "invalid agent.decision_each=0: must be >= 1"),
        ({"agent": {"sigma": 0}}, "invalid agent.sigma=0.0: must be > 0"),
        ({"agent": {"error_function": "abs"}}, "must be squared or tanh"),
        ({"agent": {"critic_from_scratch": "yes"}}, "must be true or false"),
        ({"population": 0}, "invalid population=0: must be an integer >= 1"),
        ({"episodes": 0}, "invalid episodes=0: must be an integer >= 1"),
        ({"seed": -1}, "invalid seed=-1: must be an integer >= 0"),
        ({"episodes": 2.5}, "invalid episodes=2.5: must be an integer"),
    ],
)
def test_config_validation_names_the_field_and_range(values, message):
    with pytest.raises(ConfigError) as err:
        from_dict(values)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_seed_zero_survives_validation():
    assert from_dict({"seed": 0, "population": 2}).seeds == [0, 1]
