"""Per-episode quantiles and success rates over runs, on hand-made runs with known answers."""

from __future__ import annotations

import pandas as pd
import pytest
from scipy import stats

from analysis.curves import quantile_curves, success_curves
from analysis.load import check_frame
from tests.helpers.synthetic import run_frame

# Acrobot steps per run; the last run is one episode shorter than the others.
STEPS = [
    [500, 400, 450],  # best 500 400 400
    [300, 350, 200],  # best 300 300 200
    [500, 500, 100],  # best 500 500 100
    [450, 250, 260],  # best 450 250 250
    [480, 470],  # best 480 470 (no episode 3)
]


@pytest.fixture
def frame() -> pd.DataFrame:
    return check_frame(
        pd.concat([run_frame("nfac", "acrobot", seed, s) for seed, s in enumerate(STEPS)])
    )


def test_quantiles_over_runs_per_episode(frame: pd.DataFrame) -> None:
    curves = quantile_curves(frame).set_index("episode")
    # 5 runs: quartiles and median are the 2nd, 3rd and 4th smallest best-so-far values.
    assert curves.loc[1, ["n", "q25", "median", "q75"]].tolist() == [5, 450, 480, 500]
    assert curves.loc[2, ["n", "q25", "median", "q75"]].tolist() == [5, 300, 400, 470]
    # Episode 3 exists in 4 runs only: 100 200 250 400, linear interpolation.
    assert curves.loc[3, ["n", "q25", "median", "q75"]].tolist() == [4, 175, 225, 287.5]


def test_success_rate_counts_goal_reached_so_far(frame: pd.DataFrame) -> None:
    success = success_curves(frame).set_index("episode")
    assert success["successes"].tolist() == [3, 4, 4]
    assert success["n"].tolist() == [5, 5, 4]
    assert success["rate"].tolist() == [0.6, 0.8, 1.0]
    ci = stats.binomtest(3, 5).proportion_ci(method="wilson")
    assert success.loc[1, "lo"] == pytest.approx(ci.low)
    assert success.loc[1, "hi"] == pytest.approx(ci.high)
