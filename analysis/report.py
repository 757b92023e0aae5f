"""The report: one self-contained HTML file and its Markdown twin, rendered from one document.

The document is a list of small blocks (text, table, image, code, section); two renderers turn it
into HTML (figures inlined as base64 PNG, nothing external) and Markdown (figures referenced as
PNG files beside it), so the twins cannot drift apart.
"""

from __future__ import annotations

import base64
import html
import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis import defaults, keynumbers
from analysis.curves import quantile_curves, success_curves
from analysis.figures import figure2, success_figure
from analysis.load import ResultsStore
from analysis.spec import display_name
from analysis.tables import checkpoint_table, comparison_table, health_table

# --- the document model ------------------------------------------------------------------------


@dataclass(frozen=True)
class Text:
    text: str


@dataclass(frozen=True)
class Table:
    frame: pd.DataFrame


@dataclass(frozen=True)
class Image:
    path: Path  # a PNG inside the output directory
    caption: str


@dataclass(frozen=True)
class Code:
    text: str


@dataclass(frozen=True)
class Details:
    """Collapsed by default (and so left out of a printout): long provenance."""

    summary: str
    blocks: list[Any] = field(default_factory=list)


@dataclass(frozen=True)
class Section:
    title: str
    blocks: list[Any] = field(default_factory=list)
    level: int = 2


Block = Text | Table | Image | Code | Details | Section


@dataclass(frozen=True)
class ReportFiles:
    html: Path
    markdown: Path
    figures: list[Path]


