"""Goal, time-limit, fall and rail-stop rules with their rewards and flags."""

import numpy as np
import pytest

from envs import MAX_STEPS, BatchedWorlds


def place(worlds, qpos, qvel):
    """Put world 0 in a chosen physical state mid-episode (after a reset)."""
    s = worlds.state[0]
    nq, nv = worlds.model.nq, worlds.model.nv
    s[worlds._qpos : worlds._qpos + nq] = qpos
    s[worlds._qvel : worlds._qvel + nv] = qvel


def run(worlds, action, limit=MAX_STEPS + 1):
    """Step world 0 with a constant action until its episode ends; return every step."""
    steps = []
    for _ in range(limit):
        out = worlds.step(np.array([action]))
        steps.append(out)
        if out.terminated[0] or out.truncated[0]:
            break
    return steps


def acrobot_height(obs):
    rise = 0.3 * (1 - np.cos(obs[0])) + 0.3 * (1 - np.cos(obs[0] + obs[2]))
    return np.clip(rise / 1.2, 0, 1)


def test_acrobot_starts_hanging_at_rest_whatever_the_seed():
    worlds = BatchedWorlds("acrobot", 3)
    worlds.seed([0, 1, 2])
    np.testing.assert_array_equal(worlds.reset(), np.zeros((3, 4)))


def test_acrobot_goal_gives_plus_one_and_terminates():
    worlds = BatchedWorlds("acrobot", 1)
    worlds.reset()
    place(worlds, [np.pi - 0.05, 0.0], [0.0, 0.0])  # height 0.9994 > 0.99
    out = worlds.step(np.array([0.0]))
    assert out.reward[0] == 1.0 and out.terminated[0] and not out.truncated[0]


def test_acrobot_just_below_goal_gives_zero():
    worlds = BatchedWorlds("acrobot", 1)
    worlds.reset()
    place(worlds, [np.pi - 0.3, 0.0], [0.0, 0.0])  # height ~0.978: not yet the goal
    out = worlds.step(np.array([0.0]))
    assert out.reward[0] == 0.0 and not out.terminated[0] and not out.truncated[0]


def test_acrobot_timeout_rewards_max_height_and_truncates():
    worlds = BatchedWorlds("acrobot", 1)
    worlds.reset()
    steps = run(worlds, 1.0)
    assert len(steps) == MAX_STEPS
    assert all(s.reward[0] == 0.0 for s in steps[:-1])
    last = steps[-1]
    assert last.truncated[0] and not last.terminated[0]  # the limit is not absorbing
    peak = max(acrobot_height(s.obs[0]) for s in steps)
    assert 0 < peak < 0.99
    assert last.reward[0] == pytest.approx(peak, abs=1e-12)


def test_cartpole_falls_with_minus_one_at_about_94_degrees():
    worlds = BatchedWorlds("cartpole", 1)
    worlds.seed([3])
    worlds.reset()
    steps = run(worlds, 0.0)
    assert len(steps) < MAX_STEPS
    assert all(s.reward[0] == 1.0 and not s.terminated[0] for s in steps[:-1])
    last = steps[-1]
    assert last.reward[0] == -1.0 and last.terminated[0] and not last.truncated[0]
    before, at = np.degrees(abs(steps[-2].obs[0, 2])), np.degrees(abs(last.obs[0, 2]))
    assert before < 93.9 <= at  # the pole's corner touches the ground at ~93.9 degrees
    assert abs(last.obs[0, 0]) < 0.5  # it fell; it did not hit a stop


def test_cartpole_rail_stop_gives_minus_one():
    worlds = BatchedWorlds("cartpole", 1)
    worlds.reset()
    place(worlds, [0.45, 0.0], [1.0, 0.0])  # pole upright at rest, cart sliding to the stop
    steps = run(worlds, 0.0)
    last = steps[-1]
    assert last.reward[0] == -1.0 and last.terminated[0]
    assert last.obs[0, 0] >= 0.5 and steps[-2].obs[0, 0] < 0.5
    assert len(steps) == 5


def test_cartpole_balanced_runs_500_steps_then_truncates_with_plus_one():
    worlds = BatchedWorlds("cartpole", 1)
    worlds.reset()
    place(worlds, [0.0, 0.0], [0.0, 0.0])  # exactly upright at rest: an equilibrium
    steps = run(worlds, 0.0)
    assert len(steps) == MAX_STEPS
    assert all(s.reward[0] == 1.0 for s in steps)
    assert steps[-1].truncated[0] and not steps[-1].terminated[0]
    assert not any(s.truncated[0] for s in steps[:-1])


