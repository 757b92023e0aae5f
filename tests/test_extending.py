"""docs/extending.md's checklists, enforced.

An agent: every registered agent (``nfac.config.AGENT_REGISTRY``) has its settings class and
YAML, composes on every world, is trained by the class or SB3 algorithm it names, has a search
space per world (if it learns), a one-page reference held to the engine (an engine agent that
learns), its name in the report and the commands' help; an engine agent killed and resumed from
its checkpoint equals one go. And the other way round: no agent file, space, table or reference
exists for an agent that is not registered.

A world: its MJCF file, rules, Gymnasium id, ``conf/env/`` file, the analysis's spec and the
help; a measure: every measure a world can declare flows from a run to the report and the
tuner's score.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
from importlib import resources

import numpy as np
import pandas as pd
import pytest
import yaml
from hydra import compose as hydra_compose
from omegaconf import OmegaConf

import nfac.cli.tune  # registers tune_schema, the root of conf/tune.yaml
import nfac.engine.agents
import nfac.reference
from analysis.spec import AGENT_NAMES, AGENT_ORDER, display_name
from envs.tasks import MEASURES, STEPS
from nfac.config import (
    AGENT_CONFIGS,
    AGENT_REGISTRY,
    AGENTS,
    ENGINE_AGENTS,
    ENV_NAMES,
    EXPLORATIONS,
    SB3_AGENTS,
    WORLDS,
    EnvConfig,
    Registration,
    compose,
)
from nfac.config.composing import initialised
from nfac.config.registry import Registry
from nfac.engine.agents import AGENT_CLASSES
from nfac.engine.agents.common import Agents
from nfac.engine.population import COLUMNS, TIMES
from nfac.store.results import complete_run
from nfac.store.training import RunDirectory, resume, train_into
from nfac.tune.space import load_space, spaces_dir
from tests.test_nfac_family import REFERENCE_CASES
from tests.test_reference import CASES

LEARNERS = AGENT_REGISTRY.learners()
GYM_TASK = "env.id=Pendulum-v1"  # a Gymnasium task with one action: every agent trains on it


def conf_file(*parts: str) -> str:
    node = resources.files("conf").joinpath(*parts)
    assert node.is_file(), f"conf/{'/'.join(parts)} is missing"
    return node.read_text()


def stems(*parts: str) -> list[str]:
    return [p.name.removesuffix(".yaml") for p in resources.files("conf").joinpath(*parts).iterdir()
            if p.name.endswith(".yaml")]  # fmt: skip


# --- the registration itself ---------------------------------------------------------------------


@pytest.mark.parametrize("agent", AGENTS)
def test_a_registration_names_its_settings_class(agent):
    entry = AGENT_REGISTRY[agent]
    assert dataclasses.is_dataclass(entry.config) and agent == entry.config.NAME
    assert AGENT_CONFIGS[agent] is entry.config
    assert not entry.problems()
    assert entry.display  # its name in figures and prose


def test_a_faulty_registration_is_refused_when_the_registry_is_built():
    nfac = AGENT_REGISTRY["nfac"]
    with pytest.raises(ValueError, match="share an agent name"):
        Registry(nfac, nfac)
    both = dataclasses.replace(nfac, sb3="PPO")
    with pytest.raises(ValueError, match="exactly one of engine= and sb3="):
        Registry(both)
    with pytest.raises(ValueError, match="needs reference="):
        Registry(dataclasses.replace(nfac, reference=""))
    with pytest.raises(ValueError, match="learns nothing has no reference"):
        Registry(dataclasses.replace(AGENT_REGISTRY["random"], reference="nfac.reference.nfac"))
    with pytest.raises(ValueError, match="not 'module:Class'"):
        Registry(dataclasses.replace(nfac, engine="nfac.engine.agents.nfac.NFAC"))


def test_the_names_derived_from_the_registry():
    assert AGENTS == tuple(AGENT_REGISTRY) == ("nfac", "cacla", "random", "offnfac", "penfac",
                                               "ppo", "sac", "td3")  # fmt: skip
    assert (*ENGINE_AGENTS, *SB3_AGENTS) == AGENTS
    assert set(LEARNERS) == set(AGENTS) - {"random"}
    assert tuple(AGENT_CLASSES) == ENGINE_AGENTS


# --- settings, YAML, composition -------------------------------------------------------------


@pytest.mark.parametrize("agent", AGENTS)
def test_its_yaml_extends_its_schema_and_it_composes_on_every_world(agent):
    defaults = yaml.safe_load(conf_file("agent", f"{agent}.yaml"))["defaults"]
    assert f"{agent}_schema" in defaults  # the settings class holds every default
    for world in WORLDS:
        assert compose(agent, world).agent.name == agent
    cfg = compose(agent, "gym", GYM_TASK)
    assert (cfg.agent.name, cfg.env.world) == (agent, "Pendulum-v1")


def test_every_agent_file_belongs_to_a_registered_agent_and_world():
    assert sorted(stems("agent")) == sorted(AGENTS)
    names = [f"{a}-{w}" for a in AGENTS for w in ENV_NAMES]
    assert set(stems("per_world")) <= set(names)
    for preset in ("original",):
        assert set(stems("preset_agent", preset)) <= {*names, *AGENTS}
    assert sorted(stems("zoo")) == sorted(SB3_AGENTS)  # an SB3 agent's rl-baselines3-zoo table


# --- what trains it ----------------------------------------------------------------------------


@pytest.mark.parametrize("agent", ENGINE_AGENTS)
def test_an_engine_agent_names_the_class_that_trains_it(agent):
    cls = AGENT_CLASSES[agent]
    assert issubclass(cls, Agents)
    assert cls.__module__.startswith("nfac.engine.agents.")
    assert f"{cls.__module__}:{cls.__name__}" == AGENT_REGISTRY[agent].engine


def test_every_engine_class_is_registered():
    registered = set(AGENT_CLASSES.values())
    package = nfac.engine.agents
    for module in pkgutil.iter_modules(package.__path__, f"{package.__name__}."):
        for _, cls in inspect.getmembers(importlib.import_module(module.name), inspect.isclass):
            if issubclass(cls, Agents) and cls.__module__ == module.name and cls is not Agents:
                base = cls.__name__ in ("Learners",)  # the shared bases of common.py
                assert base or cls in registered, f"{module.name}:{cls.__name__} is not registered"


@pytest.mark.parametrize("agent", SB3_AGENTS)
def test_an_sb3_agent_names_an_sb3_algorithm_and_its_zoo_table_holds_settings(agent):
    sb3 = pytest.importorskip("stable_baselines3")
    assert hasattr(sb3, AGENT_REGISTRY[agent].sb3)
    table = yaml.safe_load(conf_file("zoo", f"{agent}.yaml")) or {}
    for world in table:  # each entry resolves into the agent's settings (none unknown)
        AGENT_CONFIGS[agent](name=agent).resolved(world)
    kw, policy = compose(agent, "cartpole").agent.sb3_arguments()
    assert {"learning_rate", "gamma", "batch_size"} <= set(kw)
    assert {"net_arch", "activation_fn"} <= set(policy)


# --- search spaces -----------------------------------------------------------------------------


@pytest.mark.parametrize("agent", LEARNERS)
def test_a_learner_has_a_search_space_of_its_own_settings_on_every_world(agent):
    entry, fields = (
        AGENT_REGISTRY[agent],
        {f.name for f in dataclasses.fields(AGENT_CONFIGS[agent])},
    )
    for world in ENV_NAMES:
        space = load_space(entry.space(world))
        assert space.params, (agent, world)
        assert {p.name for p in space.params} <= fields, (agent, world)


def test_every_search_space_is_a_registered_learners():
    for path in spaces_dir().glob("*.yaml"):
        agent, _, world = path.stem.partition("-")
        assert agent in LEARNERS, f"{path.name}: no registered agent that learns is {agent!r}"
        assert world in ("", *ENV_NAMES), f"{path.name}: no world {world!r}"


# --- references --------------------------------------------------------------------------------


@pytest.mark.parametrize("agent", [a for a in ENGINE_AGENTS if AGENT_REGISTRY[a].learns])
def test_an_engine_learner_has_a_reference_that_the_engine_is_held_to(agent):
    module = importlib.import_module(AGENT_REGISTRY[agent].reference)
    assert callable(module.train)
    assert module.__name__.startswith("nfac.reference.")
    # tests/test_reference.py and tests/test_nfac_family.py hold the engine to it
    held = set(CASES) | {case[0] for case in REFERENCE_CASES.values()}
    assert agent in held, f"no test holds the engine's {agent} to its reference: add a case"


def test_every_reference_is_a_registered_agents():
    references = {e.reference for e in AGENT_REGISTRY.values() if e.reference}
    package = nfac.reference
    shared = {f"{package.__name__}.acting"}  # what the references share: the worlds, acting
    for module in pkgutil.iter_modules(package.__path__, f"{package.__name__}."):
        assert module.name in references | shared, f"{module.name} is no agent's reference"


# --- the report and the commands ---------------------------------------------------------------


@pytest.mark.parametrize("agent", AGENTS)
def test_the_report_names_and_orders_it(agent):
    assert agent in AGENT_ORDER
    assert AGENT_NAMES[agent] == display_name(agent) == AGENT_REGISTRY[agent].display
    assert display_name(f"{agent} (tuned)") == f"{AGENT_REGISTRY[agent].display} (tuned)"


@pytest.mark.parametrize(("command", "listed"), [("train", AGENTS), ("tune", LEARNERS)])
def test_the_commands_help_lists_the_registered_agents(command, listed):
    with initialised():
        cfg = hydra_compose(command, [], return_hydra_config=True)
    text = OmegaConf.select(cfg, "hydra.help.template")  # its ${nfac.agents:...} resolved
    assert f"agent={'|'.join(listed)} " in text
    if command == "train":
        assert f"{'|'.join(SB3_AGENTS)}: SB3's" in text


# --- an engine agent resumes bit for bit ---------------------------------------------------------

# small fits keep each run to seconds: named by setting, so a new agent's are covered too
SMALL = {"actor_epochs": 40, "critic_epochs": 40, "fitted_iterations": 2, "batch_episodes": 2}


def small(agent: str, *overrides: str):
    fields = {f.name for f in dataclasses.fields(AGENT_CONFIGS[agent])}
    caps = [f"agent.{k}={v}" for k, v in SMALL.items() if k in fields]
    cfg = compose(agent, "cartpole", "seed=3", "population=2", "episodes=4", *caps, *overrides)
    return dataclasses.replace(cfg, progress=False)


@pytest.mark.parametrize("agent", ENGINE_AGENTS)
def test_an_engine_agent_killed_and_resumed_from_its_checkpoint_equals_one_go(agent, tmp_path):
    cfg = small(agent)
    plain = dataclasses.asdict(cfg)
    whole = train_into(RunDirectory(tmp_path / "whole", plain), resume(cfg))
    into = RunDirectory(tmp_path / "cut", plain, checkpoints=True)
    first = resume(cfg, path=into.checkpoint)
    saved: list[int] = []

    class Killed(Exception):
        pass

    def kill() -> None:  # the first checkpoint is written, then the process "dies"
        saved.append(int(first.episodes.min()))
        raise Killed

    with pytest.raises(Killed):
        train_into(into, first, every=2, saved=kill)
    assert saved == [2] and into.checkpoint.is_file() and not complete_run(into.path)
    again = resume(cfg, path=into.checkpoint)
    assert int(again.episodes.min()) == 2  # from the checkpoint, not from the start
    cut = train_into(into, again, every=2)
    cols = [c for c in COLUMNS if c not in TIMES]
    pd.testing.assert_frame_equal(cut[cols], whole[cols])
    assert complete_run(into.path) and not into.checkpoint.exists()
    reread = pd.read_parquet(into.path / "results.parquet")
    pd.testing.assert_frame_equal(reread[cols], whole[cols], check_dtype=False)


def test_a_new_entry_appears_in_every_table_the_registry_derives():
    """A copy of CACLA under another name, in a registry built here (not installed)."""

    @dataclasses.dataclass
    class Copy(AGENT_CONFIGS["cacla"]):
        NAME = "copy"
        name: str = "copy"

    entry = Registration(Copy, "Copy", engine=AGENT_REGISTRY["cacla"].engine, reference="x.copy")
    registry = Registry(*AGENT_REGISTRY.values(), entry)
    assert tuple(registry)[-1] == "copy" and registry.of("engine")[-1] == "copy"
    assert registry.learners()[-1] == "copy" and registry.configs()["copy"] is Copy
    assert registry.cost("copy", "acrobot") == 1.0 and entry.space("gym") == "copy-gym"


# --- a world --------------------------------------------------------------------------------------


@pytest.mark.parametrize("world", WORLDS)
def test_a_world_has_its_model_rules_id_yaml_and_analysis_spec(world):
    from analysis.spec import ENVS
    from envs.registration import IDS
    from envs.tasks import TASKS
    from envs.worlds import load_model

    rules = TASKS[world]
    assert rules.name == world and isinstance(rules.lower_is_better, bool)
    assert rules.exploration in EXPLORATIONS
    model = load_model(world)  # envs/mjcf/<world>.xml compiles
    assert model.nu == 1  # one action: every agent acts on it
    assert IDS[world].startswith("nfac/")
    assert yaml.safe_load(conf_file("env", f"{world}.yaml"))["name"] == world
    assert compose("nfac", world).env == EnvConfig(world)
    spec = ENVS[world]  # the analysis's copy (tests/test_analysis_spec.py pins its facts)
    assert spec.name == world and spec.lower_is_better is rules.lower_is_better


def test_the_worlds_files_are_the_registered_worlds():
    from envs.registration import IDS

    mjcf = sorted(p.name.removesuffix(".xml") for p in resources.files("envs").joinpath("mjcf")
                  .iterdir() if p.name.endswith(".xml"))  # fmt: skip
    assert mjcf == sorted(WORLDS) and sorted(IDS) == sorted(WORLDS)
    assert sorted(stems("env")) == sorted(ENV_NAMES)


@pytest.mark.parametrize("command", ["train", "tune"])
def test_the_commands_help_lists_the_worlds(command):
    with initialised():
        cfg = hydra_compose(command, [], return_hydra_config=True)
    assert f"env={'|'.join(ENV_NAMES)} " in OmegaConf.select(cfg, "hydra.help.template")


# --- a measure -----------------------------------------------------------------------------------


def measured_by(measure: str) -> tuple[str, ...]:
    """One world measured by ``measure``: the env= overrides that select it."""
    from envs.gym_tasks import CONVENTIONS

    if measure == STEPS:
        return (WORLDS[0],)
    tasks = [task for task, rules in CONVENTIONS.items() if rules.measure == measure]
    assert tasks, f"no world is measured by {measure!r}: give one in envs/gym_tasks.py"
    return ("gym", f"env.id={tasks[0]}")


@pytest.mark.parametrize("measure", MEASURES)
def test_a_measure_flows_from_a_run_to_the_report_and_the_tuners_score(measure, tmp_path):
    from analysis import load_results
    from analysis.spec import ENVS
    from nfac.tune.objective import score

    world, *task = measured_by(measure)
    cfg = compose("cacla", world, *task, "seed=0", "population=2", "episodes=3")
    cfg = dataclasses.replace(cfg, progress=False)
    facts = cfg.env.facts()
    assert facts["measure"] == measure
    df = train_into(RunDirectory(tmp_path, dataclasses.asdict(cfg)), resume(cfg))
    # the engine's best-so-far follows the measure, in the world's direction
    running = df.groupby("seed").measure
    expected = running.cummin() if facts["lower_is_better"] else running.cummax()
    assert np.allclose(df.best.astype(float), expected.astype(float))
    # the analysis reads it (and recomputes best-so-far from it: load checks they agree);
    # loading makes a task's spec known process-wide (analysis.spec.add_tasks): undone after
    known = dict(ENVS)
    try:
        frame = load_results(tmp_path)
    finally:
        ENVS.clear()
        ENVS.update(known)
    assert len(frame) == 2 * 3 and set(frame.env) == {cfg.env.world.lower()}
    assert np.allclose(np.sort(frame.best.astype(float)), np.sort(df.best.astype(float)))
    # and the tuner scores it
    assert np.isfinite(score(df, facts, 3, cfg.seeds))
