"""The results store: tidy Parquet, JSON and text written atomically (``atomic_write``, the one
atomic writer), and a manifest of provenance beside them."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import pandas as pd

from envs import mjcf_hashes

PACKAGES = (
    "numpy",
    "torch",
    "mujoco",
    "gymnasium",
    "hydra-core",
    "optuna",
    "pandas",
    "pyarrow",
    "scipy",
    "joblib",
    "nfac-platform",
)


def umask() -> int:
    """The process's umask, read without changing it (``os.umask`` can only set it)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: Path, write) -> None:
    """Write through a temporary file in the same directory, then rename: never a half file.
    The file gets the permissions the umask gives a new file (``mkstemp`` makes it 0600)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


MANIFEST = "manifest.json"  # a run directory's last file: the run is complete once it exists


def write_run(directory: Path, files: dict[str, Callable[[str], None]]) -> None:
    """A run's files (``name -> write(path)``, ``MANIFEST`` among them) written as one: all of
    them into a temporary directory beside their place first, so that a full disk or Ctrl-C
    fails before anything is in place, then renamed into place with the manifest last. Readers
    take a run directory without its manifest for no run at all: never half a run."""
    placed: list[Path] = []
    try:
        directory.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=directory, prefix=".writing-"))
        try:
            for name, write in files.items():
                write(str(staging / name))
                os.chmod(staging / name, 0o666 & ~umask())
            for name in sorted(files, key=lambda n: n == MANIFEST):
                os.replace(staging / name, directory / name)
                placed.append(directory / name)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    except BaseException as e:
        if directory / MANIFEST not in placed:  # not committed: nothing of it stays
            for path in placed:
                path.unlink(missing_ok=True)
        if isinstance(e, OSError):
            raise RunNotWritten(
                f"cannot write the run's files in {directory} ({e.strerror or e}); "
                "nothing of the run was kept"
            ) from e
        raise


class RunNotWritten(RuntimeError):
    """A run's files could not be written (a full disk, a file size limit, a read-only mount);
    none of them was left in place. The message is one line."""


def complete_run(directory: Path) -> bool:
    """Whether ``directory`` holds a whole run (its manifest was written last)."""
    return (directory / MANIFEST).is_file()


def write_parquet(df: pd.DataFrame, path: str | Path) -> None:
    atomic_write(Path(path), lambda tmp: df.to_parquet(tmp, index=False))


def write_text(text: str, path: str | Path) -> None:
    atomic_write(Path(path), lambda tmp: Path(tmp).write_text(text))


def json_text(obj: Any) -> str:
    return json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n"


def write_json(obj: Any, path: str | Path) -> None:
    write_text(json_text(obj), path)


def config_hash(config: dict) -> str:
    """SHA-256 of the canonical JSON of a resolved config."""
    return hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()


def config_changes(a: Any, b: Any, prefix: str = "") -> list[tuple[str, Any, Any]]:
    """Where two resolved configs differ (what ``config_hash`` only tells apart): ``(dotted key,
    a's value, b's value)`` for each differing leaf, keys in sorted order; a key one side lacks
    has the value ``None`` there."""
    if isinstance(a, dict) and isinstance(b, dict):
        found = []
        for key in sorted(set(a) | set(b), key=str):
            found += config_changes(a.get(key), b.get(key), f"{prefix}{key}.")
        return found
    return [] if a == b else [(prefix.rstrip("."), a, b)]


def _cpu() -> dict[str, Any]:
    """CPU model and instruction-set flags: MuJoCo's results can differ across them."""
    info: dict[str, Any] = {"machine": platform.machine(), "processor": platform.processor()}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key == "model name" and "model" not in info:
                info["model"] = value.strip()
            elif key in ("flags", "Features") and "flags" not in info:
                info["flags"] = value.split()
    except OSError:
        pass
    info["cores"] = os.cpu_count()
    return info


def _git() -> dict[str, Any]:
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=root, capture_output=True, text=True, timeout=10
        ).stdout.strip()

    try:
        return {
            "commit": git("rev-parse", "HEAD") or None,
            "dirty": bool(git("status", "--porcelain")),
        }
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def provenance() -> dict[str, Any]:
    """Everything needed to say where a result came from."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    git = _git()
    return {
        "versions": versions,
        "git_commit": git["commit"],
        "git_dirty": git["dirty"],
        "cpu": _cpu(),
        "platform": platform.platform(),
        "hostname": platform.node(),
        "mjcf_hashes": mjcf_hashes(),
    }


def _label_value(key: str, value: Any) -> str:
    """A setting's value as a label shows it: a tuned file by its name, lists without spaces."""
    if key.split(".")[-1] == "tuned" and isinstance(value, str):
        return Path(value).name
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(",", ":"), default=str)  # true, 0.05, [1,2], null


def variant(settings: dict[str, Any], campaign: str | None = None) -> dict[str, Any]:
    """What distinguishes a run from its baseline (the defaults, or the named campaign
    definition), for the report to keep variants apart: the campaign's name and the settings
    changed on top of it, as a short label: ``quick, preset=default,
    cacla-cartpole.agent.alpha_actor=0.05``; ``""`` for a run of the plain defaults."""
    items = [f"{key}={_label_value(key, value)}" for key, value in settings.items()]
    label = ", ".join([campaign, *items] if campaign else items)
    return {"label": label, "campaign": campaign, "settings": dict(settings)}


def worlds(*configs) -> dict[str, dict[str, Any]]:
    """How each run's world is judged (measure, direction, episode limit, solved threshold),
    by its name in the results' ``env`` column: what the analysis reads without Gymnasium."""
    return {cfg.env.world: cfg.env.facts() for cfg in configs}


def manifest(
    config: dict,
    seeds: list[int],
    variant_record: dict[str, Any] | None = None,
    world_facts: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """A results directory's manifest: the resolved config and its hash, the seeds, what
    distinguishes the run (``variant``: none given, the plain defaults), how its worlds are
    judged (``worlds``, see ``worlds``) and the provenance."""
    record = {
        "config": config,
        "config_hash": config_hash(config),
        "seeds": seeds,
        "variant": variant_record if variant_record is not None else variant({}),
        **provenance(),
    }
    if world_facts:
        record["worlds"] = world_facts
    return record
