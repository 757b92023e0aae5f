"""``conf/`` composed with Hydra's compose API: the one module below the commands that uses
Hydra, so that ``nfac.config.compose`` and the commands compose the same run; the config classes
registered as Hydra schemas; which agent settings a command line gives (they win over a tuned
file, and ``nfac-tune`` holds them fixed). Imported only when something composes: importing
``nfac.config`` does not load Hydra."""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hydra import compose as hydra_compose
from hydra import initialize_config_module
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import (
    ConfigAttributeError,
    ConfigKeyError,
    ConfigTypeError,
    OmegaConfBaseException,
)

from nfac.config.registry import SB3
from nfac.config.settings import (
    AGENT_CONFIGS,
    AGENT_REGISTRY,
    ENV_NAMES,
    ConfigError,
    EnvConfig,
    TrainConfig,
    describe,
)


def command_schema(name: str, *parts: type, skip: tuple[str, ...] = (), **extra: Any) -> type:
    """A command's root schema: the fields of the config classes ``parts`` (a run's
    ``TrainConfig`` first; ``agent`` is typed by the schema its group selects), less ``skip``,
    plus the command's own ``extra`` settings (``name=type``). Every value comes from the
    command's YAML, so the schema holds types, not defaults."""
    fields, seen = [], set(skip)
    for part in parts:
        hints = typing.get_type_hints(part)
        for f in dataclasses.fields(part):
            if f.name not in seen:
                seen.add(f.name)
                kind = Any if f.name == "agent" else hints[f.name]
                kind = str if kind is Path else kind  # plain data, as the YAML gives it
                fields.append((f.name, kind, dataclasses.field(default=MISSING)))
    fields += [(key, kind, dataclasses.field(default=MISSING)) for key, kind in extra.items()]
    return dataclasses.make_dataclass(name, fields)


def register_root(name: str, schema: type | DictConfig) -> None:
    """A command's root schema (``name`` in its ``conf/<command>.yaml`` defaults list), which the
    command registers when it is imported: ``nfac-campaign`` and ``nfac-tune`` register theirs;
    a run's own schemas are registered here, because composing a run is this floor's job."""
    ConfigStore.instance().store(name=name, node=schema)


def _register_run_schemas() -> None:
    """The config dataclasses as Hydra schemas, which the YAML files extend: ``agent/<name>_schema``
    and ``env/schema`` (``conf/agent/``, ``conf/env/``) and ``train_schema`` (the root of
    ``conf/train.yaml``). The dataclasses hold every default, and composing checks every key and
    type against them."""
    store = ConfigStore.instance()
    for name, cls in AGENT_CONFIGS.items():
        store.store(group="agent", name=f"{name}_schema", node=cls)
    store.store(group="env", name="schema", node=EnvConfig)
    register_root(
        "train_schema",
        command_schema("TrainCommand", TrainConfig, tuned=str | None, tuned_anyway=bool),
    )


def _register_resolvers() -> None:
    """``${nfac.agents:}`` (every registered agent), ``${nfac.agents:learners}`` (those that
    learn, which a study can tune), ``${nfac.agents:sb3}`` (Stable-Baselines3's) as
    ``nfac|cacla|...``, and ``${nfac.envs:}``: the commands' help lists the agents their
    registrations name and the worlds (``conf/train.yaml``, ``conf/tune.yaml``), so no help text
    lists them by hand."""

    def agents(which: str = "") -> str:
        chosen = {"": tuple(AGENT_REGISTRY), "learners": AGENT_REGISTRY.learners()}
        chosen[SB3] = AGENT_REGISTRY.of(SB3)
        if which not in chosen:
            raise ValueError(f"${{nfac.agents:{which}}}: must be one of {', '.join(chosen)}")
        return "|".join(chosen[which])

    OmegaConf.register_new_resolver("nfac.agents", agents, replace=True)
    # ${nfac.envs:}: the env= choices (the worlds of envs/tasks.py, and gym)
    OmegaConf.register_new_resolver("nfac.envs", lambda: "|".join(ENV_NAMES), replace=True)


_register_run_schemas()  # before anything composes conf/
_register_resolvers()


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
    if isinstance(e, ConfigTypeError) and "deletion" in str(e):
        return ConfigError(
            f"{e.full_key} cannot be deleted (~{e.full_key}): set it instead "
            f"({e.full_key}=null clears it)"
        )
    if isinstance(e, ConfigAttributeError | ConfigKeyError):
        if cls:
            names = [f.name for f in dataclasses.fields(cls)]
        else:  # a plain mapping (campaign.episodes): the keys it holds
            parent = getattr(e, "parent_node", None)
            names = [str(k) for k in parent] if isinstance(parent, DictConfig) else []
        known = ", ".join(sorted(names)) or "none"
        return ConfigError(f"unknown setting {e.full_key}; known: {known}")
    hint = typing.get_type_hints(cls).get(key) if cls else None
    kind = describe(hint) if hint is not None else "another value"
    return ConfigError(f"invalid {e.full_key}={e.value!r}: must be {kind}")


@contextmanager
def initialised() -> Iterator[None]:
    """Hydra initialised on ``conf/`` for the block, unless it already is (inside a Hydra app,
    whose search path holds ``conf/``, or an outer block): several composes share one set-up."""
    if GlobalHydra.instance().is_initialized():
        yield
        return
    with initialize_config_module("conf", version_base="1.3"):
        yield


def _compose(config_name: str, overrides: Sequence[str], hydra_keys: bool = False) -> DictConfig:
    try:
        with initialised():
            return hydra_compose(config_name, list(overrides), return_hydra_config=hydra_keys)
    except Exception as e:
        if (error := schema_error(e)) is None:
            raise
        raise error from None


def compose_command(config_name: str, overrides: Sequence[str]) -> dict[str, Any]:
    """A command's resolved config (``conf/<config_name>.yaml``: train, campaign, tune) composed
    from ``overrides`` (Hydra's ``key=value`` syntax), as plain data without Hydra's own keys.
    A key or value a schema refuses is a ``ConfigError``; Hydra's own errors (an unknown option,
    bad override syntax) pass through."""
    return OmegaConf.to_container(_compose(config_name, overrides), resolve=True)


def compose_with_run_dir(
    config_name: str, overrides: Sequence[str], multirun: bool = False
) -> tuple[dict[str, Any], str]:
    """``compose_command``, and the directory Hydra will create for it (``hydra.run.dir``, or
    ``hydra.sweep.dir`` under ``-m``)."""
    cfg = _compose(config_name, overrides, hydra_keys=True)
    run_dir = OmegaConf.select(cfg, "hydra.sweep.dir" if multirun else "hydra.run.dir")
    OmegaConf.set_struct(cfg, False)
    cfg.pop("hydra")
    return OmegaConf.to_container(cfg, resolve=True), run_dir


def agent_overrides(overrides: list[str]) -> list[str]:
    """Agent settings given on the command line (``agent.actor_epochs=300``): they win over a
    tuned file."""
    names = []
    for o in OverridesParser.create().parse_overrides(list(overrides)):
        key = o.key_or_group
        if key.startswith("agent.") and not o.is_delete():
            names.append(key.removeprefix("agent."))
    return names
