"""`nfac-report DIR... [-o OUT]`: results store -> self-contained HTML report and Markdown twin.

Bad input ends with one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import glob
import sys
from collections.abc import Sequence
from pathlib import Path

from analysis.load import ResultsError, load_store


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
        metavar="DIR",
        help="run or campaign directories (or .parquet files, or quoted globs); directories "
        "holding tuning output (tuning_summary.json, plots/*.png, or a tuning/ subdirectory) "
        "add a tuning section",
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
    try:
        store = load_store(args.paths)
        # Imported here so that input errors come back fast, before matplotlib loads.
        from analysis.report import TITLE, build_report

        out = args.out if args.out is not None else default_output(args.paths[0])
        title = TITLE if args.title is None else args.title
        files = build_report(store, out, title, args.resamples, args.seed)
    except (ResultsError, OSError) as exc:  # OSError: e.g. an output that cannot be written
        print(f"nfac-report: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    print(f"wrote {files.html}")
    print(f"wrote {files.markdown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
