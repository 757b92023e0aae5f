"""Stable-Baselines3's final models in a run directory: ``model-<seed>.zip`` (SB3's own format,
``PPO.load`` / ``SAC.load`` / ``TD3.load``), and ``model-<seed>.normalize.npz`` with
VecNormalize's observation statistics where the agent normalised (plain arrays)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np


def model_files(run) -> dict[str, Callable[[str], None]]:
    """A run's model files as the run writer takes them (``name -> write(path)``); none for
    the engine's agents (their actors are ``policy.npz``)."""
    files: dict[str, Callable[[str], None]] = {}
    for seed, data in getattr(run, "models", {}).items():
        files[f"model-{seed}.zip"] = lambda tmp, data=data: Path(tmp).write_bytes(data)
    for seed, stats in getattr(run, "normalizers", {}).items():
        files[f"model-{seed}.normalize.npz"] = lambda tmp, stats=stats: _write_npz(tmp, stats)
    return files


def _write_npz(path: str, arrays: dict[str, np.ndarray]) -> None:
    with open(path, "wb") as f:
        np.savez(f, **arrays)
