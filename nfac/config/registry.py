"""The shape of an agent's registration: the one entry from which the platform derives every
place that names the agent (its settings class, what trains it, its reference, its search
spaces, its name in the report, its share of a campaign's schedule).

The entries themselves are ``AGENT_REGISTRY`` in ``nfac/config/settings.py``, beside the settings
classes they name; docs/extending.md is the checklist, tests/test_extending.py enforces it.
This module holds no agent and imports nothing of the platform.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

ENGINE, SB3 = "engine", "sb3"  # what trains an agent: the population engine, or Stable-Baselines3


@dataclass(frozen=True)
class Registration:
    """One agent's registration.

    ``config``: its settings dataclass (``NAME`` is the agent's name, ``agent=<name>``);
    ``display``: its name in figures and prose; exactly one of ``engine`` (``"module:Class"`` of
    the population engine's class, in ``nfac/engine/agents/``) and ``sb3`` (Stable-Baselines3's
    algorithm class, e.g. ``"PPO"``); ``reference``: the module of its one-page reference
    (``train(cfg)``, in ``nfac/reference/``), required of an engine agent that learns;
    ``learns``: false for a baseline that learns nothing (no reference, no search space);
    ``cost``: the relative cost of one of its agent-episodes per world, so that a campaign
    starts its expensive chunks first (1.0 where not given; ``benchmarks/bench_campaign.py``).
    """

    config: type
    display: str
    engine: str = ""
    sb3: str = ""
    reference: str = ""
    learns: bool = True
    cost: Mapping[str, float] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.config.NAME

    @property
    def kind(self) -> str:
        return SB3 if self.sb3 else ENGINE

    def space(self, world: str) -> str:
        """The name of its search space on ``world`` (``sweeps/spaces/<name>.yaml``): an
        engine agent's are per world, an SB3 agent's one space serves every world."""
        return self.name if self.kind == SB3 else f"{self.name}-{world}"

    def problems(self) -> list[str]:
        """What is wrong with the entry itself (tests/test_extending.py checks the files)."""
        found = []
        if bool(self.engine) == bool(self.sb3):
            found.append("names exactly one of engine= and sb3=")
        if self.engine and ":" not in self.engine:
            found.append(f"engine={self.engine!r} is not 'module:Class'")
        if self.kind == ENGINE and self.learns and not self.reference:
            found.append("an engine agent that learns needs reference= (nfac/reference/)")
        if not self.learns and self.reference:
            found.append("an agent that learns nothing has no reference")
        return [f"agent {self.name}: {p}" for p in found]


class Registry(Mapping[str, Registration]):
    """The registered agents by name, in the order figures and tables show them."""

    def __init__(self, *agents: Registration):
        self._agents = {a.name: a for a in agents}
        if len(self._agents) != len(agents):
            raise ValueError("two registrations share an agent name")
        wrong = [p for a in agents for p in a.problems()]
        if wrong:
            raise ValueError("; ".join(wrong))

    def __getitem__(self, name: str) -> Registration:
        return self._agents[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._agents)

    def __len__(self) -> int:
        return len(self._agents)

    def of(self, kind: str) -> tuple[str, ...]:
        """The names of the agents ``kind`` trains (``ENGINE`` or ``SB3``)."""
        return tuple(n for n, a in self._agents.items() if a.kind == kind)

    def learners(self) -> tuple[str, ...]:
        """The agents that learn: each has search spaces, and can be tuned."""
        return tuple(n for n, a in self._agents.items() if a.learns)

    def configs(self) -> dict[str, type]:
        return {n: a.config for n, a in self._agents.items()}

    def cost(self, agent: Any, world: Any) -> float:
        """The relative cost of an agent-episode of ``agent`` on ``world`` (1.0 if unknown)."""
        entry = self._agents.get(agent)
        return float(entry.cost.get(world, 1.0)) if entry else 1.0
