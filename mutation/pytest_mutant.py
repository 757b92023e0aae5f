"""One mutant's test run (mutation/run.py's test command, run in its copy of the tree): finds the
module cosmic-ray mutated, the one that differs from its pristine copy, and runs that module's
tests (``run.tests_of``), stopping at the first failure. Exit code: pytest's (0: it survived)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from run import DESELECT, MODULES, PRISTINE, tests_of


def mutated() -> list[str]:
    return [m for m in MODULES if Path(m).read_bytes() != (Path(PRISTINE) / m).read_bytes()]


def main() -> int:
    modules = mutated()
    files = [t for m in modules for t in tests_of(m)] if modules else []
    files = [t for t in dict.fromkeys(files) if Path(t).is_file()]  # an older suite may lack one
    if not files:  # nothing mutated (or no tests of it): the whole list, rather than nothing
        files = [t for t in dict.fromkeys(tests_of("") + tests_of("envs/")) if Path(t).is_file()]
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider"]
    return subprocess.run([*command, "-k", DESELECT, *files]).returncode


if __name__ == "__main__":
    sys.exit(main())
