"""Figure 2 of the paper, recreated, and the success-rate figure; PNG and SVG.

Figures are built on matplotlib's object API with the Agg canvas (no pyplot, no GUI backend, no
global state) inside seaborn's style contexts, so importing this module changes nothing for the
caller.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import matplotlib as mpl
import pandas as pd
import seaborn as sns
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from analysis.curves import curve_pairs
from analysis.spec import ENVS, HORIZON, EnvSpec, display_name

_PALETTE = sns.color_palette("deep", 10)
_AGENT_COLOR = {"nfac": _PALETTE[0], "cacla": _PALETTE[3], "random": _PALETTE[7]}
_SPARE = [_PALETTE[i] for i in (1, 2, 4, 5, 6, 8, 9)]
_RC = {"svg.hashsalt": "nfac-report"}  # reproducible SVG element ids


def x_limit(last_episode: int, spec: EnvSpec) -> int:
    """The paper's axis when the data reaches it, the data's range when it is shorter."""
    return spec.paper_episodes if last_episode >= spec.paper_episodes else last_episode


def curve_colors(pairs: list[tuple[str, str]]) -> dict[tuple[str, str], tuple]:
    """NFAC blue, CACLA red, random grey; variants take the remaining palette colours."""
    spare = iter(_SPARE * (1 + len(pairs) // len(_SPARE)))
    colors = {}
    for agent, label in pairs:
        plain = label == agent and agent in _AGENT_COLOR
        colors[agent, label] = _AGENT_COLOR[agent] if plain else next(spare)
    return colors


def figure2(curves: pd.DataFrame, out_dir: str | Path, stem: str = "figure2") -> list[Path]:
    """Median (line) and quartiles (band) over runs of best-so-far steps, one panel per world.

    `curves` is :func:`analysis.curves.quantile_curves` output. Returns the PNG and SVG paths.
    """

    def draw(ax: Axes, rows: pd.DataFrame, spec: EnvSpec, color: tuple, name: str) -> None:
        ax.fill_between(rows["episode"], rows["q25"], rows["q75"], color=color, alpha=0.25, lw=0)
        ax.plot(rows["episode"], rows["median"], color=color, lw=1.5, label=name)
        ax.set_ylim(0, HORIZON * 1.03)
        ax.set_ylabel(spec.ylabel)

    title = "Median and quartiles over runs of the best registered performance"
    return _save(_panels(curves, draw, title), out_dir, stem)


def success_figure(
    success: pd.DataFrame, out_dir: str | Path, stem: str = "success_rate"
) -> list[Path]:
    """Fraction of runs at the goal so far (line) with 95% Wilson intervals (band).

    `success` is :func:`analysis.curves.success_curves` output. Returns the PNG and SVG paths.
    """

    def draw(ax: Axes, rows: pd.DataFrame, spec: EnvSpec, color: tuple, name: str) -> None:
        ax.fill_between(rows["episode"], rows["lo"], rows["hi"], color=color, alpha=0.2, lw=0)
        ax.plot(rows["episode"], rows["rate"], color=color, lw=1.5, label=name)
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel(f"fraction of runs that {spec.goal_text} so far")

    title = "Runs at the goal so far, with 95% Wilson intervals"
    return _save(_panels(success, draw, title), out_dir, stem)


Draw = Callable[[Axes, pd.DataFrame, EnvSpec, tuple, str], None]


def _panels(data: pd.DataFrame, draw: Draw, title: str) -> Figure:
    """One panel per world (as in the paper), one coloured curve per (agent, label)."""
    with mpl.rc_context(_RC), sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        fig = Figure(figsize=(11, 4.2), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(1, len(ENVS), squeeze=False)[0]
        colors = curve_colors(curve_pairs(data))
        for ax, spec in zip(axes, ENVS.values(), strict=True):
            rows = data[data["env"] == spec.name]
            ax.set_title(spec.title)
            ax.set_xlabel("episode")
            if rows.empty:
                ax.text(0.5, 0.5, "no runs", ha="center", va="center", transform=ax.transAxes)
                continue
            for pair in curve_pairs(rows):
                curve = rows[(rows["agent"] == pair[0]) & (rows["label"] == pair[1])]
                draw(ax, curve, spec, colors[pair], _legend_name(pair[1], curve["n"]))
            ax.set_xlim(0, x_limit(int(rows["episode"].max()), spec))
            ax.legend(loc="best")  # fast enough here (< 0.1 s for 3 x 3000 points)
        fig.suptitle(title)
    return fig


def _legend_name(label: str, n: pd.Series) -> str:
    """'NFAC (n=150)', or 'NFAC (n=150→120)' when shorter runs leave fewer runs at the end."""
    most, last = int(n.max()), int(n.iloc[-1])
    return (
        f"{display_name(label)} (n={most})"
        if most == last
        else f"{display_name(label)} (n={most}→{last})"
    )


def _save(fig: Figure, out_dir: str | Path, stem: str) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    png, svg = out_dir / f"{stem}.png", out_dir / f"{stem}.svg"
    with mpl.rc_context(_RC):
        fig.savefig(png, dpi=150, metadata={"Software": None})
        fig.set_layout_engine("none")  # keep the layout just computed: it is the slow part
        fig.savefig(svg, metadata={"Date": None})
    return [png, svg]
