"""What an agent sees of its world: the raw observation, optionally z-scored online and with the
fraction of the episode elapsed appended (switches of the original CACLA configs).

Each raw observation is transformed once, when it arrives (at a reset or after a decision), so a
transition's s is exactly the previous transition's s'. The running statistics are each agent's
own (Welford's mean and variance over every observation it has seen), so agents stay independent.
"""

from __future__ import annotations

import numpy as np

from envs import MAX_STEPS

MIN_STD = 1e-3  # an input seen constant so far (e.g. the start state) is not blown up


class Inputs:
    def __init__(
        self,
        n: int,
        obs_dim: int,
        standard_score: bool,
        time_input: bool,
        horizon: int = MAX_STEPS,
    ):
        self.standard_score, self.time_input = standard_score, time_input
        self.horizon = horizon  # the episode limit: the time input is steps / horizon
        self.dim = obs_dim + int(time_input)
        self.count = np.zeros(n)
        self.mean = np.zeros((n, obs_dim))
        self.m2 = np.zeros((n, obs_dim))

    def see(self, idx: np.ndarray, obs: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """Agents ``idx``'s inputs for raw observations ``obs`` made after ``steps`` physics
        steps of their episodes."""
        x = obs
        if self.standard_score:
            self.count[idx] += 1
            delta = obs - self.mean[idx]
            self.mean[idx] += delta / self.count[idx, None]
            self.m2[idx] += delta * (obs - self.mean[idx])
            std = np.sqrt(self.m2[idx] / self.count[idx, None])
            x = (obs - self.mean[idx]) / np.maximum(std, MIN_STD)
        if self.time_input:
            x = np.concatenate([x, (steps / self.horizon)[:, None]], axis=1)
        return x