def test_cartpole_warmup_push_is_within_spec():
    """The push's impulse (push x 0.01 s) is the system's horizontal momentum after warm-up."""
    worlds = BatchedWorlds("cartpole", 64)
    worlds.seed(list(range(64)))
    x, dx, theta, dtheta = worlds.reset().T
    momentum = 0.085 * dx + 0.038 * (dx + 0.1 * np.cos(theta) * dtheta)
    push = momentum / 0.01
    assert np.all((np.abs(push) >= 2.5 - 1e-9) & (np.abs(push) <= 5.0 + 1e-9))
    assert (push > 0).any() and (push < 0).any()
    assert np.all(theta != 0)  # the pole has started to tip


def test_actions_are_clipped_and_bad_actions_refused():
    a, b = BatchedWorlds("acrobot", 1), BatchedWorlds("acrobot", 1)
    a.reset(), b.reset()
    for _ in range(20):
        np.testing.assert_array_equal(a.step(np.array([7.0])).obs, b.step(np.array([1.0])).obs)
    with pytest.raises(ValueError, match="finite"):
        a.step(np.array([np.nan]))
    with pytest.raises(ValueError):
        a.step(np.array([0.1, 0.2]))


def test_stepping_a_finished_world_is_refused():
    worlds = BatchedWorlds("cartpole", 1)
    with pytest.raises(RuntimeError, match="reset"):
        worlds.step(np.array([0.0]))


# --- the thresholds and measures, each at its edge -------------------------------------------


def acrobot_at_height(height: float):
    """Acrobot world 0 placed at rest, straight (q2 = 0), with its tip at ``height``."""
    worlds = BatchedWorlds("acrobot", 1)
    worlds.reset()
    q1 = np.arccos(1 - 2 * height)  # height = (1 - cos q1) / 2 when the links are aligned
    place(worlds, [q1, 0.0], [0.0, 0.0])
    return worlds.step(np.array([0.0]))


@pytest.mark.parametrize("height,goal", [(0.985, False), (0.9895, False), (0.9905, True)])
def test_the_acrobot_goal_is_a_height_above_0_99(height, goal):
    out = acrobot_at_height(height)
    assert bool(out.terminated[0]) is goal and out.reward[0] == (1.0 if goal else 0.0)


@pytest.mark.parametrize("degrees,fallen", [(92.8, False), (93.3, False), (94.0, True), (95, True)])
def test_the_pole_touches_the_ground_at_93_8_degrees(degrees, fallen):
    """The pole's corner reaches the ground at 93.83 degrees (hinge 0.02 m up, pole 0.2 m long
    and 0.0133 m wide): placed at rest on either side, one step (about 0.4 degrees) decides."""
    worlds = BatchedWorlds("cartpole", 1)
    worlds.reset()
    place(worlds, [0.0, np.radians(degrees)], [0.0, 0.0])
    out = worlds.step(np.array([0.0]))
    assert bool(out.terminated[0]) is fallen and out.reward[0] == (-1.0 if fallen else 1.0)


def test_the_measures_steps_to_the_goal_and_steps_the_pole_stayed_up():
    acrobot, cartpole = BatchedWorlds("acrobot", 1).task, BatchedWorlds("cartpole", 1).task
    steps, goal = acrobot.measure(
        np.array([37, 500]), np.array([True, False]), np.array([False, True])
    )
    assert steps.tolist() == [37, 500] and goal.tolist() == [True, False]
    # the failing step does not count; 500 steps up is the goal
    steps, goal = cartpole.measure(
        np.array([10, 11, 500]), np.array([True, True, False]), np.array([False, False, True])
    )
    assert steps.tolist() == [9, 10, 500] and goal.tolist() == [False, False, True]


def test_cartpole_pushes_span_the_whole_of_2_5_to_5_newtons():
    worlds = BatchedWorlds("cartpole", 400)
    worlds.seed(list(range(400)))
    x, dx, theta, dtheta = worlds.reset().T
    push = np.abs((0.085 * dx + 0.038 * (dx + 0.1 * np.cos(theta) * dtheta)) / 0.01)
    assert push.min() < 2.55 and push.max() > 4.95
    counts, _ = np.histogram(push, bins=5, range=(2.5, 5.0))
    assert counts.min() > 40  # uniform: about 80 in each fifth
