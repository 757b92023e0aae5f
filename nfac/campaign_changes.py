"""What changed between a campaign directory's config and the command's, in the user's terms.

A campaign directory records the resolved config: ``runs.<agent>-<world>.<key>`` for every run.
A user wrote ``campaign.seeds=10`` or ``campaign.episodes.cartpole=5``; a refusal should name
that key, not the resolved one. One change is not a conflict at all: more seeds (growth), since
each seed's results depend only on that seed, so the old chunks stay valid as they are.
"""

from __future__ import annotations

import copy
from typing import Any

# run-level keys of the resolved config -> the campaign setting that decides them
RUN_KEYS = {"population": "campaign.seeds", "seed": "campaign.seed", "preset": "campaign.preset"}


def differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    """Every dotted key where two configs differ, in order."""
    if isinstance(a, dict) and isinstance(b, dict):
        found = []
        for key in sorted(set(a) | set(b), key=str):
            found += differences(a.get(key), b.get(key), f"{prefix}{key}.")
        return found
    return [] if a == b else [prefix.rstrip(".")]


def _get(config: dict, dotted: str) -> Any:
    node: Any = config
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def user_key(dotted: str, old: dict, new: dict) -> str:
    """``runs.random-cartpole.population`` -> ``campaign.seeds changed from 8 to 10``."""
    parts = dotted.split(".")
    was, now = _get(old, dotted), _get(new, dotted)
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
    found = differences(old, new)
    if not found:
        return "the config changed"
    return user_key(found[0], old, new)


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
