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

from analysis.curves import curve_pairs, curve_rows
from analysis.spec import HORIZON, EnvSpec, display_name, worlds_in

_PALETTE = sns.color_palette("deep", 10)
_AGENT_COLOR = {
    "nfac": _PALETTE[0],
    "cacla": _PALETTE[3],
    "random": _PALETTE[7],
    "offnfac": _PALETTE[9],
    "penfac": _PALETTE[2],
}
_SPARE = [_PALETTE[i] for i in (1, 4, 5, 6, 8)]
_RC = {"svg.hashsalt": "nfac-report"}  # reproducible SVG element ids


def x_limit(last_episode: int, spec: EnvSpec) -> int:
    """The paper's axis when the data reaches it, the data's range when it is shorter (or the
    world is not the paper's)."""
    if not spec.paper_episodes:
        return last_episode
    return spec.paper_episodes if last_episode >= spec.paper_episodes else last_episode


def curve_colors(pairs: list[tuple[str, str]]) -> dict[tuple[str, str], tuple]:
    """NFAC blue, CACLA red, random grey; variants take the remaining palette colours."""
    spare = iter(_SPARE * (1 + len(pairs) // len(_SPARE)))
    colors = {}
    for agent, label in pairs:
        plain = label == agent and agent in _AGENT_COLOR
        colors[agent, label] = _AGENT_COLOR[agent] if plain else next(spare)
    return colors


def figure2(frame: pd.DataFrame, out_dir: str | Path, stem: str = "figure2") -> list[Path]:
    """Figure 2 (:func:`draw_figure2`) as PNG and SVG in ``out_dir``."""
    return _save(draw_figure2(frame), out_dir, stem)


def success_figure(
    success: pd.DataFrame, out_dir: str | Path, stem: str = "success_rate"
) -> list[Path]:
    """The success-rate figure (:func:`draw_success`) as PNG and SVG in ``out_dir``."""
    return _save(draw_success(success), out_dir, stem)


def draw_figure2(frame: pd.DataFrame) -> Figure:
    """Median (line) and quartiles (band) over runs of best-so-far steps, one panel per world.

    `frame` is the tidy results (one row per run and episode, with `label`); seaborn computes
    the median and the 25-75 percentile interval over runs at each episode (the same numbers as
    :func:`analysis.curves.quantile_curves`: linear interpolation). Best-so-far is a step
    function, so lines and bands are drawn steps-post.
    """

    def draw(ax: Axes, rows: pd.DataFrame, spec: EnvSpec, styles: dict) -> None:
        order = curve_pairs(rows)
        for k, pair in enumerate(order):
            run = curve_rows(rows, *pair)
            color, dashes, width, hatch = styles[pair]
            sns.lineplot(
                data=run,
                x="episode",
                y="best",
                estimator="median",
                errorbar=("pi", 50),
                drawstyle="steps-post",
                err_kws={"step": "post", **_band(color, hatch)},
                color=color,
                dashes=False,
                lw=width,
                label=_legend_name(pair[1], run.groupby("episode").size()),
                ax=ax,
                zorder=3 + k,  # later curves (dashed, thinner) on top: coinciding ones show
            )
            ax.get_lines()[-1].set_linestyle(dashes)
        if spec.measure == "steps":  # a return's range is the task's: the data's limits
            ax.set_ylim(0, HORIZON * 1.03)
        ax.set_ylabel(spec.ylabel)
        _note_coinciding(ax, rows, "best")

    title = "Median and quartiles over runs of the best registered performance"
    return _panels(frame, draw, title, _figure2_title)


def draw_success(success: pd.DataFrame) -> Figure:
    """Fraction of runs at the goal so far (line) with 95% Wilson intervals (band).

    `success` is :func:`analysis.curves.success_curves` output (seaborn has no Wilson interval,
    so the bands are drawn from it directly).
    """

    def draw(ax: Axes, rows: pd.DataFrame, spec: EnvSpec, styles: dict) -> None:
        for pair in curve_pairs(rows):
            curve = curve_rows(rows, *pair)
            color, dashes, width, hatch = styles[pair]
            x = curve["episode"]
            ax.fill_between(x, curve["lo"], curve["hi"], step="post", **_band(color, hatch))
            (line,) = ax.step(
                x,
                curve["rate"],
                where="post",
                color=color,
                lw=width,
                label=_legend_name(pair[1], curve["n"]),
            )
            line.set_linestyle(dashes)
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel("fraction of runs")  # what counts as the goal: the panel's title
        _note_coinciding(ax, rows, "rate", percent=True)

    title = "Runs at the goal so far, with 95% Wilson intervals"
    return _panels(success, draw, title, _success_title)


BAND_ALPHA = 0.10  # a light fill; the hatching tells overlapping bands apart
# per curve, in order: line style (solid, dashed, dotted, ...), width (the first widest, drawn
# below the others) and band hatching (different directions), so that curves and bands that
# coincide stay visible instead of blending into one line or one block
_DASHES = ["-", "--", ":", "-.", (0, (3, 1, 1, 1, 1, 1))]
_WIDTHS = [2.6, 1.8, 1.6, 1.4, 1.3]
_HATCHES = ["////", "\\\\\\\\", "||||", "----", "...."]


def _band(color: tuple, hatch: str) -> dict:
    """fill_between arguments: a light fill and a hatching in the curve's colour."""
    return {
        "facecolor": (*color[:3], BAND_ALPHA),
        "edgecolor": (*color[:3], 0.45),
        "hatch": hatch,
        "lw": 0,
    }


def _figure2_title(spec: EnvSpec) -> str:
    return spec.title


def _success_title(spec: EnvSpec) -> str:
    return f"{spec.display}: runs that {spec.goal_text} so far (higher is better)"


def _styles(pairs: list[tuple[str, str]]) -> dict[tuple[str, str], tuple]:
    colors = curve_colors(pairs)
    return {
        pair: (
            colors[pair],
            _DASHES[k % len(_DASHES)],
            _WIDTHS[min(k, len(_WIDTHS) - 1)],
            _HATCHES[k % len(_HATCHES)],
        )
        for k, pair in enumerate(pairs)
    }


def _note_coinciding(ax: Axes, rows: pd.DataFrame, value: str, percent: bool = False) -> None:
    """Say in the panel which curves lie on top of each other over the whole panel, e.g.
    "NFAC, CACLA and Random all at 500": otherwise only the top one is seen."""
    by_curve = {}
    for pair in curve_pairs(rows):
        curve = curve_rows(rows, *pair)
        if value == "best":  # the medians seaborn draws
            series = curve.groupby("episode")["best"].median()
        else:
            series = curve.set_index("episode")[value]
        by_curve[pair] = series
    notes, seen = [], set()
    for pair, series in by_curve.items():
        if pair in seen:
            continue
        same = [p for p, s in by_curve.items() if p not in seen and s.equals(series)]
        if len(same) < 2:
            continue
        seen.update(same)
        names = [display_name(p[1]) for p in same]
        who = f"{', '.join(names[:-1])} and {names[-1]}"
        if series.nunique() == 1:
            level = f"{series.iloc[0]:.0%}" if percent else f"{series.iloc[0]:g}"
            notes.append(f"{who} {'all' if len(same) > 2 else 'both'} at {level}")
        else:
            notes.append(f"{who} coincide")
    if notes:
        ax.text(
            0.02,
            0.5,
            "; ".join(notes),
            transform=ax.transAxes,
            fontsize=8,
            va="center",
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9},
        )


Draw = Callable[[Axes, pd.DataFrame, EnvSpec, dict], None]


def _panels(data: pd.DataFrame, draw: Draw, title: str, panel_title) -> Figure:
    """One panel per world the data holds (as in the paper, in its order), one styled curve per
    (agent, label)."""
    specs = worlds_in(data["env"])
    with mpl.rc_context(_RC), sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        fig = Figure(figsize=(5.5 * len(specs), 4.2), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(1, len(specs), squeeze=False)[0]
        styles = _styles(curve_pairs(data))
        for ax, spec in zip(axes, specs, strict=True):
            rows = data[data["env"] == spec.name]
            ax.set_title(panel_title(spec))
            ax.set_xlabel("episode")
            draw(ax, rows, spec, styles)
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
