"""Learning checks with the default meta-parameters (slow: `make test-slow`).

They assert that learning happens at all, against the random baseline run on the same seeds,
at the budgets where ``benchmarks/learning.py`` measured it (16 seeds).
"""

import numpy as np
import pytest

from nfac.cli.train import compose_train
from nfac.engine.population import PopulationRun

pytestmark = pytest.mark.slow


def median_best(agent: str, world: str, seeds: int, episodes: int) -> float:
    overrides = [
        f"env={world}",
        f"agent={agent}",
        "seed=0",
        f"population={seeds}",
        f"episodes={episodes}",
        "progress=false",
    ]
    cfg, _ = compose_train(overrides)
    df = PopulationRun(cfg).run()
    assert not df.diverged.any()
    return float(np.median(df[df.episode == episodes].best))


def test_cacla_learns_to_balance_the_cartpole():
    random = median_best("random", "cartpole", 16, 300)
    cacla = median_best("cacla", "cartpole", 16, 300)
    assert cacla >= 2 * random, (cacla, random)  # measured: 192 vs 68


def test_nfac_learns_to_balance_the_cartpole():
    random = median_best("random", "cartpole", 16, 50)
    nfac = median_best("nfac", "cartpole", 16, 50)
    assert nfac >= 1.2 * random, (nfac, random)  # measured: 66.5 vs 48
