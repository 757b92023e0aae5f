"""Progress that a terminal and a cluster log can both keep.

On a terminal: a tqdm bar (tqdm's ``disable=None`` turns it off when stderr is not a TTY). Piped,
redirected or under SLURM: no bar frames at all, but a plain log line every ``LOG_EVERY`` seconds
(through ``logging``, so Hydra also writes it to the run's own log file).

``Progress`` is fed by the loop that does the work (``nfac-train``); ``PolledBar`` polls work
done in other processes (a campaign's chunks, a study's workers), which cannot reach the bar.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable

from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

LOG_EVERY = 60.0  # seconds between plain progress lines when there is no terminal


class Progress:
    """``update(n)`` and ``note(text)`` feed a bar or, without a terminal, timed log lines."""

    def __init__(
        self,
        total: int,
        desc: str,
        enabled: bool = True,
        logger: logging.Logger | None = None,
        every: float = LOG_EVERY,
        initial: int = 0,
        unit: str = "ep",
        noun: str = "agent-episodes",
    ):
        self.noun = noun
        self.bar = tqdm(
            total=total,
            initial=initial,
            unit=unit,
            desc=desc,
            disable=None if enabled else True,  # None: off without a TTY
            dynamic_ncols=True,
        )
        self.total, self.desc, self.n, self.initial, self.text = total, desc, initial, initial, ""
        # plain lines only where a bar was wanted but there is no terminal to draw it on
        self.lines = enabled and self.bar.disable
        self.log = logger or logging.getLogger("nfac.progress")
        self.every, self.started = every, time.monotonic()
        self.last = self.started

    def update(self, n: int) -> None:
        self.n += n
        self.bar.update(n)
        self._maybe_log()

    def note(self, text: str) -> None:
        """Text after the count (``at goal 3/16``); drawn at the bar's next refresh, not forced."""
        self.text = text
        self.bar.set_postfix_str(text, refresh=False)  # a forced refresh would flood a log
        self._maybe_log()

    def _maybe_log(self) -> None:
        now = time.monotonic()
        if self.lines and now - self.last >= self.every:
            self.last = now
            self.log.info("%s", self.line(now))

    def line(self, now: float | None = None) -> str:
        """``desc: 120/480 agent-episodes (25%), 3.1 min elapsed, ~9 min left; text``."""
        elapsed = (now or time.monotonic()) - self.started
        share = self.n / self.total if self.total else 1.0
        rate = (self.n - self.initial) / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.n) / rate / 60 if rate > 0 else float("nan")
        eta = f", ~{left:.0f} min left" if left == left else ""
        text = f"; {self.text}" if self.text else ""
        return (
            f"{self.desc}: {self.n}/{self.total} {self.noun} ({100 * share:.0f}%), "
            f"{elapsed / 60:.1f} min elapsed{eta}{text}"
        )

    def close(self) -> None:
        self.bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class PolledBar:
    """A ``Progress`` whose count is polled: ``poll()`` returns ``(done, note)`` from what the
    workers leave behind (progress files, a study's storage), read every ``every`` seconds in a
    thread and on ``refresh()``. Disabled, it polls nothing (the storage may be remote)."""

    def __init__(
        self,
        total: int,
        desc: str,
        poll: Callable[[], tuple[int, str]],
        enabled: bool = True,
        logger: logging.Logger | None = None,
        every: float = 1.0,
        unit: str = "ep",
        noun: str = "agent-episodes",
    ):
        self.poll, self.enabled, self.every = poll, enabled, every
        done, text = poll() if enabled else (0, "")
        # what was done before this session is the bar's start, so its rate and ETA are this
        # session's
        self.bar = Progress(total, desc, enabled, logger, initial=done, unit=unit, noun=noun)
        self.bar.note(text)
        self._lock = threading.Lock()  # the poller and the caller's refresh() share the bar
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._redirect = logging_redirect_tqdm()

    def refresh(self) -> None:
        if not self.enabled:
            return
        with self._lock:
            done, text = self.poll()
            self.bar.note(text)
            self.bar.update(max(0, done - self.bar.n))

    def _loop(self) -> None:
        while not self._stop.wait(self.every):
            with contextlib.suppress(Exception):  # a busy storage, a file being replaced
                self.refresh()

    def __enter__(self) -> PolledBar:
        if self.enabled:
            self._redirect.__enter__()  # log lines above the bar, not through it
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        try:
            if self.enabled:
                self._stop.set()
                self._thread.join()
                with contextlib.suppress(Exception):  # the last count never hides an error
                    self.refresh()
        finally:
            self.bar.close()
            if self.enabled:
                self._redirect.__exit__(*exc)
