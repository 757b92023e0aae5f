"""The population engine: independence of agents, determinism, seed 0, divergence isolation, and
the loop's absorbing flags."""

import numpy as np
import pandas as pd
import pytest
import torch

from envs import MAX_STEPS
from nfac.engine.population import COLUMNS, PopulationRun
from tests.conftest import same_results, train_config

# small caps keep the tests fast; tolerances chosen so fits stop early at different epochs
QUICK = dict(
    actor_epochs=300,
    critic_epochs=300,
    fitted_iterations=5,
    critic_tolerance=1e-4,
    actor_tolerance=1e-5,
)


@pytest.mark.parametrize(
    "world,agent,kw",
    [
        ("cartpole", "nfac", QUICK),
        ("acrobot", "nfac", QUICK),
        ("cartpole", "cacla", {}),
        ("acrobot", "random", {}),
    ],
)
def test_seed_alone_equals_seed_inside_a_population_of_8(world, agent, kw):
    episodes = 6 if agent == "nfac" else 10
    population = PopulationRun(
        train_config(agent, world, seed=10, population=8, episodes=episodes, **kw)
    )
    together = population.run()
    p = 3  # seed 13
    alone_run = PopulationRun(
        train_config(agent, world, seed=13, population=1, episodes=episodes, **kw)
    )
    alone = alone_run.run()
    same_results(together[together.seed == 13], alone)
    assert (alone.episode == np.arange(1, episodes + 1)).all()
    if agent != "random":
        for name in ("theta_actor", "theta_critic"):
            torch.testing.assert_close(
                getattr(population.agent, name)[p],
                getattr(alone_run.agent, name)[0],
                rtol=0,
                atol=1e-5,
            )
    if agent == "nfac":  # the agents really did advance at their own pace
        assert together.groupby("seed").epochs.sum().nunique() > 1


def test_rerun_is_identical():
    a = PopulationRun(
        train_config("nfac", "cartpole", seed=0, population=3, episodes=4, **QUICK)
    ).run()
    b = PopulationRun(
        train_config("nfac", "cartpole", seed=0, population=3, episodes=4, **QUICK)
    ).run()
    same_results(a, b)


def test_seed_zero_is_trained_and_distinct():
    run = PopulationRun(train_config("cacla", "cartpole", seed=0, population=2, episodes=5)).run()
    assert sorted(run.seed.unique()) == [0, 1]
    zero, one = run[run.seed == 0], run[run.seed == 1]
    assert not np.array_equal(zero["return"].values, one["return"].values)
    same_results(
        zero,
        PopulationRun(train_config("cacla", "cartpole", seed=0, population=1, episodes=5)).run(),
    )


@pytest.mark.parametrize("agent", ["nfac", "cacla"])
def test_a_diverged_agent_is_frozen_and_does_not_disturb_the_others(agent):
    kw = QUICK if agent == "nfac" else {}
    clean = PopulationRun(
        train_config(agent, "cartpole", seed=20, population=4, episodes=4, **kw)
    ).run()
    broken = PopulationRun(train_config(agent, "cartpole", seed=20, population=4, episodes=4, **kw))
    broken.agent.theta_critic[1] = float("nan")  # seed 21's critic is poisoned
    result = broken.run()
    bad = result[result.seed == 21]
    assert bad.diverged.iloc[-1] and len(bad) < 4  # frozen, no further episodes
    assert not bad.goal.iloc[-1]  # an episode cut short by divergence is not a success
    assert torch.isfinite(broken.agent.theta_actor[[0, 2, 3]]).all()
    same_results(result[result.seed != 21], clean[clean.seed != 21])
    assert not result[result.seed != 21].diverged.any()


def test_results_have_the_schema_and_best_so_far():
    df = PopulationRun(train_config("random", "cartpole", seed=5, population=3, episodes=12)).run()
    assert list(df.columns) == COLUMNS
    assert df.episode.min() == 1 and df.episode.max() == 12
    for _, run in df.groupby("seed"):
        np.testing.assert_array_equal(run.best.values, np.maximum.accumulate(run.steps.values))
        assert (run.goal == (run.steps == 500)).all()
    acro = PopulationRun(train_config("random", "acrobot", seed=5, population=2, episodes=3)).run()
    for _, run in acro.groupby("seed"):
        np.testing.assert_array_equal(run.best.values, np.minimum.accumulate(run.steps.values))


@pytest.mark.parametrize("agent", ["nfac", "cacla"])
def test_a_run_cut_pickled_and_resumed_equals_an_uninterrupted_one(agent):
    import pickle

    kw = QUICK if agent == "nfac" else {}
    whole = PopulationRun(
        train_config(agent, "cartpole", seed=7, population=4, episodes=6, **kw)
    ).run()
    run = PopulationRun(train_config(agent, "cartpole", seed=7, population=4, episodes=6, **kw))
    run.run(until=2)
    assert not run.finished
    run = pickle.loads(pickle.dumps(run))  # the whole state; checkpoints: tests/test_checkpoint.py
    run.run(until=4)
    run = pickle.loads(pickle.dumps(run))
    resumed = run.run()
    assert run.finished
    same_results(resumed, whole)


# --- the loop: the world's flags become the agent's absorbing flag ------------------------------


def recorded_absorbing(world: str) -> tuple[list[np.ndarray], pd.DataFrame]:
    """Every absorbing flag the loop gives the agent, for 3 random agents' 2 episodes each."""
    run = PopulationRun(train_config("random", world, population=3, episodes=2))
    seen, observe = [], run.agent.observe

    def record(idx, s, u, a, r, discount, s2, absorbing):
        seen.append(np.array(absorbing, dtype=bool))
        observe(idx, s, u, a, r, discount, s2, absorbing)

    run.agent.observe = record
    return seen, run.run()


def test_the_500_step_limit_is_not_absorbing():
    seen, df = recorded_absorbing("acrobot")  # random agents never reach the goal
    assert (df.steps == MAX_STEPS).all() and not df.goal.any()
    assert sum(len(s) for s in seen) == 3 * 2 * MAX_STEPS
    assert not np.concatenate(seen).any()


def test_a_fall_is_absorbing():
    seen, df = recorded_absorbing("cartpole")  # random agents drop the pole within 500 steps
    assert (df.steps < MAX_STEPS).all()
    assert np.concatenate(seen).sum() == len(df)  # exactly one absorbing step per episode


# --- a step budget ends a seed's run at the episode that reaches it -------------------------


def test_a_step_budget_used_up_by_whole_episodes_ends_the_seed_there():
    """CACLA's first Acrobot episodes all last 500 steps: a budget of 1000 is used up exactly by
    two, and the seed stops there, without a step of a third episode (which would move its
    critic): it ends as a run of two episodes without a budget does."""
    budget = train_config("cacla", "acrobot", population=2, episodes=5, steps=1000)
    two = PopulationRun(train_config("cacla", "acrobot", population=2, episodes=2))
    capped = PopulationRun(budget)
    df = capped.run()
    same_results(df, two.run())
    assert (df.steps == MAX_STEPS).all() and df.groupby("seed").episode.max().tolist() == [2, 2]
    for name in ("theta_actor", "theta_critic"):
        torch.testing.assert_close(
            getattr(capped.agent, name), getattr(two.agent, name), rtol=0, atol=0
        )
