"""A budget in environment steps for every agent (``steps=N``; a campaign's ``steps: {world: N}``):
the engine's agents stop at their N-th step and leave the episode it cuts unrecorded, as SB3's
agents do; a seed alone equals itself inside a population; campaigns pass it to every run and
accept seeds that end with fewer episodes; the cost estimate projects it per step."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from nfac.campaign import Campaign, define
from nfac.campaign.worker import chunk_problem, paths, write_chunk
from nfac.config import ConfigError, compose
from nfac.engine.baselines import make_run
from nfac.engine.cost import Sample, Window, budget_episodes
from nfac.engine.population import COLUMNS, TIMES

COLS = [c for c in COLUMNS if c not in TIMES]


def task(agent: str, *more: str):
    """InvertedPendulum's episodes end when the pole falls: their lengths vary."""
    return compose(agent, "gym", "env.id=InvertedPendulum-v5", "population=3", *more)


@pytest.mark.parametrize("agent", ["random", "cacla"])
def test_a_step_budget_keeps_the_episodes_that_end_within_it(agent):
    free = make_run(task(agent, "episodes=40")).run()
    budget = 150
    capped = make_run(task(agent, "episodes=40", f"steps={budget}")).run()
    for seed, rows in free.groupby("seed"):
        total = rows.steps.cumsum()
        assert total.iloc[-1] > budget  # the budget binds before the 40 episodes end
        kept = rows[total <= budget].reset_index(drop=True)[COLS]
        ours = capped[capped.seed == seed].reset_index(drop=True)[COLS]
        # the same episodes up to the budget (nothing else changes), and none past it
        pd.testing.assert_frame_equal(ours, kept)
    assert (capped.groupby("seed").steps.sum() <= budget).all()


def test_a_seed_alone_equals_itself_inside_a_population_under_a_step_budget():
    cfg = task("cacla", "episodes=40", "steps=250")
    together = make_run(cfg).run()
    alone = make_run(cfg, seeds=[2]).run()
    pd.testing.assert_frame_equal(
        together[together.seed == 2].reset_index(drop=True)[COLS], alone[COLS]
    )


def test_the_episodes_still_end_a_run_that_the_steps_do_not():
    df = make_run(task("random", "episodes=3", "steps=100000")).run()
    assert df.groupby("seed").episode.max().tolist() == [3, 3, 3]


def test_a_step_budget_on_the_paper_world_counts_its_physics_steps():
    cfg = compose("random", "cartpole", "population=2", "episodes=500", "steps=400")
    df = make_run(cfg).run()
    assert (df.groupby("seed").steps.sum() <= 400).all()
    assert df.groupby("seed").episode.max().max() < 500


def test_an_invalid_step_budget_is_refused():
    with pytest.raises(ConfigError, match="invalid steps=0"):
        compose("random", "cartpole", "steps=0")


def test_sb3_agents_take_the_runs_step_budget():
    pytest.importorskip("stable_baselines3")
    cfg = compose(
        "ppo", "gym", "env.id=Pendulum-v1", "episodes=50", "population=1", "agent.n_envs=1"
    )
    df = make_run(dataclasses.replace(cfg, steps=450)).run()
    assert df.episode.tolist() == [1, 2] and (df.steps == 200).all()
    both = dataclasses.replace(cfg, steps=650, agent=dataclasses.replace(cfg.agent, steps=450))
    assert make_run(both).run().episode.tolist() == [1, 2]  # the smaller budget wins


SPEC = {"name": "b", "seeds": 2, "agents": ["random", "cacla"], "worlds": ["gym"]}
PENDULUM = {"name": "gym", "id": "InvertedPendulum-v5"}


def test_a_campaign_gives_every_run_its_worlds_step_budget():
    campaign = define({**SPEC, "steps": {"gym": 5000}}, env=PENDULUM)
    for run in campaign.runs.values():
        assert run["steps"] == 5000 and run["episodes"] == 5000  # the most 5000 steps can hold
    capped = define({**SPEC, "steps": {"gym": 5000}, "episodes": {"gym": 25}}, env=PENDULUM)
    assert {r["episodes"] for r in capped.runs.values()} == {25}
    # a campaign without a budget keeps its runs' configs (and hashes) as they were
    plain = define({**SPEC, "episodes": {"gym": 25}}, env=PENDULUM)
    assert all("steps" not in run for run in plain.runs.values())


def test_a_campaign_refuses_an_invalid_step_budget():
    with pytest.raises(ConfigError, match="invalid campaign.steps.gym=-1"):
        define({**SPEC, "steps": {"gym": -1}}, env=PENDULUM)


def test_a_finished_chunk_may_hold_fewer_episodes_under_a_step_budget(tmp_path):
    cfg = task("random", "episodes=1000", "steps=120")
    (chunk,) = Campaign.of("b", [cfg], chunk_size=3).chunks()
    df = make_run(cfg, seeds=list(chunk.seeds)).run()
    assert (df.groupby("seed").episode.max() < 1000).all()
    path = paths(tmp_path, chunk.name).results
    path.parent.mkdir(parents=True)
    write_chunk(df, path, chunk)
    assert chunk_problem(path, chunk) is None
    no_budget = dataclasses.replace(chunk, config={**chunk.config, "steps": None})
    write_chunk(df, path, no_budget)
    assert chunk_problem(path, no_budget) == "short of episodes (truncated)"


def test_the_estimate_of_a_step_budget_is_projected_per_step():
    cfg = task("random", "episodes=100000", "steps=20000")
    assert budget_episodes(cfg) == (20, 20000)  # 20000 steps hold 20 episodes of 1000 at least
    assert budget_episodes(task("random", "episodes=300")) == (300, None)
    # 2 seeds sampled: 4 episodes of 50 steps each in 2 CPU-s, then 4 of 100 steps in 8 CPU-s
    sample = Sample("x", 20, 2, [Window(0, 2, 2.0, 4, 50.0), Window(2, 4, 8.0, 4, 100.0)], 1000)
    assert sample.per_step() == pytest.approx(8.0 / 400)
    # measured 5 CPU-s and 300 steps per seed; the other 700 steps at 0.02 CPU-s each
    assert sample.per_seed() == pytest.approx(5.0 + 700 * 0.02)
    done = dataclasses.replace(sample, finished=True)
    assert done.per_seed() == pytest.approx(5.0)
    assert "ms per step" in sample.summary() and "of 1000 steps" in sample.summary()
    assert np.isnan(Sample("y", 20, 2, budget=1000).per_seed())


def test_a_window_that_measured_nothing_falls_back_to_the_whole_sample():
    # an SB3 run trained afresh can come out cheaper than the windows before: its window is 0
    sample = Sample("x", 20, 2, [Window(0, 2, 6.0, 4, 50.0), Window(2, 4, 0.0, 4, 100.0)], 1000)
    assert sample.per_step() == pytest.approx(6.0 / 600)


def test_the_sample_of_a_step_budget_follows_the_episodes_it_holds():
    from nfac.engine.cost import assumption, measure

    cfg = task("random", "episodes=100000", "steps=20000")  # episodes of about 6 steps
    (sample,) = measure({"r": cfg}, budget=5.0, seeds=2).values()
    # it starts from 20 episodes (20000 steps at 1000 a episode) and then takes the episodes
    # that 20000 steps hold at the length it sees, far more than 20
    assert sample.episodes > 1000 and sample.reached > 20
    assert sample.budget == 20000 and not sample.finished
    assert "of each run's episodes or steps" in assumption({"r": sample})
