"""Composing ``conf/`` into a run's config: the one path the commands and ``nfac.config.compose``
share, so that Python and the command line give the same run; and which agent settings a command
line gives (they win over a tuned file, and ``nfac-tune`` holds them fixed)."""

from __future__ import annotations

from typing import Any

from hydra import compose as hydra_compose
from hydra import initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from nfac.tuned import apply_tuned


def compose_plain(overrides: list[str], config_name: str = "train") -> dict[str, Any]:
    """The resolved config ``nfac-train`` composes from ``overrides`` (Hydra's ``key=value``
    syntax), as plain data, with a ``tuned=<file>`` merged in."""
    if GlobalHydra.instance().is_initialized():  # inside a Hydra app: its search path holds conf/
        cfg = hydra_compose(config_name, overrides=list(overrides))
    else:
        with initialize_config_module("conf", version_base="1.3"):
            cfg = hydra_compose(config_name, overrides=list(overrides))
    plain, _ = apply_tuned(OmegaConf.to_container(cfg, resolve=True), agent_overrides(overrides))
    return plain


def agent_overrides(overrides: list[str]) -> list[str]:
    """Agent settings given on the command line (``agent.actor_epochs=300``): they win over a
    tuned file."""
    names = []
    for o in OverridesParser.create().parse_overrides(list(overrides)):
        key = o.key_or_group
        if key.startswith("agent.") and not o.is_delete():
            names.append(key.removeprefix("agent."))
    return names
