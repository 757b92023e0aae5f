"""Stable-Baselines3's algorithms as agents of a run (``agent=ppo|sac|td3``: the registered
agents whose ``sb3=`` names SB3's class, ``nfac/config/settings.py``).

A population is several independent SB3 models trained one after another in this process, one
per seed. Each model is built right before it trains, with SB3's ``seed=`` set to its own seed
(which seeds torch, NumPy, Python's ``random``, the action space and its envs' first
``reset(seed=...)``), so a seed alone gives the same episodes as inside any population. Each
model trains on the world's Gymnasium id (a standard task, or ``nfac/Acrobot-v0`` and
``nfac/Cartpole-v0``) until ``episodes`` episodes have ended, or ``steps`` (or ``agent.steps``)
environment steps if that comes first; every ended episode is a row of the engine's results
(``COLUMNS``), measured as the world measures it (``envs/tasks.py``, ``envs/gym_tasks.py``).
"""

from __future__ import annotations

import io
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd
import torch

from envs.gym_tasks import GYM
from envs.registration import IDS
from envs.tasks import TASKS
from nfac.config import AGENT_REGISTRY, TrainConfig
from nfac.engine.population import COLUMNS


def gym_id(cfg: TrainConfig) -> str:
    """The Gymnasium id an SB3 model trains on: the task, or the paper world's registration."""
    return cfg.env.id if cfg.env.name == GYM else IDS[cfg.env.name]


ACTIVATIONS = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}


def algorithm_kwargs(cfg: TrainConfig, action_dim: int) -> dict[str, Any]:
    """The SB3 constructor's keyword arguments for the run's agent settings (each settings
    class says its own, ``Sb3Config.sb3_arguments``; here the names become objects)."""
    kw, policy = cfg.agent.sb3_arguments()
    policy["activation_fn"] = ACTIVATIONS[policy["activation_fn"]]
    if "action_noise" in kw:
        kw["action_noise"] = action_noise(*kw["action_noise"], action_dim)
    kw["policy_kwargs"] = policy
    return kw


def action_noise(kind: str, std: float, action_dim: int):
    """TD3's exploration noise (drawn from NumPy's global generator, which ``seed=`` seeds)."""
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    mean, sigma = np.zeros(action_dim), std * np.ones(action_dim)
    if kind == "normal":
        return NormalActionNoise(mean, sigma)
    if kind == "ornstein-uhlenbeck":
        return OrnsteinUhlenbeckActionNoise(mean, sigma)
    return None


class BaselineRun:
    """Trains ``cfg.population`` SB3 models (seeds ``cfg.seeds``), one after another; the same
    face as ``PopulationRun`` for the commands and the campaign workers (``run``, ``frame``,
    ``episodes``, ``done``, ``finished``), and ``models``: each seed's final model as SB3's zip."""

    resumable = False  # no checkpoint holds a model part-way
    pausable = False  # a model trains to its budget in one go (run(until=) cannot cut it)

    def __init__(self, cfg: TrainConfig, seeds: list[int] | None = None):
        self.cfg = cfg
        self.seeds = np.array(cfg.seeds if seeds is None else seeds, dtype=np.int64)
        n = len(self.seeds)
        self.episodes = np.zeros(n, dtype=np.int64)
        self.done = np.zeros(n, dtype=bool)
        self.reached = np.zeros(n, dtype=bool)
        self.best = np.full(n, np.nan)  # best-so-far measure of each seed
        self.models: dict[int, bytes] = {}
        self.normalizers: dict[int, dict[str, np.ndarray]] = {}  # VecNormalize's statistics
        self.facts = cfg.env.facts()
        self.agent = None  # no plain-array actor for nfac-video
        self._rows: list[dict[str, Any]] = []

    @property
    def finished(self) -> bool:
        return bool(self.done.all())

    def run(
        self, progress: Callable[[int, int], None] | None = None, until: int | None = None
    ) -> pd.DataFrame:
        """Train every seed not yet trained to its budget; ``progress(1, agents_at_goal)`` after
        each episode. A model is not cut part-way (``until`` must be the budget, or none)."""
        if until is not None and until < self.cfg.episodes:
            raise ValueError("an SB3 run trains each seed to its budget at once: no until=")
        torch.set_num_threads(self.cfg.threads)
        for i in np.flatnonzero(~self.done):
            self._train(int(i), progress)
            self.done[i] = True
        return self.frame()

    def _train(self, i: int, progress: Callable[[int, int], None] | None) -> None:
        import stable_baselines3 as sb3
        from stable_baselines3.common.monitor import Monitor
        from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

        a, seed = self.cfg.agent, int(self.seeds[i])
        env_id = gym_id(self.cfg)
        vec = DummyVecEnv([lambda: Monitor(gym.make(env_id)) for _ in range(a.n_envs)])
        if a.normalize:
            vec = VecNormalize(vec, gamma=a.gamma)
        cls = getattr(sb3, AGENT_REGISTRY[a.name].sb3)  # its registration names SB3's class
        kwargs = algorithm_kwargs(self.cfg, vec.action_space.shape[0])
        model = cls("MlpPolicy", vec, seed=seed, device="cpu", verbose=0, **kwargs)
        counter = episode_counter(self, i, seed, progress)
        limit = self.facts["episode_limit"]
        steps = step_budget(self.cfg)
        budget = steps or (self.cfg.episodes + a.n_envs) * limit  # the episodes end it first
        model.learn(total_timesteps=budget, callback=counter, progress_bar=False)
        if self._rows and self._rows[-1]["seed"] == seed:
            finite = all(bool(torch.isfinite(p).all()) for p in model.policy.parameters())
            self._rows[-1]["diverged"] = not finite
        buffer = io.BytesIO()
        model.save(buffer)
        self.models[seed] = buffer.getvalue()
        if a.normalize:
            self.normalizers[seed] = {
                "obs_mean": vec.obs_rms.mean,
                "obs_var": vec.obs_rms.var,
                "obs_count": np.float64(vec.obs_rms.count),
                "clip_obs": np.float64(vec.clip_obs),
                "epsilon": np.float64(vec.epsilon),
            }
        vec.close()

    def record(self, i: int, seed: int, length: int, ret: float, terminated: bool, wall, cpu):
        """One ended episode of seed ``seed`` as a results row."""
        if self.facts["measure"] == "steps":  # the paper's worlds: their own measure
            rule = TASKS[self.cfg.env.name]
            steps, goal = rule.measure(np.array([length]), terminated, not terminated)
            measure = float(steps[0])
            length, goal = int(steps[0]), bool(goal)
        else:
            measure, threshold = float(ret), self.facts["threshold"]
            goal = threshold is not None and measure >= threshold
        self.episodes[i] += 1
        self.reached[i] |= goal
        better = min if self.facts["lower_is_better"] else max
        best = measure if self.episodes[i] == 1 else better(self.best[i], measure)
        self.best[i] = best
        self._rows.append(
            {
                "seed": seed,
                "episode": int(self.episodes[i]),
                "steps": int(length),
                "measure": measure,
                "return": float(ret),
                "goal": goal,
                "best": best,
                "critic_error": np.nan,
                "fitted_iterations": 0,
                "epochs": 0,
                "wall_time": wall,
                "cpu_time": cpu,
                "diverged": False,
            }
        )

    def frame(self) -> pd.DataFrame:
        """The tidy results so far: one row per (seed, episode), sorted by seed and episode."""
        if not self._rows:
            return pd.DataFrame(columns=COLUMNS)
        df = pd.DataFrame(self._rows)
        if self.facts["measure"] == "steps":
            df["best"] = df["best"].astype(np.int64)
        df.insert(0, "env", self.cfg.env.world)
        df.insert(0, "agent", self.cfg.agent.name)
        return df[COLUMNS].sort_values(["seed", "episode"], ignore_index=True)


