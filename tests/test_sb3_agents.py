"""Stable-Baselines3's agents (agent=ppo|sac|td3): rl-baselines3-zoo's settings per task, tiny
runs on a standard task and on the paper's worlds, a seed alone equal to itself inside a
population, the budgets, the models written, and a tiny campaign."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from nfac.campaign import Campaign, run_campaign
from nfac.campaign.worker import chunk_problem, paths
from nfac.config import compose
from nfac.engine.baselines import BaselineRun, make_run
from nfac.engine.population import COLUMNS, TIMES

sb3 = pytest.importorskip("stable_baselines3")

BIN = Path(sys.executable).parent
# a few hundred steps: failing Cartpole episodes last tens of steps
TINY = {
    "ppo": ["agent.n_steps=64", "agent.batch_size=32", "agent.n_envs=1"],
    "sac": ["agent.learning_starts=40", "agent.batch_size=32", "agent.net_arch=[32,32]"],
    "td3": ["agent.learning_starts=40", "agent.batch_size=32", "agent.net_arch=[32,32]"],
}
COLS = [c for c in COLUMNS if c not in TIMES]


def tiny(agent: str, *more: str):
    return compose(agent, "cartpole", "episodes=6", "population=2", *TINY[agent], *more)


def test_the_zoos_values_fill_what_the_command_line_leaves_unset():
    sac = compose("sac", "gym", "env.id=Pendulum-v1").agent
    assert sac.learning_rate == 1e-3  # conf/zoo/sac.yaml, Pendulum-v1
    assert sac.buffer_size == 1_000_000 and sac.ent_coef == "auto"  # SB3's defaults
    car = compose("sac", "gym", "env.id=MountainCarContinuous-v0").agent
    assert (car.use_sde, car.train_freq, car.net_arch, car.ent_coef) == (True, 32, [64, 64], "0.1")
    mine = compose("sac", "gym", "env.id=Pendulum-v1", "agent.learning_rate=0.01").agent
    assert mine.learning_rate == 0.01  # the command line wins
    pole = compose("ppo", "cartpole").agent  # the zoo's InvertedPendulum entry
    assert (pole.n_steps, pole.gamma, pole.normalize) == (32, 0.999, True)
    td3 = compose("td3", "gym", "env.id=Pendulum-v1").agent
    assert (td3.noise_type, td3.noise_std, td3.learning_starts) == ("normal", 0.1, 1000)
    other = compose("td3", "gym", "env.id=InvertedPendulum-v5").agent  # not in the table
    assert (other.noise_type, other.learning_starts, other.net_arch) == ("none", 100, [400, 300])


@pytest.mark.parametrize("agent", ["ppo", "sac", "td3"])
def test_a_tiny_run_trains_each_seed_to_its_episodes_and_keeps_its_model(agent):
    cfg = tiny(agent)
    run = make_run(cfg)
    assert isinstance(run, BaselineRun)
    df = run.run()
    assert list(df.columns) == COLUMNS and set(df.env) == {"cartpole"}
    assert df.groupby("seed").episode.apply(list).tolist() == [list(range(1, 7))] * 2
    assert (df.groupby("seed")["steps"].cummax() == df["best"]).all()  # Cartpole: higher
    assert (df["measure"] == df["steps"]).all()  # the paper's world keeps its measure
    assert (df.wall_time > 0).all() and (df.cpu_time > 0).all() and run.finished
    model = getattr(sb3, agent.upper()).load(io.BytesIO(run.models[1]), device="cpu")
    action, _ = model.predict(np.zeros(4), deterministic=True)
    assert action.shape == (1,) and abs(float(action[0])) <= 1
    alone = make_run(cfg, seeds=[1]).run()  # a seed alone equals itself inside the population
    pd.testing.assert_frame_equal(df[df.seed == 1][COLS].reset_index(drop=True), alone[COLS])


def test_a_step_budget_ends_training_before_the_episodes():
    cfg = compose(
        "ppo", "gym", "env.id=Pendulum-v1", "episodes=50", "population=1", "agent.steps=850"
    )
    df = make_run(cfg).run()
    # Pendulum's episodes are 200 steps; 4 copies (the zoo's n_envs) share the 850 steps
    assert df.episode.tolist() == [1, 2, 3, 4] and (df.steps == 200).all()
    run = make_run(dataclass_with(cfg, n_envs=1, steps=450)).run()
    assert run.episode.tolist() == [1, 2] and (run.steps == 200).all()
    assert (run["measure"] == run["return"]).all() and not run.goal.any()


def dataclass_with(cfg, **agent):
    import dataclasses

    return dataclasses.replace(cfg, agent=dataclasses.replace(cfg.agent, **agent))


def test_a_tiny_campaign_of_sb3_agents_equals_its_runs(tmp_path):
    configs = [tiny("sac"), tiny("ppo")]
    campaign = Campaign.of("sb3", configs, chunk_size=1)
    assert run_campaign(campaign, tmp_path, backend_name="sequential", progress=False) == []
    for chunk in campaign.chunks():
        assert chunk_problem(paths(tmp_path, chunk.name).results, chunk) is None
    for cfg in configs:
        stored = pd.concat(
            pd.read_parquet(p) for p in sorted((tmp_path / "chunks").glob(f"{cfg.agent.name}-*"))
        ).reset_index(drop=True)
        pd.testing.assert_frame_equal(stored[COLS], make_run(cfg).run()[COLS])
    record = json.loads((tmp_path / "manifest.json").read_text())
    assert record["worlds"]["cartpole"]["measure"] == "steps"
    # a rerun finds every chunk done and trains nothing
    assert run_campaign(campaign, tmp_path, backend_name="sequential", progress=False) == []


def test_nfac_train_with_an_sb3_agent_writes_its_models(tmp_path):
    out = tmp_path / "run"
    args = ["agent=td3", "env=cartpole", "population=2", "episodes=3", *TINY["td3"]]
    done = subprocess.run(
        [str(BIN / "nfac-train"), *args, "progress=false", f"hydra.run.dir={out}"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert {p.name for p in out.glob("model-*.zip")} == {"model-0.zip", "model-1.zip"}
    record = json.loads((out / "manifest.json").read_text())
    assert record["config"]["agent"]["noise_type"] == "normal"  # resolved, as trained
    assert len(pd.read_parquet(out / "results.parquet")) == 6
