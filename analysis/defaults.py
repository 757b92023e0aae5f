"""What a run's config changed from the platform's defaults, for a short provenance table.

A manifest records every resolved setting (about 170 per campaign). A reader wants the few that
differ from the defaults (the config classes of ``nfac/config/settings.py``, the one place
defaults are written), and where each came from: the per-world defaults (``conf/per_world/``), a
preset (``conf/preset_agent/``), the tuned file the run named (``tuned=<file>``, wherever it
lives: the manifest records its path and SHA-256), or an override (command line or campaign
definition). Only the agent's own settings are compared, so an agent is not shown the settings
of another. Reading the settings (``nfac.config``, ``nfac.tuned``) loads neither the engine nor
MuJoCo.
"""

from __future__ import annotations

import dataclasses
import hashlib
from importlib import resources
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from nfac.config import AGENT_CONFIGS, WORLDS, ConfigError, EnvConfig
from nfac.tuned import read_tuned

COLUMNS = ["run", "setting", "default", "value", "from"]


def _conf(*parts: str) -> dict[str, Any]:
    """A YAML file of the ``conf`` package as a dict (empty if there is none)."""
    node = resources.files("conf").joinpath(*parts)
    if not node.is_file():
        return {}
    return yaml.safe_load(node.read_text()) or {}


def _defaults(agent: str | None, world: str | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """The agent's and the world's settings with their defaults (empty for unknown ones)."""
    cls = AGENT_CONFIGS.get(agent)
    env = dataclasses.asdict(EnvConfig(world)) if world in WORLDS else {}
    return (dataclasses.asdict(cls()) if cls else {}), env


def runs_of(config: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The run configs of a manifest: a campaign's ``runs``, or an nfac-train run itself."""
    if isinstance(config.get("runs"), dict):
        return config["runs"]
    if isinstance(config.get("agent"), dict):
        agent = config["agent"].get("name", "?")
        world = (config.get("env") or {}).get("name", "?")
        return {f"{agent}-{world}": config}
    return {}


def _tuned(record: Any) -> tuple[dict[str, Any] | None, str]:
    """The agent settings of the tuned file a run read, from its record in the manifest
    (``{"path", "sha256"}``), and how the table names the file: ``{}`` if the run named none;
    ``None`` if the file is no longer readable here or has changed since (its SHA-256 differs),
    so that what it gave cannot be told from an override."""
    if not isinstance(record, dict) or not record.get("path"):
        return {}, ""
    path = Path(record["path"])
    label = f"tuned={path.name}"
    try:
        if hashlib.sha256(path.read_bytes()).hexdigest() != record.get("sha256"):
            return None, f"{label} (changed since the run)"
        settings = read_tuned(path).settings
    except (OSError, ConfigError):
        return None, f"{label} (not readable here)"
    return settings, label


def differences(config: dict[str, Any], tuned: dict[str, Any] | None = None) -> pd.DataFrame:
    """One row per setting that differs from the defaults, for every run of a manifest's
    ``config``; ``tuned`` is an nfac-train manifest's record of its tuned file (a campaign's
    config holds its runs' records, under ``tuned``)."""
    rows = []
    records = config.get("tuned") if isinstance(config.get("tuned"), dict) else {}
    for name, run in runs_of(config).items():
        agent = run.get("agent") or {}
        env = run.get("env") or {}
        a, w = agent.get("name"), env.get("name")
        per_world = _conf("per_world", f"{a}-{w}.yaml")
        by_tuned, tuned_label = _tuned(records.get(name, tuned))
        preset = run.get("preset") or "default"
        # a preset's agent settings: <agent>.yaml, then <agent>-<world>.yaml over it
        by_preset = {
            **_conf("preset_agent", preset, f"{a}.yaml"),
            **_conf("preset_agent", preset, f"{a}-{w}.yaml"),
        }
        agent_defaults, env_defaults = _defaults(a, w)
        for group, values, defaults in (
            ("agent", agent, agent_defaults),
            ("env", env, env_defaults),
        ):
            for key, default in defaults.items():
                if key == "name" or key not in values or values[key] == default:
                    continue
                value = values[key]
                if group == "agent" and by_tuned and key in by_tuned and by_tuned[key] == value:
                    source = tuned_label
                elif group == "agent" and by_preset.get(key) == value:
                    source = f"preset={preset} (conf/preset_agent/{preset}/)"
                elif group == "agent" and per_world.get(key) == value:
                    source = f"conf/per_world/{a}-{w}.yaml"
                elif by_tuned is None:  # the file the run read is not here to tell
                    source = f"{tuned_label} or an override"
                else:
                    source = "an override"
                rows.append((name, f"{group}.{key}", default, value, source))
    return pd.DataFrame(rows, columns=COLUMNS)
