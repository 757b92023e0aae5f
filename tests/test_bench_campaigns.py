"""The benchmark campaigns beyond the paper (sweeps/campaign/bench-*.yaml): each composes, holds
the six agents on its task with at least 10 seeds and one budget in environment steps for every
agent, and starts: a one-seed, few-step override of each runs end to end into a report."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

import nfac.cli.campaign  # noqa: F401  (registers conf/campaign.yaml's root schema)
from nfac.campaign import define

CAMPAIGN = [sys.executable, "-c", "from nfac.cli.campaign import main; main()"]
REPORT = [sys.executable, "-m", "analysis.cli"]
BENCH = {
    "bench-pendulum": ("Pendulum-v1", 20000),
    "bench-mountaincar": ("MountainCarContinuous-v0", 50000),
    "bench-invertedpendulum": ("InvertedPendulum-v5", 20000),
}
AGENTS = {"nfac", "cacla", "random", "ppo", "sac", "td3"}
# PPO's zoo reference on Pendulum is at 100k steps: the agents that campaign affords
BUDGETS = {**BENCH, "bench-pendulum-100k": ("Pendulum-v1", 100000)}
AGENTS_OF = {"bench-pendulum-100k": {"nfac", "cacla", "random", "ppo"}}


def definition(name: str) -> dict:
    with initialize_config_module("conf", version_base="1.3"):
        node = compose("campaign", overrides=[f"campaign={name}"]).campaign
    return OmegaConf.to_container(node, resolve=True)


@pytest.mark.parametrize("name", sorted(BUDGETS))
def test_a_benchmark_campaign_gives_every_agent_one_step_budget(name: str) -> None:
    task, steps = BUDGETS[name]
    campaign = define(definition(name))
    runs = campaign.runs.values()
    assert {run["agent"]["name"] for run in runs} == AGENTS_OF.get(name, AGENTS)
    for run in runs:
        assert run["env"]["id"] == task and run["population"] >= 10
        assert run["steps"] == steps
        # the episodes never end a run before its steps do: Pendulum's hold exactly 200 steps
        limit = 200 if task == "Pendulum-v1" else 1
        assert run["episodes"] * limit >= steps


@pytest.mark.slow
def test_the_benchmark_campaigns_start_and_report_together(tmp_path: Path) -> None:
    """One seed of each, a few hundred steps, run for real, and one report over the three."""
    outs = []
    for name in sorted(BENCH):
        out = tmp_path / name
        task, _ = BENCH[name]
        # an episode at least, for each of PPO's 4 copies of Pendulum too
        steps = {"MountainCarContinuous-v0": 1000, "Pendulum-v1": 1000}.get(task, 400)
        tiny = [
            f"campaign={name}",
            "campaign.seeds=1",
            f"campaign.steps.gym={steps}",
            f"campaign.episodes.gym={steps}",
            "campaign.chunk_size=1",
            "+campaign.overrides.nfac.agent.actor_epochs=20",
            "+campaign.overrides.nfac.agent.critic_epochs=20",
            "+campaign.overrides.sac.agent.learning_starts=50",
            "+campaign.overrides.td3.agent.learning_starts=50",
            "+campaign.overrides.ppo.agent.n_steps=64",
            "+campaign.overrides.ppo.agent.batch_size=32",
            "backend=sequential",
            "progress=false",
            "estimate_budget=0",
            f"out={out}",
        ]
        done = subprocess.run(
            [*CAMPAIGN, *tiny], cwd=tmp_path, capture_output=True, text=True, timeout=900
        )
        assert done.returncode == 0, done.stderr
        frame = pd.read_parquet(out / "chunks")
        assert set(frame.agent) == AGENTS
        assert (frame.groupby("agent").steps.sum() <= steps).all()
        outs.append(str(out))
    done = subprocess.run(
        [*REPORT, *outs, "-o", str(tmp_path / "report"), "--resamples", "50"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    scores = pd.read_csv(tmp_path / "report" / "data" / "aggregates.csv")
    # one curve per agent across the three campaigns (one task each), over the three tasks
    assert set(scores["label"]) == AGENTS and set(scores["tasks"]) == {3}
