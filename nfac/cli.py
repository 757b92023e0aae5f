"""Command-line entry points (Hydra at the edge: configs are composed here and handed over)."""

from __future__ import annotations

import logging
import os
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from nfac import checks, completion, policy
from nfac.config import ConfigError, TrainConfig, compose_plain, from_dict
from nfac.loop import PopulationRun
from nfac.progress import Progress
from nfac.results import manifest, write_json, write_parquet
from nfac.tuned import agent_overrides, apply_tuned

RESULTS = ("results.parquet", "manifest.json")


def full_errors() -> bool:
    """Tracebacks on request: ``HYDRA_FULL_ERROR=1`` (Hydra's own switch) or ``NFAC_DEBUG=1``."""
    return "1" in (os.environ.get("HYDRA_FULL_ERROR"), os.environ.get("NFAC_DEBUG"))


log = logging.getLogger("nfac.train")


def fail(prog: str, message: str) -> None:
    """A one-line error for the user, no traceback (unless asked for: ``full_errors``)."""
    if full_errors() and sys.exception() is not None:
        raise sys.exception()
    print(f"{prog}: error: {message}", file=sys.stderr)
    sys.exit(2)


def check_train(plain: dict, overrides: list[str]) -> tuple[TrainConfig, dict, dict | None]:
    """A run's validated config, its plain form (tuned file merged in) and the tuned file's
    record; refuses what cannot run (bad values, a population that cannot fit, broken worlds)."""
    plain, tuned = apply_tuned(plain, agent_overrides(overrides))
    cfg = from_dict(plain)
    checks.train_fits(cfg)
    checks.worlds_load()
    return cfg, plain, tuned


def compose_train(overrides: list[str]) -> tuple[TrainConfig, dict]:
    """A run's config composed as ``nfac-train`` composes it, and its plain form:
    ``compose_train(["env=cartpole", "preset=original"])`` (see ``nfac.config.compose``)."""
    plain = compose_plain(overrides)
    return from_dict(plain), plain


def run_population(cfg: TrainConfig, out: Path, plain: dict, tuned: dict | None = None) -> None:
    """Train, then write ``results.parquet`` and ``manifest.json`` in ``out``."""
    n = cfg.population
    run = PopulationRun(cfg)
    bar = Progress(n * cfg.episodes, f"{cfg.agent.name} on {cfg.env.name}, {n} seeds", cfg.progress)

    def progress(done: int, at_goal: int) -> None:
        bar.note(f"at goal {at_goal}/{n}")
        bar.update(done)

    with bar:
        df = run.run(progress)
    write_parquet(df, out / "results.parquet")
    write_json({**manifest(plain, cfg.seeds), "tuned": tuned}, out / "manifest.json")
    policy.save(out / policy.FILE, run.agent, cfg, run.seeds)  # for nfac-video
    last = df[df.episode == df.groupby("seed").episode.transform("max")]
    q = np.percentile(last.best, [25, 50, 75])
    log.info(  # logged, so that the run's own log file (nfac-train.log) holds it
        f"{cfg.agent.name} on {cfg.env.name}: best-so-far after {cfg.episodes} episodes, "
        f"quartiles {q[0]:g} / {q[1]:g} / {q[2]:g} over {n} seeds; "
        f"{int(df.diverged.any() and last.diverged.sum())} diverged; results in {out}"
    )


@hydra.main(version_base="1.3", config_path="pkg://conf", config_name="train")
def _train(cfg: DictConfig) -> None:
    prog = "nfac-train"
    out = Path(HydraConfig.get().runtime.output_dir)
    try:
        if any((out / name).exists() for name in RESULTS):  # never replace another run's results
            raise ConfigError(f"{out} holds another run's results: choose another hydra.run.dir")
        train_cfg, plain, tuned = check_train(
            OmegaConf.to_container(cfg, resolve=True), list(HydraConfig.get().overrides.task)
        )
    except ConfigError as e:
        _discard(out)
        fail(prog, str(e))
        return
    try:
        run_population(train_cfg, out, plain, tuned)
    except KeyboardInterrupt:
        _discard(out)
        print(
            f"{prog}: interrupted; nothing was written (the run directory is removed)",
            file=sys.stderr,
        )
        sys.exit(130)


def _discard(out: Path) -> None:
    """Remove a run directory that holds nothing but Hydra's record and log: a run that did not
    happen leaves no directory behind."""
    if out.is_dir() and all(p.name == ".hydra" or p.suffix == ".log" for p in out.iterdir()):
        shutil.rmtree(out, ignore_errors=True)


def _sweeps(args: list[str]) -> bool:
    """Whether the overrides ask for a sweep (``a=1,2``, ``range(...)``); a list value such as
    ``campaign.agents=[nfac,cacla]`` is not one."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    try:
        return any(o.is_sweep_override() for o in OverridesParser.create().parse_overrides(args))
    except Exception:  # bad syntax: composing reports it in one line
        return False


def preflight(
    prog: str,
    config_name: str,
    out_setting: str = "hydra.run.dir",
    check: Callable[[dict, list[str], Path], None] | None = None,
) -> None:
    """Compose and check the config once before Hydra runs, so that bad input is a one-line
    error and Hydra creates no directory for a run that will not happen: an unknown option or
    bad override, an output directory that is a file or cannot be written (``out_setting``
    names it), and whatever ``check(plain_config, overrides, run_dir)`` refuses (``ConfigError``).
    (Sweeps and Hydra's own flags are left to Hydra.)"""
    args = sys.argv[1:]
    if any(a.startswith("-") for a in args) or _sweeps(args):
        return
    from hydra import compose, initialize_config_module

    try:
        with initialize_config_module("conf", version_base="1.3"):
            cfg = compose(config_name, overrides=args, return_hydra_config=True)
            run_dir = OmegaConf.select(cfg, "hydra.run.dir")
            OmegaConf.set_struct(cfg, False)
            cfg.pop("hydra")
            plain = OmegaConf.to_container(cfg, resolve=True)
    except Exception as e:  # Hydra's errors: unknown option, bad override syntax, ...
        text = str(e).split("Config search path")[0]
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()] or [type(e).__name__]
        head, *rest = lines
        if rest and rest[0].startswith("Available options"):
            fail(prog, f"{head}: choose one of {', '.join(rest[1:])}")
        fail(prog, " ".join(lines))
        return
    try:
        checks.writable_dir(run_dir, out_setting)
        if check is not None:
            with initialize_config_module("conf", version_base="1.3"):
                check(plain, args, Path(run_dir))
    except ConfigError as e:
        fail(prog, str(e))


def _check_new_run(plain: dict, args: list[str], run_dir: Path) -> None:
    if any((run_dir / name).exists() for name in RESULTS):
        raise ConfigError(f"{run_dir} holds another run's results: choose another hydra.run.dir")
    check_train(plain, args)


def train() -> None:
    """``nfac-train env=acrobot agent=nfac seed=0 population=16 episodes=300``"""
    try:
        preflight("nfac-train", "train", check=_check_new_run)
        completion.run(_train)
    except KeyboardInterrupt:  # before the run started (checks, Hydra setting up)
        print("nfac-train: interrupted; nothing was written", file=sys.stderr)
        sys.exit(130)
