"""The report beyond the paper: six agents on three Gymnasium tasks (synthetic results in the
store's format, with known scores), rliable's aggregates, performance profiles, probabilities of
improvement, and sample efficiency against steps and CPU-seconds; the paper's worlds alone keep
their report as it was."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import load_results
from analysis.cli import main
from analysis.efficiency import efficiency_curves, with_axes
from analysis.load import check_frame
from analysis.report import benchmark_sections
from analysis.scores import FINAL_EPISODES, REFERENCES, Reference, run_scores
from analysis.spec import ENVS
from tests.helpers.synthetic import run_frame, task_facts, task_run, write_campaign

AGENTS = {"nfac": 0.5, "cacla": 0.3, "random": 0.0, "ppo": 0.6, "sac": 1.0, "td3": 0.8}
COST = {"nfac": 5e-3, "cacla": 1e-3, "random": 1e-5, "ppo": 2e-3, "sac": 2e-2, "td3": 1.5e-2}
TASKS = ("Pendulum-v1", "MountainCarContinuous-v0", "InvertedPendulum-v5")
SEEDS = 5
EPISODES = 30


def target(agent: str, seed: int) -> float:
    """The normalised score a run is built to have: its agent's level, plus 0.01 per seed."""
    return AGENTS[agent] + 0.01 * seed


def campaign_chunks() -> list[pd.DataFrame]:
    """One chunk per agent and task, all its seeds. A run earns the random return until its
    last FINAL_EPISODES episodes, then its target normalised score exactly. The engine's
    populations share one clock (cpu_time counts all its seeds); SB3's seeds time themselves."""
    chunks = []
    for task in TASKS:
        ref = REFERENCES[task.lower()]
        limit = {"Pendulum-v1": 200, "MountainCarContinuous-v0": 999}.get(task, 1000)
        for agent in AGENTS:
            runs = []
            for seed in range(SEEDS):
                returns = np.full(EPISODES, ref.random)
                returns[-FINAL_EPISODES:] = ref.random + target(agent, seed) * (
                    ref.solved - ref.random
                )
                share = 1 if agent in ("ppo", "sac", "td3") else SEEDS
                runs.append(task_run(agent, task, seed, returns, limit, COST[agent] * share))
            chunks.append(pd.concat(runs, ignore_index=True))
    return chunks


@pytest.fixture(autouse=True, scope="module")
def _world_specs_restored():
    """Loading a task's manifest makes the task known to analysis.spec (ENVS, a module global):
    this module's tasks are forgotten after it, as other modules expect the paper's worlds."""
    saved = dict(ENVS)
    yield
    ENVS.clear()
    ENVS.update(saved)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("bench")
    return write_campaign(root, campaign_chunks(), {"worlds": task_facts(*TASKS)})


@pytest.fixture(scope="module")
def report(campaign: Path) -> Path:
    assert main([str(campaign), "--resamples", "200"]) == 0
    return campaign / "report"


def test_run_scores_are_the_normalised_mean_of_the_last_episodes(campaign: Path) -> None:
    scores = run_scores(load_results(campaign))
    assert len(scores) == len(TASKS) * len(AGENTS) * SEEDS
    expected = [target(a, s) for a, s in zip(scores["agent"], scores["seed"], strict=True)]
    np.testing.assert_allclose(scores["normalised"], expected, atol=1e-9)


def test_normalisation_is_direction_aware() -> None:
    # a task where fewer is better: 500 at random, 100 solved
    fewer = Reference(random=500.0, solved=100.0, source="test")
    np.testing.assert_allclose(fewer.normalise([500, 300, 100, 50]), [0, 0.5, 1, 1.125])
    more = Reference(random=-1000.0, solved=-200.0, source="test")
    np.testing.assert_allclose(more.normalise([-1000, -600, -200]), [0, 0.5, 1])


def test_the_aggregates_table_holds_the_known_iqm_and_median(report: Path) -> None:
    table = pd.read_csv(report / "data" / "aggregates.csv").set_index("label")
    assert sorted(table.index) == sorted(AGENTS)
    for agent, level in AGENTS.items():
        row = table.loc[agent]
        # 15 scores level + 0, .01, ..., .04 three times: the middle half averages level + .02;
        # each task's mean is level + .02 too
        assert row["iqm"] == pytest.approx(level + 0.02)
        assert row["median"] == pytest.approx(level + 0.02)
        assert row["iqm_lo"] <= row["iqm"] <= row["iqm_hi"]
        assert row["iqm_hi"] - row["iqm_lo"] <= 0.04 + 1e-9  # the runs span 0.04
        assert (row["tasks"], row["runs"]) == (3, 15)


def test_probabilities_of_improvement_for_every_pair(report: Path) -> None:
    poi = pd.read_csv(report / "data" / "improvement.csv")
    assert len(poi) == 15  # every pair of six curves once
    for _, row in poi.iterrows():
        # every run of the better agent scores above every run of the worse one
        better = AGENTS[row["a"]] > AGENTS[row["b"]]
        assert (row["p"], row["lo"], row["hi"]) == ((1, 1, 1) if better else (0, 0, 0))
        assert row["tasks"] == 3


def test_performance_profiles(report: Path) -> None:
    profiles = pd.read_csv(report / "data" / "profiles.csv")
    at = profiles[np.isclose(profiles["tau"], 0.5)].set_index("label")["fraction"]
    assert at["sac"] == 1 and at["td3"] == 1 and at["ppo"] == 1 and at["random"] == 0
    assert at["nfac"] == pytest.approx(0.8)  # 0.51-0.54 above, 0.50 not (strictly above)
    for _, curve in profiles.groupby("label"):
        assert (np.diff(curve["fraction"]) <= 0).all()
        assert (curve["lo"] <= curve["fraction"]).all() and (curve["fraction"] <= curve["hi"]).all()


