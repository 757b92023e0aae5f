"""Command-line entry points (Hydra at the edge: configs are composed here and handed over)."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from nfac import completion, policy
from nfac.config import ConfigError, TrainConfig, from_dict
from nfac.loop import PopulationRun
from nfac.progress import Progress
from nfac.results import manifest, write_json, write_parquet

log = logging.getLogger("nfac.train")


def fail(prog: str, message: str) -> None:
    """A one-line error for the user, no traceback."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    sys.exit(2)


def resolve(cfg: DictConfig, prog: str) -> tuple[TrainConfig, dict]:
    plain = OmegaConf.to_container(cfg, resolve=True)
    try:
        return from_dict(plain), plain
    except ConfigError as e:
        fail(prog, str(e))
        raise  # unreachable


def compose_train(overrides: list[str]) -> tuple[TrainConfig, dict]:
    """A run's config composed as ``nfac-train`` composes it (per-world and tuned configs
    included), from plain Python: ``compose_train(["env=cartpole", "population=16"])``."""
    from hydra import compose, initialize_config_module

    with initialize_config_module("conf", version_base="1.3"):
        plain = OmegaConf.to_container(compose("train", overrides=overrides), resolve=True)
    return from_dict(plain), plain


def run_population(cfg: TrainConfig, out: Path, plain: dict) -> None:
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
    write_json(manifest(plain, cfg.seeds), out / "manifest.json")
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
    train_cfg, plain = resolve(cfg, "nfac-train")
    run_population(train_cfg, Path(HydraConfig.get().runtime.output_dir), plain)


def preflight(prog: str, config_name: str) -> None:
    """Compose the config once before Hydra runs, so that an unknown world or agent or a bad
    override is a one-line error instead of Hydra's multi-line report. (Sweeps and Hydra's own
    flags are left to Hydra.)"""
    args = sys.argv[1:]
    if any(a.startswith("-") for a in args) or any("," in a for a in args):
        return
    from hydra import compose, initialize_config_module

    try:
        with initialize_config_module("conf", version_base="1.3"):
            compose(config_name, overrides=args)
    except Exception as e:  # Hydra's errors: unknown option, bad override syntax, ...
        text = str(e).split("Config search path")[0]
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()] or [type(e).__name__]
        head, *rest = lines
        if rest and rest[0].startswith("Available options"):
            fail(prog, f"{head}: choose one of {', '.join(rest[1:])}")
        fail(prog, " ".join(lines))


def train() -> None:
    """``nfac-train env=acrobot agent=nfac seed=0 population=16 episodes=300``"""
    preflight("nfac-train", "train")
    completion.run(_train)
