"""A sampled mutation-testing run (cosmic-ray) over the engine, the worlds' rules, the results
store, the key numbers and their statistics: ``make mutation`` (``SAMPLE=24 SEED=0 TESTS=HEAD``).

cosmic-ray mutates source files in place, so the run works in a temporary copy of the committed
tree (``git archive``), never in the work tree. Every mutant of the modules below is listed, a
seeded random sample of them is run (the others are marked skipped: a full run is hours on a
shared 2-core machine), and each sampled mutant runs the fast tests of its module and of what is
built on it (``tests_of``; mutation/pytest_mutant.py), stopping at the first failure.
``TESTS=<rev>`` takes the tests from another commit (the kill rate of an
older suite against the same mutants). Prints the kill rate and the surviving mutants' diffs.
"""

from __future__ import annotations

import argparse
import io
import json
import random
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

ROOT = Path(__file__).resolve().parent.parent
MODULES = [
    # the engine: rounds, flags, episodes; the agents' updates; fits, nets, Rprop, exploration
    "nfac/engine/population.py",
    "nfac/engine/agents/common.py",
    "nfac/engine/agents/nfac.py",
    "nfac/engine/agents/cacla.py",
    "nfac/engine/agents/random.py",
    "nfac/engine/buffer.py",
    "nfac/engine/fit.py",
    "nfac/engine/rprop.py",
    "nfac/engine/nets.py",
    "nfac/engine/explore.py",
    "nfac/engine/inputs.py",
    "envs/tasks.py",  # the worlds' rules
    # the results store: atomic writes, manifests, checkpoints, policies, a run into its files
    "nfac/store/results.py",
    "nfac/store/checkpoint.py",
    "nfac/store/policy.py",
    "nfac/store/models.py",
    "nfac/store/training.py",
    "analysis/keynumbers.py",  # the key numbers
    "analysis/stats.py",  # their statistics
]
# Left out, with why (docs/testing.md): the numba kernel (compiled.py, kernel.py: a mutant
# recompiles it, and its tests compare it bit for bit with the torch path, minutes a mutant), the
# NFAC family (offnfac, penfac, episodes, traces, adam: tests/test_nfac_family.py is 2.5 min),
# SB3's baselines and the cost estimate (they train SB3 models or time runs).
# each mutant runs the fast tests of its module and of what is built on it, quickest killers first,
# stopping at the first failure (mutation/pytest_mutant.py finds which module a mutant is in)
WORLDS = ["tests/test_rules.py", "tests/test_worlds.py"]
ENGINE = [
    "tests/test_agents.py",
    "tests/test_inputs.py",
    "tests/test_population.py",
    "tests/test_nets_rprop.py",
]
STORE = [
    "tests/test_results_store.py",
    "tests/test_policy.py",
    "tests/test_checkpoint.py",
    "tests/test_training.py",
]
ANALYSIS = ["tests/test_analysis_stats.py", "tests/test_analysis_keynumbers.py"]


def tests_of(module: str) -> list[str]:
    """The test files a mutant of ``module`` runs, in order."""
    if module.startswith("analysis/"):
        return ANALYSIS
    if module.startswith("nfac/store/"):
        return STORE
    if module.startswith("envs/"):
        return WORLDS + ENGINE + STORE
    return ENGINE + STORE  # the engine: the worlds' tests do not run it


# the slowest population cases (10-15 s each under load) are left out of every mutant's run
DESELECT = "not pickled and not kw0 and not frozen"
TIMEOUT = 300.0  # seconds per mutant: a mutant that hangs counts as killed
PRISTINE = ".pristine"


