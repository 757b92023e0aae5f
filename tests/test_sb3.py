"""An SB3 PPO trains on each world through the Gymnasium ids (SB3 is a test extra)."""

import numpy as np
import pytest

import envs  # noqa: F401  (registers the Gymnasium ids)

sb3 = pytest.importorskip("stable_baselines3")


@pytest.mark.parametrize("env_id", ["nfac/Acrobot-v0", "nfac/Cartpole-v0"])
def test_ppo_trains_a_few_thousand_steps(env_id):
    import torch
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    env = make_vec_env(env_id, n_envs=2, seed=0)
    model = sb3.PPO("MlpPolicy", env, n_steps=512, batch_size=128, n_epochs=2, seed=0, device="cpu")
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=2048)
    assert model.num_timesteps >= 2048
    after = list(model.policy.parameters())
    assert any(not torch.equal(a, b) for a, b in zip(before, after, strict=True))  # it learned
    obs = env.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2, 1) and np.all(np.abs(action) <= 1)
