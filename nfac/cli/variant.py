"""What distinguishes a run, read from the command line that made it: the settings the user
changed on top of the defaults (``nfac-train``) or of the named campaign definition
(``nfac-campaign``), for the manifest's variant label (``nfac.store.results.variant``), by which
the report keeps variants apart. Which seeds ran, how many episodes, and how (threads, workers,
progress) are not part of what a variant is: more seeds or episodes of one variant extend it."""

from __future__ import annotations

from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser

from nfac.store.results import variant

NOT_VARIANT = {"seed", "population", "episodes", "threads", "progress"}
CAMPAIGN_NOT_VARIANT = {"name", "seed", "seeds", "agents", "worlds", "episodes", "chunk_size"}
DELETED = "<deleted>"


def _leaves(value: Any, key: str) -> dict[str, Any]:
    """A setting as dotted leaves (``campaign.overrides={nfac-acrobot: {agent: {gamma: 0.9}}}``
    sets ``nfac-acrobot.agent.gamma``)."""
    if isinstance(value, dict) and value:
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_leaves(v, f"{key}.{k}"))
        return out
    return {key: value}


def _lookup(plain: dict[str, Any], dotted: str) -> Any:
    node: Any = plain
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return DELETED
        node = node[part]
    return node


def changed(plain: dict[str, Any], overrides: list[str], root: str = "") -> dict[str, Any]:
    """The settings under ``root`` that ``overrides`` (Hydra's ``key=value`` syntax) set, with
    their resolved values in ``plain``, keyed relative to ``root``; group choices
    (``env=cartpole``) and keys without ``root`` are left out."""
    prefix = f"{root}." if root else ""
    found: dict[str, Any] = {}
    for o in OverridesParser.create().parse_overrides(list(overrides)):
        key = o.key_or_group
        if not key.startswith(prefix) or (not root and "." not in key):
            continue  # a group choice (env=, agent=, campaign=) or a top-level setting
        found.update(_leaves(_lookup(plain, key), key.removeprefix(prefix)))
    return found


def train_variant(plain: dict[str, Any], overrides: list[str], tuned: dict | None) -> dict:
    """An ``nfac-train`` run's variant: its preset (other than the default), its tuned file and
    the settings its command line changed (``agent.alpha_actor=0.05``)."""
    settings: dict[str, Any] = {}
    if plain.get("preset", "default") != "default":
        settings["preset"] = plain["preset"]
    if tuned is not None:
        settings["tuned"] = tuned["path"]
    settings.update(
        {k: v for k, v in changed(plain, overrides).items() if k.split(".")[0] not in NOT_VARIANT}
    )
    return variant(settings)


def campaign_variant(plain: dict[str, Any], overrides: list[str]) -> dict:
    """An ``nfac-campaign`` campaign's variant: its name, and what its command line changed in
    the definition: the preset, ``campaign.overrides`` (per run, ``nfac-cartpole.tuned=...``)
    and any other setting of the definition that changes what trains."""
    spec = plain["campaign"]
    settings: dict[str, Any] = {}
    if plain.get("preset") is not None and plain["preset"] != spec.get("preset", "default"):
        settings["preset"] = plain["preset"]
    for key, value in changed(plain, overrides, root="campaign").items():
        if key.split(".")[0] not in CAMPAIGN_NOT_VARIANT:
            settings[key.removeprefix("overrides.")] = value
    return variant(settings, campaign=spec["name"])