def test_the_report_shows_the_benchmark_beside_figure2(report: Path) -> None:
    markdown = (report / "report.md").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
    assert links == [
        "figure2.png",
        "success_rate.png",
        "aggregates.png",
        "profiles.png",
        "improvement.png",
        "efficiency.png",
    ]
    assert all((report / link).is_file() for link in links)
    for text in (
        "Beyond the paper: aggregates over tasks (rliable)",
        "Sample efficiency and cost",
        "Gymnasium's reward_threshold",
        "| SAC | 3 | 15 | 1.02 [",
    ):
        assert text in markdown
    html = (report / "report.html").read_text()
    assert html.count('<img src="data:image/png;base64,') == 6


def test_efficiency_against_steps_and_cpu_seconds(campaign: Path) -> None:
    frame = load_results(campaign)
    axes = with_axes(frame)
    last = axes.groupby(["env", "agent", "seed"]).tail(1).set_index(["env", "agent", "seed"])
    # the engine's population clock is shared by its 5 seeds; SB3's seeds time themselves
    steps = EPISODES * 200
    assert last.loc[("pendulum-v1", "nfac", 0), "cpu_seconds"] == pytest.approx(steps * 5e-3)
    assert last.loc[("pendulum-v1", "sac", 0), "cpu_seconds"] == pytest.approx(steps * 2e-2)
    assert last.loc[("pendulum-v1", "sac", 0), "env_steps"] == steps
    curves = efficiency_curves(frame, "steps")
    sac = curves[(curves.env == "pendulum-v1") & (curves.agent == "sac")]
    assert sac["x"].max() == pytest.approx(steps) and (sac["n"] == SEEDS).all()
    # the last point is the final score: the median seed's, -150 + 0.02 * (solved - random)
    ref = REFERENCES["pendulum-v1"]
    assert sac["median"].iloc[-1] == pytest.approx(ref.random + 1.02 * (ref.solved - ref.random))
    cpu = efficiency_curves(frame, "cpu")
    assert set(cpu["agent"]) == set(AGENTS)


def test_the_score_so_far_by_hand() -> None:
    run = task_run("sac", "Pendulum-v1", 0, [1.0, 2.0, 3.0], 100)
    curves = efficiency_curves(check_frame(run), "steps", points=6)  # x = 50, 100, ..., 300
    # nothing has ended by 50 (the point is left out); by 100 one episode (1), by 200 two (their
    # mean 1.5), by 300 three (2)
    assert curves["x"].tolist() == [100, 150, 200, 250, 300]
    assert curves["median"].tolist() == [1.0, 1.0, 1.5, 1.5, 2.0]


def test_the_paper_worlds_alone_get_no_benchmark_sections(tmp_path: Path) -> None:
    frame = check_frame(
        pd.concat(
            [run_frame("nfac", "acrobot", 0, [500, 300]), run_frame("sac", "cartpole", 0, [20, 30])]
        )
    )
    assert benchmark_sections(frame, tmp_path, 50, 0) == ([], {})
    assert list(tmp_path.iterdir()) == []


def test_one_campaign_per_task_gives_one_curve_per_agent(tmp_path: Path) -> None:
    """Campaigns of one task each (their names, and their runs' env.id, differ) are not
    variants of each other: an agent's runs on the three tasks are one curve."""
    chunks = campaign_chunks()
    for task in TASKS:
        runs = {
            f"{agent}-gym": {"agent": {"name": agent}, "env": {"name": "gym", "id": task}}
            for agent in AGENTS
        }
        manifest = {
            "config": {"name": f"bench-{task}", "runs": runs},
            "config_hash": task,
            "variant": {"label": "gym" if task != TASKS[0] else f"bench-{task}"},
            "worlds": task_facts(task),
        }
        mine = [c for c in chunks if c["env"].iloc[0] == task]
        write_campaign(tmp_path / task, mine, manifest)
    frame = load_results([tmp_path / task for task in TASKS])
    assert set(frame["label"]) == set(AGENTS)
    # one label over two tasks' configs needs no config hash to tell them apart
    assert set(frame.loc[frame.env != TASKS[0].lower(), "variant"]) == {"gym"}
    # two variants of one agent on one task are still two curves
    again = tmp_path / "again"
    write_campaign(again, chunks[:1], {"variant": {"label": "other"}, "worlds": task_facts(*TASKS)})
    both = load_results([tmp_path / TASKS[0], again])
    agent = chunks[0]["agent"].iloc[0]
    assert set(both.loc[both.agent == agent, "label"]) == {
        f"{agent} (bench-{TASKS[0]})",
        f"{agent} (other)",
    }


def test_a_results_file_without_rows_loads_as_no_runs(tmp_path: Path) -> None:
    """A step budget shorter than a run's first episode leaves its chunk without rows (SB3's
    runs write a frame of the columns alone): the report reads the others."""
    from nfac.engine.population import COLUMNS

    run = task_run("sac", "Pendulum-v1", 0, [-1000.0, -500.0], 200)
    empty = pd.DataFrame(columns=COLUMNS)
    write_campaign(tmp_path, [run, empty], {"worlds": task_facts("Pendulum-v1")})
    frame = load_results(tmp_path)
    assert len(frame) == 2 and frame["seed"].dtype == np.int64
    assert run_scores(frame)["score"].tolist() == [-750.0]
