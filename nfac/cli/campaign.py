"""``nfac-campaign``: a campaign (``nfac.campaign``) composed by Hydra from ``conf/campaign.yaml``
and a definition in ``sweeps/campaign/``; under ``-m``, one campaign directory per sweep point."""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import MISSING, DictConfig, OmegaConf

from nfac import checks
from nfac.campaign import Campaign, check_directory, check_runner, define, run_campaign, seed_text
from nfac.cli import completion
from nfac.cli.errors import failed, user_errors
from nfac.cli.preflight import preflight, swept_keys_only
from nfac.cli.variant import campaign_variant
from nfac.config import ConfigError, from_dict
from nfac.config.composing import register_root

PROG = "nfac-campaign"
KEPT = "rerun the same command to resume"  # finished chunks and checkpoints stay


@dataclass
class DaskSettings:
    scheduler_address: str | None = None


@dataclass
class CampaignCommand:
    """``conf/campaign.yaml``'s root schema: the definition (``sweeps/campaign/<name>.yaml``,
    shaped as ``nfac.campaign.spec.CampaignSpec``) and how to run it. The definition stays
    untyped here: a typed node refuses deletions (``~campaign.overrides``), and
    ``nfac.campaign.define`` checks every key and value of it before anything runs;
    ``check_runner`` checks the rest."""

    campaign: Any = MISSING
    preset: str | None = None
    out: str = MISSING
    checkpoint_every: int = MISSING
    fresh: bool = MISSING
    backend: str = MISSING
    workers: int | None = None
    dask: DaskSettings = dataclasses.field(default_factory=DaskSettings)
    progress: bool = MISSING


register_root("campaign_schema", CampaignCommand)  # before anything composes conf/campaign.yaml


@hydra.main(version_base="1.3", config_path="pkg://conf", config_name="campaign")
def _campaign(cfg: DictConfig) -> None:
    with user_errors(PROG, (ConfigError,), KEPT):
        plain = OmegaConf.to_container(cfg, resolve=True)
        campaign = define_command(plain)
        overrides = list(HydraConfig.get().overrides.task)
        campaign = dataclasses.replace(campaign, variant=campaign_variant(plain, overrides))
        failures = run_campaign(
            campaign,
            campaign_dir(cfg),
            backend_name=cfg.backend,
            workers=cfg.workers,
            scheduler_address=cfg.dask.scheduler_address,
            checkpoint_every=cfg.checkpoint_every,
            fresh=cfg.fresh,
            progress=cfg.progress,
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


def define_command(plain: dict[str, Any]) -> Campaign:
    """The campaign of a resolved ``nfac-campaign`` config: its definition, with the command's
    ``preset=`` (when given) winning over the definition's."""
    spec = dict(plain["campaign"])
    if plain.get("preset") is not None:
        spec["preset"] = plain["preset"]
    return define(spec)


def _check_command(plain: dict, args: list[str], run_dir: Path) -> None:
    """Everything ``nfac-campaign`` refuses, checked before Hydra writes into the directory."""
    checks.worlds_load()
    campaign = define_command(plain)
    check_runner(plain["backend"], plain["workers"], plain["checkpoint_every"])
    check_directory(Path(plain["out"]), campaign, plain["fresh"])
    for run in campaign.runs.values():
        chunk = dict(run, population=min(run["population"], campaign.chunk_size))
        checks.train_fits(from_dict(chunk), "campaign.chunk_size")


def main() -> None:
    """``nfac-campaign campaign=quick [workers=2] [backend=dask] [fresh=true]``"""
    with user_errors(PROG, (), KEPT):  # Ctrl-C before the campaign (checks, Hydra setting up)
        preflight(PROG, "campaign", "out", _check_command)
        sys.argv += swept_keys_only(sys.argv[1:], "campaign")  # -m: name points by swept keys
        completion.run(_campaign)
