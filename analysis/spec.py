"""What the analysis knows about each world and agent: direction of "better", paper axes, names.

This is the only place that encodes task knowledge; the rest of the package reads it from here.
"""

from __future__ import annotations

from dataclasses import dataclass

HORIZON = 500  # episode length cap in both worlds (README: the worlds)


@dataclass(frozen=True)
class EnvSpec:
    name: str
    title: str
    lower_is_better: bool  # Acrobot: steps to the goal; Cartpole: steps the pole stayed up
    paper_episodes: int  # x-axis extent of the paper's Figure 2 panel
    ylabel: str
    goal_text: str  # what "goal" means, for success-rate captions


ENVS: dict[str, EnvSpec] = {
    "acrobot": EnvSpec(
        name="acrobot",
        title="Acrobot (lower is better)",
        lower_is_better=True,
        paper_episodes=1000,
        ylabel="best steps to reach the goal",
        goal_text="reached the goal",
    ),
    "cartpole": EnvSpec(
        name="cartpole",
        title="Cartpole (higher is better)",
        lower_is_better=False,
        paper_episodes=3000,
        ylabel="best steps the goal is preserved",
        goal_text="held the pole 500 steps",
    ),
}

# Curves are ordered the same way in every figure and table.
AGENT_ORDER = ("nfac", "cacla", "random")
AGENT_NAMES = {"nfac": "NFAC", "cacla": "CACLA", "random": "Random"}


def display_name(label: str) -> str:
    """Curve name for humans: the paper's spelling for the three agents, the label otherwise."""
    return AGENT_NAMES.get(label, label)


def curve_order(labels: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """Sort (agent, label) pairs: NFAC, CACLA, random first, then anything else by name."""

    def key(pair: tuple[str, str]) -> tuple[int, str, str]:
        agent, label = pair
        rank = AGENT_ORDER.index(agent) if agent in AGENT_ORDER else len(AGENT_ORDER)
        return rank, agent, label

    return sorted(labels, key=key)
