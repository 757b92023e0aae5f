"""What the manifests say about the results beside them: which variant each results file holds,
and how much of each campaign is there.

A variant is what distinguishes a run from its baseline (the campaign's name, its preset, tuned
files, overrides): ``nfac-train`` and ``nfac-campaign`` record it as a short label in the
manifest (``variant.label``). Results written before labels were recorded get one derived from
the manifest's config. Two manifests whose label is the same but whose configs of one run differ
are different variants all the same: their labels get the config hash, so that the report never
pools two configs into one curve.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analysis import defaults

# what a run's config holds that does not make it another variant: which seeds, how long, how
NOT_VARIANT = ("seed", "population", "episodes", "threads", "progress")


def recorded_label(data: dict[str, Any]) -> str:
    """The manifest's variant label, or one derived from its config for results written before
    labels were recorded: a campaign's name and tuned files, or an ``nfac-train`` run's preset,
    tuned file and the settings an override changed."""
    record = data.get("variant")
    if isinstance(record, dict) and isinstance(record.get("label"), str):
        return record["label"]
    config = data.get("config") or {}
    if isinstance(config.get("runs"), dict):  # a campaign
        tuned = config.get("tuned") or {}
        items = [f"{run}.tuned={Path(str(t.get('path'))).name}" for run, t in sorted(tuned.items())]
        return ", ".join([str(config.get("name", "campaign")), *items])
    if not isinstance(config.get("agent"), dict):
        return ""
    items = [f"preset={config['preset']}"] if config.get("preset", "default") != "default" else []
    if isinstance(data.get("tuned"), dict):
        items.append(f"tuned={Path(str(data['tuned'].get('path'))).name}")
    changed = defaults.differences(config)
    overridden = changed[changed["from"] == "an override"]
    items += [f"{s}={_text(v)}" for s, v in overridden[["setting", "value"]].values]
    return ", ".join(items)


def _text(value: Any) -> str:
    """A setting's value as the writers' labels show it (nfac/store/results.py)."""
    return value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))


def run_configs(data: dict[str, Any]) -> dict[tuple[str, str], str]:
    """Each run of a manifest, ``(agent, world)`` (a Gymnasium task by its id), with its config
    as canonical JSON, less what does not make a variant (seeds, episodes, threads)."""
    out = {}
    for run in defaults.runs_of(data.get("config") or {}).values():
        if not isinstance(run, dict) or not isinstance(run.get("agent"), dict):
            continue
        env = run.get("env") or {}
        world = env.get("id") if env.get("name") == "gym" else env.get("name")  # a task by its id
        key = (str(run["agent"].get("name")), str(world).strip().lower())
        kept = {k: v for k, v in run.items() if k not in NOT_VARIANT}
        out[key] = json.dumps(kept, sort_keys=True, default=str)
    return out


def distinguish(
    labels: Sequence[str], manifests: Sequence[dict[str, Any]], runs: Sequence[set]
) -> list[str]:
    """Labels, one per manifest, with the config hash added where one label covers different
    configs of one run (``runs``: the (agent, world) pairs each manifest's results hold)."""
    configs = [run_configs(m) for m in manifests]
    clash = set()
    for i in range(len(labels)):
        for j in range(i):
            if labels[i] != labels[j]:
                continue
            common = runs[i] & runs[j] & configs[i].keys() & configs[j].keys()
            if any(configs[i][k] != configs[j][k] for k in common):
                clash.update((i, j))
    return [
        f"{label}{', ' if label else ''}config {str(manifests[i].get('config_hash', '?'))[:8]}"
        if i in clash
        else label
        for i, label in enumerate(labels)
    ]


@dataclass(frozen=True)
class Coverage:
    """How much of a campaign its directory holds: runs (agent, world, seed) and agent-episodes
    finished, of those its manifest defines, and the chunks stopped mid-way (checkpoints)."""

    path: Path  # the campaign directory
    name: str
    runs: int
    runs_expected: int
    episodes: int
    episodes_expected: int
    checkpoints: int

    @property
    def finished(self) -> bool:
        return self.runs >= self.runs_expected

    def text(self, where: str | None = None) -> str:
        """``campaign quick (runs/quick) is unfinished: 24 of 96 runs (25% of its
        agent-episodes) are there; ...``; ``where``: the directory as the reader sees it."""
        share = self.episodes / self.episodes_expected if self.episodes_expected else 0.0
        running = (
            f"; {self.checkpoints} chunk(s) stopped mid-way or still running"
            if self.checkpoints
            else ""
        )
        return (
            f"campaign {self.name} ({where or self.path}) is unfinished: {self.runs} of "
            f"{self.runs_expected} runs ({share:.0%} of its agent-episodes) are there{running}; "
            "it is still running, or rerun its nfac-campaign command to finish it"
        )


def coverage(
    path: Path, data: dict[str, Any], present: dict[tuple[str, str, int], int]
) -> Coverage | None:
    """A campaign's coverage from its manifest (``path``) and the runs its results hold
    (``(agent, world, seed) -> episodes``); ``None`` if the manifest does not define its runs."""
    config = data.get("config") or {}
    expected: dict[tuple[str, str, int], int] = {}
    try:
        for run in config["runs"].values():
            agent, env = run["agent"]["name"], run["env"]["name"]
            if env == "gym":  # a Gymnasium task: the results name it by its id
                env = str(run["env"]["id"]).strip().lower()
            for seed in range(run["seed"], run["seed"] + run["population"]):
                expected[agent, env, seed] = int(run["episodes"])
    except (KeyError, TypeError, AttributeError, ValueError):
        return None
    done = {k: min(v, expected[k]) for k, v in present.items() if k in expected}
    return Coverage(
        path=path.parent,
        name=str(config.get("name", "?")),
        runs=len(done),
        runs_expected=len(expected),
        episodes=sum(done.values()),
        episodes_expected=sum(expected.values()),
        checkpoints=len(list((path.parent / "checkpoints").glob("*.npz"))),
    )
