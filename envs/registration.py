"""The paper's worlds as Gymnasium ids. Registered by name (``envs.gym_env:NfacEnv``), so that
registering starts no MuJoCo: the physics loads when an env is made."""

from __future__ import annotations

import gymnasium as gym

from envs.tasks import MAX_STEPS, TASKS

IDS = {world: f"nfac/{world.capitalize()}-v0" for world in TASKS}  # nfac/Acrobot-v0, ...


def register() -> None:
    """Register the paper's worlds with Gymnasium (idempotent), with their batched stepper as the
    vector entry point: ``gym.make_vec(id, n, vectorization_mode="vector_entry_point")``."""
    for world, env_id in IDS.items():
        if env_id not in gym.registry:
            gym.register(
                env_id,
                entry_point="envs.gym_env:NfacEnv",
                vector_entry_point="envs.vector_env:NfacVectorEnv",
                max_episode_steps=MAX_STEPS,
                kwargs={"world": world},
            )
