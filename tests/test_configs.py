"""Config composition: every agent x world x preset composes and validates, and Python's
``nfac.config.compose`` gives exactly what the ``nfac-train`` command line composes."""

import dataclasses
import subprocess
import sys

import pytest
import yaml

from nfac.config import AGENTS, PRESETS, WORLDS, compose, from_dict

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
        periods = {a: compose(a, world, f"preset={preset}").agent.decision_each for a in AGENTS}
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
    cli = from_dict(plain)
    assert dataclasses.asdict(cli) == dataclasses.asdict(compose(agent, world, *overrides))
