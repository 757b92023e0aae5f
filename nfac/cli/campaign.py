"""``nfac-campaign``: a campaign (``nfac.campaign``) composed by Hydra from ``conf/campaign.yaml``
and a definition in ``sweeps/campaign/``; under ``-m``, one campaign directory per sweep point;
``estimate=true``: its cost, measured on a sample, and nothing else."""

from __future__ import annotations

import dataclasses
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.types import RunMode
from omegaconf import MISSING, DictConfig, OmegaConf

from nfac import checks
from nfac.campaign import (
    Campaign,
    CampaignError,
    check_directory,
    check_runner,
    chunk_problem,
    define,
    estimate,
    paths,
    run_campaign,
    seed_text,
)
from nfac.campaign.estimate import workers_of
from nfac.campaign.spec import CampaignSpec
from nfac.cli import completion
from nfac.cli.errors import fail, failed, user_errors
from nfac.cli.preflight import MULTIRUN, preflight, swept_keys_only
from nfac.cli.variant import campaign_variant
from nfac.config import ConfigError, from_dict
from nfac.config.composing import register_root

PROG = "nfac-campaign"
KEPT = "rerun the same command to resume"  # finished chunks and checkpoints stay
# settings that say how to run a campaign, not which one: `nfac-campaign out=<dir>` with only
# these resumes the campaign recorded in <dir>'s manifest
RUNNER = {
    "out",
    "workers",
    "backend",
    "progress",
    "checkpoint_every",
    "dask.scheduler_address",
    "fresh",
    "estimate",
    "estimate_budget",
}


@dataclass
class DaskSettings:
    scheduler_address: str | None = None


@dataclass
class CampaignCommand:
    """``conf/campaign.yaml``'s root schema: the definition (``sweeps/campaign/<name>.yaml``,
    the keys of ``nfac.campaign.spec.CampaignSpec``; see ``campaign_schema``) and how to run it.
    ``nfac.campaign.define`` checks the definition's values, and the runs and agents' settings
    ``campaign.overrides`` names, before anything runs; ``check_runner`` checks the rest."""

    campaign: Any = MISSING
    preset: str | None = None
    env: Any = None  # env=gym env.id=<id> (conf/env/): the campaign's one world
    out: str = MISSING
    checkpoint_every: int = MISSING
    fresh: bool = MISSING
    backend: str = MISSING
    workers: int | None = None
    dask: DaskSettings = dataclasses.field(default_factory=DaskSettings)
    progress: bool = MISSING
    estimate: bool = MISSING
    estimate_budget: float = MISSING


def campaign_schema() -> DictConfig:
    """``CampaignCommand`` as a node whose ``campaign`` holds ``CampaignSpec``'s keys, so that a
    misspelt one is refused listing the real ones, and whose ``campaign.overrides`` takes any key
    without ``+`` (``campaign.overrides.cacla-cartpole.tuned=<file>``, ``campaign.overrides.nfac.
    agent.actor_epochs=300``): the keys it can hold are the runs and the agents' settings, which
    only ``define`` knows (it refuses the rest, naming the real ones). The definition's node is
    untyped, so that ``~campaign.overrides`` can delete; the open flag survives Hydra's merges,
    and Hydra closes every other node."""
    node = OmegaConf.structured(CampaignCommand)
    node.campaign = OmegaConf.create({**dataclasses.asdict(CampaignSpec()), "overrides": {}})
    node.campaign.overrides._set_flag("struct", False)
    return node


register_root("campaign_schema", campaign_schema())  # before anything composes conf/campaign.yaml


@hydra.main(version_base="1.3", config_path="pkg://conf", config_name="campaign")
def _campaign(cfg: DictConfig) -> None:
    given = list(HydraConfig.get().overrides.task)
    if cfg.estimate:  # only reached past the preflight (Hydra's flags): it writes nothing
        fail(
            PROG, "estimate=true runs without -m and Hydra's flags: nfac-campaign ... estimate=true"
        )
    with user_errors(PROG, (ConfigError,), KEPT):
        plain = OmegaConf.to_container(cfg, resolve=True)
        campaign = define_command(plain, given)
        campaign = dataclasses.replace(campaign, variant=campaign_variant(plain, given))
        failures = run_campaign(
            campaign,
            campaign_dir(cfg),
            backend_name=cfg.backend,
            workers=cfg.workers,
            scheduler_address=cfg.dask.scheduler_address,
            checkpoint_every=cfg.checkpoint_every,
            fresh=cfg.fresh,
            progress=cfg.progress,
            estimate_budget=cfg.estimate_budget,
            overrides=given,
        )
    if failures:
        details = [f"{r.name} ({seed_text(r.seeds)}): {r.error}" for r in failures]
        failed(PROG, f"{len(failures)} chunk(s) failed:", details)


def campaign_dir(cfg: DictConfig) -> str:
    """``out``; under ``-m``, each sweep point's own directory unless ``out`` is swept or set."""
    hc = HydraConfig.get()
    given = any(o.split("=")[0].lstrip("+~") == "out" for o in hc.overrides.task)
    if hc.mode == RunMode.MULTIRUN and not given:
        return hc.runtime.output_dir
    return cfg.out


