"""Every setting and its default, as dataclasses: every run is constructible from them without
Hydra. ``conf/`` only composes YAML into these shapes (``nfac.config.composing``); ``from_dict``
checks and converts, and every invalid value raises ``ConfigError`` with a one-line message
naming the field and its range.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import operator
import typing
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import UnionType
from typing import Any, ClassVar, Union

import yaml

from envs.gym_tasks import GYM
from envs.tasks import MAX_STEPS, STEPS, TASKS
from nfac.config.registry import ENGINE, SB3, Registration, Registry

WORLDS = tuple(TASKS)  # the paper's worlds
ENV_NAMES = (*WORLDS, GYM)  # env=: a paper world, or gym with env.id=<Gymnasium id>
EXPLORATIONS = ("epsilon_greedy", "gaussian")
PRESETS = ("default", "original")  # conf/preset/: today's behaviour, or the original code's


class ConfigError(ValueError):
    """An invalid configuration value; the message is one line, fit for a user."""


def require(
    ok: bool, name: str, value: Any, allowed: str, error: type[ConfigError] = ConfigError
) -> None:
    """Raise ``error`` (one line: ``invalid name=value: must be allowed``) unless ``ok``."""
    if not ok:
        raise error(f"invalid {name}={value!r}: must be {allowed}")


@dataclass
class EnvConfig:
    """A world and how agents explore in it; ``exploration`` defaults to the world's own (the
    paper: epsilon-greedy on Acrobot, a truncated Gaussian on Cartpole; Gaussian on a Gymnasium
    task). ``name=gym`` trains on the Gymnasium task ``id`` (``envs/gym_tasks.py``)."""

    name: str = "acrobot"
    integrator: str = "euler"
    exploration: str = ""  # "": the world's (envs/tasks.py)
    id: str = ""  # the Gymnasium task of env=gym, e.g. Pendulum-v1

    def __post_init__(self) -> None:
        if not self.exploration and self.name in TASKS:
            self.exploration = TASKS[self.name].exploration
        if not self.exploration and self.name == GYM:
            self.exploration = "gaussian"

    @property
    def world(self) -> str:
        """The world's name in the results (``env`` column): the paper world, or the task id."""
        return self.id if self.name == GYM else self.name

    def validate(self) -> None:
        require(self.name in ENV_NAMES, "env.name", self.name, f"one of {', '.join(ENV_NAMES)}")
        require(
            self.integrator in ("euler", "rk4"), "env.integrator", self.integrator, "euler or rk4"
        )
        require(
            self.exploration in EXPLORATIONS,
            "env.exploration",
            self.exploration,
            f"one of {', '.join(EXPLORATIONS)}",
        )
        if self.name != GYM and self.id:
            raise ConfigError(
                f"env.id={self.id!r} names a Gymnasium task: use it with env=gym, or drop env.id"
            )
        if self.name == GYM:
            gym_task(self.id)  # served, or one line saying why not

    def facts(self) -> dict[str, Any]:
        """How the world is judged, for the results' readers (the manifest's ``world``)."""
        if self.name == GYM:
            return gym_task(self.id).facts()
        task = TASKS[self.name]
        return {
            "name": self.name,
            "measure": STEPS,
            "lower_is_better": task.lower_is_better,
            "episode_limit": MAX_STEPS,
            "threshold": None,
        }


def gym_task(env_id: str):
    """``envs.gym_tasks.gym_task``, its refusal as a ``ConfigError``. Imported when a Gymnasium
    task is named: reading the settings starts no Gymnasium."""
    from envs.gym_tasks import GymTaskError
    from envs.gym_tasks import gym_task as task

    try:
        return task(env_id)
    except GymTaskError as e:
        raise ConfigError(str(e)) from None


def _one_of(cfg: Any, name: str, allowed: tuple[str, ...]) -> None:
    value = getattr(cfg, name)
    require(value in allowed, f"agent.{name}", value, f"one of {', '.join(allowed)}")


def _counts(cfg: Any, *names: str) -> None:
    for name in names:
        value = getattr(cfg, name)
        require(int(value) == value and value >= 1, f"agent.{name}", value, "an integer >= 1")


