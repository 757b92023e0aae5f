"""Checks made before anything is written: can the output go where it is asked to, and can the
population fit in memory. Each raises ``ConfigError`` with a one-line message naming the setting,
the problem and the fix, so that a command refuses bad input before it creates a directory."""

from __future__ import annotations

import math
import os
from pathlib import Path

import psutil

from nfac.config import ConfigError, TrainConfig

# Bytes per agent besides its episode buffer and fit data: MuJoCo state, RNG blocks, per-agent
# arrays and the rows of results (measured order of magnitude, rounded up).
AGENT_OVERHEAD = 64 * 1024
FLOAT = 8


def existing_parent(path: Path) -> Path:
    """The nearest ancestor of ``path`` (or itself) that exists."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def writable_dir(path: str | Path, setting: str) -> None:
    """``path`` is, or can be created as, a directory this process can write into."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{setting}={path} is a file, not a directory: choose another {setting}")
    base = existing_parent(path)
    if not base.is_dir():
        raise ConfigError(
            f"{setting}={path}: {base} is a file, not a directory: choose another {setting}"
        )
    if not _can_write(base):
        raise ConfigError(f"{setting}={path}: cannot write in {base}: choose another {setting}")


def writable_file(path: str | Path, setting: str, create_dirs: bool = True) -> None:
    """A file can be written at ``path``. Without ``create_dirs`` its directory must exist (a
    mistyped path must not create directories anywhere without a word)."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{setting}={path} is a directory: give a file path")
    if path.exists():
        if not os.access(path, os.W_OK) or not _can_write(path.parent):
            raise ConfigError(f"{setting}={path}: the file cannot be written: choose another path")
        return
    if not create_dirs and not path.parent.is_dir():
        raise ConfigError(
            f"{setting}={path}: directory {path.parent} does not exist: create it first, "
            "or choose another path"
        )
    writable_dir(path.parent, setting)


def _can_write(directory: Path) -> bool:
    """Write access to an existing directory: tried for real, since the permission bits do not
    tell (root ignores them; a read-only mount overrides them)."""
    try:
        fd = os.open(directory / f".nfac-write-test-{os.getpid()}", os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return True
    except OSError:
        return False
    os.close(fd)
    os.unlink(directory / f".nfac-write-test-{os.getpid()}")
    return True


def population_bytes(population: int, obs_dim: int, capacity: int, hidden: int) -> int:
    """Memory a population of agents needs, estimated from its buffers: each agent's episode
    buffer (s, s', u, a, r, discount, absorbing) and two fit datasets (x, y, mask), float64,
    ``capacity`` decisions long, plus its networks' parameters and Rprop state."""
    buffer = capacity * (2 * obs_dim + 5)
    fits = 2 * capacity * (obs_dim + 2)
    params = 3 * 2 * ((obs_dim + 1) * hidden + hidden + 1)  # parameters, step, previous gradient
    return population * ((buffer + fits + params) * FLOAT + AGENT_OVERHEAD)


def fits_in_memory(population: int, obs_dim: int, capacity: int, hidden: int, setting: str) -> None:
    """Refuse a population that cannot fit in the memory available now."""
    need = population_bytes(population, obs_dim, capacity, hidden)
    have = psutil.virtual_memory().available
    if need > have:
        raise ConfigError(
            f"{setting}={population} cannot fit in memory: it needs about {_size(need)}, "
            f"{_size(have)} are available; use a smaller {setting} (a campaign splits its seeds "
            "into chunks)"
        )


def _size(n: float) -> str:
    units = ("B", "kB", "MB", "GB", "TB", "PB", "EB")
    k = min(len(units) - 1, int(math.log(max(n, 1), 1000)))
    return f"{n / 1000**k:.3g} {units[k]}"


def train_fits(cfg: TrainConfig, setting: str = "population") -> None:
    """``fits_in_memory`` for a run's config."""
    a = cfg.agent  # the random agent has no networks
    facts = cfg.env.facts()
    capacity = math.ceil(facts["episode_limit"] / getattr(a, "decision_each", 1))
    hidden = max(getattr(a, "actor_hidden", 0), getattr(a, "critic_hidden", 0))
    obs_dim = 4 if cfg.env.name != "gym" else _obs_dim(cfg.env.id)
    fits_in_memory(cfg.population, obs_dim, capacity, hidden, setting)


def _obs_dim(env_id: str) -> int:
    from envs.gym_tasks import gym_task

    return gym_task(env_id).obs_dim


def worlds_load() -> None:
    """Every world's MJCF compiles (the manifest hashes them all, so one missing file would only
    show after training)."""
    import envs

    for world in envs.WORLDS:
        path = envs.mjcf_path(world)
        try:
            envs.load_model(world)
        except (ValueError, OSError) as e:
            first = (str(e).strip().splitlines() or [type(e).__name__])[0]
            raise ConfigError(
                f"cannot load the {world} world from {path}: {first}; restore the file "
                "(reinstall the package)"
            ) from None


def agent_installed(agent: str) -> None:
    """An SB3 agent needs Stable-Baselines3, an optional extra."""
    import importlib.util

    from nfac.config import SB3_AGENTS

    if agent in SB3_AGENTS and importlib.util.find_spec("stable_baselines3") is None:
        raise ConfigError(
            f"agent={agent} needs Stable-Baselines3, which is not installed: "
            "pip install -c constraints.txt -e '.[sb3]'"
        )
