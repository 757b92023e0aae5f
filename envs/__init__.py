"""The paper's MuJoCo worlds: MJCF files, their rules, a batched stepper and Gymnasium envs."""

from envs.batched import BatchedWorlds, Step
from envs.gym_env import NfacEnv, register
from envs.tasks import MAX_STEPS
from envs.worlds import WORLDS, load_model, mjcf_hashes, mjcf_path

register()

__all__ = [
    "MAX_STEPS",
    "WORLDS",
    "BatchedWorlds",
    "NfacEnv",
    "Step",
    "load_model",
    "mjcf_hashes",
    "mjcf_path",
    "register",
]
