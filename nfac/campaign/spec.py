"""What a campaign is: named (agent, world) runs, each a resolved ``TrainConfig``, cut into chunks
of seeds; and ``define``, which composes one from a ``sweeps/campaign/*.yaml`` definition."""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from nfac.campaign.worker import Chunk
from nfac.config import (
    AGENTS,
    ENV_NAMES,
    PRESETS,
    ConfigError,
    TrainConfig,
    compose_plain,
    from_dict,
    is_int,
    require,
)
from nfac.tuned import apply_tuned


@dataclass
class CampaignSpec:
    """The shape of a campaign definition (``sweeps/campaign/*.yaml``); ``define`` checks its
    values. ``overrides``: per agent or ``<agent>-<world>``, settings merged over each composed
    run (``agent: {...}``, ``tuned: <file>``)."""

    name: str | None = None  # required (define refuses a definition without it)
    preset: str = "default"
    seed: int = 0
    seeds: int | None = None  # required
    agents: list[str] | None = None  # required, and so are worlds and their episodes
    worlds: list[str] | None = None
    episodes: dict[str, int] | None = None
    # per world, a budget in environment steps per seed for every agent (TrainConfig.steps);
    # `episodes` then caps the episodes (none: the steps budget itself, the most it can hold)
    steps: dict[str, int] | None = None
    chunk_size: int = 25
    overrides: dict[str, Any] | None = None
    # the campaign's one world with its settings, as `env=gym env.id=<id>` gives it on the
    # command line ({name: gym, id: Pendulum-v1}); the command line's env= wins
    env: dict[str, Any] | None = None


SETTINGS = tuple(f.name for f in dataclasses.fields(CampaignSpec))
OVERRIDE_KEYS = ("agent", "env", "tuned", "tuned_anyway")  # what campaign.overrides.<run> sets


class CampaignError(ConfigError):
    """An unusable campaign definition or directory; the message is one line."""


@dataclass(frozen=True)
class Campaign:
    """Named runs (``"<agent>-<world>"`` -> resolved ``TrainConfig`` as a plain dict) cut into
    chunks of ``chunk_size`` seeds. ``config()`` is what the directory's hash covers: everything
    that decides the results and their files, nothing about how they are computed."""

    name: str
    runs: dict[str, dict]
    chunk_size: int = 25
    # seed counts the campaign had before it grew: each growth's new seeds get chunks of their
    # own, so the chunks (and files) of the earlier seeds stay as they were
    segments: tuple[int, ...] = ()
    tuned: dict[str, dict] = field(default_factory=dict)  # run -> the tuned file it used
    # what distinguishes the campaign (nfac.store.results.variant; none: its name alone), in its
    # manifest for the report; not in config(): it names the results, it does not decide them
    variant: dict[str, Any] | None = None

    @classmethod
    def of(cls, name: str, configs: list[TrainConfig], chunk_size: int = 25) -> Campaign:
        """A campaign from plain Python configs (one per agent and world)."""
        runs = {}
        for cfg in configs:
            cfg = dataclasses.replace(cfg, progress=False, threads=1).validate()
            run = dataclasses.asdict(cfg)
            if run["steps"] is None:  # no step budget: hashed as before the setting existed
                del run["steps"]
            runs[f"{cfg.agent.name}-{cfg.env.name}"] = run
        return cls(name, runs, chunk_size)

    def config(self) -> dict[str, Any]:
        config = {"name": self.name, "chunk_size": self.chunk_size, "runs": self.runs}
        return {**config, "tuned": self.tuned} if self.tuned else config

    def seeds(self) -> list[int]:
        return sorted({s for run in self.runs.values() for s in _seeds(run)})

    def chunks(self) -> list[Chunk]:
        out = []
        for key, run in self.runs.items():
            seeds = _seeds(run)
            bounds = [b for b in self.segments if b < len(seeds)] + [len(seeds)]
            width = max(3, len(str(seeds[bounds[0] - 1])))  # the first size names the files
            start = 0
            for end in bounds:
                for i in range(start, end, self.chunk_size):
                    part = tuple(seeds[i : min(i + self.chunk_size, end)])
                    name = f"{key}-{part[0]:0{width}d}-{part[-1]:0{width}d}"
                    out.append(Chunk(name, run, part))
                start = end
        return out


def _seeds(run: dict) -> list[int]:
    return list(range(run["seed"], run["seed"] + run["population"]))


def _check(ok: bool, name: str, value: Any, allowed: str) -> None:
    require(ok, name, value, allowed, CampaignError)