@dataclass
class RandomConfig:
    """The random baseline: uniform actions held for ``decision_each`` physics steps."""

    NAME: ClassVar[str] = "random"
    name: str = NAME
    decision_each: int = 1  # action repeat: the agent decides every k physics steps

    # What the population loop asks of every agent; the random one learns nothing, so it sees
    # the raw observation and its discount is never used (class constants, not settings).
    gamma: ClassVar[float] = 1.0
    discount: ClassVar[str] = "per_step"
    epsilon: ClassVar[float] = 0.0
    sigma: ClassVar[float] = 1.0
    standard_score: ClassVar[bool] = False
    time_input: ClassVar[bool] = False

    def validate(self) -> None:
        require(self.name == type(self).NAME, "agent.name", self.name, type(self).NAME)
        require(self.decision_each >= 1, "agent.decision_each", self.decision_each, ">= 1")


@dataclass
class LearnerConfig:
    """What NFAC and CACLA share: the discount, the networks, exploration and inputs."""

    name: str
    gamma: float = 0.99
    decision_each: int = 1  # action repeat: the agent decides every k physics steps
    actor_hidden: int = 5  # the paper: 5 for both agents
    critic_hidden: int = 25
    epsilon: float = 0.05  # epsilon-greedy: probability of a uniform random action
    sigma: float = 0.3  # Gaussian exploration: standard deviation (truncated to [-1, 1])
    # Fidelity switches (docs/fidelity.md): the defaults are this platform's behaviour;
    # preset=original sets each one as the authors' code ran.
    discount: str = "per_step"  # gamma^k over a k-step repeat; "per_decision": gamma (original)
    clip_derivative: bool = False  # FANN: derivatives of tanh units at outputs clipped to +-0.98
    lecun: bool = False  # hidden units sqrt(3) tanh(0.6585 x), N(0, sqrt(fan_in)/2) weights
    standard_score: bool = False  # inputs z-scored online by each agent's running statistics
    time_input: bool = False  # the fraction of the episode elapsed as an extra input
    # engine (not what is learned): numba runs NFAC's whole fits and CACLA's steps compiled, torch
    # in batched tensor operations (NFAC: one epoch per call); auto = numba where it is installed
    # and compiles (nfac/engine/fit.py, kernel.py). The two paths differ in the last bits.
    fit_backend: str = "auto"

    NAME: ClassVar[str] = ""

    def validate(self) -> None:
        require(self.name == type(self).NAME, "agent.name", self.name, type(self).NAME)
        require(0 < self.gamma <= 1, "agent.gamma", self.gamma, "in (0, 1]")
        require(self.decision_each >= 1, "agent.decision_each", self.decision_each, ">= 1")
        _counts(self, "actor_hidden", "critic_hidden")
        require(0 <= self.epsilon <= 1, "agent.epsilon", self.epsilon, "in [0, 1]")
        require(self.sigma > 0, "agent.sigma", self.sigma, "> 0")
        _one_of(self, "discount", ("per_step", "per_decision"))
        _one_of(self, "fit_backend", ("auto", "numba", "torch"))


@dataclass
class NfacConfig(LearnerConfig):
    """Neural Fitted Actor-Critic: after each episode, an Rprop fit of the actor and fitted-V
    iterations of the critic on the episode's transitions."""

    NAME: ClassVar[str] = "nfac"
    name: str = NAME

    actor_on_nonpositive: bool = True  # eq. 5: fit u where delta <= 0 (the original's switch)
    critic_from_scratch: bool = True  # re-initialise the critic before each fitted iteration
    fitted_iterations: int = 30  # cap on fitted V iterations per update
    iteration_tolerance: float = 1e-4  # stop iterating when the fit error settles to this
    actor_tolerance: float = 1e-6  # Rprop fit stops when its MSE changes by less, twice
    critic_tolerance: float = 1e-6
    actor_epochs: int = 5000  # epoch caps of the original
    critic_epochs: int = 10000
    error_function: str = "squared"  # or "tanh", FANN's error function
    rprop: str = "irprop-"  # or "fann": +step on a sign change, step floor 1e-4, |w| <= 1500
    fann_convergence: bool = False  # tanh-output MSE on halved errors; MSE < tol from epoch 3
    persist_actor_rprop: bool = False  # the actor's Rprop state carried across episodes (FANN)
    critic_selection: str = "last"  # or "best": lowest-error iterate, <= 10 non-improving ones

    def validate(self) -> None:
        super().validate()
        _counts(self, "fitted_iterations", "actor_epochs", "critic_epochs")
        for name in ("iteration_tolerance", "actor_tolerance", "critic_tolerance"):
            require(getattr(self, name) >= 0, f"agent.{name}", getattr(self, name), ">= 0")
        require(
            self.error_function in ("squared", "tanh"),
            "agent.error_function",
            self.error_function,
            "squared or tanh",
        )
        _one_of(self, "rprop", ("irprop-", "fann"))
        _one_of(self, "critic_selection", ("last", "best"))


