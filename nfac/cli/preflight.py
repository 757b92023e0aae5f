"""Compose and check a command's config once, before Hydra runs: bad input is a one-line error,
and Hydra creates no directory for a run that will not happen."""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib import resources
from pathlib import Path

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from nfac import checks
from nfac.cli.errors import fail
from nfac.config import ConfigError
from nfac.config.composing import compose_with_run_dir, initialised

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


EXCLUDE = "hydra.job.config.override_dirname.exclude_keys"


def swept_keys_only(args: list[str], config_name: str) -> list[str]:
    """Under ``-m``, the Hydra override that names each sweep point's directory after its swept
    keys only: ``hydra.job.override_dirname`` otherwise holds every override of the point, so
    that the settings a real campaign needs make paths too long, and a list value's brackets
    make them read as glob patterns. Hydra passes the override on to every point (and every
    launcher); ``[]`` when there is no sweep or the command line sets the key itself."""
    if not {"-m", "--multirun"} & set(args):
        return []
    try:
        overrides = OverridesParser.create().parse_overrides([a for a in args if a[:1] != "-"])
    except Exception:  # bad syntax or a flag's value: Hydra reports it
        return []
    if any(o.key_or_group == EXCLUDE for o in overrides):
        return []
    fixed = [
        o.key_or_group for o in overrides if not o.is_sweep_override() and not o.is_hydra_override()
    ]
    conf = OmegaConf.load(resources.files("conf").joinpath(f"{config_name}.yaml"))
    keys = [*OmegaConf.select(conf, EXCLUDE, default=[]), *dict.fromkeys(fixed)]
    return [f"{EXCLUDE}=[{','.join(repr(k) for k in keys)}]"] if fixed else []


def _hydra_message(e: Exception) -> str:
    """Hydra's error (unknown option, bad override syntax, ...) in one line."""
    if isinstance(e, ConfigError):  # a key or value a schema refused, said already
        return str(e)
    text = str(e).split("Config search path")[0]
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()] or [type(e).__name__]
    head, *rest = lines
    if rest and rest[0].startswith("Available options"):
        # the schemas the YAML files extend (env/schema, agent/nfac_schema) are not choices
        options = [o for o in rest[1:] if o != "schema" and not o.endswith("_schema")]
        return f"{head}: choose one of {', '.join(options)}"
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
        plain, run_dir = compose_with_run_dir(config_name, args, multirun)
    except Exception as e:
        fail(prog, label + _hydra_message(e))
    try:
        checks.writable_dir(run_dir, "hydra.sweep.dir" if multirun else out_setting)
        if check is not None:
            with initialised():  # the check's own composes share one set-up
                check(plain, args, None if multirun else Path(run_dir))
    except ConfigError as e:
        fail(prog, label + str(e))
    return plain
