"""What the analysis knows about each world and agent: direction of "better", paper axes, names.

The analysis reads only the results store and never imports the engine or the worlds, so it keeps
its own copy of the world facts it needs, here and nowhere else in the package: the other modules
(and the report's prose, in analysis/sections.py) take them from this file. The agents' order and
names come from their registrations (``nfac.config``, the settings floor the analysis may read).
tests/test_analysis_spec.py pins this copy to envs/tasks.py. The paper's claims in
analysis/keynumbers.py name the paper's two worlds by design; their numbers come from here too.
"""

from __future__ import annotations

from dataclasses import dataclass

from nfac.config import AGENT_REGISTRY, AGENTS

HORIZON = 500  # episode length cap in both worlds (envs/tasks.py: MAX_STEPS)


@dataclass(frozen=True)
class EnvSpec:
    name: str  # as in the results' `env` column
    display: str  # the world's name in figures and prose
    lower_is_better: bool  # Acrobot: steps to the goal; Cartpole: steps the pole stayed up
    paper_episodes: int  # x-axis extent of the paper's Figure 2 panel (0: not a paper world)
    ylabel: str
    goal_text: str  # what "goal" means, for success-rate captions
    measure: str = "steps"  # the column best-so-far follows: steps, or a task's return

    @property
    def title(self) -> str:
        """Figure 2's panel title: the name and the direction of better."""
        return f"{self.display} ({'lower' if self.lower_is_better else 'higher'} is better)"


WORLD_SPECS: dict[str, EnvSpec] = {  # the engine's own worlds, fixed
    "acrobot": EnvSpec(
        name="acrobot",
        display="Acrobot",
        lower_is_better=True,
        paper_episodes=1000,
        ylabel="best steps to reach the goal",
        goal_text="reached the goal",
    ),
    "cartpole": EnvSpec(
        name="cartpole",
        display="Cartpole",
        lower_is_better=False,
        paper_episodes=3000,
        ylabel="best steps the goal is preserved",
        goal_text=f"held the pole {HORIZON} steps",
    ),
}

# Every world the analysis knows: the engine's, then the Gymnasium tasks that loaded manifests
# record (add_tasks), so ENVS grows within a process while WORLD_SPECS never changes.
ENVS: dict[str, EnvSpec] = dict(WORLD_SPECS)


def task_spec(facts: dict) -> EnvSpec:
    """A Gymnasium task's spec from the facts its manifest records (``worlds``: measure,
    direction, solved threshold), so that the analysis reads it without Gymnasium."""
    threshold = facts.get("threshold")
    goal = (
        f"reached the solved return {threshold:g}"
        if threshold is not None
        else "reached a solved return (none is conventional for it)"
    )
    return EnvSpec(
        name=str(facts["name"]).strip().lower(),
        display=str(facts["name"]),
        lower_is_better=bool(facts.get("lower_is_better", False)),
        paper_episodes=0,
        ylabel="best-so-far episode return",
        goal_text=goal,
        measure="measure",
    )


def add_tasks(facts: dict[str, dict]) -> None:
    """Make the Gymnasium tasks a manifest records (``worlds``) known to the analysis; the
    paper's worlds keep the specs above."""
    for item in facts.values():
        if isinstance(item, dict) and item.get("measure") == "return" and "name" in item:
            spec = task_spec(item)
            ENVS.setdefault(spec.name, spec)


def worlds_in(envs) -> list[EnvSpec]:
    """The worlds among `envs` (names, e.g. a frame's ``env`` column), in the paper's order."""
    present = set(envs)
    return [spec for spec in ENVS.values() if spec.name in present]


# Curves are ordered the same way in every figure and table: the agents' registration order, and
# each agent's name for humans is its registration's (nfac/config/settings.py, AGENT_REGISTRY).
AGENT_ORDER = AGENTS
AGENT_NAMES = {name: entry.display for name, entry in AGENT_REGISTRY.items()}


# Stable-Baselines3's agents train their seeds one after another, each timing itself from its
# start (``cpu_time`` is that seed's); the engine's agents share their population's process, and
# its clock (``cpu_time`` is all the population's seeds' together)
OWN_CLOCK = ("ppo", "sac", "td3")


def display_name(label: str) -> str:
    """Curve name for humans: the paper's spelling for the three agents, also before a variant
    (``"nfac (tuned)"`` -> ``"NFAC (tuned)"``), the label otherwise."""
    agent, sep, variant = label.partition(" (")
    return f"{AGENT_NAMES.get(agent, agent)}{sep}{variant}" if agent in AGENT_NAMES else label


def curve_order(labels: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """Sort (agent, label) pairs: NFAC, CACLA, random first, then anything else by name."""

    def key(pair: tuple[str, str]) -> tuple[int, str, str]:
        agent, label = pair
        rank = AGENT_ORDER.index(agent) if agent in AGENT_ORDER else len(AGENT_ORDER)
        return rank, agent, label

    return sorted(labels, key=key)
