"""Composing ``conf/`` into a run's config: the one path the commands and ``nfac.config.compose``
share, so that Python and the command line give the same run; and which agent settings a command
line gives (they win over a tuned file, and ``nfac-tune`` holds them fixed)."""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from hydra import compose as hydra_compose
from hydra import initialize_config_module
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf
from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException

from nfac.config import _KINDS, AGENT_CONFIGS, ConfigError, EnvConfig
from nfac.tuned import apply_tuned


def register_schemas() -> None:
    """The config dataclasses as Hydra schemas (``agent/<name>_schema``, ``env/schema``), which
    ``conf/agent/*.yaml`` and ``conf/env/*.yaml`` extend: the dataclasses hold every default, and
    composing checks every key and type against them."""
    store = ConfigStore.instance()
    for name, cls in AGENT_CONFIGS.items():
        store.store(group="agent", name=f"{name}_schema", node=cls)
    store.store(group="env", name="schema", node=EnvConfig)


def schema_error(e: BaseException) -> ConfigError | None:
    """A key or value a schema refused while composing (Hydra wraps OmegaConf's error), said the
    way ``nfac.config`` says it: ``unknown setting agent.gama; known: ...``, ``invalid
    agent.gamma='abc': must be a number``; ``None`` for any other error."""
    while e is not None and not (isinstance(e, OmegaConfBaseException) and e.full_key):
        e = e.__cause__ or e.__context__
    if e is None:
        return None
    cls = e.object_type if dataclasses.is_dataclass(e.object_type) else None
    key = e.full_key.rsplit(".", 1)[-1]
    if isinstance(e, ConfigAttributeError | ConfigKeyError):
        known = ", ".join(sorted(f.name for f in dataclasses.fields(cls))) if cls else "?"
        return ConfigError(f"unknown setting {e.full_key}; known: {known}")
    kind = _KINDS.get(typing.get_type_hints(cls).get(key)) if cls else None
    return ConfigError(f"invalid {e.full_key}={e.value!r}: must be {kind or 'another value'}")


def compose_command(config_name: str, overrides: list[str]) -> dict[str, Any]:
    """A command's resolved config (``conf/<config_name>.yaml``: train, campaign, tune) composed
    from ``overrides`` (Hydra's ``key=value`` syntax), as plain data without Hydra's own keys."""
    try:
        if GlobalHydra.instance().is_initialized():  # inside a Hydra app: its search path has conf/
            cfg = hydra_compose(config_name, overrides=list(overrides))
        else:
            with initialize_config_module("conf", version_base="1.3"):
                cfg = hydra_compose(config_name, overrides=list(overrides))
    except Exception as e:
        if (error := schema_error(e)) is None:
            raise
        raise error from None
    return OmegaConf.to_container(cfg, resolve=True)


def compose_plain(overrides: list[str]) -> dict[str, Any]:
    """The resolved config ``nfac-train`` composes from ``overrides`` (Hydra's ``key=value``
    syntax), as plain data, with a ``tuned=<file>`` merged in."""
    plain = compose_command("train", overrides)
    return apply_tuned(plain, agent_overrides(overrides))[0]


def agent_overrides(overrides: list[str]) -> list[str]:
    """Agent settings given on the command line (``agent.actor_epochs=300``): they win over a
    tuned file."""
    names = []
    for o in OverridesParser.create().parse_overrides(list(overrides)):
        key = o.key_or_group
        if key.startswith("agent.") and not o.is_delete():
            names.append(key.removeprefix("agent."))
    return names