def define(spec: dict[str, Any], env: dict[str, Any] | None = None) -> Campaign:
    """A campaign from its definition (a ``sweeps/campaign/*.yaml`` as a dict); ``env`` (the
    command's ``env=gym env.id=Pendulum-v1``, as a dict), or else the definition's own ``env``,
    replaces its worlds by that one.

    Each run's config: the agent's defaults, then per-world defaults, then the ``preset``'s
    settings (via Hydra's config groups, as ``nfac-train`` composes them), then a tuned file if
    the overrides name one (``tuned: <path>``), then the definition's ``overrides`` for the
    agent, then for ``<agent>-<world>``."""
    unknown = sorted(set(spec) - set(SETTINGS))
    if unknown:
        raise CampaignError(f"unknown campaign setting {unknown[0]}; known: {', '.join(SETTINGS)}")
    name, seed, seeds = spec.get("name"), spec.get("seed", 0), spec.get("seeds")
    agents, worlds = list(spec.get("agents") or []), list(spec.get("worlds") or [])
    env = env or spec.get("env")
    if env:
        _check(isinstance(env, Mapping) and "name" in env, "campaign.env", env, "{name: <world>}")
        worlds = [env["name"]]
    episodes, overrides = dict(spec.get("episodes") or {}), dict(spec.get("overrides") or {})
    steps = dict(spec.get("steps") or {})
    chunk_size, preset = spec.get("chunk_size", 25), spec.get("preset", "default")
    _check(preset in PRESETS, "preset", preset, f"one of {', '.join(PRESETS)}")
    _check(isinstance(name, str) and name.strip() != "", "campaign.name", name, "a name")
    _check(is_int(seed) and seed >= 0, "campaign.seed", seed, "an integer >= 0")
    _check(is_int(seeds) and seeds >= 1, "campaign.seeds", seeds, "an integer >= 1")
    _check(is_int(chunk_size) and chunk_size >= 1, "campaign.chunk_size", chunk_size, ">= 1")
    _check(bool(agents), "campaign.agents", agents, f"a list of {', '.join(AGENTS)}")
    _check(bool(worlds), "campaign.worlds", worlds, f"a list of {', '.join(ENV_NAMES)}")
    for agent in agents:
        _check(agent in AGENTS, "campaign.agents", agent, f"one of {', '.join(AGENTS)}")
    for world in worlds:
        _check(world in ENV_NAMES, "campaign.worlds", world, f"one of {', '.join(ENV_NAMES)}")
        budget = steps.get(world)
        if budget is not None:
            _check(is_int(budget) and budget >= 1, f"campaign.steps.{world}", budget, ">= 1")
            episodes.setdefault(world, budget)  # no episode lasts less than a step
        n = episodes.get(world)
        _check(is_int(n) and n >= 1, f"campaign.episodes.{world}", n, "an integer >= 1")
    # keys for agents or worlds left out of this campaign are fine (e.g. campaign.agents=[nfac]);
    # nfac-campaign refuses those its command line gives (nfac.cli.campaign)
    keys = [*AGENTS, *(f"{a}-{w}" for a in AGENTS for w in ENV_NAMES)]
    for key, entry in overrides.items():
        _check(key in keys, "campaign.overrides key", key, f"one of {', '.join(keys)}")
        shape = f"a mapping of {', '.join(OVERRIDE_KEYS)}"
        _check(isinstance(entry, Mapping | None), f"campaign.overrides.{key}", entry, shape)
        extra = sorted(set(entry or {}) - set(OVERRIDE_KEYS))
        if extra:
            raise CampaignError(
                f"unknown setting campaign.overrides.{key}.{extra[0]}; known: "
                f"{', '.join(OVERRIDE_KEYS)} (the campaign sets seeds and episodes for every run)"
            )

    configs, tuned = [], {}
    for agent in agents:
        for world in worlds:
            extra = (overrides.get(agent), overrides.get(f"{agent}-{world}"))
            plain = compose_run(agent, world, *extra, preset=preset, env=env)
            plain.update(seed=seed, population=seeds, episodes=episodes[world])
            plain.update(steps=steps.get(world))
            try:
                plain, record = _tuned(plain, extra)
                configs.append(from_dict(plain))
            except ConfigError as e:
                raise CampaignError(f"run {agent}-{world}: {e}") from None
            if record:
                tuned[f"{agent}-{world}"] = record
    campaign = Campaign.of(name, configs, chunk_size)
    return dataclasses.replace(campaign, tuned=tuned)


def _tuned(plain: dict, extra: tuple[dict | None, ...]) -> tuple[dict, dict | None]:
    """A run's tuned file (``overrides: {<agent>-<world>: {tuned: <path>}}``) merged in; the
    agent settings the campaign's overrides give still win."""
    keep = {k for e in extra if e for k in (e.get("agent") or {})}
    return apply_tuned(plain, keep, setting="tuned")


def compose_run(
    agent: str,
    world: str,
    *overrides: dict | None,
    preset: str = "default",
    env: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """``conf/train.yaml`` for this agent, world and preset (composed as ``nfac-train`` composes
    it, with ``env``'s settings: ``{"name": "gym", "id": "Pendulum-v1"}``), with dict overrides
    merged on top."""
    settings = [f"env.{k}={v}" for k, v in (env or {}).items() if k != "name" and v != ""]
    merged = compose_plain([f"agent={agent}", f"env={world}", f"preset={preset}", *settings])
    for extra in overrides:
        if extra:
            merged = _merge(merged, extra)
    return merged


def _merge(base: dict[str, Any], extra: Mapping[str, Any]) -> dict[str, Any]:
    """``extra`` merged into a copy of ``base``: mappings key by key, anything else replaced (as
    Hydra merges configs). Unknown keys are kept, so that ``from_dict`` names them in one line."""
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = _plain(value)
    return out


def _plain(value: Any) -> Any:
    """Plain dicts and lists (a definition may come as Hydra's ``DictConfig`` and ``ListConfig``,
    which ``from_dict`` does not take for mappings and lists)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, Sequence) and not isinstance(value, str | bytes):
        return [_plain(v) for v in value]
    return copy.deepcopy(value)