@dataclass
class CaclaConfig(LearnerConfig):
    """CACLA (Van Hasselt & Wiering 2007): online, one SGD step per decision."""

    NAME: ClassVar[str] = "cacla"
    name: str = NAME

    epsilon: float = 0.1
    alpha_actor: float = 0.01
    alpha_critic: float = 0.01
    variance: bool = False  # CACLA+Var
    beta: float = 0.001
    alpha_per_connection: bool = False  # the original: each rate divided by the net's weights

    def validate(self) -> None:
        super().validate()
        for name in ("alpha_actor", "alpha_critic"):
            require(getattr(self, name) > 0, f"agent.{name}", getattr(self, name), "> 0")
        require(0 < self.beta <= 1, "agent.beta", self.beta, "in (0, 1]")


TRACES = ("one", "is", "retrace", "distance", "distance_min")  # OffnfacConfig.trace


@dataclass
class OffnfacConfig(NfacConfig):
    """Off-policy NFAC(lambda)-V (the authors' later OffNFAC, docs/nfac-family.md): NFAC's fits
    on the last ``buffer_episodes`` whole episodes, the critic fitted on lambda-returns whose
    traces are cut by ``trace``. At buffer_episodes=1, trace=one, lam=0 it is NFAC exactly.
    The authors' code ships no configuration for it: these defaults are this platform's."""

    NAME: ClassVar[str] = "offnfac"
    name: str = NAME

    buffer_episodes: int = 5  # K: the last K whole episodes (the original's max_trajectory)
    lam: float = 0.9  # lambda of the lambda-returns (0: NFAC's one-step targets)
    # kappa, the trace coefficient of each stored transition: one (plain lambda), is (pi/mu),
    # retrace (min(1, pi/mu)), distance (1 - |a - pi(s)|/2), distance_min (1 - min(|a - pi(s)|,
    # |u - pi(s)|)/2); pi is the current actor's exploration policy, mu the one that acted
    trace: str = "retrace"
    actor_data: str = (
        "last"  # the actor's fit: NFAC's on the last episode, or "buffer" (kappa-weighted)
    )

    def validate(self) -> None:
        super().validate()
        _counts(self, "buffer_episodes")
        require(0 <= self.lam <= 1, "agent.lam", self.lam, "in [0, 1]")
        _one_of(self, "trace", TRACES)
        _one_of(self, "actor_data", ("last", "buffer"))


