"""Gymnasium conventions: the declared time limit, and the batched stepper as a VectorEnv that
behaves as Gymnasium's own sync vector env over the single envs, bit for bit."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import envs  # noqa: F401  (registers the Gymnasium ids)
from envs.vector_env import NfacVectorEnv

IDS = ["nfac/Acrobot-v0", "nfac/Cartpole-v0"]


@pytest.mark.parametrize("env_id", IDS)
def test_time_limit_is_declared_at_registration(env_id):
    assert gym.spec(env_id).max_episode_steps == 500
    assert gym.make(env_id).spec.max_episode_steps == 500


def test_acrobot_truncation_reward_stays_in_the_env():
    env = gym.make(IDS[0])
    env.reset(seed=0)
    for t in range(1, 501):
        obs, reward, term, trunc, _ = env.step(np.array([np.sin(t / 20)]))
        if t < 500:
            assert (reward, term, trunc) == (0.0, False, False)
    peak = env.unwrapped.worlds.memory[0]  # the episode's best normalised height
    assert trunc and not term and reward == peak > 0


def trace(vec, seed, steps, rng):
    """Everything a vector env returns over ``steps`` random steps."""
    obs, _ = vec.reset(seed=seed)
    out = [obs]
    finals = []
    for _ in range(steps):
        obs, r, term, trunc, info = vec.step(rng.uniform(-1.2, 1.2, (vec.num_envs, 1)))
        out += [obs, r, term, trunc]
        if "_final_obs" in info:
            finals += [np.stack(info["final_obs"][info["_final_obs"]]), info["_final_obs"]]
    return out, finals


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("env_id", IDS)
def test_vector_entry_point_equals_the_sync_vector_env(env_id, mode):
    steps = 1100 if "Acrobot" in env_id else 400  # Acrobot: two time limits; Cartpole: many falls
    fast = gym.make_vec(env_id, 4, vectorization_mode="vector_entry_point", autoreset_mode=mode)
    assert isinstance(fast.unwrapped, NfacVectorEnv)
    assert fast.metadata["autoreset_mode"] == mode
    sync = gym.make_vec(
        env_id, 4, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}
    )
    a, fa = trace(fast, 3, steps, np.random.default_rng(0))
    b, fb = trace(sync, 3, steps, np.random.default_rng(0))
    assert len(a) == len(b) and len(fa) == len(fb)
    for x, y in zip(a + fa, b + fb, strict=True):
        np.testing.assert_array_equal(x, y)
    ended = np.sum([t | u for t, u in zip(a[3::4], a[4::4], strict=True)])
    assert ended >= 4  # the traces cover episode ends and autoresets


def test_vector_env_checks_its_arguments():
    with pytest.raises(ValueError, match="does not render"):
        NfacVectorEnv(2, "cartpole", render_mode="rgb_array")
    with pytest.raises(ValueError, match="need 2 seeds"):
        NfacVectorEnv(2, "cartpole").reset(seed=[1, 2, 3])


def test_reset_mask_resets_only_those_worlds():
    vec = NfacVectorEnv(3, "cartpole")
    first, _ = vec.reset(seed=0)
    moved, *_ = vec.step(np.zeros((3, 1)))
    again, _ = vec.reset(seed=0, options={"reset_mask": np.array([True, False, False])})
    np.testing.assert_array_equal(again[0], first[0])
    np.testing.assert_array_equal(again[1:], moved[1:])
