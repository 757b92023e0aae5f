"""Composing ``conf/`` into a run's config: the one path the commands and ``nfac.config.compose``
share, so that Python and the command line give the same run."""

from __future__ import annotations

from typing import Any

from hydra import compose as hydra_compose
from hydra import initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from nfac.tuned import agent_overrides, apply_tuned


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
