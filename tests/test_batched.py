"""The batched stepper: determinism, independence of worlds, equality with Gymnasium and MjData."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401  (registers the Gymnasium ids)
from envs import BatchedWorlds, NfacEnv

WORLDS = ["acrobot", "cartpole"]


def policy_actions(seed, n):
    return np.random.default_rng(seed).uniform(-1.2, 1.2, size=n)  # some beyond the clip


def rollout_single_env(env, seed, actions, episodes):
    """Observations and rewards of a Gymnasium env over several episodes."""
    trace = []
    obs, _ = env.reset(seed=seed)
    trace.append(obs)
    k, done_episodes = 0, 0
    while done_episodes < episodes:
        obs, r, term, trunc, _ = env.step(np.array([actions[k]]))
        k += 1
        trace.append(np.r_[obs, r, term, trunc])
        if term or trunc:
            done_episodes += 1
            obs, _ = env.reset()
            trace.append(obs)
    return trace, k


@pytest.mark.parametrize("world", WORLDS)
def test_world_p_of_a_batch_equals_a_single_gym_env_bit_for_bit(world):
    seeds = [11, 0, 7, 3]
    p = 2
    actions = policy_actions(5, 2000)
    single, used = rollout_single_env(gym.make(f"nfac/{world.title()}-v0"), seeds[p], actions, 3)

    worlds = BatchedWorlds(world, len(seeds))
    worlds.seed(seeds)
    batch_trace = [worlds.reset()[p]]
    other = np.random.default_rng(9)
    for k in range(used):
        acts = other.uniform(-1, 1, len(seeds))
        acts[p] = actions[k]
        live = np.flatnonzero(~worlds.finished)
        out = worlds.step(acts[live], live)
        i = int(np.flatnonzero(live == p)[0])
        batch_trace.append(np.r_[out.obs[i], out.reward[i], out.terminated[i], out.truncated[i]])
        ended = live[out.terminated | out.truncated]
        if len(ended):
            obs = worlds.reset(ended)
            if p in ended:
                batch_trace.append(obs[int(np.flatnonzero(ended == p)[0])])
    assert len(batch_trace) == len(single)
    for a, b in zip(batch_trace, single, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("world", WORLDS)
def test_same_seed_same_trajectory_and_seed_zero_works(world):
    def trace(seed):
        worlds = BatchedWorlds(world, 2)
        worlds.seed([seed, seed + 1])
        obs = [worlds.reset()]
        for a in policy_actions(1, 100):
            live = np.flatnonzero(~worlds.finished)
            if len(live) == 0:
                break
            obs.append(worlds.step(np.full(len(live), a), live).obs)
        return np.concatenate(obs)

    np.testing.assert_array_equal(trace(0), trace(0))
    if world == "cartpole":  # only the cartpole's start is random
        assert not np.array_equal(trace(0)[:2], trace(1)[:2])


def test_seed_zero_is_a_seed_not_a_default():
    env = NfacEnv("cartpole")
    zero, _ = env.reset(seed=0)
    again, _ = env.reset(seed=0)
    one, _ = env.reset(seed=1)
    np.testing.assert_array_equal(zero, again)
    assert not np.array_equal(zero, one)
    worlds = BatchedWorlds("cartpole", 1)
    worlds.seed([0])
    np.testing.assert_array_equal(worlds.reset()[0], zero)


@pytest.mark.parametrize("world", WORLDS)
def test_batched_state_stepping_equals_a_persistent_mjdata(world):
    """Stepping state vectors in C is the same physics as mj_step on one MjData per world."""
    worlds = BatchedWorlds(world, 1)
    worlds.seed([4])
    worlds.reset()
    data = mujoco.MjData(worlds.model)
    mujoco.mj_setState(worlds.model, data, worlds.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    for a in policy_actions(2, 15):
        out = worlds.step(np.array([a]))
        data.ctrl[0] = np.clip(a, -1, 1)
        mujoco.mj_step(worlds.model, data)
        expected = np.empty_like(worlds.state[0])
        mujoco.mj_getState(worlds.model, data, expected, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        np.testing.assert_array_equal(worlds.state[0], expected)
        if out.terminated[0] or out.truncated[0]:
            break


@pytest.mark.parametrize("env_id", ["nfac/Acrobot-v0", "nfac/Cartpole-v0"])
def test_gymnasium_env_checker_passes(env_id):
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


def test_gym_env_refuses_bad_actions():
    env = NfacEnv("acrobot")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(1,\)"):
        env.step(np.array([0.1, 0.2]))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.inf]))
