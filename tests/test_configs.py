"""Config composition: every agent x world x preset composes and validates, and Python's
``nfac.config.compose`` gives exactly what the ``nfac-train`` command line composes."""

import dataclasses
import importlib
import re
import subprocess
import sys
from importlib import resources

import pytest
import yaml

import envs
from envs.tasks import TASKS
from nfac.config import (
    AGENT_CONFIGS,
    AGENTS,
    ENGINE_AGENTS,
    PRESETS,
    SB3_AGENTS,
    WORLDS,
    ConfigError,
    EnvConfig,
    compose,
    from_dict,
)
from nfac.config.composing import compose_command
from nfac.engine.agents import AGENT_CLASSES

TRAIN = [sys.executable, "-c", "from nfac.cli.train import main; main()"]


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("agent", AGENTS)
def test_every_agent_world_and_preset_composes_and_validates(agent, world, preset):
    cfg = compose(agent, world, f"preset={preset}")
    assert (cfg.agent.name, cfg.env.name, cfg.preset) == (agent, world, preset)


@pytest.mark.parametrize("world", WORLDS)
def test_the_random_agent_shares_the_learning_agents_control_period(world):
    for preset in PRESETS:
        periods = {
            a: compose(a, world, f"preset={preset}").agent.decision_each for a in ENGINE_AGENTS
        }
        assert len(set(periods.values())) == 1, (preset, periods)


def test_the_cli_line_overrides_the_preset():
    cfg = compose("nfac", "acrobot", "preset=original", "agent.rprop=irprop-")
    assert cfg.agent.rprop == "irprop-" and cfg.agent.error_function == "tanh"


@pytest.mark.parametrize(
    "args",
    [
        ("nfac", "cartpole", "preset=original"),
        ("cacla", "acrobot", "preset=original", "agent.gamma=0.95"),
        ("random", "acrobot"),
        ("sac", "gym", "env.id=Pendulum-v1", "agent.tau=0.02"),
    ],
)
def test_python_compose_equals_the_command_line_field_by_field(args):
    agent, world, *overrides = args
    proc = subprocess.run(
        [*TRAIN, "--cfg", "job", f"agent={agent}", f"env={world}", *overrides],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    plain = yaml.safe_load(proc.stdout)
    assert plain.pop("tuned") is None  # no tuned file named: nothing to merge
    assert plain.pop("tuned_anyway") is False
    cli = from_dict(plain)
    assert dataclasses.asdict(cli) == dataclasses.asdict(compose(agent, world, *overrides))


@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("agent", AGENTS)
def test_the_config_classes_hold_the_defaults_the_command_line_composes(agent, world):
    """One source of defaults: ``conf/agent/`` only names its schema, so the command line's agent
    is the config class's defaults plus the per-world file, and its world is ``EnvConfig``'s."""
    per_world = resources.files("conf").joinpath("per_world", f"{agent}-{world}.yaml")
    values = yaml.safe_load(per_world.read_text()) if per_world.is_file() else {}
    cfg = compose(agent, world)
    want = AGENT_CONFIGS[agent](**values)
    if agent in SB3_AGENTS:  # its unset settings: the zoo's for the world, else SB3's defaults
        want = want.resolved(world)
    assert cfg.agent == want
    assert cfg.env == EnvConfig(world)


def test_each_agent_carries_only_its_own_settings():
    """A CACLA run's manifest holds no NFAC setting, and the random agent's only its period."""
    nfac, cacla = (compose(a, "cartpole").agent for a in ("nfac", "cacla"))
    assert not hasattr(cacla, "critic_epochs") and not hasattr(nfac, "alpha_actor")
    assert dataclasses.asdict(compose("random", "cartpole").agent) == {
        "name": "random",
        "decision_each": 1,
    }
    assert compose("cacla", "acrobot").agent.epsilon == 0.1  # CACLA's own, not NFAC's 0.05


def test_the_registries_agree():
    """Agent and world names exist once per layer, pinned here: the config's, the engine's and
    the worlds' (an agent's whole checklist: tests/test_extending.py)."""
    assert tuple(AGENT_CLASSES) == ENGINE_AGENTS
    assert (*ENGINE_AGENTS, *SB3_AGENTS) == AGENTS
    assert tuple(envs.WORLDS) == WORLDS
    for world in WORLDS:
        assert EnvConfig(world).exploration == TASKS[world].exploration


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("agent.gama=3", "unknown setting agent.gama; known: actor_epochs"),
        ("agent.gamma=abc", "invalid agent.gamma='abc': must be a number"),
        ("agent.actor_hidden=2.5", "invalid agent.actor_hidden=2.5: must be an integer"),
    ],
)
def test_composition_checks_keys_and_types_against_the_config_classes(override, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        compose("nfac", "acrobot", override)
    with pytest.raises(ConfigError, match="unknown setting agent.variance"):
        compose("nfac", "acrobot", "agent.variance=true")  # a CACLA setting on NFAC


@pytest.mark.parametrize(
    ("command", "override", "message"),
    [
        ("train", "seed=abc", "invalid seed='abc': must be an integer"),
        ("train", "tuned=[1]", "invalid tuned=[1]: must be a string or null"),
        ("campaign", "workers=abc", "invalid workers='abc': must be an integer or null"),
        ("campaign", "fresh=maybe", "invalid fresh='maybe': must be true or false"),
        ("tune", "trials=abc", "invalid trials='abc': must be an integer"),
        ("tune", "triasl=3", "unknown setting triasl; known: agent, baseline"),
        ("tune", "sampler.seed=x", "invalid sampler.seed='x': must be an integer or null"),
    ],
)
def test_every_command_config_is_typed_by_its_schema(command, override, message):
    """The commands' roots (conf/train.yaml, campaign.yaml, tune.yaml) extend schemas built from
    the config classes: a bad key or type is refused while composing, in one line. Each command
    registers its root when imported (train's is the settings floor's own)."""
    importlib.import_module(f"nfac.cli.{command}")
    with pytest.raises(ConfigError, match=re.escape(message)):
        compose_command(command, [override])
    assert compose_command(command, [])  # and the shipped configs compose
