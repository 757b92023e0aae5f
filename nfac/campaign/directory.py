"""The campaign directory: held by one campaign process at a time, checked before anything
changes, then started, resumed, grown or restarted.

It holds ``manifest.json`` (the resolved config, its hash and provenance), ``chunks/`` and
``checkpoints/``. A changed config is refused in the user's terms: the manifest records
``runs.<agent>-<world>.<key>``, but the user wrote ``campaign.seeds=10``, so a refusal names that
key. One change is no conflict at all: more seeds (growth), since each seed's results depend only
on that seed, so the old chunks stay valid as they are.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import fcntl
import json
import logging
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NoReturn

import envs
from nfac import checks
from nfac.campaign.spec import Campaign, CampaignError
from nfac.config import from_dict
from nfac.store.results import (
    config_changes,
    config_hash,
    manifest,
    provenance,
    variant,
    worlds,
    write_json,
)

log = logging.getLogger("nfac.campaign")

# run-level keys of the resolved config -> the campaign setting that decides them
RUN_KEYS = {"population": "campaign.seeds", "seed": "campaign.seed", "preset": "campaign.preset"}
REFUSED = "pass fresh=true to delete its results and start again, or choose another out="


@contextlib.contextmanager
def claimed(out: Path) -> Iterator[None]:
    """Hold the campaign directory: one campaign process per directory at a time."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "w") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CampaignError(f"{out} is in use by another nfac-campaign; wait for it") from None
        yield


def check_directory(out: Path, campaign: Campaign, fresh: bool) -> dict[str, Any] | None:
    """Whether ``campaign`` can start or resume in ``out``, without changing anything there:
    refuses a directory of another config or a damaged manifest (unless ``fresh``). Returns the
    manifest to resume from, or ``None`` for a new campaign."""
    checks.writable_dir(out, "out")
    path = out / "manifest.json"
    if fresh or not out.is_dir():
        return None
    config = campaign.config()
    if path.exists():
        try:
            record = json.loads(path.read_text())
            if not isinstance(record, dict):
                raise ValueError("not a JSON object")
        except (OSError, ValueError) as e:
            raise CampaignError(
                f"{path} is damaged ({type(e).__name__}); pass fresh=true to delete the "
                "campaign's results and start again, or choose another out="
            ) from None
        old = record.get("config", {})
        old = old if isinstance(old, dict) else {}
        if record.get("config_hash") != config_hash(config) and growth(old, config) is None:
            _refuse(out, old, config)  # more seeds is growth (prepare records it)
        _check_worlds(out, record, campaign)
        return record
    if list((out / "chunks").glob("*.parquet")):
        raise CampaignError(
            f"{out}/chunks holds results but there is no manifest.json; "
            "pass fresh=true to start again, or choose another out="
        )
    return None


def _check_worlds(out: Path, record: dict[str, Any], campaign: Campaign) -> None:
    """Refuse to resume on a world whose MJCF changed since the campaign started: the config
    hash does not cover the file, and the resumed chunks would train on another world."""
    was, now = record.get("mjcf_hashes") or {}, envs.mjcf_hashes()
    worlds = sorted({run["env"]["name"] for run in campaign.runs.values()})
    for world in worlds:
        if world in was and was[world] != now.get(world):
            raise CampaignError(
                f"the {world} world's MJCF ({envs.mjcf_path(world)}) changed since the campaign in "
                f"{out} started: restore the file to resume, or {REFUSED}"
            )


def _refuse(out: Path, old: dict, config: dict) -> NoReturn:
    raise CampaignError(
        f"{out} holds a campaign with a different config ({explain(old, config)}); {REFUSED}"
    )


