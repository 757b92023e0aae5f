"""The report: compute everything from a results store, then write it all into one directory.

``report.html`` (self-contained) and its Markdown twin ``report.md``, the figures (PNG + SVG), the
tables as CSV in ``data/``, and copies of the images the report shows (filmstrips, tuning plots),
so that the directory can move as a whole. What the report says is in :mod:`analysis.sections`;
how it is rendered, in :mod:`analysis.document`.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from analysis import benchmark, keynumbers
from analysis.benchfigures import (
    aggregates_figure,
    efficiency_figure,
    improvement_figure,
    profiles_figure,
)
from analysis.benchsections import aggregates_section, efficiency_section
from analysis.curves import quantile_curves, success_curves
from analysis.document import Section, render_html, render_markdown
from analysis.efficiency import efficiency_curves
from analysis.figures import figure2, success_figure
from analysis.load import ResultsStore, Tuning
from analysis.scores import REFERENCES, reference_table, run_scores
from analysis.sections import (
    data_section,
    figure2_section,
    filmstrip_sections,
    health_section,
    importances_shown,
    key_numbers_section,
    preset_section,
    provenance_section,
    statistics_section,
    subtitle,
    success_section,
    tuning_sections,
    unfinished_notes,
)
from analysis.spec import worlds_in
from analysis.tables import checkpoint_table, comparison_table, health_table, variant_table

TITLE = "NFAC: Figure 2 and key numbers, recreated"


@dataclass(frozen=True)
class ReportFiles:
    html: Path
    markdown: Path
    figures: list[Path]


def build_report(
    store: ResultsStore,
    out_dir: str | Path,
    title: str = TITLE,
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
        "variant_comparisons": variant_table(frame),
        "run_health": health_table(frame),
    }
    beyond, beyond_tables = benchmark_sections(frame, out_dir, n_resamples, seed)
    (out_dir / "data").mkdir(exist_ok=True)
    every = {"curves": curves, "success": success, **tables, **beyond_tables}
    for name, table in every.items():
        table.to_csv(out_dir / "data" / f"{name}.csv", index=False)

    # what ran, and what is missing, before any number; then what a reader came for (numbers,
    # figures, statistics); provenance last and short
    worlds = worlds_in(frame["env"])
    doc = [
        *unfinished_notes(store, out_dir),
        key_numbers_section(tables["key_numbers"]),
        figure2_section(fig2[0], worlds),
        success_section(succ[0], worlds),
        statistics_section(
            tables["checkpoints"],
            tables["comparisons"],
            tables["variant_comparisons"],
            n_resamples,
            seed,
            worlds,
        ),
        *beyond,
        preset_section(store),
        health_section(tables["run_health"], worlds),
        data_section(store, tables["run_health"], out_dir),
        *filmstrip_sections(copy_filmstrips(store, out_dir), out_dir),
        provenance_section(store, out_dir),
        *tuning_sections(copy_tuning_plots(store, out_dir), out_dir),
    ]
    line = subtitle(store)
    html_path, md_path = out_dir / "report.html", out_dir / "report.md"
    html_path.write_text(render_html(title, doc, line), encoding="utf-8")
    md_path.write_text(render_markdown(title, doc, out_dir, line), encoding="utf-8")
    return ReportFiles(html_path, md_path, fig2 + succ)


def benchmark_sections(
    frame, out_dir: Path, n_resamples: int, seed: int
) -> tuple[list[Section], dict]:
    """Beyond the paper, where the results hold Gymnasium tasks: rliable's aggregates of the
    runs' normalised scores, and sample efficiency against steps and CPU-seconds (their
    sections, and their tables for ``data/``). None for the paper's worlds alone, whose report
    stays as it was."""
    specs = [spec for spec in worlds_in(frame["env"]) if not spec.paper_episodes]
    tasks = [spec.name for spec in specs]
    if not tasks:
        return [], {}
    frame = frame[frame["env"].isin(tasks)]
    scores = run_scores(frame)
    tables = {
        "run_scores": scores,
        "task_scores": benchmark.task_table(scores),
        "references": reference_table(tasks),
        "aggregates": benchmark.aggregate_table(scores, n_resamples, seed),
        "profiles": benchmark.profile_table(scores, n_resamples, seed),
        "improvement": benchmark.improvement_table(scores, n_resamples, seed),
        "efficiency_steps": efficiency_curves(frame, "steps"),
        "efficiency_cpu": efficiency_curves(frame, "cpu"),
    }
    figures = {}
    if not tables["aggregates"].empty:
        figures["aggregates"] = aggregates_figure(tables["aggregates"], out_dir)[0]
        figures["profiles"] = profiles_figure(tables["profiles"], out_dir)[0]
    if not tables["improvement"].empty:
        figures["improvement"] = improvement_figure(tables["improvement"], out_dir)[0]
    efficiency = efficiency_figure(tables["efficiency_steps"], tables["efficiency_cpu"], out_dir)
    left_out = [spec.display for spec in specs if spec.name not in REFERENCES]
    sections = [
        aggregates_section(tables, figures, left_out, n_resamples, seed),
        efficiency_section(efficiency[0]),
    ]
    return sections, tables


def copy_filmstrips(store: ResultsStore, out_dir: Path) -> list[tuple[Path, Path]]:
    """Filmstrips that nfac-video wrote beside the results (``filmstrip*.png``), copied into
    ``filmstrips/``: (copy, original) pairs."""
    found = sorted({p for f in store.files for p in Path(f).parent.glob("filmstrip*.png")})
    if not found:
        return []
    home = out_dir / "filmstrips"
    home.mkdir(exist_ok=True)
    return [
        (_copy(strip, home / f"{i + 1}-{strip.parent.name}-{strip.name}"), strip)
        for i, strip in enumerate(found)
    ]


def copy_tuning_plots(store: ResultsStore, out_dir: Path) -> list[tuple[Tuning, list[Path]]]:
    """Each tuning output with its plots copied into ``tuning/`` (``tuning-N/`` for several)."""
    out = []
    for i, tuning in enumerate(store.tuning):
        home = out_dir / ("tuning" if len(store.tuning) == 1 else f"tuning-{i + 1}")
        home.mkdir(exist_ok=True)
        # importances from a handful of trials are not shown, so not copied either
        plots = [
            p
            for p in tuning.plots
            if importances_shown(tuning.summary) or "importance" not in p.stem
        ]
        out.append((tuning, [_copy(plot, home / plot.name) for plot in plots]))
    return out


def _copy(source: Path, dest: Path) -> Path:
    """Copy beside the Markdown so that its image links resolve (a report written into the
    results directory may find the file already there)."""
    if source.resolve() != dest.resolve():
        shutil.copyfile(source, dest)
    return dest
