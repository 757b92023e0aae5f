"""Tuned meta-parameters, used only when asked: ``tuned=<path>`` names a YAML file written by
``nfac-tune`` whose keys replace the agent's defaults (settings given on the command line still
win). Nothing is picked up silently: a run's manifest records the file's path and SHA-256."""

from __future__ import annotations

import copy
import hashlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from nfac.config.settings import ConfigError


def apply_tuned(
    plain: dict[str, Any], keep: Iterable[str] = (), setting: str = "tuned"
) -> tuple[dict[str, Any], dict[str, str] | None]:
    """``plain`` (a resolved run config) without its ``tuned`` key, with the tuned file's agent
    settings merged in except those named in ``keep``; and the file's record for the manifest
    (``None`` when no file was named)."""
    plain = copy.deepcopy(plain)
    path = plain.pop("tuned", None)
    if path is None:
        return plain, None
    settings, record = read_tuned(path, setting)
    keep = set(keep)
    plain["agent"].update({k: v for k, v in settings.items() if k not in keep})
    return plain, record


def read_tuned(path: str | Path, setting: str = "tuned") -> tuple[dict[str, Any], dict[str, str]]:
    """A tuned file's agent settings and its record ``{"path", "sha256"}``."""
    path = Path(path).expanduser().resolve()
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ConfigError(
            f"{setting}={path}: cannot read it ({e.strerror}); give the .yaml file nfac-tune "
            "wrote (in its out= directory), or drop the setting"
        ) from None
    try:
        settings = yaml.safe_load(data)
    except yaml.YAMLError as e:
        raise ConfigError(f"{setting}={path} is not valid YAML ({type(e).__name__})") from None
    if not isinstance(settings, dict) or not all(isinstance(k, str) for k in settings):
        raise ConfigError(f"{setting}={path} must hold agent settings (a mapping of names)")
    return settings, {"path": str(path), "sha256": hashlib.sha256(data).hexdigest()}
