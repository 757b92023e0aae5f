"""The paper's key numbers (Zimmer et al. 2016, section 4), recomputed from our runs.

Exact definitions (the report prints them too). "Runs present at e" are the runs that have an
episode e; quantiles interpolate linearly between order statistics (numpy's default).

1. Acrobot, 75% at the goal: the first episode e at which at least 75% of the runs present at e
   have reached the goal at some episode <= e (their best-so-far is below 500).
   Paper: NFAC 151, CACLA 544.
2. Acrobot, 75th percentile at episode 1000: the 75th percentile over the runs present at episode
   1000 of their best-so-far steps to the goal. Paper: NFAC 313, CACLA 453.
3. Cartpole, 25% hold 500 steps: the first episode e at which at least 25% of the runs present at e
   have held the pole 500 steps at some episode <= e. Paper: NFAC 623, CACLA 1419.
4. Cartpole, medians meet: the first episode e such that the NFAC and CACLA medians over runs of
   best-so-far are equal at e and at every later episode up to the last episode both have.
   Paper: "converge after 2200 episodes".

The claims are the paper's, about its two worlds; the numbers of the worlds (the 500-step
horizon) come from :mod:`analysis.spec`.

A value that is not reached (the criterion never holds, the data is too short, a 75th percentile
still at the 500-step limit) is text, never a number; the note then gives the value at the last
available episode, labelled as such.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from analysis.curves import curve_pairs, success_curves
from analysis.load import CURVE
from analysis.spec import HORIZON, curve_order, display_name
from analysis.tables import agent_pairs


@dataclass(frozen=True)
class Claim:
    key: str
    env: str
    text: str  # the paper's claim
    definition: str  # exactly what is computed
    paper: dict[str, str]  # agent -> the paper's value


CLAIMS = (
    Claim(
        "acrobot_goal_75",
        "acrobot",
        "Acrobot: first episode at which 75% of runs have reached the goal",
        "first episode e at which >= 75% of the runs present at e have reached the goal at some "
        f"episode <= e (best-so-far < {HORIZON})",
        {"nfac": "151", "cacla": "544"},
    ),
    Claim(
        "acrobot_q75_1000",
        "acrobot",
        "Acrobot: 75th percentile of best steps to the goal after 1000 episodes",
        "75th percentile (linear interpolation) over the runs present at episode 1000 of their "
        f"best-so-far steps to the goal; 'not reached' while it is still {HORIZON}",
        {"nfac": "313", "cacla": "453"},
    ),
    Claim(
        "cartpole_hold_25",
        "cartpole",
        f"Cartpole: first episode at which 25% of runs hold the pole {HORIZON} steps",
        f"first episode e at which >= 25% of the runs present at e have held the pole {HORIZON} "
        "steps at some episode <= e",
        {"nfac": "623", "cacla": "1419"},
    ),
    Claim(
        "cartpole_medians_meet",
        "cartpole",
        "Cartpole: the NFAC and CACLA medians converge after",
        "first episode e from which the NFAC and CACLA medians over runs of best-so-far are equal "
        "at every episode up to the last episode both have",
        {"nfac vs cacla": "about 2200"},
    ),
)


@dataclass(frozen=True)
class KeyNumber:
    claim: Claim
    curve: str  # display name: "NFAC", "CACLA (variant)", "NFAC vs CACLA"
    paper: str
    value: float | None  # None when not reached or not available
    text: str  # what the table shows: the number, "not reached (...)", "n/a (...)"
    note: str  # n behind the value, or the value at the last available episode
    runs: str = "0"  # the runs behind it (the paper's: 150 per curve), "25 vs 25" for a pair


PAPER_RUNS = 150  # runs per curve behind the paper's numbers and Figure 2


# --- small pure helpers ------------------------------------------------------------------------


def first_episode_at_fraction(success: pd.DataFrame, fraction: float) -> int | None:
    """First episode whose share of runs at the goal so far is >= `fraction` (None: never).

    `success` is one curve of :func:`analysis.curves.success_curves`. 0.25 and 0.75 are exact in
    binary floating point, so ``successes >= fraction * n`` has no rounding surprise at equality.
    """
    hit = success[success["successes"] >= fraction * success["n"]]
    return int(hit["episode"].min()) if not hit.empty else None


def medians_meet(a: pd.DataFrame, b: pd.DataFrame) -> int | None:
    """First episode from which two median curves are equal up to their last common episode."""
    both = (
        a[["episode", "median"]]
        .merge(b[["episode", "median"]], on="episode")
        .sort_values("episode")
    )
    equal = (both["median_x"] == both["median_y"]).to_numpy()
    if both.empty or not equal[-1]:
        return None
    unequal = np.flatnonzero(~equal)
    start = unequal[-1] + 1 if unequal.size else 0
    return int(both["episode"].iloc[start])


# --- the table ---------------------------------------------------------------------------------


def key_numbers(frame: pd.DataFrame) -> list[KeyNumber]:
    """All key numbers for the environments present in `frame`, paper values alongside."""
    # Split once: filtering millions of rows by string per claim and curve is the slow part.
    by_env = dict(tuple(frame.groupby("env")))
    runs_of = dict(tuple(frame.groupby(CURVE)))
    success_of = dict(tuple(success_curves(frame).groupby(CURVE)))
    out: list[KeyNumber] = []
    for claim in CLAIMS:
        if claim.env not in by_env:
            continue
        if claim.key == "cartpole_medians_meet":
            out += _meets(claim, by_env[claim.env])
            continue
        for agent, label in _pairs(by_env[claim.env]):
            key = (claim.env, agent, label)
            name = display_name(label)
            paper = claim.paper.get(agent, "—")  # the paper's, beside each variant of the agent
            if key not in runs_of:
                out.append(KeyNumber(claim, name, paper, None, "no runs", ""))
                continue
            if claim.key == "acrobot_q75_1000":
                number = _quantile_at(claim, name, paper, runs_of[key], episode=1000, q=0.75)
            else:
                fraction = 0.75 if claim.key == "acrobot_goal_75" else 0.25
                number = _first_fraction(claim, name, paper, success_of[key], fraction)
            out.append(replace(number, runs=str(runs_of[key]["seed"].nunique())))
    return out


COLUMNS = ["claim", "curve", f"runs (paper: {PAPER_RUNS})", "paper", "ours", "note"]


def key_numbers_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Key numbers as a frame: claim, curve, runs, paper, ours, note."""
    rows = [(k.claim.text, k.curve, k.runs, k.paper, k.text, k.note) for k in key_numbers(frame)]
    return pd.DataFrame(rows, columns=COLUMNS)


