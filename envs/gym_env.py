"""Gymnasium environments ``nfac/Acrobot-v0`` and ``nfac/Cartpole-v0`` over the batched stepper.

A Gymnasium env is a batch of one world: the rules and the physics are the batched stepper's, so a
single env and world p of a batch with the same seed and actions give identical trajectories.
Rendering goes through Gymnasium's ``MujocoRenderer`` (what ``gymnasium.envs.mujoco`` uses), from
the MJCF's ``side`` camera; headless, set ``MUJOCO_GL=egl`` (or ``osmesa``, see docs/rendering.md).
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from envs.batched import STATE_SPEC, BatchedWorlds

FPS = 100  # one frame per physics step of 0.01 s


def _has_window() -> bool:
    """A window needs a display and MuJoCo's GLFW backend (EGL and OSMesa are offscreen only);
    without them GLFW aborts the process, so "human" is offered only where it can work."""
    return bool(os.environ.get("DISPLAY")) and os.environ.get("MUJOCO_GL", "glfw") == "glfw"


RENDER_MODES = ["rgb_array", "depth_array"] + (["human"] if _has_window() else [])


class NfacEnv(gym.Env):
    """One paper world. Episodes end by ``terminated`` (absorbing) or ``truncated`` (500 steps).

    The env applies the 500-step limit itself, because Acrobot's reward at the limit (the best
    height of the episode) is part of the task; the registration also declares it as
    ``max_episode_steps`` (so ``gym.make`` adds a ``TimeLimit`` that agrees with it)."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": FPS}

    def __init__(
        self,
        world: str,
        integrator: str = "euler",
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        camera_name: str = "side",
    ):
        if render_mode == "human" and "human" not in RENDER_MODES:
            raise ValueError(
                "render_mode='human' needs a display (DISPLAY) and MUJOCO_GL unset or glfw; "
                "headless, use render_mode='rgb_array' (docs/rendering.md)"
            )
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(
                f"unknown render_mode {render_mode!r}; choose one of {', '.join(RENDER_MODES)}"
            )
        self.worlds = BatchedWorlds(world, 1, integrator)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(4,), dtype=np.float64)
        self.render_mode = render_mode
        self._render = dict(width=width, height=height, camera_name=camera_name)
        self._renderer = None  # made on the first render: no GL context unless one is drawn

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None or self.worlds.rngs[0] is not self.np_random:
            self.worlds.seed([self.np_random])
        obs = self.worlds.reset()[0]
        if self.render_mode == "human":
            self.render()
        return obs, {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (1,):
            raise ValueError(f"action must have shape (1,), got shape {action.shape}")
        out = self.worlds.step(action[None])
        if self.render_mode == "human":
            self.render()
        return out.obs[0], float(out.reward[0]), bool(out.terminated[0]), bool(out.truncated[0]), {}

    def render(self) -> np.ndarray | None:
        """The frame (``rgb_array``: ``[height, width, 3]`` uint8), or a window (``human``)."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() needs a render_mode, e.g. gym.make(id, render_mode='rgb_array')"
            )
            return None
        if self._renderer is None:
            from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

            self._data = mujoco.MjData(self.worlds.model)
            self._renderer = MujocoRenderer(self.worlds.model, self._data, **self._render)
        model = self.worlds.model
        mujoco.mj_setState(model, self._data, self.worlds.state[0], STATE_SPEC)
        mujoco.mj_forward(model, self._data)  # positions of the bodies for the scene
        return self._renderer.render(self.render_mode)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
