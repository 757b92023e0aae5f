"""Shell completion without the internal config groups.

``per_world`` and ``preset_agent`` are config groups only so that Hydra can fold per-world and
preset values into ``agent`` (``zoo`` holds the SB3 agents' tables, which the settings read);
a user never sets them (``preset=`` and ``tuned=`` are the user's
choices). Hydra's completion plugin lists every group, so
the commands filter its answer to a completion query (``-sc query=bash``, what the installed
completion function calls) before it reaches the shell.
"""

from __future__ import annotations

import contextlib
import io
import sys
from collections.abc import Callable

INTERNAL = ("per_world", "preset_agent", "zoo")  # zoo: the SB3 agents' tables, read as data


def _internal(word: str) -> bool:
    group = word.lstrip("+~").split("=")[0].split("@")[0].split("/")[0]
    return group in INTERNAL


def is_query(args: list[str]) -> bool:
    flags = ("-sc", "--shell-completion", "--shell_completion")
    return any(a in flags for a in args) and any(a.startswith("query=") for a in args)


def run(main: Callable[[], None], args: list[str] | None = None) -> None:
    """Run a Hydra main; for a completion query, drop the internal groups from its answer."""
    if not is_query(sys.argv[1:] if args is None else args):
        main()
        return
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main()
    for line in out.getvalue().splitlines():
        print(" ".join(w for w in line.split(" ") if not _internal(w)))
