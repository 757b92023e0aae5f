"""The commands' one error and exit policy.

Bad input is one line on stderr naming the problem and the fix, and exit code 2; an interrupt
(Ctrl-C) is one line saying what was kept, and 130; a run that went wrong part-way is 1. No
traceback, unless asked for with ``HYDRA_FULL_ERROR=1`` (Hydra's own switch) or ``NFAC_DEBUG=1``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import NoReturn

BAD_INPUT, FAILED, INTERRUPTED = 2, 1, 130


def full_errors() -> bool:
    """Tracebacks on request: ``HYDRA_FULL_ERROR=1`` or ``NFAC_DEBUG=1``."""
    return "1" in (os.environ.get("HYDRA_FULL_ERROR"), os.environ.get("NFAC_DEBUG"))


def fail(prog: str, message: str, code: int = BAD_INPUT) -> NoReturn:
    """A one-line error for the user and exit ``code``, no traceback (unless ``full_errors``)."""
    if full_errors() and sys.exception() is not None:
        raise sys.exception()
    print(f"{prog}: error: {message}", file=sys.stderr)
    sys.exit(code)


def failed(prog: str, summary: str, details: Iterable[str] = ()) -> NoReturn:
    """A run that went wrong part-way (failed chunks, dead workers): ``prog: summary``, a line per
    detail, exit 1. What finished is kept; the message says how to go on."""
    print(f"{prog}: {summary}", file=sys.stderr)
    for line in details:
        print(f"  {line}", file=sys.stderr)
    sys.exit(FAILED)


def interrupted(prog: str, kept: str) -> NoReturn:
    """Ctrl-C: say what was kept (``kept``), exit 130."""
    print(f"{prog}: interrupted; {kept}", file=sys.stderr)
    sys.exit(INTERRUPTED)


@contextmanager
def user_errors(
    prog: str,
    errors: tuple[type[BaseException], ...],
    kept: str,
    cleanup: Callable[[], None] = lambda: None,
) -> Iterator[None]:
    """Inside: ``errors`` (bad input) become ``fail``, Ctrl-C becomes ``interrupted(prog, kept)``;
    ``cleanup`` runs first in both cases (e.g. removing a directory that holds nothing yet)."""
    try:
        yield
    except errors as e:
        cleanup()
        fail(prog, str(e))
    except KeyboardInterrupt:
        cleanup()
        interrupted(prog, kept)