def step_budget(cfg: TrainConfig) -> int | None:
    """A seed's budget in environment steps: the run's ``steps`` (every agent's) or the SB3
    agent's own ``agent.steps``, the smaller where both are set; ``None``: episodes alone."""
    given = [n for n in (cfg.steps, getattr(cfg.agent, "steps", None)) if n is not None]
    return min(given) if given else None


def episode_counter(run: BaselineRun, i: int, seed: int, progress):
    """The callback that records seed ``seed``'s episodes (SB3 is imported when a model trains:
    it is an optional extra)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Episodes(BaseCallback):
        """Records each ended episode (SB3's ``Monitor`` puts it in the step's info) and stops
        training once the run's ``episodes`` have ended, or its ``agent.steps``."""

        def __init__(self, run: BaselineRun, i: int, seed: int, progress):
            super().__init__()
            self.run, self.i, self.seed, self.progress = run, i, seed, progress

        def _on_training_start(self) -> None:
            self.wall, self.cpu = time.perf_counter(), time.process_time()

        def _on_step(self) -> bool:
            run, budget = self.run, self.run.cfg.episodes
            for info in self.locals["infos"]:
                episode = info.get("episode")
                if episode is None or run.episodes[self.i] >= budget:
                    continue
                terminated = not info.get("TimeLimit.truncated", False)
                run.record(
                    self.i,
                    self.seed,
                    int(episode["l"]),
                    float(episode["r"]),
                    terminated,
                    time.perf_counter() - self.wall,
                    time.process_time() - self.cpu,
                )
                if self.progress is not None:
                    self.progress(1, int(run.reached.sum()))
            steps = step_budget(run.cfg)  # PPO would finish its rollout past it otherwise
            return bool(run.episodes[self.i] < budget) and (
                steps is None or self.num_timesteps < steps
            )

    return Episodes(run, i, seed, progress)


def resumable(cfg: TrainConfig) -> bool:
    """Whether a checkpoint can hold ``cfg``'s run: the engine's agents on the paper's worlds
    (arrays); not SB3's models, nor a Gymnasium task's envs (their state lives inside them)."""
    from nfac.config import SB3_AGENTS

    return cfg.agent.name not in SB3_AGENTS and cfg.env.name != GYM


def make_run(cfg: TrainConfig, seeds: list[int] | None = None):
    """The run of ``cfg``'s agent: a ``PopulationRun`` (the engine's agents) or a
    ``BaselineRun`` (Stable-Baselines3's)."""
    from nfac.config import SB3_AGENTS

    if cfg.agent.name in SB3_AGENTS:
        return BaselineRun(cfg, seeds)
    from nfac.engine.population import PopulationRun

    return PopulationRun(cfg, seeds)
