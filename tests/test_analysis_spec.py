"""analysis/spec.py keeps its own copy of the world facts (the analysis must not import the
engine or the worlds): these tests pin that copy to envs/tasks.py, the rules the runs obey."""

from __future__ import annotations

import pytest

from analysis.spec import ENVS, HORIZON, WORLD_SPECS
from envs.tasks import MAX_STEPS, TASKS


def test_the_analysis_knows_exactly_the_engines_worlds() -> None:
    # WORLD_SPECS, not ENVS: loading a Gymnasium task's results adds it to ENVS for the process
    assert list(WORLD_SPECS) == list(TASKS)
    assert all(spec.name == name == TASKS[name].name for name, spec in WORLD_SPECS.items())
    assert all(ENVS[name] == spec for name, spec in WORLD_SPECS.items())


@pytest.mark.parametrize("world", list(TASKS))
def test_better_points_the_way_the_world_measures(world: str) -> None:
    assert ENVS[world].lower_is_better is TASKS[world].lower_is_better


def test_the_horizon_is_the_worlds_episode_limit() -> None:
    assert HORIZON == MAX_STEPS
    assert ENVS["cartpole"].goal_text == f"held the pole {MAX_STEPS} steps"


def test_titles_say_the_direction_of_better() -> None:
    assert [spec.title for spec in WORLD_SPECS.values()] == [
        "Acrobot (lower is better)",
        "Cartpole (higher is better)",
    ]