def tree(rev: str, paths: list[str], into: Path) -> None:
    """Extract ``paths`` of commit ``rev`` into ``into``."""
    data = subprocess.run(
        ["git", "archive", "--format=tar", rev, *paths], cwd=ROOT, check=True, capture_output=True
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")


def config(work: Path) -> Path:
    """cosmic-ray's settings for the tree in ``work``, and a pristine copy of every module under
    ``work/.pristine`` (how mutation/pytest_mutant.py tells which one is mutated)."""
    for module in MODULES:
        (work / PRISTINE / module).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(work / module, work / PRISTINE / module)
    command = [sys.executable, "mutation/pytest_mutant.py"]
    path = work / "cosmic-ray.toml"
    path.write_text(
        "[cosmic-ray]\n"
        f"module-path = {json.dumps(MODULES)}\n"
        f"timeout = {TIMEOUT}\n"
        "excluded-modules = []\n"
        f'test-command = "{" ".join(command)}"\n\n'
        '[cosmic-ray.distributor]\nname = "local"\n'
    )
    return path


def sample(session: Path, n: int, seed: int, only: list[dict] | None = None) -> int:
    """Keep a seeded random sample of ``n`` mutants (``only``: those of it that are among these
    outcomes' mutants); mark the others skipped. Returns the total."""
    with use_db(str(session), WorkDB.Mode.open) as db:
        # job ids are random: sort by the mutation itself, so a seed picks the same mutants of
        # the same source whatever the session (and TESTS= compares suites on the same mutants)
        items = sorted(db.pending_work_items, key=_identity)
        chosen = random.Random(seed).sample(items, min(n, len(items)))
        if only is not None:
            wanted = [{k: o[k] for k in ("module", "line", "operator", "occurrence")} for o in only]
            chosen = [w for w in chosen if _where(w) in wanted]
        keep = {w.job_id for w in chosen}
        skipped = WorkResult(worker_outcome=WorkerOutcome.SKIPPED)
        db.set_multiple_results([w.job_id for w in items if w.job_id not in keep], skipped)
        return len(items)


def _identity(item) -> tuple:
    return tuple(
        (str(m.module_path), m.operator_name, m.occurrence, tuple(m.start_pos))
        for m in item.mutations
    )


def _where(item) -> dict:
    m = item.mutations[0]
    return {
        "module": str(m.module_path),
        "line": m.start_pos[0],
        "operator": m.operator_name,
        "occurrence": m.occurrence,
    }


def summary(session: Path, total: int) -> dict:
    with use_db(str(session), WorkDB.Mode.open) as db:
        ran = [
            (item, result)
            for item, result in db.completed_work_items
            if result.worker_outcome != WorkerOutcome.SKIPPED
        ]
    killed = [i for i, r in ran if r.test_outcome == TestOutcome.KILLED]
    survived = [(i, r) for i, r in ran if r.test_outcome == TestOutcome.SURVIVED]
    counted = len(killed) + len(survived)
    return {
        "mutants": total,
        "sampled": len(ran),
        "killed": len(killed),
        "survived": len(survived),
        "incompetent": len(ran) - counted,
        "kill_rate": round(len(killed) / counted, 3) if counted else None,
        "survivors": [r.diff for _, r in survived],
        # every sampled mutant and what became of it, to compare two suites mutant by mutant
        "outcomes": sorted(
            ({**_where(i), "outcome": str(r.test_outcome)} for i, r in ran),
            key=lambda w: (w["module"], w["line"], w["operator"], w["occurrence"]),
        ),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=24, help="mutants to run")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sample")
    parser.add_argument("--tests", default="HEAD", help="the commit whose tests/ to use")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "mutation")
    parser.add_argument(
        "--survivors-of",
        type=Path,
        help="an earlier run's summary: rerun only the sample's mutants that survived it",
    )
    args = parser.parse_args()
    only = None
    if args.survivors_of:
        outcomes = json.loads(args.survivors_of.read_text())["outcomes"]
        only = [o for o in outcomes if o["outcome"] == str(TestOutcome.SURVIVED)]
    commit = subprocess.run(  # resolved before the tree is taken: HEAD may move during the run
        ["git", "rev-parse", args.tests], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="nfac-mutation-") as tmp:
        work = Path(tmp)
        tree("HEAD", ["."], work)
        if args.tests != "HEAD":
            subprocess.run(["rm", "-rf", str(work / "tests")], check=True)
            tree(args.tests, ["tests"], work)
        cfg, session = config(work), work / "session.sqlite"
        cr = [str(Path(sys.executable).parent / "cosmic-ray")]
        subprocess.run([*cr, "init", str(cfg), str(session)], cwd=work, check=True)
        total = sample(session, args.sample, args.seed, only)
        subprocess.run([*cr, "exec", str(cfg), str(session)], cwd=work, check=True)
        result = {
            "tests": args.tests,
            "tests_commit": commit,
            "seed": args.seed,
            "survivors_of": str(args.survivors_of) if only is not None else None,
            **summary(session, total),
        }
    args.out.mkdir(parents=True, exist_ok=True)
    rerun = "-survivors" if only is not None else ""
    name = f"tests-{args.tests.replace('/', '_')}-seed{args.seed}-n{args.sample}{rerun}.json"
    (args.out / name).write_text(json.dumps(result, indent=2) + "\n")
    result.pop("outcomes")
    for diff in result.pop("survivors"):
        print(diff)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
