"""Tuned meta-parameters, used only when asked: ``tuned=<path>`` names a YAML file written by
``nfac-tune`` whose agent settings replace the agent's defaults (settings given on the command
line still win). Nothing is picked up silently: a run's manifest records the file's path and
SHA-256.

A file says where it belongs (``tuned_for``: agent, world, preset) and where it came from
(``provenance``: study, trial, scores on the tuning and on fresh seeds); its ``agent`` mapping
holds the settings. A run of another agent, world or preset refuses it, unless asked
(``tuned_anyway=true``): settings tuned under one preset's switches mean something else under
the other's. Files of the first format (the settings alone, at the top) are still read; they
say nothing of where they belong, so nothing is checked."""

from __future__ import annotations

import copy
import hashlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from nfac.config.settings import ConfigError

FOR = ("agent", "env", "preset")  # what a tuned file belongs to, as a run's config names them


def apply_tuned(
    plain: dict[str, Any], keep: Iterable[str] = (), setting: str = "tuned"
) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """``plain`` (a resolved run config) without its ``tuned`` and ``tuned_anyway`` keys, with
    the tuned file's agent settings merged in except those named in ``keep``; and the file's
    record for the manifest (``None`` when no file was named)."""
    plain = copy.deepcopy(plain)
    path, anyway = plain.pop("tuned", None), bool(plain.pop("tuned_anyway", False))
    if path is None:
        return plain, None
    tuned = read_tuned(path, setting)
    run = run_identity(plain)
    if tuned.belongs is not None and tuned.belongs != run and not anyway:
        raise ConfigError(
            f"{setting}={path} was tuned for {_identity(tuned.belongs)}, not "
            f"{_identity(run)}: name a file tuned for this run, or set tuned_anyway=true"
        )
    keep = set(keep)
    plain["agent"].update({k: v for k, v in tuned.settings.items() if k not in keep})
    return plain, tuned.record


def run_identity(plain: dict[str, Any]) -> dict[str, str]:
    """What a tuned file must belong to for this run: its agent, world and preset."""
    return {
        "agent": plain["agent"]["name"],
        "env": plain["env"]["name"],
        "preset": plain.get("preset", "default"),
    }


def _identity(d: dict[str, str]) -> str:
    return f"{d['agent']} on {d['env']} with preset={d['preset']}"


class Tuned:
    """A tuned file as read: its agent ``settings``, where it ``belongs`` (``None`` for files of
    the first format) and its ``record`` for a run's manifest."""

    def __init__(self, settings: dict[str, Any], belongs: dict[str, str] | None, record: dict):
        self.settings, self.belongs, self.record = settings, belongs, record


def read_tuned(path: str | Path, setting: str = "tuned") -> Tuned:
    """A tuned file, checked: a mapping with ``tuned_for`` and ``agent`` (or, in the first
    format, agent settings alone)."""
    path = Path(path).expanduser().resolve()
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ConfigError(
            f"{setting}={path}: cannot read it ({e.strerror}); give the .yaml file nfac-tune "
            "wrote (its export=), or drop the setting"
        ) from None
    try:
        content = yaml.safe_load(data)
    except yaml.YAMLError as e:
        raise ConfigError(f"{setting}={path} is not valid YAML ({type(e).__name__})") from None
    if not isinstance(content, dict) or not all(isinstance(k, str) for k in content):
        raise ConfigError(f"{setting}={path} must hold agent settings (a mapping of names)")
    belongs, settings = None, content
    if "tuned_for" in content:
        belongs, settings = content.get("tuned_for"), content.get("agent")
        if not isinstance(belongs, dict) or set(belongs) != set(FOR):
            raise ConfigError(f"{setting}={path}: tuned_for must give {', '.join(FOR)}")
        if not isinstance(settings, dict):
            raise ConfigError(f"{setting}={path}: agent must be a mapping of agent settings")
        belongs = {k: str(belongs[k]) for k in FOR}
    record = {"path": str(path), "sha256": hashlib.sha256(data).hexdigest()}
    if belongs is not None:
        record["tuned_for"] = belongs
    return Tuned(settings, belongs, record)