def build_report(
    store: ResultsStore,
    out_dir: str | Path,
    title: str = "NFAC: Figure 2 and key numbers, recreated",
    n_resamples: int = 2000,
    seed: int = 0,
) -> ReportFiles:
    """Compute everything from `store` and write report.html, report.md, figures and CSV tables."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    frame = store.frame
    curves, success = quantile_curves(frame), success_curves(frame)
    fig2, succ = figure2(frame, out_dir), success_figure(success, out_dir)
    tables = {
        "key_numbers": keynumbers.key_numbers_table(frame),
        "checkpoints": checkpoint_table(frame, n_resamples=n_resamples, seed=seed),
        "comparisons": comparison_table(frame),
        "run_health": health_table(frame),
    }
    (out_dir / "data").mkdir(exist_ok=True)
    for name, table in {"curves": curves, "success": success, **tables}.items():
        table.to_csv(out_dir / "data" / f"{name}.csv", index=False)

    # what a reader came for first (numbers, figures, statistics); provenance last and short
    doc = [
        Section(
            "Key numbers: paper vs ours",
            [
                Table(tables["key_numbers"]),
                Details(
                    "Definitions (runs are the unit; 'runs present at e' have an episode e)",
                    [
                        Table(
                            pd.DataFrame(
                                [(c.text, c.definition) for c in keynumbers.CLAIMS],
                                columns=["claim", "definition"],
                            )
                        )
                    ],
                ),
            ],
        ),
        Section(
            "Figure 2, recreated",
            [
                Image(
                    fig2[0], "Median (line) and quartiles (band) over runs of best-so-far steps."
                ),
                Text(
                    "Each run's best-so-far steps (running minimum on Acrobot, running maximum on "
                    "Cartpole) over its exploratory learning episodes; at each episode the median "
                    "and the 25th/75th percentiles over the runs that have that episode (n in the "
                    "legend; n=a→b when shorter runs leave b runs at the end). No interpolation. "
                    "The x axes are the paper's (Acrobot 0-1000, Cartpole 0-3000) when the data "
                    "reaches them, the data's range otherwise. Curves lying on top of each "
                    "other are named in the panel; later curves are dashed or dotted over the "
                    "first, and bands are hatched, so that none hides another."
                ),
            ],
        ),
        Section(
            "Success rate",
            [
                Image(succ[0], "Fraction of runs at the goal so far, 95% Wilson intervals."),
                Text(
                    "Acrobot: the run has reached the goal at some episode so far; Cartpole: it "
                    "has held the pole 500 steps at some episode so far. Over the runs present at "
                    "each episode, with 95% Wilson score intervals."
                ),
            ],
        ),
        _statistics(tables, n_resamples, seed),
        _which_algorithm(store),
        Section(
            "Runs: divergence and failures",
            [
                Text(
                    "Every run is kept in every statistic: diverged runs are frozen by the "
                    "training code and their rows stay in; runs that never reached the goal "
                    "count at their 500-step (Acrobot) or best (Cartpole) values."
                ),
                Table(_health_view(tables["run_health"])),
            ],
        ),
        _overview(store, tables["run_health"]),
        *_filmstrips(store, out_dir),
        _provenance(store, out_dir),
        *_tuning(store, out_dir),
    ]
    html_path, md_path = out_dir / "report.html", out_dir / "report.md"
    html_path.write_text(render_html(title, doc), encoding="utf-8")
    md_path.write_text(render_markdown(title, doc, out_dir), encoding="utf-8")
    return ReportFiles(html_path, md_path, fig2 + succ)


# --- sections ----------------------------------------------------------------------------------


def _overview(store: ResultsStore, health: pd.DataFrame) -> Section:
    frame = store.frame
    seeds = frame.groupby(["env", "agent", "label"])["seed"].unique()
    overview = pd.DataFrame(
        {
            "world": health["env"],
            "curve": health["label"].map(display_name),
            "runs": health["runs"],
            "seeds": [
                compress_ints(sorted(seeds[key]))
                for key in zip(health["env"], health["agent"], health["label"], strict=True)
            ],
            "episodes per run": [
                _span(a, b)
                for a, b in zip(health["min_episodes"], health["max_episodes"], strict=True)
            ],
        }
    )
    n_runs = int(health["runs"].sum())
    text = f"{len(frame)} rows ({n_runs} runs) from {len(store.files)} results file(s)."
    return Section("Data", [Text(text), Table(overview)])


PRESET_TEXT = {
    "original": "preset=original: the authors' original code as it ran (each action held for "
    "decision_each physics steps, gamma per decision, FANN's Rprop, error function, "
    "convergence rules and derivative clip, the actor's Rprop state kept across episodes, the "
    "lowest-error critic iterate, no actor target where delta <= 0).",
    "default": "preset=default: this platform's own defaults (docs/fidelity.md lists how they "
    "differ from the original code).",
}


def run_presets(store: ResultsStore) -> list[str]:
    """The presets the runs were composed with, from their manifests (a campaign's manifest
    holds one config per run)."""
    found = set()
    for manifest in store.manifests:
        config = manifest.data.get("config") or {}
        for run in [config, *(config.get("runs") or {}).values()]:
            if isinstance(run, dict) and "agent" in run:
                found.add(str(run.get("preset", "default")))
    return sorted(found)


def _which_algorithm(store: ResultsStore) -> Section:
    presets = run_presets(store)
    blocks: list[Block] = [Text(PRESET_TEXT.get(p, f"preset={p}")) for p in presets]
    if not presets:
        blocks.append(Text("No manifest records the preset these runs were composed with."))
    blocks.append(
        Text(
            "Where the paper's text and the original code disagree: the paper's eq. 5 also fits "
            "the actor toward its own output u where delta <= 0; the original code has this "
            "term as a switch that is off in every one of its configs. preset=original follows "
            "the code (agent.actor_on_nonpositive=false), preset=default the paper (true). "
            "docs/fidelity.md lists every difference."
        )
    )
    return Section("Which algorithm ran: the preset", blocks)


def _span(lo: int, hi: int) -> str:
    return str(hi) if lo == hi else f"{lo}-{hi}"


def _statistics(tables: dict[str, pd.DataFrame], n_resamples: int, seed: int) -> Section:
    cp, cmp = tables["checkpoints"], tables["comparisons"]
    checkpoints = pd.DataFrame(
        {
            "world": cp["env"],
            "curve": cp["label"].map(display_name),
            "episode": cp["episode"],
            "n": cp["n"],
            "median best [95% CI]": [
                f"{fmt(m)} [{fmt(lo)}, {fmt(hi)}]"
                for m, lo, hi in zip(cp["median"], cp["ci_lo"], cp["ci_hi"], strict=True)
            ],
            "quartiles": [f"{fmt(a)}-{fmt(b)}" for a, b in zip(cp["q25"], cp["q75"], strict=True)],
            "at goal so far [95% Wilson]": [
                f"{r:.0%} [{lo:.0%}, {hi:.0%}]"
                for r, lo, hi in zip(cp["rate"], cp["rate_lo"], cp["rate_hi"], strict=True)
            ],
        }
    )
    comparisons = pd.DataFrame(
        {
            "world": cmp["env"],
            "episode": cmp["episode"],
            "NFAC median (n)": [
                f"{fmt(m)} ({n})" for m, n in zip(cmp["median_a"], cmp["n_a"], strict=True)
            ],
            "CACLA median (n)": [
                f"{fmt(m)} ({n})" for m, n in zip(cmp["median_b"], cmp["n_b"], strict=True)
            ],
            "U": cmp["U"].map(fmt),
            "p": cmp["p"].map(fmt_p),
            "p (Holm)": cmp["p_holm"].map(fmt_p),
            "A12 = P(NFAC better)": cmp["a12_better"].map(lambda v: fmt(v, ".2f")),
        }
    )
    if cmp["a"].nunique() > 1 or cmp["b"].nunique() > 1:  # several variants: name the pair
        comparisons.insert(2, "pair", cmp["a"] + " vs " + cmp["b"])
    return Section(
        "Statistics over runs",
        [
            Text(
                "Best-so-far at checkpoint episodes (50, 100, 200, 300, 500, 1000, 2000, 3000 "
                "where the data has them, plus its last episode). The median's 95% CI is a "
                f"percentile bootstrap over runs (scipy.stats.bootstrap, {n_resamples} "
                f"resamples, seed {seed}); quartiles interpolate linearly."
            ),
            Table(checkpoints),
            Text(
                "NFAC vs CACLA at each checkpoint: two-sided Mann-Whitney U over runs "
                "(scipy.stats.mannwhitneyu), p-values Holm-adjusted over every test in this "
                "table, and the Vargha-Delaney effect size A12 = P(a random NFAC run is better "
                "than a random CACLA run) + P(tie)/2, better meaning fewer steps on Acrobot and "
                "more on Cartpole (0.5: no effect; 0.56/0.64/0.71: small/medium/large)."
            ),
            Table(comparisons) if not cmp.empty else Text("No NFAC and CACLA runs to compare."),
        ],
    )


def _health_view(health: pd.DataFrame) -> pd.DataFrame:
    def diverged(count: int, first: Any) -> str:
        return "0" if count == 0 else f"{count} (first at episode {first})"

    return pd.DataFrame(
        {
            "world": health["env"],
            "curve": health["label"].map(display_name),
            "runs": health["runs"],
            "episodes per run": [
                _span(a, b)
                for a, b in zip(health["min_episodes"], health["max_episodes"], strict=True)
            ],
            "diverged": [
                diverged(c, f)
                for c, f in zip(health["diverged"], health["first_divergence"], strict=True)
            ],
            "never reached the goal": health["never_reached_goal"],
            "shorter than the longest run": health["shorter_than_longest"],
        }
    )


def relative(path: Path, out_dir: Path) -> str:
    """A path as seen from the report, so that the report can move with its results."""
    return Path(os.path.relpath(Path(path).resolve(), Path(out_dir).resolve())).as_posix()


def _provenance(store: ResultsStore, out_dir: Path) -> Section:
    files = [relative(f, out_dir) for f in store.files]
    blocks: list[Block] = [
        Details(
            f"Results files read ({len(files)}, paths relative to this report)",
            [Code("\n".join(files))],
        )
    ]
    if not store.manifests:
        blocks.append(Text("No manifest.json was found beside these results."))
    for manifest in store.manifests:
        data = manifest.data
        changed = defaults.differences(data.get("config") or {})
        facts = pd.DataFrame(
            [
                ("config hash", str(data.get("config_hash", "—"))[:12]),
                (
                    "git commit",
                    f"{str(data.get('git_commit') or '—')[:12]}"
                    f"{' (dirty)' if data.get('git_dirty') else ''}",
                ),
                (
                    "versions",
                    ", ".join(
                        f"{k} {v}"
                        for k, v in (data.get("versions") or {}).items()
                        if k in ("mujoco", "torch", "numpy", "nfac-platform")
                    ),
                ),
                ("host", str(data.get("hostname", "—"))),
            ],
            columns=["manifest", "value"],
        )
        inner: list[Block] = [Table(facts)]
        if changed.empty:
            inner.append(Text("No setting differs from the defaults (conf/agent/, conf/env/)."))
        else:
            inner += [
                Text("Settings that differ from the defaults (conf/agent/, conf/env/):"),
                Table(changed.astype(str)),
            ]
        inner.append(Details("The full manifest", [Table(key_values(data))]))
        blocks.append(Section(relative(manifest.path, out_dir), inner, level=3))
    return Section("Provenance", blocks)


def _filmstrips(store: ResultsStore, out_dir: Path) -> list[Section]:
    """Filmstrips that nfac-video wrote beside the results (``filmstrip*.png``)."""
    found = sorted({p for f in store.files for p in Path(f).parent.glob("filmstrip*.png")})
    if not found:
        return []
    home = out_dir / "filmstrips"
    home.mkdir(exist_ok=True)
    images: list[Block] = []
    for i, strip in enumerate(found):
        copy = home / f"{i + 1}-{strip.parent.name}-{strip.name}"
        shutil.copyfile(strip, copy)
        images.append(
            Image(
                copy,
                f"{relative(strip.parent, out_dir)}: the trained policy, "
                "left to right over one greedy episode",
            )
        )
    return [Section("Watch a trained policy", images)]


def _tuning(store: ResultsStore, out_dir: Path) -> list[Section]:
    sections = []
    for i, tuning in enumerate(store.tuning):
        # Copy the plots beside the Markdown so its image links resolve.
        home = out_dir / ("tuning" if len(store.tuning) == 1 else f"tuning-{i + 1}")
        home.mkdir(exist_ok=True)
        images: list[Block] = []
        for plot in tuning.plots:
            if plot.resolve() != (home / plot.name).resolve():
                shutil.copyfile(plot, home / plot.name)
            images.append(Image(home / plot.name, plot.stem.replace("_", " ")))
        blocks: list[Block] = [
            Text(f"From {relative(tuning.path, out_dir)}."),
            Details("The tuning summary", [Table(key_values(tuning.summary))]),
        ]
        sections.append(Section("Tuning", blocks + images))
    return sections


# --- formatting --------------------------------------------------------------------------------


def fmt(value: Any, spec: str = "g") -> str:
    """A number for a table: '—' for missing, integers without a decimal point."""
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "—"
    return format(value, spec)


def fmt_p(p: float) -> str:
    return fmt(p, ".3g") if np.isnan(p) or p >= 1e-4 else "<1e-4"


def compress_ints(values: list[int]) -> str:
    """[0, 1, 2, 3, 7, 9, 10] -> '0-3, 7, 9-10' (seeds lists are long)."""
    parts, i = [], 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and values[j + 1] == values[j] + 1:
            j += 1
        parts.append(str(values[i]) if i == j else f"{values[i]}-{values[j]}")
        i = j + 1
    return ", ".join(parts)


def key_values(data: dict[str, Any]) -> pd.DataFrame:
    """A nested JSON object as a two-column table of dotted keys and values."""

    def walk(obj: dict[str, Any], prefix: str) -> list[tuple[str, str]]:
        rows = []
        for key, value in obj.items():
            name = f"{prefix}.{key}" if prefix else str(key)
            if isinstance(value, dict) and value:
                rows.extend(walk(value, name))
            elif isinstance(value, str):
                rows.append((name, value))
            elif (
                isinstance(value, list)
                and len(value) > 3
                and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
            ):
                rows.append((name, f"{compress_ints(sorted(value))} ({len(value)} values)"))
            else:
                rows.append((name, json.dumps(value)))
        return rows

    return pd.DataFrame(walk(data, ""), columns=["key", "value"])


# --- rendering ---------------------------------------------------------------------------------

_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1150px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border-bottom: 1px solid #ddd; padding: 0.3em 0.7em; text-align: left;
         vertical-align: top; }
th { background: #f4f4f4; }
figure { margin: 1em 0; } figure img { max-width: 100%; }
figcaption { color: #555; font-size: 0.9em; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
details { margin: 0.6em 0; } summary { cursor: pointer; color: #345; }
@media print {
  body { max-width: none; margin: 0; font-size: 9.5pt; }
  figure, table { break-inside: avoid; }
  details:not([open]) { display: none; }
}
"""


