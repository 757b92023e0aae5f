"""Where the MJCF worlds live, how they are compiled, and their fingerprints (for provenance)."""

from __future__ import annotations

import hashlib
from importlib import resources
from pathlib import Path

import mujoco

from envs.tasks import TASKS

WORLDS = tuple(TASKS)  # the world registry is envs/tasks.py's (docs/extending.md)
INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "rk4": mujoco.mjtIntegrator.mjINT_RK4}


def mjcf_path(world: str) -> Path:
    """Path of a world's MJCF file, shipped as package data."""
    if world not in WORLDS:
        raise ValueError(f"unknown world {world!r}; choose one of {', '.join(WORLDS)}")
    return Path(str(resources.files("envs") / "mjcf" / f"{world}.xml"))


def load_model(world: str, integrator: str = "euler") -> mujoco.MjModel:
    """Compile a world: Euler (first-order semi-implicit, like the paper's ODE) or RK4."""
    if integrator not in INTEGRATORS:
        raise ValueError(
            f"unknown integrator {integrator!r}; choose one of {', '.join(INTEGRATORS)}"
        )
    model = mujoco.MjModel.from_xml_path(str(mjcf_path(world)))
    model.opt.integrator = INTEGRATORS[integrator]
    return model


def mjcf_hashes() -> dict[str, str]:
    """SHA-256 of every world's MJCF file: results are only comparable for identical worlds."""
    return {w: hashlib.sha256(mjcf_path(w).read_bytes()).hexdigest() for w in WORLDS}
