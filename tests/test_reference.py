"""The batched engine (nfac/engine/population.py) held to the one-page references
(nfac/reference/): the same seed gives the same per-episode results, alone and inside a population.

Engine and reference are independent implementations of the same arithmetic in another order
(hand-written backprop against autograd, the compiled kernel's own exp against torch's, a folded
output layer against A (2s - 1) W2 + b2), so their floats agree to the last bits, not bitwise.
The integer columns and flags must be equal, the floats (return, critic_error) within RTOL.
"""

import dataclasses
import functools
import importlib

import numpy as np
import pandas as pd
import pytest

from nfac.config import WORLDS, compose
from nfac.engine.population import COLUMNS, PopulationRun

# Measured on these cases: at most 2.2e-12 relative (last bits grown through the fits and, on
# Acrobot, its chaotic dynamics); up to ~3e-9 on other seeds. A change to the algorithm moves them
# by far more: gamma 0.99 -> 0.989 in a reference alone, by 2e-3 or more (tried).
RTOL = 1e-8
EXACT = ["agent", "env", "seed", "episode", "steps", "goal", "best", "fitted_iterations",
         "epochs", "diverged"]  # fmt: skip
FLOAT = ["return", "critic_error"]
SEED = 5  # alone, and the middle seed of a population of 3
BACKENDS = ("numba", "torch")

# Small settings keep each case to a second or two, and the agreement lasts some episodes only
# (which is why these are few, and the seed a fixed one):
# - NFAC: iRprop- moves a weight by a whole step however small its gradient, so where a gradient
#   is 0 up to rounding (a hidden unit saturated on every sample: sigmoid(z) is 1 - 1e-16 in one
#   implementation and 1 in the other), the two can step it differently, and from then on they
#   train different, equally valid, agents. On Cartpole with these settings, seeds 0-7 first
#   parted at episodes 11, 2, -, -, 12, 13, 6, 3 (-: not within 15); on Acrobot, not within 12.
# - CACLA: no sign rule; the default preset agreed for 10 episodes on seeds 0-7 (and seed 0 for
#   30 on Acrobot, 100 on Cartpole). With preset=original, Acrobot's chaotic dynamics amplify the
#   last bits of its actions episode after episode: seeds 0-7 parted (beyond 1e-6) at episodes
#   -, 2, 6, 6, 9, -, -, 10 (-: not within 10).
CASES = {
    "nfac": ("episodes=8", "agent.actor_epochs=50", "agent.critic_epochs=50",
             "agent.fitted_iterations=3"),
    "cacla": ("episodes=6",),
}  # fmt: skip


@functools.cache
def reference(agent: str, world: str, *overrides: str, seed: int = SEED) -> pd.DataFrame:
    module = importlib.import_module(f"nfac.reference.{agent}")
    return module.train(compose(agent, world, f"seed={seed}", "population=1", *overrides))


def engine(agent: str, world: str, *overrides: str, population=1, seed=SEED) -> pd.DataFrame:
    first = seed - population // 2  # ``seed`` in the middle of the population
    cfg = compose(agent, world, f"seed={first}", f"population={population}", *overrides)
    df = PopulationRun(dataclasses.replace(cfg, progress=False)).run()
    return df[df.seed == seed].reset_index(drop=True)


def assert_same(ours: pd.DataFrame, theirs: pd.DataFrame) -> None:
    assert list(ours.columns) == COLUMNS
    assert len(ours) == len(theirs)
    for column in EXACT:
        np.testing.assert_array_equal(ours[column], theirs[column], err_msg=column)
    for column in FLOAT:
        np.testing.assert_allclose(ours[column], theirs[column], rtol=RTOL, err_msg=column)


# both agents' two update paths (numba falls back to torch where it is missing)
PATHS = [(agent, f"agent.fit_backend={path}") for agent in ("nfac", "cacla") for path in BACKENDS]


@pytest.mark.parametrize("world", WORLDS)  # every world: a new one is held to the reference too
@pytest.mark.parametrize(("agent", "path"), PATHS)
def test_engine_equals_reference(agent, path, world):
    ours = reference(agent, world, *CASES[agent])
    assert list(ours.episode) == list(range(1, int(CASES[agent][0].split("=")[1]) + 1))
    assert_same(ours, engine(agent, world, *CASES[agent], *filter(None, [path])))
    if agent == "nfac":  # the fits really ran
        assert (ours.epochs > 0).all() and (ours.fitted_iterations > 0).all()


@pytest.mark.parametrize(
    ("agent", "world", "path"),
    [
        ("nfac", "cartpole", "agent.fit_backend=numba"),
        ("nfac", "cartpole", "agent.fit_backend=torch"),
        ("cacla", "acrobot", "agent.fit_backend=numba"),
        ("cacla", "acrobot", "agent.fit_backend=torch"),
    ],
)
def test_a_seed_inside_a_population_of_3_equals_the_reference(agent, world, path):
    ours = reference(agent, world, *CASES[agent])
    case = (*CASES[agent], *filter(None, [path]))
    assert_same(ours, engine(agent, world, *case, population=3))


@pytest.mark.parametrize("path", ["agent.fit_backend=numba", "agent.fit_backend=torch"])
def test_nfac_switches_equal_reference(path):
    """NFAC's switches the reference covers, each away from its default."""
    switches = ("agent.discount=per_decision", "agent.actor_on_nonpositive=false",
                "agent.critic_from_scratch=false", "agent.persist_actor_rprop=true")  # fmt: skip
    case = (*CASES["nfac"][1:], "episodes=5", *switches)
    assert_same(reference("nfac", "acrobot", *case), engine("nfac", "acrobot", *case, path))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("world", ["acrobot", "cartpole"])
def test_cacla_as_the_original_code_ran_equals_reference(world, backend):
    """Every CACLA switch as preset=original sets it: the per-decision discount, per-connection
    rates, clipped derivatives, LeCun units; z-scored and time inputs (Acrobot), CACLA+Var
    (Cartpole)."""
    case = ("preset=original", "episodes=6")
    ours = engine("cacla", world, *case, f"agent.fit_backend={backend}")
    assert_same(reference("cacla", world, *case), ours)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_diverging_cacla_is_frozen_at_the_same_episode(backend):
    case = ("episodes=8", "agent.alpha_actor=1000", "agent.alpha_critic=1000")
    ours = reference("cacla", "cartpole", *case)
    assert ours.diverged.iloc[-1] and not ours.diverged.iloc[:-1].any() and len(ours) < 8
    assert_same(ours, engine("cacla", "cartpole", *case, f"agent.fit_backend={backend}"))


@pytest.mark.parametrize(
    ("agent", "overrides", "message"),
    [
        ("nfac", ["agent.rprop=fann"], "rprop=fann not covered by the reference"),
        ("nfac", ["preset=original"], "not covered by the reference"),
        ("nfac", ["agent.lecun=true"], "lecun=True not covered"),
        ("nfac", ["population=2"], "population=1"),
        ("cacla", ["population=2"], "population=1"),
    ],
)
def test_what_the_reference_does_not_cover_is_refused(agent, overrides, message):
    module = importlib.import_module(f"nfac.reference.{agent}")
    with pytest.raises(ValueError, match=message):
        module.train(compose(agent, "cartpole", "episodes=1", "population=1", *overrides))
