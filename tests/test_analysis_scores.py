"""The aggregates' normalisation (analysis/scores.py) held to the tasks it names: the solved
scores to envs/gym_tasks.py's thresholds, a random score to a fresh measurement."""

from __future__ import annotations

import pytest

from analysis.scores import REFERENCES
from envs.gym_tasks import CONVENTIONS
from nfac.config import compose
from nfac.engine.population import PopulationRun


def test_solved_scores_are_the_tasks_thresholds_where_they_have_one() -> None:
    ids = {task.lower(): task for task in CONVENTIONS}
    assert set(REFERENCES) == set(ids)
    for name, reference in REFERENCES.items():
        threshold = CONVENTIONS[ids[name]].threshold
        if threshold is None:  # Pendulum: a stated reference, and the text says whose
            assert "no Gymnasium threshold" in reference.source
        else:
            assert reference.solved == threshold and "reward_threshold" in reference.source
        assert reference.solved > reference.random  # every task here: higher is better


def test_the_random_score_is_the_random_agents_measured_return() -> None:
    # as benchmarks/random_returns.py measures it: seeds 0-99, 10 episodes each
    cfg = compose(
        "random", "gym", "env.id=InvertedPendulum-v5", "population=100", "episodes=10",
        "seed=0", "progress=false",
    )  # fmt: skip
    measured = PopulationRun(cfg).run()["measure"].mean()
    assert REFERENCES["invertedpendulum-v5"].random == pytest.approx(measured, abs=0.05)
