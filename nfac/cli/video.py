"""``nfac-video``: a GIF, MP4 or filmstrip of a trained policy playing one episode.

The policy is a run directory's ``policy.npz`` (written by ``nfac-train``), or one run of a
campaign directory (``run=<agent>-<world>``: its chunks' ``policies/*.npz``); the episode is
the greedy actor (no exploration) in the Gymnasium env, reset with the seed's number, drawn by
Gymnasium's MuJoCo renderer. Without a display, rendering defaults to EGL (``MUJOCO_GL=egl``);
``MUJOCO_GL=osmesa`` works where the ``libosmesa6`` package is installed (docs/rendering.md).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

if TYPE_CHECKING:
    from nfac.store.policy import Policy

COLUMNS = ["seed", "episode", "steps", "best"]

FORMATS = (".gif", ".mp4", ".png")
EXAMPLES = """examples:
  nfac-video outputs/train/cartpole-nfac/2026-01-01_12-00-00 -o cartpole.gif
  nfac-video RUN --seed 3 -o seed3.mp4          (MP4 needs: pip install 'nfac-platform[video]')
  nfac-video RUN -o RUN/filmstrip.png --frames 6   (a still strip; nfac-report embeds it)
  nfac-video runs/quick run=nfac-acrobot -o acrobot.gif   (one run of a campaign)
headless: MUJOCO_GL=egl (the default without a display) or MUJOCO_GL=osmesa (apt libosmesa6)."""


def best_seed(results: pd.DataFrame | None, seeds: np.ndarray, lower_is_better: bool) -> int:
    """The seed whose last 10 episodes were best on average (ties: the lowest seed); without
    results, the first seed."""
    if results is None or results.empty:
        return int(seeds[0])
    df = results[results.seed.isin(seeds)]
    last = df[df.episode > df.groupby("seed").episode.transform("max") - 10]
    score = last.groupby("seed").steps.mean()
    score = score if lower_is_better else -score
    return int(score.sort_index().idxmin())


def campaign_runs(directory: Path) -> list[str]:
    """The runs of a campaign directory (``<agent>-<world>``), from its manifest."""
    from nfac.store.policy import PolicyError

    try:
        record = json.loads((directory / "manifest.json").read_text())
        return sorted(record["config"]["runs"])
    except (OSError, ValueError, KeyError, TypeError):
        raise PolicyError(f"{directory}/manifest.json is not a campaign's manifest") from None


def find_policy(directory: Path, run: str | None) -> tuple[Policy, pd.DataFrame | None]:
    """A run directory's policy and results, or one run's of a campaign directory (its chunks'
    policies combined). ``run`` (``<agent>-<world>``) picks the campaign's run."""
    from nfac.store.policy import PolicyError, combine, load

    if not (directory / "chunks").is_dir():
        if run is not None:
            raise PolicyError(
                f"{directory} is not a campaign directory: run= picks a campaign's run"
            )
        results = directory / "results.parquet"
        frame = pd.read_parquet(results, columns=COLUMNS) if results.is_file() else None
        return load(directory), frame
    runs = campaign_runs(directory)
    policies = directory / "policies"
    learners = [r for r in runs if list(policies.glob(f"{r}-*.npz"))]
    if run is None and len(learners) == 1:
        run = learners[0]
    if run is None or run not in runs:
        what = "choose one" if run is None else f"{run} is not one of them"
        raise PolicyError(
            f"{directory} is a campaign of runs {', '.join(runs)}: {what} with run=<agent>-<world>"
        )
    files = sorted(policies.glob(f"{run}-*.npz"))
    if not files:
        raise PolicyError(
            f"no policy of run {run} in {policies}: the random agent has none, and "
            "campaigns keep them only for chunks that finished (since this version)"
        )
    chunks = [directory / "chunks" / f"{f.stem}.parquet" for f in files]
    frame = pd.concat([pd.read_parquet(c, columns=COLUMNS) for c in chunks if c.is_file()])
    return combine([load(f) for f in files]), frame


def play(policy, seed: int, every: int, size: tuple[int, int]) -> tuple[list[np.ndarray], dict]:
    """Frames (one per ``every`` physics steps, the last always) of one greedy episode."""
    from envs import NfacEnv

    env = NfacEnv(
        policy.world, policy.integrator, render_mode="rgb_array", width=size[0], height=size[1]
    )
    obs, _ = env.reset(seed=seed)
    frames, steps, total, action = [env.render()], 0, 0.0, None
    done = False
    while not done:
        if steps % policy.decision_each == 0:
            action = policy.act(seed, obs)
        obs, reward, terminated, truncated, _ = env.step(action)
        steps, total, done = steps + 1, total + reward, terminated or truncated
        if steps % every == 0 or done:
            frames.append(env.render())
    env.close()
    return frames, {"steps": steps, "return": total, "terminated": terminated}


def filmstrip(frames: list[np.ndarray], n: int) -> np.ndarray:
    """``n`` frames evenly spread over the episode, side by side with a thin gap."""
    pick = np.linspace(0, len(frames) - 1, min(n, len(frames))).round().astype(int)
    gap = np.full((frames[0].shape[0], 4, 3), 255, dtype=np.uint8)
    parts = [p for i in pick for p in (frames[i], gap)][:-1]
    return np.concatenate(parts, axis=1)


