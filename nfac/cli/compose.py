"""Composing ``conf/`` into a run's config: the one path the commands and ``nfac.config.compose``
share, so that Python and the command line give the same run; and which agent settings a command
line gives (they win over a tuned file, and ``nfac-tune`` holds them fixed)."""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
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

from nfac.campaign.spec import CampaignSpec
from nfac.config import AGENT_CONFIGS, ConfigError, EnvConfig, TrainConfig, describe
from nfac.tuned import apply_tuned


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


@dataclass
class DaskSettings:
    scheduler_address: str | None = None


@dataclass
class CampaignCommand:
    """``conf/campaign.yaml``: the definition (``sweeps/campaign/<name>.yaml``), typed by
    ``nfac.campaign.spec.CampaignSpec``, and how to run it. ``campaign.overrides`` is open (see
    ``register_schemas``); ``nfac.campaign.define`` checks its keys and values against the runs
    and the agents' settings before anything runs, and ``check_runner`` checks the rest."""

    campaign: CampaignSpec = dataclasses.field(default_factory=CampaignSpec)
    preset: str | None = None
    out: str = MISSING
    checkpoint_every: int = MISSING
    fresh: bool = MISSING
    backend: str = MISSING
    workers: int | None = None
    dask: DaskSettings = dataclasses.field(default_factory=DaskSettings)
    progress: bool = MISSING
    estimate: bool = MISSING
    estimate_budget: float = MISSING


def register_schemas() -> None:
    """The config dataclasses as Hydra schemas, which the YAML files extend: ``agent/<name>_schema``
    and ``env/schema`` (``conf/agent/``, ``conf/env/``), ``train_schema`` and ``campaign_schema``
    and ``tune_schema`` (the commands' roots). The dataclasses hold every default, and composing
    checks every key and type against them."""
    from nfac.tune.config import TuneConfig  # the tuning layer, not Hydra: imported on use

    store = ConfigStore.instance()
    for name, cls in AGENT_CONFIGS.items():
        store.store(group="agent", name=f"{name}_schema", node=cls)
    store.store(group="env", name="schema", node=EnvConfig)
    train = command_schema("TrainCommand", TrainConfig, tuned=str | None)
    store.store(name="train_schema", node=train)
    store.store(name="campaign_schema", node=campaign_schema())
    # a run's settings and the study's, its space named by a string
    tune = command_schema(
        "TuneCommand", TrainConfig, TuneConfig, skip=("train", "space", "fixed"), space=str
    )
    store.store(name="tune_schema", node=tune)


def campaign_schema() -> DictConfig:
    """``CampaignCommand`` as a node whose ``campaign.overrides`` takes any key without ``+``
    (``campaign.overrides.cacla-cartpole.tuned=<file>``, ``campaign.overrides.nfac.agent.
    actor_epochs=300``): the keys it can hold are the runs and the agents' settings, which
    only ``define`` knows (it refuses the rest, listing the real ones). The open flag survives
    Hydra's merges; Hydra closes every other node."""
    node = OmegaConf.structured(CampaignCommand)
    node.campaign.overrides = {}
    node.campaign.overrides._set_flag("struct", False)
    return node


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
