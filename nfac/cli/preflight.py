"""Compose and check a command's config once, before Hydra runs: bad input is a one-line error,
and Hydra creates no directory for a run that will not happen."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from hydra import compose, initialize_config_module
from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from nfac import checks
from nfac.cli.compose import schema_error
from nfac.cli.errors import fail
from nfac.config import ConfigError

MULTIRUN = ("-m", "--multirun")


def sweep_points(args: list[str]) -> list[list[str]] | None:
    """The overrides of each point of a sweep (``a=1,2 b=3``: two points), in Hydra's basic
    sweeper's order; one point without a sweep; ``None`` for bad syntax (composing reports it in
    one line). A list value such as ``campaign.agents=[nfac,cacla]`` is not a sweep."""
    try:
        parsed = OverridesParser.create().parse_overrides(args)
    except Exception:
        return None
    return [point for batch in BasicSweeper.split_arguments(parsed, None) for point in batch]


def swept_keys(args: list[str]) -> list[str]:
    """The keys a sweep varies (``campaign.seeds=8,16`` -> ``campaign.seeds``)."""
    try:
        parsed = OverridesParser.create().parse_overrides(args)
    except Exception:
        return []
    return [o.key_or_group for o in parsed if o.is_sweep_override()]


def _hydra_message(e: Exception) -> str:
    """Hydra's error (unknown option, bad override syntax, ...) in one line."""
    if (error := schema_error(e)) is not None:
        return str(error)
    text = str(e).split("Config search path")[0]
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()] or [type(e).__name__]
    head, *rest = lines
    if rest and rest[0].startswith("Available options"):
        return f"{head}: choose one of {', '.join(rest[1:])}"
    return " ".join(lines)


def preflight(
    prog: str,
    config_name: str,
    out_setting: str = "hydra.run.dir",
    check: Callable[[dict, list[str], Path | None], None] | None = None,
) -> dict | None:
    """Refuse, in one line, an unknown option or bad override, an output directory that is a file
    or cannot be written (``out_setting`` names it), and whatever ``check(plain_config,
    overrides, run_dir)`` refuses (``ConfigError``). Under ``-m`` every point of the sweep is
    checked before any runs (``run_dir`` is then ``None``: Hydra names each point's directory),
    and a refusal names the point. Hydra's own flags are left to Hydra, and so is a sweep
    without ``-m``. Returns the resolved config (the first point's), or ``None`` if skipped."""
    args = sys.argv[1:]
    multirun = any(a in MULTIRUN for a in args)
    args = [a for a in args if a not in MULTIRUN]
    if any(a.startswith("-") for a in args):
        return None
    points = sweep_points(args) or [args]  # bad syntax: composing says it in one line
    if len(points) > 1 and not multirun:
        return None  # a sweep without -m: Hydra's own error
    keys = swept_keys(args)
    plains = []
    for point in points:
        where = " ".join(o for o in point if o.split("=")[0].lstrip("+~") in keys)
        label = f"sweep point {where}: " if multirun and where else ""
        plains.append(_check_point(prog, config_name, point, out_setting, check, multirun, label))
    return plains[0]


def _check_point(
    prog: str,
    config_name: str,
    args: list[str],
    out_setting: str,
    check: Callable[[dict, list[str], Path | None], None] | None,
    multirun: bool,
    label: str,
) -> dict:
    try:
        with initialize_config_module("conf", version_base="1.3"):
            cfg = compose(config_name, overrides=args, return_hydra_config=True)
            run_dir = OmegaConf.select(cfg, "hydra.sweep.dir" if multirun else "hydra.run.dir")
            OmegaConf.set_struct(cfg, False)
            cfg.pop("hydra")
            plain = OmegaConf.to_container(cfg, resolve=True)
    except Exception as e:
        fail(prog, label + _hydra_message(e))
    try:
        checks.writable_dir(run_dir, "hydra.sweep.dir" if multirun else out_setting)
        if check is not None:
            with initialize_config_module("conf", version_base="1.3"):
                check(plain, args, None if multirun else Path(run_dir))
    except ConfigError as e:
        fail(prog, label + str(e))
    return plain
