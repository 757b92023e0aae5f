"""Test-wide setup, and what the test files share (docs/testing.md):

- ``train_config``: a small run's ``TrainConfig`` from its agent, world, seeds and settings
- ``cli``: one of the platform's commands run as a user runs it, in a subprocess
- ``same_results``: two results frames row for row with identical values, wall times aside

Each is a fixture for a test's arguments and a plain function of this module for what runs at
collection (a ``parametrize`` list of configs) or inside a file's own helpers.
"""

import os

# before anything imports mujoco, which picks its GL backend at import
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import subprocess  # noqa: E402
import sys  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402

import numpy as np
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from nfac.config import EnvConfig, TrainConfig, agent_config  # noqa: E402
from nfac.engine.population import COLUMNS, TIMES  # noqa: E402

# the console scripts (pyproject.toml), run through this interpreter: no PATH lookup
COMMANDS = {
    "nfac-train": "from nfac.cli.train import main; main()",
    "nfac-tune": "from nfac.cli.tune import main; main()",
    "nfac-campaign": "from nfac.cli.campaign import main; main()",
    "nfac-report": "from analysis.cli import main; main()",
}


def train_config(
    agent: str,
    world: str = "cartpole",
    *,
    seed: int = 0,
    population: int = 1,
    episodes: int = 2,
    steps: int | None = None,
    exploration: str = "",
    **agent_settings,
) -> TrainConfig:
    """A validated config of ``population`` seeds from ``seed``, no progress bar; ``steps`` a
    step budget per seed, ``exploration`` "" the world's own (envs/tasks.py); ``agent_settings``
    override the agent's defaults."""
    return TrainConfig(
        env=EnvConfig(world, exploration=exploration),
        agent=agent_config(agent, **agent_settings),
        seed=seed,
        population=population,
        episodes=episodes,
        steps=steps,
        progress=False,
    ).validate()


def cli(
    prog: str, *args: str, cwd, timeout: float = 300, env: dict | None = None
) -> subprocess.CompletedProcess:
    """``prog`` (``nfac-train``, ``nfac-tune``, ``nfac-campaign``, ``nfac-report``) with ``args``
    in ``cwd``: its exit code and its output, captured as text."""
    return subprocess.run(
        [sys.executable, "-c", COMMANDS[prog], *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def same_results(
    got: pd.DataFrame,
    want: pd.DataFrame,
    *,
    skip: Sequence[str] = TIMES,
    key: Sequence[str] | None = None,
    exact: bool = True,
) -> None:
    """The same rows with bit-identical values in every results column (``COLUMNS``) but the wall
    times and ``skip``. ``key``: the rows may come in any order, none repeated (a campaign's).
    ``exact=False``: floats equal to pandas' default tolerance (relative 1e-5), where a result is
    known to round differently in its last bits (the torch path's batched forward pass).

    ``critic_error``, the reported critic MSE, is held to 1e-12 relative, not to the bit: a fresh
    clone's CI saw a campaign's worker processes report it 2.6e-16 relative off the same seeds
    trained in the test's process, every other column bit-identical. In one process, a seed alone
    and in a population report it identically (checked over 150 NFAC Cartpole episodes, and
    chunks of 2 against a population of 4): the cause is not yet found."""
    cols = [c for c in COLUMNS if c not in skip]
    if key is not None:
        assert not got.duplicated(list(key)).any(), "a row is repeated"
        got, want = (f.sort_values(list(key)) for f in (got, want))
    got, want = (f[cols].reset_index(drop=True) for f in (got, want))
    loose = [c for c in ("critic_error",) if c in cols and exact]
    pd.testing.assert_frame_equal(
        got.drop(columns=loose), want.drop(columns=loose), check_exact=exact
    )
    for c in loose:
        np.testing.assert_allclose(got[c], want[c], rtol=1e-12, atol=0, equal_nan=True, err_msg=c)


@pytest.fixture(name="train_config")
def _train_config() -> Callable[..., TrainConfig]:
    return train_config


@pytest.fixture(name="cli")
def _cli() -> Callable[..., subprocess.CompletedProcess]:
    return cli


@pytest.fixture(name="same_results")
def _same_results() -> Callable[..., None]:
    return same_results