def prepare(out: Path, campaign: Campaign, fresh: bool, session: dict[str, Any]) -> Campaign:
    """Start, resume (same config only), grow (more seeds, nothing else changed) or restart
    (``fresh``) the campaign in ``out``; returns the campaign with its recorded growth."""
    path = out / "manifest.json"
    record = check_directory(out, campaign, fresh)
    if fresh:
        for sub in ("chunks", "checkpoints", "policies", "errors"):
            shutil.rmtree(out / sub, ignore_errors=True)
        path.unlink(missing_ok=True)
    # temporaries of writes that a kill interrupted
    for sub in ("chunks", "checkpoints", "policies"):
        for tmp in (out / sub).glob(".*.tmp"):
            tmp.unlink()
    for old in (out / "checkpoints").glob("*.pkl"):  # an earlier version's: never unpickled
        log.warning("ignoring %s: pickled checkpoints are never loaded (delete it)", old)
    named = campaign.variant or variant({}, campaign=campaign.name)
    if record is not None:
        if record.get("config_hash") != config_hash(campaign.config()):
            _grow(out, record, campaign, session)
        _warn_provenance(record)
        campaign = dataclasses.replace(campaign, segments=tuple(record.get("seed_segments", [])))
    else:
        record = manifest(campaign.config(), campaign.seeds(), named)
    # how each world is judged, for the report (no Gymnasium needed to read it)
    record["worlds"] = worlds(*(from_dict(run) for run in campaign.runs.values()))
    # what distinguishes it, kept from the first session (a campaign begun before variants were
    # recorded gets it now: its config has not changed)
    record.setdefault("variant", named)
    # The manifest keeps the first session's provenance; every session is listed under it.
    record["sessions"] = [*record.get("sessions", []), session]
    if "overrides" in session:  # the command line that defines it now (nfac-campaign out=<dir>)
        record["overrides"] = session["overrides"]
    write_json(record, path)
    return campaign


def _grow(out: Path, record: dict[str, Any], campaign: Campaign, session: dict) -> None:
    """Accept more seeds (recorded in the manifest); refuse any other change, in user's terms."""
    old, config = record.get("config", {}), campaign.config()
    before = growth(old, config)
    if before is None:
        _refuse(out, old, config)
    after = len(campaign.seeds())
    log.info(
        "campaign %s grows from %d to %d seeds; the old chunks are kept",
        campaign.name,
        before,
        after,
    )
    record.update(config=config, config_hash=config_hash(config), seeds=campaign.seeds())
    record["seed_segments"] = [*record.get("seed_segments", []), before]
    record["growth"] = [
        *record.get("growth", []),
        {"from_seeds": before, "to_seeds": after, "started": session["started"]},
    ]


def _warn_provenance(old: dict[str, Any]) -> None:
    """Results can differ across versions and CPUs (MuJoCo): say so when resuming elsewhere."""
    now = provenance()
    for key in ("versions", "git_commit"):  # a changed MJCF is refused (_check_worlds)
        if old.get(key) != now[key]:
            log.warning("resuming with different %s than the campaign started with", key)
    if old.get("cpu", {}).get("flags") != now["cpu"].get("flags"):
        log.warning("resuming on a CPU with different instruction-set flags")


# --- changes in the user's terms ---------------------------------------------------------------


def describe(dotted: str, was: Any, now: Any, old: dict, new: dict) -> str:
    """``runs.random-cartpole.population`` -> ``campaign.seeds changed from 8 to 10``."""
    parts = dotted.split(".")
    if parts[0] == "runs" and len(parts) == 2:  # a run added or removed
        what = "added" if now else "removed"
        return f"campaign.agents or campaign.worlds changed ({parts[1]} {what})"
    if parts[0] == "runs":
        run, key = parts[1], ".".join(parts[2:])
        world = (new["runs"].get(run) or old["runs"][run])["env"]["name"]
        if key in RUN_KEYS:
            name = RUN_KEYS[key]
        elif key == "episodes":
            name = f"campaign.episodes.{world}"
        else:  # an agent or env setting: from conf/, a tuned file, or campaign.overrides
            where = "campaign.overrides, a tuned file, the preset or conf/per_world/"
            name = f"{key} of run {run} ({where})"
        return f"{name} changed from {was!r} to {now!r}"
    return f"campaign.{dotted} changed from {was!r} to {now!r}"


def explain(old: dict, new: dict) -> str:
    """The first difference in the user's terms (campaign.seeds is shared by every run)."""
    found = config_changes(old, new)
    if not found:
        return "the config changed"
    return describe(*found[0], old, new)


def growth(old: dict, new: dict) -> int | None:
    """The old seed count if ``new`` is ``old`` with more seeds and nothing else changed."""
    runs_old, runs_new = old.get("runs") or {}, new.get("runs") or {}
    if not runs_old or set(runs_old) != set(runs_new):
        return None
    sizes = {run["population"] for run in runs_old.values()}
    grown = {run["population"] for run in runs_new.values()}
    if len(sizes) != 1 or len(grown) != 1 or grown.pop() <= (size := sizes.pop()):
        return None
    same = copy.deepcopy(old)
    for name, run in same["runs"].items():
        run["population"] = runs_new[name]["population"]
    return size if same == new else None
