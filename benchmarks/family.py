"""The NFAC family benchmark (docs/nfac-family/): NFAC, off-policy NFAC at K = 1, 5 and 20 stored
episodes with each trace coefficient, PeNFAC and CACLA, on both worlds, same seeds and budgets
(``sweeps/campaign/family.yaml``). Each variant is one campaign directory,
``benchmarks/results/family/<world>/<variant>/``, committed as its chunks finish: a rerun on any
fresh clone resumes and recomputes nothing.

    python benchmarks/family.py run --world acrobot      # every variant, one after another
    python benchmarks/family.py run --world cartpole --only offnfac-K20-is
    python benchmarks/family.py report                   # docs/nfac-family/ from what is there

The report is ``nfac-report`` on every variant (figures, the paper's claims per curve, tests
between variants), per world, and a table of episodes to the paper's claims and of cost: CPU per
agent-episode (each chunk's CPU time over its agent-episodes; a chunk is one process training
its seeds as a population) and Rprop epochs per update, NFAC's fits included.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.keynumbers import key_numbers
from analysis.load import load_results

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "family"
DOCS = ROOT / "docs" / "nfac-family"
BIN = Path(sys.executable).parent
WORLDS = ("acrobot", "cartpole")
TRACES = ("one", "is", "retrace", "distance", "distance_min")
BUFFERS = (1, 5, 20)
CLAIM = {"acrobot": "acrobot_goal_75", "cartpole": "cartpole_hold_25"}

# variant -> the campaign's agents and its overrides (over sweeps/campaign/family.yaml)
VARIANTS: dict[str, tuple[str, list[str]]] = {
    "nfac": ("nfac", []),
    "penfac": ("penfac", []),
    "cacla": ("cacla", []),
    **{
        f"offnfac-K{k}-{trace}": (
            "offnfac",
            [
                f"campaign.overrides.offnfac.agent.buffer_episodes={k}",
                f"campaign.overrides.offnfac.agent.trace={trace}",
            ],
        )
        for k in BUFFERS
        for trace in TRACES
    },
}


def command(world: str, variant: str, workers: int, extra: list[str], results: Path) -> list[str]:
    """The ``nfac-campaign`` command of one variant on one world (rerun: it resumes)."""
    agent, overrides = VARIANTS[variant]
    return [
        str(BIN / "nfac-campaign"),
        "campaign=family",
        f"campaign.agents=[{agent}]",
        f"campaign.worlds=[{world}]",
        *overrides,
        f"workers={workers}",
        "progress=false",
        *extra,
        f"out={results / world / variant}",
    ]


def run(world: str, only: list[str], workers: int, extra: list[str], results: Path) -> None:
    for variant in only or VARIANTS:
        print(f"== {world} {variant}", flush=True)
        subprocess.run(command(world, variant, workers, extra, results), check=True, cwd=ROOT)


def finished(world: str, results: Path) -> dict[str, Path]:
    """The variants of ``world`` whose campaign directory holds results, in VARIANTS' order."""
    found = {v: results / world / v for v in VARIANTS}
    return {v: p for v, p in found.items() if any((p / "chunks").glob("*.parquet"))}


def costs(directory: Path) -> dict[str, float]:
    """CPU-ms per agent-episode (each chunk's last CPU time over its rows) and epochs per
    update, over the directory's chunks."""
    chunks = [pd.read_parquet(f) for f in sorted((directory / "chunks").glob("*.parquet"))]
    cpu = sum(float(c["cpu_time"].max()) for c in chunks)
    rows = sum(len(c) for c in chunks)
    epochs = pd.concat(chunks)["epochs"] if "epochs" in chunks[0] else pd.Series(dtype=float)
    return {
        "cpu_ms": 1000 * cpu / rows,
        "cpu_h": cpu / 3600,
        "epochs": float(epochs.mean()) if len(epochs) else np.nan,
    }


def table(world: str, dirs: dict[str, Path]) -> pd.DataFrame:
    """One row per variant: runs, episodes to the paper's claim, final median best, costs."""
    frame = load_results({v: str(p) for v, p in dirs.items()})
    rows = []
    for variant, path in dirs.items():
        runs = frame[frame["variant"] == variant]
        last = runs["episode"].max()
        ours = [k for k in key_numbers(runs) if k.claim.key == CLAIM[world]]
        number = next(k for k in ours if k.text != "no runs")  # its own curve, not an absent one
        rows.append(
            {
                "variant": variant,
                "runs": runs["seed"].nunique(),
                "episodes": int(last),
                "claim": number.text,
                "at the end": number.note if number.value is None else "",
                "median best at the end": float(runs[runs["episode"] == last]["best"].median()),
                **costs(path),
            }
        )
    out = pd.DataFrame(rows)
    nfac = out.loc[out["variant"] == "nfac", "cpu_ms"]
    out["cpu x NFAC"] = out["cpu_ms"] / nfac.iloc[0] if len(nfac) else np.nan
    return out


def report(results: Path, docs: Path) -> None:
    docs.mkdir(parents=True, exist_ok=True)
    parts = []
    for world in WORLDS:
        dirs = finished(world, results)
        if not dirs:
            continue
        labelled = [f"{v}={p}" for v, p in dirs.items()]
        subprocess.run(
            [
                str(BIN / "nfac-report"),
                *labelled,
                "-o",
                str(docs / world),
                "--title",
                f"The NFAC family on {world}",
            ],
            check=True,
            cwd=ROOT,
        )
        t = table(world, dirs)
        parts.append(f"## {world.capitalize()}\n\n{t.to_markdown(index=False, floatfmt='.3g')}\n")
    (docs / "results.md").write_text(
        "# The NFAC family benchmark: episodes to the paper's claims and cost\n\n"
        "Generated by `python benchmarks/family.py report` from the committed campaigns in "
        "`benchmarks/results/family/` (definition: `sweeps/campaign/family.yaml`). `claim`: "
        "Acrobot, the first episode at which 75% of the runs have reached the goal; Cartpole, "
        "the first at which 25% have held the pole 500 steps. `cpu_ms`: CPU-milliseconds per "
        "agent-episode; `epochs`: Rprop epochs per update (NFAC's fits; PeNFAC's Adam steps "
        "are not epochs). Figures and statistics per world: `<world>/report.md`.\n\n"
        + "\n".join(parts)
    )
    print(f"wrote {docs / 'results.md'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    go = sub.add_parser("run", help="run (or resume) the variants' campaigns on one world")
    go.add_argument("--world", choices=WORLDS, required=True)
    go.add_argument("--only", nargs="*", choices=list(VARIANTS), default=[])
    go.add_argument("--workers", type=int, default=2)
    go.add_argument("extra", nargs="*", help="more nfac-campaign overrides (after --)")
    parser.add_argument("--results", type=Path, default=RESULTS, help="the campaigns' folder")
    parser.add_argument("--docs", type=Path, default=DOCS, help="where the report goes")
    sub.add_parser("report", help="docs/nfac-family/ from the committed campaigns")
    args = parser.parse_args()
    results, docs = args.results.resolve(), args.docs.resolve()
    if args.what == "run":
        run(args.world, args.only, args.workers, args.extra, results)
    else:
        report(results, docs)


if __name__ == "__main__":
    main()