@dataclass
class PenfacConfig(LearnerConfig):
    """PeNFAC (Zimmer & Weng 2019, docs/nfac-family.md): on-policy batches of episodes, the critic
    fitted on lambda-returns by Adam, then the actor by Adam on the sign-of-advantage loss plus an
    adaptive penalty on its distance to the policy that collected the batch. Defaults: the
    authors' published configuration (their repository's README), on this platform's networks."""

    NAME: ClassVar[str] = "penfac"
    name: str = NAME

    sigma: float = 0.2  # the authors' Gaussian noise
    batch_episodes: int = 5  # update after every this many episodes, on them (update_each_episode)
    lam: float = 0.9  # lambda of the critic's lambda-returns and of GAE
    fitted_iterations: int = (
        10  # critic: targets recomputed this many times (number_fitted_iteration)
    )
    critic_steps: int = 1  # full-batch Adam steps per fitted iteration (stoch_iter_critic)
    actor_steps: int = 30  # full-batch Adam steps of the actor per update (stoch_iter_actor)
    alpha_actor: float = 1e-4  # Adam learning rates (alpha_a, alpha_v)
    alpha_critic: float = 1e-3
    adam_beta1: float = 0.0  # the authors' momentum=0: Adam without first-moment averaging
    adam_beta2: float = 0.999
    adam_epsilon: float = 1e-8
    trust_region: bool = True  # the penalty beta * 1/2 |pi_old(s) - pi(s)|^2 (disable_trust_region)
    beta_target: float = 0.03  # the RMS distance |pi_old - pi| the penalty's weight aims at
    beta_start: float = 1e-4  # the penalty's weight at the first update (the original's)
    conserve_beta: bool = True  # carry the weight from one update to the next

    def validate(self) -> None:
        super().validate()
        _counts(self, "batch_episodes", "fitted_iterations", "critic_steps", "actor_steps")
        require(0 <= self.lam <= 1, "agent.lam", self.lam, "in [0, 1]")
        for name in ("alpha_actor", "alpha_critic", "adam_epsilon", "beta_target", "beta_start"):
            require(getattr(self, name) > 0, f"agent.{name}", getattr(self, name), "> 0")
        for name in ("adam_beta1", "adam_beta2"):
            require(0 <= getattr(self, name) < 1, f"agent.{name}", getattr(self, name), "in [0, 1)")


@functools.cache
def zoo_table(agent: str) -> dict[str, dict[str, Any]]:
    """rl-baselines3-zoo's hyperparameters for ``agent``, per task (``conf/zoo/<agent>.yaml``)."""
    text = resources.files("conf").joinpath("zoo", f"{agent}.yaml").read_text()
    return yaml.safe_load(text) or {}