def render_html(title: str, blocks: list[Block]) -> str:
    """A standalone HTML page: styles and figures inline, no external reference."""
    body = "\n".join(_html(b) for b in blocks)
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n{body}\n</body>\n</html>\n"
    )


def _html(block: Block) -> str:
    if isinstance(block, Section):
        inner = "\n".join(_html(b) for b in block.blocks)
        heading = f"<h{block.level}>{html.escape(block.title)}</h{block.level}>"
        return f"<section>\n{heading}\n{inner}\n</section>"
    if isinstance(block, Details):
        inner = "\n".join(_html(b) for b in block.blocks)
        return f"<details>\n<summary>{html.escape(block.summary)}</summary>\n{inner}\n</details>"
    if isinstance(block, Text):
        return f"<p>{html.escape(block.text)}</p>"
    if isinstance(block, Code):
        return f"<pre><code>{html.escape(block.text)}</code></pre>"
    if isinstance(block, Table):
        return block.frame.to_html(index=False, border=0, na_rep="—", escape=True)
    data = base64.b64encode(block.path.read_bytes()).decode("ascii")
    caption = html.escape(block.caption)
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{caption}">'
        f"<figcaption>{caption}</figcaption></figure>"
    )


def render_markdown(title: str, blocks: list[Block], out_dir: Path) -> str:
    """The Markdown twin; images are links to the PNG files in `out_dir`."""
    return f"# {title}\n\n" + "\n\n".join(_markdown(b, out_dir) for b in blocks) + "\n"


def _markdown(block: Block, out_dir: Path) -> str:
    if isinstance(block, Section):
        inner = "\n\n".join(_markdown(b, out_dir) for b in block.blocks)
        return f"{'#' * block.level} {block.title}\n\n{inner}"
    if isinstance(block, Details):  # GitHub and most viewers fold <details> in Markdown too
        inner = "\n\n".join(_markdown(b, out_dir) for b in block.blocks)
        return (
            f"<details>\n<summary>{html.escape(block.summary)}</summary>\n\n{inner}\n\n</details>"
        )
    if isinstance(block, Text):
        return block.text
    if isinstance(block, Code):
        return f"```\n{block.text}\n```"
    if isinstance(block, Table):
        return markdown_table(block.frame)
    return f"![{block.caption}]({block.path.relative_to(out_dir).as_posix()})\n\n*{block.caption}*"


def markdown_table(frame: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table (pandas' to_markdown needs the optional tabulate)."""

    def cell(value: Any) -> str:
        text = "—" if value is None or (isinstance(value, float) and np.isnan(value)) else value
        return " ".join(str(text).split()).replace("|", "\\|")

    header = [cell(c) for c in frame.columns]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(False)]
    return "\n".join(lines)
