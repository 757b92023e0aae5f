"""The paper's MuJoCo worlds: MJCF files, their rules, a batched stepper and Gymnasium envs;
and any Gymnasium task with Box observations and actions as a world (``envs.gym_tasks``,
``envs.GymWorlds``).

Importing ``envs`` registers the Gymnasium ids (``nfac/Acrobot-v0``, ``nfac/Cartpole-v0``) and
loads the rules (``envs.tasks``), not the physics: MuJoCo starts with the first use of the
stepper, the models or an env (``envs.BatchedWorlds``, ``envs.load_model``, ``gym.make``). So
the settings and the analysis can read the worlds' rules without starting MuJoCo.
"""

from typing import Any

from envs.registration import IDS, register
from envs.tasks import MAX_STEPS

register()

__all__ = [
    "IDS",
    "MAX_STEPS",
    "WORLDS",
    "BatchedWorlds",
    "GymWorlds",
    "NfacEnv",
    "Step",
    "load_model",
    "mjcf_hashes",
    "mjcf_path",
    "register",
]


def __getattr__(name: str) -> Any:
    """The stepper, the env and the models, imported on first use (they import MuJoCo)."""
    if name in ("BatchedWorlds", "Step"):
        from envs import batched as module
    elif name == "GymWorlds":
        from envs import gym_world as module
    elif name == "NfacEnv":
        from envs import gym_env as module
    elif name in ("WORLDS", "load_model", "mjcf_hashes", "mjcf_path"):
        from envs import worlds as module
    else:
        raise AttributeError(f"module 'envs' has no attribute {name!r}")
    return getattr(module, name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
