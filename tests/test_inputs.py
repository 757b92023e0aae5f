"""What an agent sees (nfac/engine/inputs.py): the raw observation, z-scored by each agent's own
running statistics, with the elapsed fraction of the episode appended."""

import numpy as np
import pytest

from nfac.engine.inputs import MIN_STD, Inputs
from nfac.engine.population import PopulationRun
from tests.conftest import train_config


def test_raw_observations_pass_through_and_the_time_input_adds_one_column():
    obs = np.array([[0.5, -1.0, 2.0], [3.0, 4.0, 5.0]])
    plain = Inputs(2, 3, standard_score=False, time_input=False)
    assert plain.dim == 3 and plain.see(np.array([0, 1]), obs, np.array([0, 0])) is obs
    timed = Inputs(2, 3, standard_score=False, time_input=True, horizon=500)
    assert timed.dim == 4
    x = timed.see(np.array([0, 1]), obs, np.array([100, 250]))
    np.testing.assert_array_equal(x, np.column_stack([obs, [0.2, 0.5]]))


def test_standard_scores_use_every_observation_seen_so_far():
    rng = np.random.default_rng(0)
    history = rng.normal(loc=[1.0, -3.0], scale=[2.0, 0.5], size=(20, 2))
    inputs = Inputs(1, 2, standard_score=True, time_input=False)
    for t, obs in enumerate(history):
        x = inputs.see(np.array([0]), obs[None], np.array([t]))
        seen = history[: t + 1]
        std = np.maximum(seen.std(axis=0), MIN_STD)  # the population std, floored
        np.testing.assert_allclose(x[0], (obs - seen.mean(axis=0)) / std, rtol=1e-10, atol=1e-12)
    assert x.shape == (1, 2)


def test_a_constant_input_is_not_blown_up():
    inputs = Inputs(1, 1, standard_score=True, time_input=False)
    for value in (2.0, 2.0, 2.0 + 1e-6):
        x = inputs.see(np.array([0]), np.array([[value]]), np.array([0]))
    assert abs(x[0, 0]) < 1e-3  # a tiny change over a floored std, not a huge z-score


def test_each_agent_keeps_its_own_statistics():
    together = Inputs(3, 1, standard_score=True, time_input=True, horizon=10)
    alone = Inputs(1, 1, standard_score=True, time_input=True, horizon=10)
    for t, (a, b) in enumerate([(1.0, 5.0), (2.0, 7.0), (4.0, 0.0)]):
        x = together.see(np.array([0, 2]), np.array([[a], [b]]), np.array([t, t]))
        y = alone.see(np.array([0]), np.array([[b]]), np.array([t]))
        np.testing.assert_array_equal(x[1], y[0])
    assert together.count.tolist() == [3, 0, 3]


@pytest.mark.parametrize("world,time_input", [("cartpole", False), ("acrobot", True)])
def test_the_run_feeds_the_agents_these_inputs(world, time_input):
    cfg = train_config("cacla", world, standard_score=True, time_input=time_input)
    run = PopulationRun(cfg)
    assert run.agent.actor.inputs == run.worlds.obs_dim + int(time_input)
