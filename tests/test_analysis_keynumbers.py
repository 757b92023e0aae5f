"""The paper's key numbers on runs built so that every answer is known exactly."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.keynumbers import key_numbers, medians_meet
from analysis.load import check_frame
from tests.helpers.synthetic import first_success_steps, run_frame


def runs(agent: str, env: str, firsts: list[int], values: list[int], n: int) -> list[pd.DataFrame]:
    return [
        run_frame(agent, env, seed, first_success_steps(n, first, value, env))
        for seed, (first, value) in enumerate(zip(firsts, values, strict=True))
    ]


NEVER = 10**6


@pytest.fixture(scope="module")
def numbers() -> dict[tuple[str, str], object]:
    parts = [
        # Acrobot, 1000 episodes. NFAC: 3 of 4 runs reach the goal, at episodes 10, 20, 30, with
        # best 200, 300, 400 steps -> 75% at episode 30; best at 1000 = 200 300 400 500 -> q75 425.
        *runs("nfac", "acrobot", [10, 20, 30, NEVER], [200, 300, 400, 0], 1000),
        # CACLA: 6 of 8 runs, the 6th at episode 55 (exactly 75%); best 300 x6, 500 x2 -> q75 350.
        *runs("cacla", "acrobot", [5, 15, 25, 35, 45, 55, NEVER, NEVER], [300] * 8, 1000),
        *runs("random", "acrobot", [NEVER] * 4, [0] * 4, 1000),
        # Cartpole, 800 episodes. NFAC holds 500 steps from 100, 150, 400, never: 25% at 100,
        # median 500 from 400. CACLA from 200, 300, 600, 700: 25% at 200, median 500 from 600.
        # The medians are also equal (transiently) at episodes 1-149 and 300-399.
        *runs("nfac", "cartpole", [100, 150, 400, NEVER], [500] * 4, 800),
        *runs("cacla", "cartpole", [200, 300, 600, 700], [500] * 4, 800),
        *runs("random", "cartpole", [NEVER] * 4, [0] * 4, 800),
    ]
    found = key_numbers(check_frame(pd.concat(parts)))
    return {(k.claim.key, k.curve): k for k in found}


def test_acrobot_first_episode_with_75_percent_at_goal(numbers) -> None:
    nfac, cacla = numbers["acrobot_goal_75", "NFAC"], numbers["acrobot_goal_75", "CACLA"]
    assert (nfac.value, nfac.text, nfac.paper) == (30, "30", "151")
    assert (cacla.value, cacla.text, cacla.paper) == (55, "55", "544")
    assert "6/8 runs" in cacla.note
    random = numbers["acrobot_goal_75", "Random"]
    assert random.value is None and random.text == "not reached (data ends at episode 1000)"
    assert random.paper == "—" and "0/4 runs" in random.note


def test_acrobot_75th_percentile_at_episode_1000(numbers) -> None:
    assert numbers["acrobot_q75_1000", "NFAC"].value == 425
    assert numbers["acrobot_q75_1000", "NFAC"].paper == "313"
    assert numbers["acrobot_q75_1000", "CACLA"].value == 350
    random = numbers["acrobot_q75_1000", "Random"]  # still at the 500-step limit
    assert random.value is None and random.text == "not reached"


def test_cartpole_first_episode_with_25_percent_holding(numbers) -> None:
    assert numbers["cartpole_hold_25", "NFAC"].value == 100
    assert numbers["cartpole_hold_25", "CACLA"].value == 200
    assert numbers["cartpole_hold_25", "CACLA"].paper == "1419"
    assert numbers["cartpole_hold_25", "Random"].value is None


def test_cartpole_medians_meet_for_good(numbers) -> None:
    meet = numbers["cartpole_medians_meet", "NFAC vs CACLA"]
    assert (meet.value, meet.text, meet.paper) == (600, "600", "about 2200")
    assert "from episode 600 to 800" in meet.note


def test_short_data_is_not_a_number() -> None:
    frame = check_frame(
        pd.concat(runs("nfac", "acrobot", [10, 20, NEVER, NEVER], [200, 300, 0, 0], 300))
    )
    found = {k.claim.key: k for k in key_numbers(frame) if k.curve == "NFAC"}
    q75 = found["acrobot_q75_1000"]
    assert q75.value is None and q75.text == "n/a (data ends at episode 300)"
    assert "at the last available episode (300): 500" in q75.note
    goal = found["acrobot_goal_75"]
    assert goal.value is None and goal.text == "not reached (data ends at episode 300)"
    assert "2/4 runs (50%)" in goal.note


def test_medians_that_differ_at_the_end_never_meet() -> None:
    a = pd.DataFrame({"episode": [1, 2, 3], "median": [10.0, 20.0, 500.0]})
    b = pd.DataFrame({"episode": [1, 2, 3], "median": [10.0, 20.0, 30.0]})
    assert medians_meet(a, b) is None
    assert medians_meet(a, a) == 1
    c = pd.DataFrame({"episode": [1, 2, 3, 4], "median": [10.0, 5.0, 500.0, np.nan]})
    assert medians_meet(a, c) == 3  # only common episodes count
