"""Gymnasium tasks as worlds (env=gym env.id=<id>): the task table against Gymnasium's specs,
the tasks refused, action scaling, seeding (a seed alone equals itself inside a population),
the command line and the report."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

from envs.gym_tasks import CONVENTIONS, GymTaskError, gym_task
from envs.gym_world import GymWorlds, scale_actions
from nfac.config import compose
from nfac.engine.population import COLUMNS, TIMES, PopulationRun
from nfac.store import checkpoint

BIN = Path(sys.executable).parent


class Echo(gym.Env):
    """Observes the action it was last given and is rewarded with its first component."""

    def __init__(self, low=(-2.0, 0.0), high=(3.0, 10.0), obs_space=None):
        self.action_space = gym.spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        n = len(low)
        self.observation_space = obs_space or gym.spaces.Box(-np.inf, np.inf, (n,), np.float64)
        self.last = np.zeros(n)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.last = self.np_random.uniform(size=self.action_space.shape)
        return self.last.copy(), {}

    def step(self, action):
        self.last = np.asarray(action, dtype=np.float64)
        return self.last.copy(), float(self.last[0]), False, False, {}


def _register(env_id: str, **kwargs) -> str:
    if env_id not in gym.registry:
        gym.register(env_id, entry_point=Echo, max_episode_steps=5, kwargs=kwargs)
    return env_id


ECHO = _register("test/Echo-v0")
ONE = _register("test/EchoOne-v0", low=(-2.0,), high=(3.0,))
IMAGE = _register(
    "test/EchoImage-v0",
    obs_space=gym.spaces.Box(0, 255, (8, 8, 3), np.uint8),
    low=(-1.0,),
    high=(1.0,),
)
DICT = _register(
    "test/EchoDict-v0",
    obs_space=gym.spaces.Dict({"x": gym.spaces.Box(-1, 1, (2,))}),
    low=(-1.0,),
    high=(1.0,),
)
UNBOUNDED = _register("test/EchoUnbounded-v0", low=(-np.inf,), high=(np.inf,))


@pytest.mark.parametrize("env_id", sorted(CONVENTIONS))
def test_the_task_table_holds_gymnasiums_limits_and_thresholds(env_id):
    spec, rules = gym.spec(env_id), CONVENTIONS[env_id]
    assert rules.episode_limit == spec.max_episode_steps
    assert rules.threshold == spec.reward_threshold
    task = gym_task(env_id)
    assert (task.measure, task.lower_is_better) == ("return", False)


def test_a_task_outside_the_table_takes_the_specs_defaults():
    task = gym_task("Hopper-v5")
    spec = gym.spec("Hopper-v5")
    assert task.episode_limit == spec.max_episode_steps and task.threshold == spec.reward_threshold
    assert (task.obs_dim, task.action_dim) == (11, 3)


@pytest.mark.parametrize(
    "env_id, words",
    [
        ("", "env=gym needs a task"),
        ("CartPole-v1", "Discrete(2), not a Box"),
        ("Nope-v0", "Gymnasium has no such task"),
        ("test/EchoImage-v0", "not a flat Box"),
        ("test/EchoDict-v0", "not a flat Box"),
        ("test/EchoUnbounded-v0", "not a bounded vector"),
    ],
)
def test_tasks_the_engine_cannot_serve_are_refused_in_one_line(env_id, words):
    with pytest.raises(GymTaskError) as e:
        gym_task(env_id)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_actions_in_minus_one_one_are_scaled_to_the_tasks_bounds():
    low, high = np.array([-2.0, 0.0]), np.array([3.0, 10.0])
    a = np.array([[-1.0, -1.0], [1.0, 1.0], [0.0, 0.0], [5.0, -7.0]])
    np.testing.assert_allclose(scale_actions(a, low, high), [[-2, 0], [3, 10], [0.5, 5], [3, 0]])
    worlds = GymWorlds(ECHO, 2)
    worlds.reset()
    out = worlds.step(np.array([[1.0, -1.0], [0.0, 0.5]]))
    np.testing.assert_allclose(out.obs, [[3.0, 0.0], [0.5, 7.5]])  # what the envs received
    np.testing.assert_allclose(out.reward, [3.0, 0.5])


def test_each_copy_is_seeded_from_its_own_stream_and_truncated_at_the_limit():
    rngs = lambda seeds: [np.random.default_rng(s) for s in seeds]  # noqa: E731
    pair, alone = GymWorlds(ECHO, 2), GymWorlds(ECHO, 1)
    pair.seed(rngs([7, 8]))
    alone.seed(rngs([8]))
    np.testing.assert_array_equal(pair.reset()[1], alone.reset()[0])
    for _ in range(4):
        out = pair.step(np.zeros((2, 2)))
        assert not (out.truncated.any() or out.terminated.any())
    out = pair.step(np.zeros((2, 2)))  # the fifth step: the registered limit
    assert out.truncated.all() and not out.terminated.any()
    with pytest.raises(RuntimeError, match="reset"):
        pair.step(np.zeros((2, 2)))


@pytest.mark.parametrize("agent", ["random", "cacla"])
def test_a_seed_alone_equals_itself_inside_a_population(agent):
    cfg = compose(agent, "gym", "env.id=Pendulum-v1", "episodes=2", "population=3")
    together = PopulationRun(cfg).run()
    alone = PopulationRun(cfg, seeds=[1]).run()
    cols = [c for c in COLUMNS if c not in TIMES]
    pd.testing.assert_frame_equal(
        together[together.seed == 1][cols].reset_index(drop=True), alone[cols]
    )
    assert set(together.env) == {"Pendulum-v1"} and (together.steps == 200).all()
    # the measure is the return; best-so-far its running maximum (higher is better)
    np.testing.assert_allclose(together["measure"], together["return"])
    assert (together.groupby("seed")["measure"].cummax() == together["best"]).all()
    assert not together.goal.any()  # Pendulum-v1 has no solved threshold
    again = PopulationRun(cfg).run()
    pd.testing.assert_frame_equal(again[cols], together[cols])  # reproducible


def test_the_solved_threshold_decides_the_goal():
    cfg = compose("random", "gym", f"env.id={ONE}", "episodes=3", "population=2")
    run = PopulationRun(cfg)
    df = run.run()
    assert (df.steps == 5).all()  # the registered TimeLimit
    assert not df.goal.any()  # no threshold registered: never solved
    assert not run.resumable
    with pytest.raises(checkpoint.CheckpointError, match="cannot be checkpointed"):
        checkpoint.save(run, "unused.npz")


def test_the_engines_agents_refuse_a_task_with_several_actions():
    from nfac.config import ConfigError

    with pytest.raises(ConfigError, match="one action for agent=cacla .* use agent=sac"):
        compose("cacla", "gym", "env.id=Hopper-v5")


@pytest.mark.parametrize(
    "args, words",
    [
        (["env=gym"], "env=gym needs a task: add env.id="),
        (["env=gym", "env.id=CartPole-v1"], "not a Box (continuous); choose a task"),
        (["env=gym", "env.id=Hopper-v5", "agent=nfac"], "use agent=sac, td3 or ppo"),
    ],
)
def test_bad_tasks_on_the_command_line_are_one_line_and_write_nothing(tmp_path, args, words, cli):
    out = tmp_path / "run"
    done = cli("nfac-train", *args, f"hydra.run.dir={out}", cwd=tmp_path)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nfac-train: error: ") and words in lines[0]
    assert not out.exists()


def test_nfac_train_on_a_task_and_its_report(tmp_path, cli):
    out = tmp_path / "run"
    args = ["env=gym", "env.id=Pendulum-v1", "agent=random", "population=2", "episodes=3"]
    done = cli("nfac-train", *args, "progress=false", f"hydra.run.dir={out}", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "manifest.json").read_text())
    assert record["worlds"]["Pendulum-v1"] == {
        "name": "Pendulum-v1",
        "measure": "return",
        "lower_is_better": False,
        "episode_limit": 200,
        "threshold": None,
    }
    from analysis import load_results

    frame = load_results(out)
    assert set(frame.env) == {"pendulum-v1"} and len(frame) == 6
    assert frame["best"].dtype == float
    assert (frame.groupby("seed")["measure"].cummax() == frame["best"]).all()
    report = cli("nfac-report", str(out), "-o", str(tmp_path / "report"), cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    text = (tmp_path / "report" / "report.md").read_text()
    assert "Pendulum-v1 (higher is better)" in text or "running maximum on Pendulum-v1" in text
