"""The agents, each batched over a population and readable in one file.

Which class trains which agent is the agent's registration (``engine="module:Class"`` in
``nfac.config.AGENT_REGISTRY``): ``AGENT_CLASSES`` is read from it, so a new agent's file is
found without a line here (docs/extending.md).
"""

from __future__ import annotations

import importlib

from nfac.config import AGENT_REGISTRY, ENGINE_AGENTS


def engine_class(name: str) -> type:
    """The engine class of the registered agent ``name`` (``module:Class``, imported)."""
    module, _, cls = AGENT_REGISTRY[name].engine.partition(":")
    return getattr(importlib.import_module(module), cls)


# the engine class that trains each agent, by name (nfac.config.AGENT_CONFIGS: its settings)
AGENT_CLASSES: dict[str, type] = {name: engine_class(name) for name in ENGINE_AGENTS}

__all__ = ["AGENT_CLASSES", "engine_class"]
