"""Where the Figure 2 studies stand, read from their committed journals (``studies/*.log``):
trials done of each budget, what they took, what the rest projects to, the baseline's tuning score
and the best so far. The budgets are the Makefile's study targets'.

    python benchmarks/studies.py                      # print the table
    python benchmarks/studies.py --write docs/tuning.md  # and replace it there, between markers

Times are each trial's wall time as its worker recorded it (one thread per worker; on a machine
shared with other work, wall time exceeds CPU time).
"""

from __future__ import annotations

import argparse
import re
import statistics
from pathlib import Path

import optuna
from optuna.storages.journal import JournalFileBackend
from optuna.trial import TrialState

from nfac.tune.estimate import MEASURED, study_cost
from nfac.tune.study import counted

ROOT = Path(__file__).resolve().parents[1]
BEGIN, END = "<!-- studies table: benchmarks/studies.py -->", "<!-- end of studies table -->"
TARGET = re.compile(
    r"^study-(\w+)-(\w+):[^\n]*\n\t[^\n]*?trials=(\d+) episodes=(\d+)", re.MULTILINE
)
REEVALUATE = 16 / 8  # reevaluate.population / population in the Makefile's STUDY: whole trials


def hours(seconds: float) -> str:
    """Worker-hours (each trial's wall time on one thread)."""
    return f"{seconds / 3600:.2f} h" if seconds >= 360 else f"{seconds / 60:.0f} min"


def budgets() -> dict[str, tuple[int, int]]:
    """``{"nfac-cartpole": (trials, episodes)}`` from the Makefile's study targets."""
    text = (ROOT / "Makefile").read_text()
    return {f"{a}-{w}": (int(t), int(e)) for a, w, t, e in TARGET.findall(text)}


def row(name: str, trials: int, episodes: int) -> list[str]:
    path = ROOT / "studies" / f"{name}.log"
    if not path.is_file():
        return [name, f"{trials} x 8 seeds x {episodes}", "not started", "", "", "", ""]
    storage = optuna.storages.JournalStorage(JournalFileBackend(str(path)))
    study = optuna.load_study(study_name=name, storage=storage)
    found = counted(study)
    cost = study_cost(found, trials)
    done = cost.finished + cost.failed
    spent = sum(cost.complete) + sum(cost.pruned)
    left = max(0, trials - done)
    per_trial = cost.per_trial()
    whole = statistics.fmean(cost.complete) if len(cost.complete) >= MEASURED else None
    if per_trial is not None and whole is not None:
        rest = hours(left * per_trial + 4 * whole * REEVALUATE)  # top 3 and the baseline
    else:
        rest = f"(fewer than {MEASURED} finished trials)"
    exported = study.user_attrs.get("exported")
    if exported:  # finished: re-evaluated and written out
        rest = f"none: exported trial {exported['trial']}"
    finished = [t for t in found if t.state == TrialState.COMPLETE]
    base = next((t for t in finished if t.user_attrs.get("baseline")), None)
    best = None
    if finished:
        pick = min if study.direction == optuna.study.StudyDirection.MINIMIZE else max
        best = pick(finished, key=lambda t: t.value)
    return [
        name,
        f"{trials} x 8 seeds x {episodes}",
        f"{done}: {len(cost.complete)} complete, {len(cost.pruned)} pruned, {cost.failed} failed",
        hours(spent),
        rest,
        f"{base.value:.1f}" if base else "",
        f"{best.value:.1f} (trial {best.number})" if best else "",
    ]


def table() -> str:
    head = [
        "study",
        "budget (trials x seeds x episodes)",
        "trials done",
        "spent (worker time)",
        "projected rest (incl. re-evaluation)",
        "baseline score",
        "best score",
    ]
    rows = [row(name, *budget) for name, budget in budgets().items()]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="a Markdown file holding the table's markers")
    args = parser.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    text = table()
    print(text)
    if args.write:
        doc = args.write.read_text()
        if BEGIN not in doc or END not in doc:
            raise SystemExit(f"studies.py: {args.write} has no {BEGIN} ... {END} markers")
        start, stop = doc.index(BEGIN) + len(BEGIN), doc.index(END)
        args.write.write_text(doc[:start] + "\n" + text + "\n" + doc[stop:])


if __name__ == "__main__":
    main()
