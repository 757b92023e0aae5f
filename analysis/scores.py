"""Each run's score on a task, and how scores are normalised for the aggregates: in this one place.

**Score.** A run's score is the mean of its world's measure (a task's episode return) over its
last ``FINAL_EPISODES`` learning episodes (all of them if it has fewer): what the policy earns
at the end of its budget, while it still explores, for every agent alike. It is not the
zoo's evaluation return (greedy episodes after training), which this platform does not run.

**Normalisation.** Per task, ``(score - random) / (solved - random)``: 0 is the uniform random
agent's expected return, 1 the task's solved score (``REFERENCES``). One formula serves both
directions: on a task where lower is better ``solved`` lies below ``random``, and better scores
still normalise higher. A task without a reference here is left out of the aggregates, and the
report says so. The random returns were measured with this platform's random agent (uniform
actions over the task's bounds), 100 seeds x 10 episodes each (seeds 0-99); the solved scores
are Gymnasium's ``reward_threshold`` where the task has one (tests/test_analysis_scores.py
holds them to envs/gym_tasks.py), otherwise the stated reference named in ``source``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from analysis.load import RUN
from analysis.spec import ENVS

FINAL_EPISODES = 10  # a run's score: the mean measure of its last this many episodes


@dataclass(frozen=True)
class Reference:
    """A task's normalisation: ``random`` scores 0, ``solved`` scores 1."""

    random: float
    solved: float
    source: str  # where `solved` comes from

    def normalise(self, score: np.ndarray | float) -> np.ndarray:
        return (np.asarray(score, dtype=float) - self.random) / (self.solved - self.random)


# keys: the results' env names (analysis.spec: lower-case task ids)
REFERENCES: dict[str, Reference] = {
    "pendulum-v1": Reference(
        random=-1229.4,
        solved=-150.0,
        source="no Gymnasium threshold; about what rl-baselines3-zoo's SAC and TD3 reach "
        "(-157 and -152 after 20k steps, its benchmark.md)",
    ),
    "mountaincarcontinuous-v0": Reference(
        random=-33.2, solved=90.0, source="Gymnasium's reward_threshold"
    ),
    "invertedpendulum-v5": Reference(
        random=5.0, solved=950.0, source="Gymnasium's reward_threshold"
    ),
    "inverteddoublependulum-v5": Reference(
        random=47.6, solved=9100.0, source="Gymnasium's reward_threshold"
    ),
}


def run_scores(frame: pd.DataFrame) -> pd.DataFrame:
    """One row per run: ``env, agent, label, seed, episodes, score`` (the mean measure of its
    last ``FINAL_EPISODES`` episodes) and ``normalised`` (NaN on a task without a reference)."""
    rows = []
    for env, part in frame.groupby("env", sort=False):
        spec = ENVS.get(str(env))
        column = spec.measure if spec is not None and spec.measure in part else "steps"
        ordered = part.sort_values(RUN + ["episode"])
        last = ordered.groupby(RUN, sort=True).tail(FINAL_EPISODES)
        runs = last.groupby(RUN, sort=True).agg(episodes=("episode", "max"), score=(column, "mean"))
        reference = REFERENCES.get(str(env))
        runs["normalised"] = (
            reference.normalise(runs["score"].to_numpy()) if reference is not None else np.nan
        )
        rows.append(runs.reset_index())
    columns = [*RUN, "episodes", "score", "normalised"]
    return pd.concat(rows, ignore_index=True)[columns] if rows else pd.DataFrame(columns=columns)


def reference_table(envs) -> pd.DataFrame:
    """The references of the tasks among ``envs``, as the report shows them."""
    rows = [
        (ENVS[e].display if e in ENVS else e, r.random, r.solved, r.source)
        for e in dict.fromkeys(envs)
        if (r := REFERENCES.get(e)) is not None
    ]
    return pd.DataFrame(rows, columns=["task", "random (0)", "solved (1)", "solved score from"])
