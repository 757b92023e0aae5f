"""The report's sections beyond the paper, for the Gymnasium tasks: rliable's aggregates of
normalised scores, and sample efficiency against steps and CPU-seconds. Like
:mod:`analysis.sections`, they turn tables already computed into document blocks."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.document import Block, Image, Section, Table, Text
from analysis.formatting import fmt
from analysis.scores import FINAL_EPISODES
from analysis.spec import ENVS, display_name


def _interval(value: float, lo: float, hi: float) -> str:
    return f"{fmt(value, '.2f')} [{fmt(lo, '.2f')}, {fmt(hi, '.2f')}]"


def _task(env: str) -> str:
    return ENVS[env].display if env in ENVS else env


def aggregates_section(
    tables: dict[str, pd.DataFrame],
    figures: dict[str, Path],
    left_out: list[str],
    n_resamples: int,
    seed: int,
) -> Section:
    """Scores per task, then IQM and median over tasks, performance profiles and the
    probabilities of improvement, each with its intervals."""
    tasks, refs = tables["task_scores"], tables["references"]
    blocks: list[Block] = [
        Text(
            f"Each run's score is the mean measure (the episode return) of its last "
            f"{FINAL_EPISODES} learning episodes, normalised per task as (score - random) / "
            "(solved - random): 0 is the uniform random agent's expected return, 1 the task's "
            "solved score (the table below; analysis/scores.py). Aggregates follow rliable "
            "(Agarwal et al. 2021): the interquartile mean (the 25% trimmed mean of all runs' "
            "scores pooled over tasks), the median of the tasks' mean scores, the score "
            "distribution (the fraction of runs scoring above tau) and the probability of "
            "improvement P(X > Y) (per task the Mann-Whitney U over n m, averaged over tasks). "
            "Intervals are 95% percentile intervals of a stratified bootstrap (runs resampled "
            f"within each task; {n_resamples} resamples, seed {seed})."
        ),
        Table(refs),
    ]
    if left_out:
        blocks.append(
            Text(
                f"Left out of the aggregates (no reference score in analysis/scores.py): "
                f"{', '.join(left_out)}."
            )
        )
    blocks.append(
        Table(
            pd.DataFrame(
                {
                    "task": tasks["env"].map(_task),
                    "curve": tasks["label"].map(display_name),
                    "runs": tasks["runs"],
                    "score median (quartiles)": [
                        f"{fmt(m, '.4g')} ({fmt(a, '.4g')} to {fmt(b, '.4g')})"
                        for m, a, b in zip(
                            tasks["score_median"],
                            tasks["score_q25"],
                            tasks["score_q75"],
                            strict=True,
                        )
                    ],
                    "normalised median": tasks["normalised_median"].map(lambda v: fmt(v, ".2f")),
                }
            )
        )
    )
    agg = tables["aggregates"]
    if agg.empty:
        blocks.append(Text("No run is on a task with a reference: nothing to aggregate."))
        return Section("Beyond the paper: aggregates over tasks (rliable)", blocks)
    blocks += [
        Image(figures["aggregates"], "IQM and median of normalised scores, 95% CIs."),
        Table(
            pd.DataFrame(
                {
                    "curve": agg["label"].map(display_name),
                    "tasks": agg["tasks"],
                    "runs": agg["runs"],
                    "IQM [95% CI]": [
                        _interval(*v)
                        for v in zip(agg["iqm"], agg["iqm_lo"], agg["iqm_hi"], strict=True)
                    ],
                    "median [95% CI]": [
                        _interval(*v)
                        for v in zip(agg["median"], agg["median_lo"], agg["median_hi"], strict=True)
                    ],
                }
            )
        ),
        Image(
            figures["profiles"],
            "Performance profiles: the fraction of runs above each normalised score, 95% bands.",
        ),
    ]
    poi = tables["improvement"]
    if not poi.empty:
        blocks += [
            Image(figures["improvement"], "Probability of improvement, 95% CIs."),
            Text(
                "P(X > Y) over the tasks both ran: 0.5 is no difference; P(Y > X) is one minus "
                "it, with the interval mirrored."
            ),
            Table(
                pd.DataFrame(
                    {
                        "X": poi["a"].map(display_name),
                        "Y": poi["b"].map(display_name),
                        "tasks": poi["tasks"],
                        "P(X > Y) [95% CI]": [
                            _interval(*v) for v in zip(poi["p"], poi["lo"], poi["hi"], strict=True)
                        ],
                    }
                )
            ),
        ]
    return Section("Beyond the paper: aggregates over tasks (rliable)", blocks)


def efficiency_section(png: Path) -> Section:
    return Section(
        "Sample efficiency and cost",
        [
            Image(png, "Score so far against environment steps and against CPU-seconds."),
            Text(
                f"At each point a run's score so far: the mean measure of its last "
                f"{FINAL_EPISODES} episodes ended by then (its final score at its end); median "
                "and quartiles over the runs present, drawn where at least half of a curve's "
                "runs are. Left: against the environment steps the run has taken. Right: "
                "against the CPU-seconds it has cost, logarithmic: a Stable-Baselines3 seed's "
                "own clock; the engine's seeds train together in one process, and each is "
                "given an even share of its CPU time (analysis/efficiency.py)."
            ),
        ],
    )
