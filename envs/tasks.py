"""The rules of each world, vectorised over a batch of worlds: observation, reward, termination.

These rules exist once; the batched stepper and the Gymnasium environments both use them.
Every function takes arrays with a leading batch dimension ``[n, ...]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the rules read a compiled model; importing them starts no MuJoCo
    import mujoco

MAX_STEPS = 500  # episode length limit of the paper

# What a world's episodes are measured by (the results' `measure` column, which best-so-far
# follows): a paper world by steps (its rules' `measure` below), a Gymnasium task by its return
# (envs/gym_tasks.py). docs/extending.md lists what reads them; tests/test_extending.py runs each.
STEPS, RETURN = "steps", "return"
MEASURES = (STEPS, RETURN)


@dataclass(frozen=True)
class Outcome:
    """Reward and flags of one step for a batch of worlds, plus the updated episode memory."""

    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    memory: np.ndarray


def wrap_angle(theta: np.ndarray) -> np.ndarray:
    """Wrap angles to [-pi, pi)."""
    return (theta + np.pi) % (2 * np.pi) - np.pi


class Acrobot:
    """Double swing-up: fixed hanging start, goal when the tip is (almost) fully upright.

    Episode memory: the maximum normalised height seen so far (the reward at the time limit).
    """

    name = "acrobot"
    goal_height = 0.99
    warmup_steps = 0
    lower_is_better = True  # the measure is steps to reach the goal
    exploration = "epsilon_greedy"  # the paper's exploration here

    def __init__(self, model: mujoco.MjModel):
        # link lengths from the compiled geometry (box half-lengths along z); by name, because
        # the MJCF also holds visual geoms (the floor)
        self.lengths = np.array([2.0 * model.geom(g).size[2] for g in ("link1", "link2")])
        self.reach = 2.0 * self.lengths.sum()  # tip travel from hanging to upright: 1.2 m

    def start(self, rngs: list[np.random.Generator], nq: int, nv: int):
        """Straight down, at rest, always the same (the RNGs are not used)."""
        n = len(rngs)
        return np.zeros((n, nq)), np.zeros((n, nv)), np.zeros((n, 0, 1))

    def observe(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """[theta1, dtheta1, theta2, dtheta2]; theta2 relative to link 1; zero when hanging."""
        return np.stack(
            [wrap_angle(qpos[:, 0]), qvel[:, 0], wrap_angle(qpos[:, 1]), qvel[:, 1]], axis=1
        )

    def height(self, qpos: np.ndarray) -> np.ndarray:
        """Tip height above rest, normalised by the full reach (1.2 m), clipped to [0, 1]."""
        l1, l2 = self.lengths
        rise = l1 * (1 - np.cos(qpos[:, 0])) + l2 * (1 - np.cos(qpos[:, 0] + qpos[:, 1]))
        return np.clip(rise / self.reach, 0.0, 1.0)

    def initial_memory(self, n: int) -> np.ndarray:
        return np.zeros(n)

    def judge(self, qpos: np.ndarray, steps: np.ndarray, memory: np.ndarray) -> Outcome:
        """+1 and terminate at the goal; max height at the limit (truncated); else 0."""
        h = self.height(qpos)
        peak = np.maximum(memory, h)
        goal = h > self.goal_height
        timeout = ~goal & (steps >= MAX_STEPS)
        reward = np.where(goal, 1.0, np.where(timeout, peak, 0.0))
        return Outcome(reward, goal, timeout, peak)

    @staticmethod
    def measure(steps, terminated, truncated) -> tuple[np.ndarray, np.ndarray]:
        """(steps to reach the goal, 500 if not reached; goal reached)."""
        return np.where(terminated, steps, MAX_STEPS), np.asarray(terminated, dtype=bool)


class Cartpole:
    """Balance: start upright after a random push, fail when the pole hits the ground or a stop.

    Episode memory is unused (zeros).
    """

    name = "cartpole"
    warmup_steps = 5
    lower_is_better = False  # the measure is steps the pole stayed up
    exploration = "gaussian"  # the paper's exploration here (truncated to [-1, 1])
    push_range = (2.5, 5.0)  # N, magnitude of the push during the first warm-up step

    def __init__(self, model: mujoco.MjModel):
        slider = model.joint("slider").id
        self.rail = float(model.jnt_range[slider, 1])
        self.gear = float(model.actuator_gear[0, 0])
        pole = model.geom("pole")
        self.pole_length = 2.0 * float(pole.size[2])
        self.pole_half_width = float(pole.size[0])
        self.hinge_height = float(model.body("cart").pos[2])

    def start(self, rngs: list[np.random.Generator], nq: int, nv: int):
        """Upright at rest; the warm-up control pushes with U[2.5, 5] N of random sign at step 1."""
        n = len(rngs)
        push = np.array([r.uniform(*self.push_range) * r.choice([-1.0, 1.0]) for r in rngs])
        warmup = np.zeros((n, self.warmup_steps, 1))
        warmup[:, 0, 0] = push / self.gear  # the actuator's gear turns control into newtons
        return np.zeros((n, nq)), np.zeros((n, nv)), warmup

    def observe(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """[x, dx, theta, dtheta], raw."""
        return np.stack([qpos[:, 0], qvel[:, 0], qpos[:, 1], qvel[:, 1]], axis=1)

    def fallen(self, qpos: np.ndarray) -> np.ndarray:
        """The pole's lowest corner reaches the ground (about 94 degrees from vertical)."""
        theta = qpos[:, 1]
        lowest = (
            self.hinge_height
            + np.minimum(0.0, self.pole_length * np.cos(theta))
            - self.pole_half_width * np.abs(np.sin(theta))
        )
        return lowest <= 0.0

    def initial_memory(self, n: int) -> np.ndarray:
        return np.zeros(n)

    def judge(self, qpos: np.ndarray, steps: np.ndarray, memory: np.ndarray) -> Outcome:
        """-1 and terminate on falling or reaching a stop; otherwise +1; truncate at the limit."""
        failed = self.fallen(qpos) | (np.abs(qpos[:, 0]) >= self.rail)
        timeout = ~failed & (steps >= MAX_STEPS)
        reward = np.where(failed, -1.0, 1.0)
        return Outcome(reward, failed, timeout, memory)

    @staticmethod
    def measure(steps, terminated, truncated) -> tuple[np.ndarray, np.ndarray]:
        """(steps the pole stayed up: the failing step does not count, 500 = success; success)."""
        return np.where(terminated, steps - 1, steps), np.asarray(truncated, dtype=bool)


TASKS = {"acrobot": Acrobot, "cartpole": Cartpole}
