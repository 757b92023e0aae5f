"""``nfac-train``: one population run, composed by Hydra from ``conf/train.yaml``."""

from __future__ import annotations

import logging
import shutil
import sys
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from nfac import checks
from nfac.cli import completion
from nfac.cli.errors import fail, failed, user_errors
from nfac.cli.preflight import preflight
from nfac.cli.variant import train_variant
from nfac.config import ConfigError, TrainConfig, as_plain, compose_plain, from_dict
from nfac.config.composing import agent_overrides
from nfac.engine.baselines import make_run
from nfac.progress import Progress
from nfac.store.results import RunNotWritten, complete_run
from nfac.store.training import RunDirectory, train_into
from nfac.tuned import apply_tuned

PROG = "nfac-train"
NOTHING_KEPT = "nothing was written"

log = logging.getLogger("nfac.train")


def check_train(plain: dict, overrides: list[str]) -> tuple[TrainConfig, dict, dict | None]:
    """A run's validated config, its plain form (tuned file merged in) and the tuned file's
    record; refuses what cannot run (bad values, a population that cannot fit, broken worlds)."""
    plain, tuned = apply_tuned(plain, agent_overrides(overrides))
    cfg = from_dict(plain)
    checks.train_fits(cfg)
    checks.worlds_load()
    checks.agent_installed(cfg.agent.name)
    return cfg, as_plain(cfg), tuned


def compose_train(overrides: list[str]) -> tuple[TrainConfig, dict]:
    """A run's config composed as ``nfac-train`` composes it, and its plain form:
    ``compose_train(["env=cartpole", "preset=original"])`` (see ``nfac.config.compose``)."""
    plain = compose_plain(overrides)
    return from_dict(plain), plain


def run_population(
    cfg: TrainConfig,
    out: Path,
    plain: dict,
    tuned: dict | None = None,
    variant: dict | None = None,
) -> None:
    """Train, then write the run directory ``out`` (``nfac.store.training.RunDirectory``:
    ``results.parquet``, ``policy.npz``, SB3's models, ``manifest.json`` last); ``variant``: what
    distinguishes the run (``nfac.cli.variant.train_variant``; none: the plain defaults)."""
    n = cfg.population
    run = make_run(cfg)
    bar = Progress(n * cfg.episodes, f"{cfg.agent.name} on {cfg.env.name}, {n} seeds", cfg.progress)

    def progress(done: int, at_goal: int) -> None:
        bar.note(f"at goal {at_goal}/{n}")
        bar.update(done)

    with bar:  # the files are written inside: the run is done once they are
        df = train_into(RunDirectory(out, plain, tuned, variant), run, progress=progress)
    last = df[df.episode == df.groupby("seed").episode.transform("max")]
    q = np.percentile(last.best, [25, 50, 75])
    log.info(  # logged, so that the run's own log file (nfac-train.log) holds it
        f"{cfg.agent.name} on {cfg.env.world}: best-so-far after {int(last.episode.max())} "
        "episodes, "
        f"quartiles {q[0]:g} / {q[1]:g} / {q[2]:g} over {n} seeds; "
        f"{int(last.diverged.sum())} diverged; results in {out}"
    )


def _refuse_used(run_dir: Path | None) -> None:
    """Never replace another run's results. Results without a manifest are no run (the writer
    puts the manifest last): what a failed write left, which a rerun replaces."""
    if run_dir is not None and complete_run(run_dir):
        raise ConfigError(f"{run_dir} holds another run's results: choose another hydra.run.dir")


@hydra.main(version_base="1.3", config_path="pkg://conf", config_name="train")
def _train(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    kept = f"{NOTHING_KEPT} (the run directory is removed)"
    with user_errors(PROG, (ConfigError,), kept, cleanup=lambda: _discard(out)):
        _refuse_used(out)
        overrides = list(HydraConfig.get().overrides.task)
        train_cfg, plain, tuned = check_train(OmegaConf.to_container(cfg, resolve=True), overrides)
        try:
            run_population(train_cfg, out, plain, tuned, train_variant(plain, overrides, tuned))
        except RunNotWritten as e:  # a full disk: the training is lost, nothing half written
            _discard(out)
            failed(PROG, f"{e}: free space (or choose another hydra.run.dir) and run again")


def _discard(out: Path) -> None:
    """Remove a run directory that holds nothing but Hydra's record and log: a run that did not
    happen leaves no directory behind."""
    if out.is_dir() and all(p.name == ".hydra" or p.suffix == ".log" for p in out.iterdir()):
        shutil.rmtree(out, ignore_errors=True)


def _check_new_run(plain: dict, args: list[str], run_dir: Path | None) -> None:
    _refuse_used(run_dir)
    check_train(plain, args)


def _show_job_with_tuned(args: list[str]) -> bool:
    """``--cfg job`` with a ``tuned=<file>``: Hydra would print the config without the file's
    settings; print what trains instead (the file merged in, the command line still winning)."""
    if not ("--cfg" in args or "-c" in args) or not any(a.startswith("tuned=") for a in args):
        return False
    flag = args.index("--cfg" if "--cfg" in args else "-c")
    if args[flag + 1 : flag + 2] != ["job"]:
        return False
    overrides = args[:flag] + args[flag + 2 :]
    try:
        plain = as_plain(from_dict(compose_plain(overrides)))
    except ConfigError as e:
        fail(PROG, str(e))
    print(OmegaConf.to_yaml(plain), end="")
    return True


def main() -> None:
    """``nfac-train env=acrobot agent=nfac seed=0 population=16 episodes=300``"""
    with user_errors(PROG, (), NOTHING_KEPT):  # Ctrl-C before the run (checks, Hydra setting up)
        if _show_job_with_tuned(sys.argv[1:]):
            return
        preflight(PROG, "train", check=_check_new_run)
        completion.run(_train)