def define_command(plain: dict[str, Any], given: list[str] = ()) -> Campaign:
    """The campaign of a resolved ``nfac-campaign`` config: its definition, with the command's
    ``preset=`` (when given) winning over the definition's. An override on the command line
    (``given``) for a run the campaign does not have is refused: it would be dropped silently
    (a definition's own overrides may name runs a command line left out)."""
    spec = dict(plain["campaign"])
    if plain.get("preset") is not None:
        spec["preset"] = plain["preset"]
    campaign = define(spec, plain.get("env"))
    runs = sorted(campaign.runs)
    agents = {run["agent"]["name"] for run in campaign.runs.values()}
    for name in _override_targets(given):
        if name not in campaign.runs and name not in agents:
            raise CampaignError(
                f"campaign.overrides.{name} matches no run of this campaign (its runs: "
                f"{', '.join(runs)}): name one of them or its agent"
            )
    return campaign


def _override_targets(given: list[str]) -> list[str]:
    """The runs or agents the command line's ``campaign.overrides`` name."""
    names = []
    for o in OverridesParser.create().parse_overrides(list(given)):
        key = o.key_or_group
        if o.is_delete() or not key.startswith("campaign.overrides"):
            continue
        if key == "campaign.overrides":
            value = o.value()
            names += [str(k) for k in value] if isinstance(value, dict) else []
        else:
            names.append(key.split(".")[2])
    return names


def _check_command(plain: dict, args: list[str], run_dir: Path | None) -> None:
    """Everything ``nfac-campaign`` refuses, checked before Hydra writes into the directory
    (``run_dir`` is ``None`` under ``-m``: each point gets a new directory unless ``out=``)."""
    checks.worlds_load()
    campaign = define_command(plain, args)
    check_runner(plain["backend"], plain["workers"], plain["checkpoint_every"])
    ok = plain["estimate_budget"] >= 0
    if not ok:
        raise CampaignError(f"invalid estimate_budget={plain['estimate_budget']!r}: must be >= 0")
    if run_dir is not None or any(a.split("=")[0] == "out" for a in args):
        check_directory(Path(plain["out"]), campaign, plain["fresh"])
    for run in campaign.runs.values():
        chunk = dict(run, population=min(run["population"], campaign.chunk_size))
        checks.train_fits(from_dict(chunk), "campaign.chunk_size")
        checks.agent_installed(run["agent"]["name"])


def recalled(args: list[str]) -> list[str]:
    """``args``, or, when they name only ``out=<dir>`` and how to run it, the overrides that
    defined the campaign recorded in ``<dir>/manifest.json`` followed by ``args``: ``nfac-campaign
    out=<dir>`` resumes the campaign there as it was defined."""
    if any(a in MULTIRUN or a.startswith("-") for a in args):
        return args
    keys = {a.split("=")[0].lstrip("+~") for a in args}
    out = next((a.split("=", 1)[1] for a in args if a.split("=")[0] == "out"), None)
    if out is None or not keys <= RUNNER:
        return args
    try:
        record = json.loads((Path(out) / "manifest.json").read_text())
        recorded = [str(o) for o in record.get("overrides") or []]
    except (OSError, ValueError, AttributeError, TypeError):
        return args  # no campaign there yet, or a damaged manifest: the checks say so
    defining = [o for o in recorded if o.split("=")[0].lstrip("+~") not in RUNNER]
    if defining:
        print(f"{PROG}: {out} was defined by: {' '.join(defining)}")
    return [*defining, *args]


def _estimate(plain: dict, args: list[str]) -> None:
    """``estimate=true``: the campaign's cost, from a measured sample; nothing is written."""
    if any(a in MULTIRUN for a in sys.argv[1:]):
        fail(PROG, "estimate=true estimates one campaign: run it without -m, point by point")
    campaign = define_command(plain, args)
    out = Path(plain["out"])
    chunks = campaign.chunks()
    todo = [
        c
        for c in chunks
        if plain["fresh"]
        or not paths(out, c.name).results.is_file()
        or chunk_problem(paths(out, c.name).results, c) is not None
    ]
    runs = len(campaign.runs)
    seeds = len(campaign.seeds())
    head = (
        f"{PROG}: campaign {campaign.name}, {runs} runs x {seeds} seeds in {len(chunks)} chunks "
        f"({len(chunks) - len(todo)} done)"
    )
    if not todo:
        print(f"{head}: nothing left to run")
        return
    if any(run["agent"]["name"] == "nfac" for run in campaign.runs.values()):
        from nfac.engine.fit import warm_up

        warm_up()  # compiled (or loaded) outside the sample's timing
    workers = workers_of(plain["backend"], plain["workers"])
    projection = estimate(todo, workers, plain["estimate_budget"] or 1.0)
    print(f"{head}:")
    for line in projection.report():
        print(f"  {line}")
    print(f"  the sample took {projection.sampled_cpu:.0f} CPU-s; nothing was written to {out}")


def main() -> None:
    """``nfac-campaign campaign=quick [workers=2] [backend=dask] [fresh=true] [estimate=true]``"""
    with user_errors(PROG, (), KEPT):  # Ctrl-C before the campaign (checks, Hydra setting up)
        sys.argv[1:] = recalled(sys.argv[1:])
        plain = preflight(PROG, "campaign", "out", _check_command)
        sys.argv += swept_keys_only(sys.argv[1:], "campaign")  # -m: name points by swept keys
        if plain is not None and plain["estimate"]:
            with user_errors(PROG, (ConfigError,), "nothing was written"):
                _estimate(plain, sys.argv[1:])
            return
        completion.run(_campaign)