def write(path: Path, frames: list[np.ndarray], fps: float, strip: int) -> None:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".png":
        Image.fromarray(filmstrip(frames, strip)).save(path)
    elif path.suffix == ".gif":
        images = [Image.fromarray(f) for f in frames]
        images[0].save(path, save_all=True, append_images=images[1:], duration=1000 / fps, loop=0)
    else:
        import imageio.v2 as imageio  # the video extra: imageio + imageio-ffmpeg

        imageio.mimwrite(path, frames, fps=fps, macro_block_size=8)


def parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="nfac-video",
        description="Write a GIF, MP4 or filmstrip PNG of a trained policy from a run directory.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "run", type=Path, help="an nfac-train run directory (holds policy.npz), or a campaign's"
    )
    p.add_argument(
        "pick",
        nargs="?",
        metavar="run=AGENT-WORLD",
        help="a campaign directory's run, e.g. run=nfac-acrobot (needed if it has several)",
    )
    p.add_argument("--seed", default="best", help="a seed of the run, or best (default)")
    p.add_argument("-o", "--out", type=Path, required=True, help="out.gif, out.mp4 or out.png")
    p.add_argument("--every", type=int, default=4, help="physics steps per frame (default 4)")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    p.add_argument("--size", default="480x360", help="WIDTHxHEIGHT in pixels (default 480x360)")
    p.add_argument("--frames", type=int, default=6, help="frames in a filmstrip (default 6)")
    return p.parse_intermixed_args(argv)  # run=... may follow the options


def main(argv: list[str] | None = None) -> None:
    args = parse(argv)
    prog = "nfac-video"

    def fail(message: str) -> None:
        print(f"{prog}: error: {message}", file=sys.stderr)
        sys.exit(2)

    if args.out.suffix not in FORMATS:
        fail(
            f"unknown output format {args.out.suffix or args.out.name!r}; use {', '.join(FORMATS)}"
        )
    try:
        size = tuple(int(v) for v in args.size.lower().split("x"))
        assert len(size) == 2 and min(size) >= 16
    except (ValueError, AssertionError):
        fail(f"invalid --size {args.size!r}: must be WIDTHxHEIGHT, e.g. 480x360")
    if args.every < 1 or args.fps <= 0 or args.frames < 1:
        fail("--every, --fps and --frames must be positive")
    if args.out.suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            fail("MP4 needs imageio-ffmpeg: pip install 'nfac-platform[video]' (or write a .gif)")
    pick = None
    if args.pick is not None:
        key, _, pick = args.pick.partition("=")
        if key != "run" or not pick:
            fail(f"invalid {args.pick!r}: give run=<agent>-<world>, e.g. run=nfac-acrobot")
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "egl"  # before mujoco is imported: headless by default

    from nfac import checks
    from nfac.config import ConfigError
    from nfac.store.policy import PolicyError

    try:  # before the episode is rendered: an output that cannot be written fails now
        checks.writable_file(args.out, "-o")
    except ConfigError as e:
        fail(str(e))

    from envs.tasks import TASKS

    try:
        policy, results = find_policy(args.run, pick)
        if args.seed == "best":
            seed = best_seed(results, policy.seeds, TASKS[policy.world].lower_is_better)
        elif args.seed.lstrip("-").isdigit():
            seed = int(args.seed)
            policy.row(seed)
        else:
            fail(f"invalid --seed {args.seed!r}: must be a seed of the run or best")
    except PolicyError as e:
        fail(str(e))
    # GLFW warns before failing without a display; the one-line error below says it all
    warnings.filterwarnings("ignore", module="glfw")
    try:
        frames, info = play(policy, seed, args.every, size)
    except Exception as e:  # no GL context: EGL/OSMesa missing, or no display for GLFW
        backend = os.environ.get("MUJOCO_GL", "glfw")
        fail(
            f"cannot render with MUJOCO_GL={backend} ({type(e).__name__}: {e}); headless, use "
            "MUJOCO_GL=egl, or MUJOCO_GL=osmesa after apt-get install libosmesa6"
        )
    try:
        write(args.out, frames, args.fps, args.frames)
    except OSError as e:  # a full disk while writing: no half file left
        args.out.unlink(missing_ok=True)
        fail(f"cannot write -o {args.out} ({e.strerror or e}): free space or choose another -o")
    print(
        f"{prog}: {policy.agent} on {policy.world}, seed {seed}: {info['steps']} steps, "
        f"return {info['return']:.3g}{' (terminated)' if info['terminated'] else ''}; "
        f"{len(frames)} frames -> {args.out}"
    )
    if (compared := training_line(results, seed)) is not None:
        print(f"{prog}: {compared}")


def training_line(results: pd.DataFrame | None, seed: int) -> str | None:
    """How the greedy episode compares with the seed's training: the video plays the final
    actor without exploration, training's best-so-far is the best exploring episode."""
    rows = None if results is None else results[results.seed == seed]
    if rows is None or rows.empty:
        return None
    last = rows.loc[rows.episode.idxmax()]
    return (
        f"in training (exploring), seed {seed} ended at episode {int(last.episode)} with "
        f"{int(last.steps)} steps, best so far {int(last.best)}; the video plays the final "
        "actor greedily, without exploration"
    )
