"""The settings: every setting and its default (:mod:`nfac.config.settings`), and a run composed
from ``conf/`` exactly as ``nfac-train`` composes it (:func:`compose`: Hydra's compose API in
:mod:`nfac.config.composing`, then a ``tuned=<file>`` through :mod:`nfac.tuned`).

Importing this package loads the dataclasses and the worlds' rules only (no engine, no MuJoCo);
Hydra and ``conf/`` are loaded by the first compose.
"""

from __future__ import annotations

from typing import Any

from nfac.config.registry import Registration
from nfac.config.settings import (
    AGENT_CONFIGS,
    AGENT_REGISTRY,
    AGENTS,
    ENGINE_AGENTS,
    ENV_NAMES,
    EXPLORATIONS,
    PRESETS,
    SB3_AGENTS,
    SEED_LIMIT,
    TRACES,
    WORLDS,
    AgentConfig,
    ConfigError,
    EnvConfig,
    LearnerConfig,
    Sb3Config,
    TrainConfig,
    agent_config,
    as_plain,
    describe,
    from_dict,
    is_int,
    require,
    to_config,
)

# every registered agent's settings class (NfacConfig, PpoConfig, ...), named by its registration
_AGENT_CLASSES = {entry.config.__name__: entry.config for entry in AGENT_REGISTRY.values()}
globals().update(_AGENT_CLASSES)

__all__ = [
    "AGENTS",
    "AGENT_CONFIGS",
    "AGENT_REGISTRY",
    "ENGINE_AGENTS",
    "ENV_NAMES",
    "EXPLORATIONS",
    "PRESETS",
    "SB3_AGENTS",
    "SEED_LIMIT",
    "TRACES",
    "WORLDS",
    "Registration",
    "AgentConfig",
    "ConfigError",
    "EnvConfig",
    "LearnerConfig",
    "Sb3Config",
    "TrainConfig",
    "agent_config",
    "as_plain",
    "compose",
    "compose_plain",
    "describe",
    "from_dict",
    "is_int",
    "require",
    "to_config",
    *_AGENT_CLASSES,
]


def compose_plain(overrides: list[str]) -> dict[str, Any]:
    """The resolved config ``nfac-train`` composes from ``overrides`` (Hydra's ``key=value``
    syntax) as plain data, every setting resolved, with a ``tuned=<file>`` merged in."""
    return as_plain(_composed(overrides))


def _composed(overrides: list[str]) -> TrainConfig:
    # on use: Hydra, conf/ and a tuned file's YAML are loaded by the first compose only
    from nfac.config.composing import agent_overrides, compose_command
    from nfac.tuned import apply_tuned

    plain, _ = apply_tuned(compose_command("train", overrides), agent_overrides(overrides))
    return from_dict(plain)


def compose(agent: str, world: str, *overrides: str) -> TrainConfig:
    """A run's validated config, composed exactly as ``nfac-train`` composes it: the agent's
    defaults, ``conf/per_world/``, the preset's settings, a ``tuned=<file>`` if given, then
    ``overrides`` in Hydra's ``key=value`` syntax, e.g. ``compose("nfac", "acrobot",
    "preset=original", "agent.gamma=0.9", "population=16")``."""
    return _composed([f"agent={agent}", f"env={world}", *overrides])
