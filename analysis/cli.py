"""`nfac-report [LABEL=]DIR... [-o OUT]`: results store -> self-contained HTML report and
Markdown twin; several variants (campaigns, tuned and untuned, ...) side by side.

Bad input ends with one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import glob
import sys
from collections.abc import Sequence
from pathlib import Path

from analysis.load import ResultsError, load_store


def sources(args: Sequence[str]) -> list[tuple[str | None, str]]:
    """Arguments as (label, path): ``label=path`` names a variant itself (``tuned=runs/tuned``);
    an existing path is a path whatever its characters (sweep points are named ``0-a=1``)."""
    out = []
    for arg in args:
        label, sep, path = arg.partition("=")
        named = sep and label and "/" not in label and not Path(arg).exists()
        out.append((label, path) if named else (None, arg))
    return out


def default_output(first: str) -> Path:
    """`report/` inside the first directory given (beside the first file for a file or glob)."""
    path = Path(first)
    if path.is_dir():
        return path / "report"
    matches = sorted(glob.glob(first, recursive=True)) or [first]
    match = Path(matches[0])
    return (match if match.is_dir() else match.parent) / "report"


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="nfac-report",
        description=(
            "Aggregate NFAC/CACLA/random runs into Figure 2 of Zimmer et al. (2016), the paper's "
            "key numbers, statistics over runs and provenance, as one self-contained HTML file "
            "and a Markdown twin."
        ),
    )
    p.add_argument(
        "paths",
        nargs="+",
        metavar="[LABEL=]DIR",
        help="run or campaign directories (or .parquet files, or quoted globs); directories "
        "holding tuning output (tuning_summary.json, plots/*.png, or a tuning/ subdirectory) "
        "add a tuning section. Runs that differ in config are variants, drawn side by side "
        "and compared: named by their manifests, or by LABEL= (untuned=runs/a tuned=runs/b)",
    )
    p.add_argument("-o", "--out", type=Path, help="output directory (default: DIR/report)")
    p.add_argument("--title", help="report title")
    p.add_argument(
        "--resamples", type=int, default=2000, help="bootstrap resamples (default: 2000)"
    )
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed (default: 0)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    given = sources(args.paths)
    try:
        store = load_store(given)
        # Imported here so that input errors come back fast, before matplotlib loads.
        from analysis.report import TITLE, build_report

        out = args.out if args.out is not None else default_output(given[0][1])
        title = TITLE if args.title is None else args.title
        files = build_report(store, out, title, args.resamples, args.seed)
    except (ResultsError, OSError) as exc:  # OSError: e.g. an output that cannot be written
        print(f"nfac-report: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    for c in store.coverage:
        if not c.finished:
            print(f"nfac-report: note: {c.text()}", file=sys.stderr)
    print(f"wrote {files.html}")
    print(f"wrote {files.markdown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