@dataclass
class Sb3Config:
    """What the Stable-Baselines3 agents share. A setting left ``null`` takes
    rl-baselines3-zoo's value for the world (``conf/zoo/<agent>.yaml``), else SB3's own default
    (``SB3_DEFAULTS``); ``TrainConfig.validate`` fills them in, so a run's manifest records the
    values it trained with. The budget is ``episodes`` (training stops once that many episodes
    have ended), or ``steps`` environment steps if that comes first."""

    name: str
    steps: int | None = None  # a budget in environment steps besides `episodes`; null: none
    learning_rate: float | None = None
    gamma: float | None = None
    batch_size: int | None = None
    net_arch: list[int] | None = None  # hidden layers of each network
    activation: str | None = None  # tanh | relu
    n_envs: int | None = None  # copies of the world each model collects from
    normalize: bool | None = None  # VecNormalize: observations and rewards (the zoo's `normalize`)
    use_sde: bool | None = None  # state-dependent exploration (SAC, PPO)
    log_std_init: float | None = None

    NAME: ClassVar[str] = ""
    SB3_DEFAULTS: ClassVar[dict[str, Any]] = {}

    def validate(self) -> None:
        require(self.name == type(self).NAME, "agent.name", self.name, type(self).NAME)
        unset = [f.name for f in dataclasses.fields(self) if getattr(self, f.name) is None]
        unset = [n for n in unset if n != "steps"]
        require(not unset, f"agent.{unset[0] if unset else ''}", None, "set (validate fills it)")
        if self.steps is not None:
            require(is_int(self.steps) and self.steps >= 1, "agent.steps", self.steps, ">= 1")
        require(self.learning_rate > 0, "agent.learning_rate", self.learning_rate, "> 0")
        require(0 < self.gamma <= 1, "agent.gamma", self.gamma, "in (0, 1]")
        _counts(self, "batch_size", "n_envs")
        require(
            bool(self.net_arch) and all(is_int(h) and h >= 1 for h in self.net_arch),
            "agent.net_arch",
            self.net_arch,
            "a list of integers >= 1",
        )
        _one_of(self, "activation", ("tanh", "relu"))

    def resolved(self, world: str) -> Sb3Config:
        """A copy with every unset setting from the zoo's table for ``world`` (a Gymnasium id,
        or acrobot/cartpole), else SB3's default."""
        zoo = zoo_table(self.NAME).get(world, {})
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(zoo) - names)
        if unknown:  # a table entry this class cannot take: a bug in conf/zoo/, said plainly
            raise ConfigError(f"conf/zoo/{self.NAME}.yaml: {world}.{unknown[0]} is no setting")
        values = {
            f.name: getattr(self, f.name)
            if getattr(self, f.name) is not None or f.name == "steps"
            else zoo.get(f.name, self.SB3_DEFAULTS.get(f.name))
            for f in dataclasses.fields(self)
        }
        return to_config(type(self), values, "agent.")

    def sb3_arguments(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """The SB3 algorithm's keyword arguments and its ``policy_kwargs`` for these settings,
        as plain values: ``activation_fn`` by name, TD3's ``action_noise`` as (kind, std);
        ``nfac.engine.baselines`` makes the objects. Each algorithm adds its own."""
        policy = {"net_arch": list(self.net_arch), "activation_fn": self.activation}
        kw = {"learning_rate": self.learning_rate, "gamma": self.gamma}
        kw["batch_size"] = self.batch_size
        return kw, policy


@dataclass
class PpoConfig(Sb3Config):
    """SB3's PPO (on-policy, clipped surrogate)."""

    NAME: ClassVar[str] = "ppo"
    name: str = NAME
    n_steps: int | None = None  # steps per copy between updates
    n_epochs: int | None = None
    gae_lambda: float | None = None
    clip_range: float | None = None
    ent_coef: float | None = None
    vf_coef: float | None = None
    max_grad_norm: float | None = None
    sde_sample_freq: int | None = None
    ortho_init: bool | None = None

    SB3_DEFAULTS: ClassVar[dict[str, Any]] = {
        "learning_rate": 3e-4,
        "gamma": 0.99,
        "batch_size": 64,
        "net_arch": [64, 64],
        "activation": "tanh",
        "n_envs": 1,
        "normalize": False,
        "use_sde": False,
        "log_std_init": 0.0,
        "n_steps": 2048,
        "n_epochs": 10,
        "gae_lambda": 0.95,
        "clip_range": 0.2,
        "ent_coef": 0.0,
        "vf_coef": 0.5,
        "max_grad_norm": 0.5,
        "sde_sample_freq": -1,
        "ortho_init": True,
    }

    def validate(self) -> None:
        super().validate()
        _counts(self, "n_steps", "n_epochs")
        require(0 <= self.gae_lambda <= 1, "agent.gae_lambda", self.gae_lambda, "in [0, 1]")
        require(self.clip_range > 0, "agent.clip_range", self.clip_range, "> 0")

    def sb3_arguments(self) -> tuple[dict[str, Any], dict[str, Any]]:
        kw, policy = super().sb3_arguments()
        policy.update(log_std_init=self.log_std_init, ortho_init=self.ortho_init)
        kw.update(
            n_steps=self.n_steps,
            n_epochs=self.n_epochs,
            gae_lambda=self.gae_lambda,
            clip_range=self.clip_range,
            ent_coef=self.ent_coef,
            vf_coef=self.vf_coef,
            max_grad_norm=self.max_grad_norm,
            use_sde=self.use_sde,
            sde_sample_freq=self.sde_sample_freq,
        )
        return kw, policy


@dataclass
class OffPolicyConfig(Sb3Config):
    """What SAC and TD3 share: a replay buffer and soft target updates."""

    buffer_size: int | None = None
    learning_starts: int | None = None
    tau: float | None = None
    train_freq: int | None = None  # environment steps between updates
    gradient_steps: int | None = None

    def validate(self) -> None:
        super().validate()
        _counts(self, "buffer_size", "train_freq", "gradient_steps")
        require(self.learning_starts >= 0, "agent.learning_starts", self.learning_starts, ">= 0")
        require(0 < self.tau <= 1, "agent.tau", self.tau, "in (0, 1]")

    def sb3_arguments(self) -> tuple[dict[str, Any], dict[str, Any]]:
        kw, policy = super().sb3_arguments()
        kw.update(
            buffer_size=self.buffer_size,
            learning_starts=self.learning_starts,
            tau=self.tau,
            train_freq=self.train_freq,
            gradient_steps=self.gradient_steps,
        )
        return kw, policy


@dataclass
class SacConfig(OffPolicyConfig):
    """SB3's SAC (soft actor-critic)."""

    NAME: ClassVar[str] = "sac"
    name: str = NAME
    ent_coef: str | None = None  # "auto" (learned), "auto_0.1" (learned from 0.1) or "0.1"

    SB3_DEFAULTS: ClassVar[dict[str, Any]] = {
        "learning_rate": 3e-4,
        "gamma": 0.99,
        "batch_size": 256,
        "net_arch": [256, 256],
        "activation": "relu",
        "n_envs": 1,
        "normalize": False,
        "use_sde": False,
        "log_std_init": -3.0,
        "buffer_size": 1_000_000,
        "learning_starts": 100,
        "tau": 0.005,
        "train_freq": 1,
        "gradient_steps": 1,
        "ent_coef": "auto",
    }

    def sb3_arguments(self) -> tuple[dict[str, Any], dict[str, Any]]:
        kw, policy = super().sb3_arguments()
        policy["log_std_init"] = self.log_std_init
        auto = self.ent_coef.startswith("auto")
        kw.update(ent_coef=self.ent_coef if auto else float(self.ent_coef), use_sde=self.use_sde)
        return kw, policy


@dataclass
class Td3Config(OffPolicyConfig):
    """SB3's TD3 (twin delayed DDPG)."""

    NAME: ClassVar[str] = "td3"
    name: str = NAME
    policy_delay: int | None = None
    target_policy_noise: float | None = None
    target_noise_clip: float | None = None
    noise_type: str | None = None  # action noise: none | normal | ornstein-uhlenbeck
    noise_std: float | None = None

    SB3_DEFAULTS: ClassVar[dict[str, Any]] = {
        "learning_rate": 1e-3,
        "gamma": 0.99,
        "batch_size": 256,
        "net_arch": [400, 300],
        "activation": "relu",
        "n_envs": 1,
        "normalize": False,
        "use_sde": False,
        "log_std_init": 0.0,
        "buffer_size": 1_000_000,
        "learning_starts": 100,
        "tau": 0.005,
        "train_freq": 1,
        "gradient_steps": 1,
        "policy_delay": 2,
        "target_policy_noise": 0.2,
        "target_noise_clip": 0.5,
        "noise_type": "none",
        "noise_std": 0.1,
    }

    def validate(self) -> None:
        super().validate()
        _counts(self, "policy_delay")
        _one_of(self, "noise_type", ("none", "normal", "ornstein-uhlenbeck"))
        require(self.noise_std >= 0, "agent.noise_std", self.noise_std, ">= 0")

    def sb3_arguments(self) -> tuple[dict[str, Any], dict[str, Any]]:
        kw, policy = super().sb3_arguments()
        kw.update(
            policy_delay=self.policy_delay,
            target_policy_noise=self.target_policy_noise,
            target_noise_clip=self.target_noise_clip,
            action_noise=(self.noise_type, self.noise_std),
        )
        return kw, policy


# --- the agents' registrations: every place that names an agent is derived from these ---------
# (nfac/config/registry.py: what an entry declares; docs/extending.md: adding an agent)

AGENT_REGISTRY = Registry(  # in the order figures and tables show them
    Registration(
        NfacConfig,
        "NFAC",
        engine="nfac.engine.agents.nfac:NFAC",
        reference="nfac.reference.nfac",
        # Rprop fits on Cartpole's large values dominate; Acrobot's episodes are 500 steps early
        cost={"cartpole": 50.0, "acrobot": 8.0},
    ),
    Registration(
        CaclaConfig,
        "CACLA",
        engine="nfac.engine.agents.cacla:CACLA",
        reference="nfac.reference.cacla",
        cost={"acrobot": 8.0, "cartpole": 2.0},
    ),
    Registration(
        RandomConfig,
        "Random",
        engine="nfac.engine.agents.random:Random",
        learns=False,
        cost={"acrobot": 1.5, "cartpole": 0.5},
    ),
    Registration(
        OffnfacConfig,
        "Off-policy NFAC",
        engine="nfac.engine.agents.offnfac:OffNFAC",
        reference="nfac.reference.offnfac",
        cost={"cartpole": 80.0, "acrobot": 12.0},  # NFAC's fits on up to K episodes
    ),
    Registration(
        PenfacConfig,
        "PeNFAC",
        engine="nfac.engine.agents.penfac:PeNFAC",
        reference="nfac.reference.penfac",
        cost={"acrobot": 4.0, "cartpole": 1.0},  # 40 Adam steps per batch of episodes
    ),
    Registration(PpoConfig, "PPO", sb3="PPO"),
    Registration(SacConfig, "SAC", sb3="SAC"),
    Registration(Td3Config, "TD3", sb3="TD3"),
)
AGENT_CONFIGS: dict[str, type] = AGENT_REGISTRY.configs()  # each agent's settings class
AGENTS = tuple(AGENT_REGISTRY)  # the agents' names, as WORLDS holds the worlds'
ENGINE_AGENTS = AGENT_REGISTRY.of(ENGINE)  # trained by the population engine (nfac.engine)
SB3_AGENTS = AGENT_REGISTRY.of(SB3)  # Stable-Baselines3's, one model per seed (engine.baselines)
AgentConfig = functools.reduce(operator.or_, AGENT_CONFIGS.values())  # any registered class


def agent_config(name: str, **values: Any) -> AgentConfig:
    """The settings of agent ``name`` (its class defaults, then ``values``), e.g.
    ``agent_config("cacla", alpha_actor=0.05)``; an unknown agent is a ``ConfigError``."""
    require(name in AGENT_CONFIGS, "agent.name", name, f"one of {', '.join(AGENTS)}")
    return to_config(AGENT_CONFIGS[name], {"name": name, **values}, "agent.")


@dataclass
class TrainConfig:
    """One population run: seeds ``seed .. seed + population - 1``, ``episodes`` each, or
    fewer where ``steps`` (a budget in environment steps per seed, for every agent) ends a seed
    first: it stops at its ``steps``-th step, and the episode that cuts short is not recorded
    (as SB3's ``Monitor`` records none)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    agent: AgentConfig = field(default_factory=NfacConfig)
    seed: int = 0
    population: int = 1
    episodes: int = 300
    threads: int = 1  # torch threads: populations are parallel over agents, not inside ops
    progress: bool = True
    preset: str = "default"  # which conf/preset/ the agent's settings were composed with
    steps: int | None = None  # environment steps per seed besides `episodes`; null: no budget

    def validate(self) -> TrainConfig:
        """Check every setting; an SB3 agent's unset settings are filled in first
        (``Sb3Config.resolved``)."""
        self.env.validate()
        if isinstance(self.agent, Sb3Config):
            self.agent = self.agent.resolved(self.env.world)
        self.agent.validate()
        if self.env.name == GYM and self.agent.name in ENGINE_AGENTS:
            task = gym_task(self.env.id)
            require(
                task.action_dim == 1,
                "env.id",
                self.env.id,
                f"a task with one action for agent={self.agent.name} (it has "
                f"{task.action_dim}); use agent=sac, td3 or ppo",
            )
        require(self.preset in PRESETS, "preset", self.preset, f"one of {', '.join(PRESETS)}")
        require(isinstance(self.seed, int) and self.seed >= 0, "seed", self.seed, "an integer >= 0")
        require(self.population >= 1, "population", self.population, "an integer >= 1")
        require(self.episodes >= 1, "episodes", self.episodes, "an integer >= 1")
        if self.steps is not None:
            require(is_int(self.steps) and self.steps >= 1, "steps", self.steps, ">= 1 or null")
        require(self.threads >= 1, "threads", self.threads, "an integer >= 1")
        _check_bounds(self)
        return self

    @property
    def seeds(self) -> list[int]:
        return list(range(self.seed, self.seed + self.population))


# --- hardening: values that would hang or overflow (kept apart from the fields above) -------------

SEED_LIMIT = 2**63  # seeds are int64 in the engine and the results


def _check_bounds(cfg: TrainConfig) -> None:
    """Every float finite (an infinite sigma never ends the truncated-Gaussian resampling; NaN
    passes no comparison), unless its default is infinite; the seeds within int64."""
    for prefix, part in (("env.", cfg.env), ("agent.", cfg.agent)):
        for f in dataclasses.fields(part):
            value, default = getattr(part, f.name), f.default
            if isinstance(value, float) and not math.isfinite(value):
                infinite_ok = isinstance(default, float) and math.isinf(default)
                require(infinite_ok and value == default, prefix + f.name, value, "a finite number")
    last = cfg.seed + cfg.population - 1
    allowed = f"an integer <= 2**63 - population ({SEED_LIMIT - cfg.population})"
    require(last < SEED_LIMIT, "seed", cfg.seed, allowed)


def is_int(value: Any) -> bool:
    """An integer, not a bool (``True`` is an ``int`` to Python, never a seed count)."""
    return isinstance(value, int) and not isinstance(value, bool)


_KINDS = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def _fits(value: Any, kind: Any) -> bool:
    if kind is Any:
        return True
    if kind is type(None):
        return value is None
    if kind is bool:
        return isinstance(value, bool)
    if kind is int:
        return is_int(value)
    if kind is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if kind is Path:
        return isinstance(value, str | Path)
    origin = typing.get_origin(kind) or kind
    return isinstance(value, origin)


def _kinds(hint: Any) -> tuple:
    return typing.get_args(hint) if typing.get_origin(hint) in (Union, UnionType) else (hint,)


def describe(hint: Any) -> str:
    """What a setting of type ``hint`` must be, in words: ``an integer or null``."""
    words = {type(None): "null", dict: "a mapping", list: "a list", **_KINDS}
    kinds = (typing.get_origin(k) or k for k in _kinds(hint))
    return " or ".join(words.get(k, getattr(k, "__name__", str(k))) for k in kinds)


def to_config(
    cls: type,
    values: dict[str, Any],
    prefix: str = "",
    error: type[ConfigError] = ConfigError,
    **given: Any,
) -> Any:
    """``cls(**values, **given)``, every value checked against its field's type hint first (nested
    dataclasses from nested dicts): an unknown key or a value of the wrong type raises ``error``
    with one line naming the setting, e.g. ``invalid agent.gamma='a': must be a number``.
    (Range checks stay in each class's ``validate``: they are domain knowledge.)"""
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.name not in given]
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise error(f"unknown setting {prefix}{unknown[0]}; known: {', '.join(sorted(names))}")
    kwargs = dict(given)
    for key, value in values.items():
        hint = hints[key]
        if dataclasses.is_dataclass(hint):
            require(isinstance(value, dict | None), prefix + key, value, "a mapping", error)
            kwargs[key] = to_config(hint, dict(value or {}), f"{prefix}{key}.", error)
            continue
        kinds = _kinds(hint)
        if not any(_fits(value, k) for k in kinds):
            require(False, prefix + key, value, describe(hint), error)
        kwargs[key] = float(value) if float in kinds and isinstance(value, int) else value
    return cls(**kwargs)


def from_dict(values: dict[str, Any]) -> TrainConfig:
    """A validated ``TrainConfig`` from plain nested dicts (e.g. a resolved Hydra config); the
    agent's class is chosen by ``agent.name``."""
    values = dict(values)
    agent = values.pop("agent", None) or {}
    require(isinstance(agent, dict), "agent", agent, "a mapping")
    agent = agent_config(
        agent.get("name", "nfac"), **{k: v for k, v in agent.items() if k != "name"}
    )
    return to_config(TrainConfig, values, agent=agent).validate()


def as_plain(cfg: TrainConfig) -> dict[str, Any]:
    """A run's config as plain data, every setting resolved: what manifests record and hash."""
    return dataclasses.asdict(cfg)
