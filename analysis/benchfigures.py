"""The benchmark's figures, PNG and SVG: rliable's aggregates with their intervals, performance
profiles with bands, probabilities of improvement, and sample efficiency against environment
steps and against CPU-seconds. Drawn as :mod:`analysis.figures` draws (matplotlib's object API,
seaborn's styles, each curve its own colour, line style and band hatching)."""

from __future__ import annotations

from pathlib import Path

import matplotlib as mpl
import pandas as pd
import seaborn as sns
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from analysis.efficiency import AXES
from analysis.figures import _RC, _band, _save, _styles
from analysis.scores import FINAL_EPISODES
from analysis.spec import ENVS, curve_order, display_name


def _figure(width: float, height: float, rows: int = 1, cols: int = 1):
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False)


def _pairs(table: pd.DataFrame) -> list[tuple[str, str]]:
    return curve_order(list(table[["agent", "label"]].drop_duplicates().itertuples(False, None)))


def aggregates_figure(table: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """IQM and median of normalised scores per curve, with their 95% intervals."""
    pairs = _pairs(table)
    styles = _styles(pairs)
    with mpl.rc_context(_RC), sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        fig, axes = _figure(9, 1.2 + 0.45 * len(pairs), 1, 2)
        for ax, (metric, name) in zip(axes[0], (("iqm", "IQM"), ("median", "Median")), strict=True):
            for k, pair in enumerate(reversed(pairs)):
                row = table[table["label"] == pair[1]].iloc[0]
                color = styles[pair][0]
                ax.plot(
                    [row[f"{metric}_lo"], row[f"{metric}_hi"]],
                    [k, k],
                    color=color,
                    lw=6,
                    alpha=0.45,
                    solid_capstyle="butt",
                )
                ax.plot([row[metric]], [k], "o", color=color, ms=6)
            ax.set_yticks(range(len(pairs)), [display_name(p[1]) for p in reversed(pairs)])
            ax.axvline(0, color="0.5", lw=0.8, ls=":")
            ax.axvline(1, color="0.5", lw=0.8, ls="--")
            ax.set_title(name)
            ax.set_xlabel("normalised score (0: random, 1: solved)")
        fig.suptitle(
            "Aggregate normalised scores over tasks and runs, 95% stratified-bootstrap CIs"
        )
        return _save(fig, out_dir, "aggregates")


def profiles_figure(profiles: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """Score distributions: the fraction of runs above each normalised score, with bands."""
    pairs = _pairs(profiles)
    styles = _styles(pairs)
    with mpl.rc_context(_RC), sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        fig, axes = _figure(6.5, 4.2)
        ax = axes[0][0]
        for k, pair in enumerate(pairs):
            rows = profiles[profiles["label"] == pair[1]]
            color, dashes, width, hatch = styles[pair]
            ax.fill_between(rows["tau"], rows["lo"], rows["hi"], **_band(color, hatch))
            (line,) = ax.plot(
                rows["tau"],
                rows["fraction"],
                color=color,
                lw=width,
                label=display_name(pair[1]),
                zorder=3 + k,
            )
            line.set_linestyle(dashes)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("normalised score tau (0: random, 1: solved)")
        ax.set_ylabel("fraction of runs with score > tau")
        ax.legend(loc="best")
        fig.suptitle("Performance profiles (score distributions), 95% stratified-bootstrap bands")
        return _save(fig, out_dir, "profiles")


def improvement_figure(table: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """P(first curve > second) for each pair, with its 95% interval; 0.5 is no difference."""
    with mpl.rc_context(_RC), sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        fig, axes = _figure(6.5, 1.2 + 0.32 * len(table))
        ax = axes[0][0]
        names = [
            f"{display_name(a)} > {display_name(b)}" for a, b in zip(table.a, table.b, strict=True)
        ]
        for k, (_, row) in enumerate(table.iloc[::-1].iterrows()):
            ax.plot(
                [row["lo"], row["hi"]],
                [k, k],
                color="tab:blue",
                lw=6,
                alpha=0.45,
                solid_capstyle="butt",
            )
            ax.plot([row["p"]], [k], "o", color="tab:blue", ms=5)
        ax.set_yticks(range(len(names)), names[::-1])
        ax.axvline(0.5, color="0.4", lw=0.8, ls="--")
        ax.set_xlim(-0.02, 1.02)
        ax.set_xlabel("P(X > Y): a random run of X scores above a random run of Y")
        fig.suptitle("Probability of improvement, averaged over tasks, 95% CIs")
        return _save(fig, out_dir, "improvement")


def efficiency_figure(steps: pd.DataFrame, cpu: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """One row per task: the score so far (median and quartiles over runs) against environment
    steps (left) and against CPU-seconds per run (right, logarithmic)."""
    envs = list(dict.fromkeys(steps["env"]))
    pairs = curve_order(
        list(pd.concat([steps, cpu])[["agent", "label"]].drop_duplicates().itertuples(False, None))
    )
    styles = _styles(pairs)
    with mpl.rc_context(_RC), sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        fig, axes = _figure(11, 3.4 * len(envs), len(envs), 2)
        for row, env in zip(axes, envs, strict=True):
            spec = ENVS.get(env)
            title = spec.display if spec is not None else env
            for ax, (axis, data) in zip(row, (("steps", steps), ("cpu", cpu)), strict=True):
                _efficiency_panel(ax, data[data["env"] == env], styles)
                ax.set_title(f"{title}: score against {AXES[axis]}")
                ax.set_xlabel(AXES[axis])
                ax.set_ylabel(f"score so far (mean of the last {FINAL_EPISODES} returns)")
                if axis == "cpu":
                    ax.set_xscale("log")
        fig.suptitle("Sample efficiency and cost: median and quartiles over runs")
        return _save(fig, out_dir, "efficiency")


def _efficiency_panel(ax: Axes, rows: pd.DataFrame, styles: dict) -> None:
    if rows.empty:
        ax.text(0.5, 0.5, "no CPU times in these results", transform=ax.transAxes, ha="center")
        return
    for k, pair in enumerate(_pairs(rows)):
        curve = rows[rows["label"] == pair[1]]
        color, dashes, width, hatch = styles[pair]
        ax.fill_between(curve["x"], curve["q25"], curve["q75"], **_band(color, hatch))
        (line,) = ax.plot(
            curve["x"],
            curve["median"],
            color=color,
            lw=width,
            zorder=3 + k,
            marker="o" if len(curve) < 3 else None,  # a point or two: no line to see
            label=f"{display_name(pair[1])} (n={int(curve['runs'].iloc[0])})",
        )
        line.set_linestyle(dashes)
    ax.legend(loc="best", fontsize=7)
