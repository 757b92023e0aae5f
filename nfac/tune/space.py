"""Declarative Optuna search spaces: ``sweeps/spaces/<agent>-<world>.yaml``, or an agent's for
every world, ``sweeps/spaces/<agent>.yaml`` (the SB3 agents').

A space maps agent settings (``nfac.config``) to distributions::

    gamma:         {type: float, low: 0.9, high: 0.999}
    alpha_actor:   {type: float, low: 1.0e-4, high: 0.1, log: true}
    critic_hidden: {type: int, low: 5, high: 50, step: 5}
    variance:      {type: categorical, choices: [false, true]}

Everything is checked on loading; a malformed space raises ``SpaceError`` with a one-line message
naming the file, the parameter and the problem.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import optuna
import yaml

from nfac.config import AGENT_CONFIGS, ConfigError, from_dict

KINDS = ("float", "int", "categorical")
_KEYS = {
    "float": {"type", "low", "high", "log", "step"},
    "int": {"type", "low", "high", "log", "step"},
    "categorical": {"type", "choices"},
}
# What a study may not vary: the agent's identity and the policy size the paper fixed at 5.
_FIXED = {"name", "actor_hidden"}


class SpaceError(ConfigError):
    """A malformed search space; the message is one line."""


@dataclass(frozen=True)
class Param:
    """One dimension: a float or int range (optionally log-scaled or stepped) or a choice."""

    name: str
    kind: str
    low: float | int | None = None
    high: float | int | None = None
    log: bool = False
    step: float | int | None = None
    choices: tuple[Any, ...] = ()

    def suggest(self, trial: optuna.Trial) -> Any:
        if self.kind == "float":
            return trial.suggest_float(self.name, self.low, self.high, log=self.log, step=self.step)
        if self.kind == "int":
            return trial.suggest_int(
                self.name, self.low, self.high, log=self.log, step=self.step or 1
            )
        return trial.suggest_categorical(self.name, list(self.choices))

    def as_dict(self) -> dict[str, Any]:
        if self.kind == "categorical":
            return {"type": self.kind, "choices": list(self.choices)}
        out = {"type": self.kind, "low": self.low, "high": self.high}
        if self.log:
            out["log"] = True
        if self.step is not None:
            out["step"] = self.step
        return out


@dataclass(frozen=True)
class SearchSpace:
    """The parameters a study samples, in file order; ``source`` says where they came from."""

    params: tuple[Param, ...]
    source: str = "<dict>"

    def suggest(self, trial: optuna.Trial) -> dict[str, Any]:
        """Sample every parameter for ``trial``: the agent settings it will train with."""
        return {p.name: p.suggest(trial) for p in self.params}

    def as_dict(self) -> dict[str, dict[str, Any]]:
        return {p.name: p.as_dict() for p in self.params}


def spaces_dir() -> Path:
    """``sweeps/spaces`` of the installed package."""
    return Path(str(resources.files("sweeps"))) / "spaces"


def load_space(name: str | Path) -> SearchSpace:
    """A space by name (``sweeps/spaces/<name>.yaml``) or by path to a YAML file."""
    path = Path(name)
    if path.suffix not in (".yaml", ".yml"):
        path = spaces_dir() / f"{name}.yaml"
        agent_wide = spaces_dir() / f"{name.split('-')[0]}.yaml"  # an agent's, for any world
        if not path.is_file() and agent_wide.is_file():
            path = agent_wide
        if not path.is_file():
            known = ", ".join(sorted(p.stem for p in spaces_dir().glob("*.yaml")))
            raise SpaceError(f"no search space {name!r} in {spaces_dir()}; known: {known}")
    if not path.is_file():
        raise SpaceError(f"search space {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        where = getattr(e, "problem_mark", None)
        line = f" (line {where.line + 1})" if where else ""
        raise SpaceError(f"search space {path}: not valid YAML{line}") from None
    return parse_space(data, str(path))


def parse_space(data: Any, source: str = "<dict>") -> SearchSpace:
    """Check a space given as plain data (``{name: {type: ..., ...}}``)."""
    if not isinstance(data, dict) or not data:
        raise SpaceError(f"search space {source}: must be a non-empty mapping of parameter specs")
    owner: dict[str, str] = {}  # each agent setting, and the first agent that has it
    for agent, cls in AGENT_CONFIGS.items():  # (for checking its values)
        for f in dataclasses.fields(cls):
            owner.setdefault(f.name, agent)
    known = set(owner) - _FIXED
    params = []
    for name, spec in data.items():

        def bad(problem: str, name: str = name) -> SpaceError:
            return SpaceError(f"search space {source}: {name}: {problem}")

        if name not in known:
            raise bad(f"not a tunable agent setting; known: {', '.join(sorted(known))}")
        if not isinstance(spec, dict):
            raise bad("must be a mapping such as {type: float, low: 0.9, high: 0.999}")
        kind = spec.get("type")
        if kind not in KINDS:
            raise bad(f"unknown type {kind!r}; use one of {', '.join(KINDS)}")
        extra = sorted(set(spec) - _KEYS[kind])
        if extra:
            raise bad(f"unknown key {extra[0]!r} for type {kind}; use {sorted(_KEYS[kind])}")
        param = _categorical(name, spec, bad) if kind == "categorical" else _range(name, spec, bad)
        for value in (param.low, param.high) if kind != "categorical" else param.choices:
            try:  # every value the sampler can return must be a valid agent setting
                from_dict({"agent": {"name": owner[name], name: value}})
            except ConfigError as e:
                raise bad(str(e)) from None
        params.append(param)
    return SearchSpace(tuple(params), source)


def _categorical(name: str, spec: dict, bad) -> Param:
    choices = spec.get("choices")
    if not isinstance(choices, list) or not choices:
        raise bad("choices must be a non-empty list")
    if any(not isinstance(c, bool | int | float | str) for c in choices):
        raise bad("choices must be numbers, strings or booleans")
    if len({repr(c) for c in choices}) < len(choices):
        raise bad("choices repeat a value")
    return Param(name, "categorical", choices=tuple(choices))


def _range(name: str, spec: dict, bad) -> Param:
    kind = spec["type"]
    number = int if kind == "int" else int | float
    low, high, log, step = (
        spec.get("low"),
        spec.get("high"),
        spec.get("log", False),
        spec.get("step"),
    )
    for key, value in (("low", low), ("high", high)):
        if not isinstance(value, number) or isinstance(value, bool) or not math.isfinite(value):
            raise bad(f"{key} must be {'an integer' if kind == 'int' else 'a finite number'}")
    if not low < high:
        raise bad(f"low ({low}) must be below high ({high})")
    if not isinstance(log, bool):
        raise bad("log must be true or false")
    if log and low <= 0:
        raise bad(f"a log scale needs low > 0 (got {low})")
    if step is not None:
        if not isinstance(step, number) or isinstance(step, bool) or step <= 0:
            raise bad("step must be a positive number" + (" (an integer)" if kind == "int" else ""))
        if log:
            raise bad("log and step cannot be combined (Optuna's rule)")
    if kind == "float":
        low, high = float(low), float(high)
        step = None if step is None else float(step)
    return Param(name, kind, low, high, log, step)