def _pairs(rows: pd.DataFrame) -> list[tuple[str, str]]:
    """The curves of one world; NFAC and CACLA appear even without runs (as 'no runs')."""
    present = curve_pairs(rows)
    agents = {agent for agent, _ in present}
    return curve_order(present + [(a, a) for a in ("nfac", "cacla") if a not in agents])


def _share(row: pd.Series) -> str:
    return f"{int(row['successes'])}/{int(row['n'])} runs ({row['successes'] / row['n']:.0%})"


def _first_fraction(
    claim: Claim, name: str, paper: str, curve: pd.DataFrame, fraction: float
) -> KeyNumber:
    episode = first_episode_at_fraction(curve, fraction)
    last = curve.iloc[-1]
    if episode is None:
        note = f"at the last available episode ({last['episode']}): {_share(last)}"
        text = f"not reached (data ends at episode {last['episode']})"
        return KeyNumber(claim, name, paper, None, text, note)
    at = curve[curve["episode"] == episode].iloc[0]
    return KeyNumber(claim, name, paper, float(episode), str(episode), f"{_share(at)} at goal")


def _quantile_at(
    claim: Claim, name: str, paper: str, runs: pd.DataFrame, episode: int, q: float
) -> KeyNumber:
    total = runs.groupby(["seed"]).ngroups
    last = int(runs["episode"].max())
    at = episode if last >= episode else last
    values = runs.loc[runs["episode"] == at, "best"].to_numpy()
    value = float(np.quantile(values, q))
    over = f"over {values.size} of {total} runs" if values.size < total else f"over {total} runs"
    if at != episode:
        note = f"at the last available episode ({last}): {value:g} {over}"
        return KeyNumber(claim, name, paper, None, f"n/a (data ends at episode {last})", note)
    if value >= HORIZON:  # the quantile run has not reached the goal yet
        note = f"the 75th percentile is at the {HORIZON}-step limit {over}"
        return KeyNumber(claim, name, paper, None, "not reached", note)
    return KeyNumber(claim, name, paper, value, f"{value:g}", over)


def _meets(claim: Claim, rows: pd.DataFrame) -> list[KeyNumber]:
    """The medians-meet number of each NFAC and CACLA pair (one per variant where both agents
    have the same variants, :func:`analysis.tables.agent_pairs`)."""
    paper = claim.paper["nfac vs cacla"]
    pairs = agent_pairs(rows)
    if not pairs:
        return [
            KeyNumber(claim, "NFAC vs CACLA", paper, None, "n/a (needs NFAC and CACLA runs)", "")
        ]
    medians = rows.groupby(CURVE + ["episode"])["best"].median().rename("median").reset_index()
    out = []
    for (_, la), (_, lb) in pairs:
        name = f"{display_name(la)} vs {display_name(lb)}"
        a, b = (medians[medians["label"] == label] for label in (la, lb))
        runs = " vs ".join(str(rows.loc[rows["label"] == x, "seed"].nunique()) for x in (la, lb))
        out.append(replace(_meet(claim, name, paper, a, b), runs=runs))
    return out


def _meet(claim: Claim, name: str, paper: str, a: pd.DataFrame, b: pd.DataFrame) -> KeyNumber:
    common = a.merge(b, on="episode")
    last = common.iloc[-1]
    episode = medians_meet(a, b)
    if episode is None:
        note = (
            f"at the last common episode ({last['episode']}): "
            f"NFAC {last['median_x']:g}, CACLA {last['median_y']:g}"
        )
        text = f"not reached (data ends at episode {last['episode']})"
        return KeyNumber(claim, name, paper, None, text, note)
    note = f"both medians {last['median_x']:g} from episode {episode} to {last['episode']}"
    return KeyNumber(claim, name, paper, float(episode), str(episode), note)
