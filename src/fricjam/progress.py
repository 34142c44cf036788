"""Progress of a loop over a known number of items (packings, mode analyses, responses).

``Progress(total, label)`` is told after each item (``update``) and reports

- done / total and the percentage done,
- rate = done / elapsed (items per second, shown per s, min or h),
- elapsed wall time since the reporter was made,
- estimated time left = (total - done) / rate, i.e. the mean time per item so far times
  the items left (unknown before the first item).

Where it reports depends on the stream (stderr by default):

- not a terminal (a Snakemake rule log, a pipe, a file): one complete line per item,
  ``LABEL: DONE/TOTAL NOTE (PCT%, RATE, elapsed E, ETA T)``, flushed at once, so a
  killed job's log shows how far it got;
- a terminal: one line redrawn in place (carriage return), ``LABEL [####----] DONE/TOTAL
  PCT% RATE elapsed E ETA T NOTE``, cut to the terminal width, redrawn at most every
  ``min_interval`` seconds and always on the last item, ended with a newline by ``close``.

Usage::

    with Progress(len(items), "fricjam modes") as progress:
        for item in items:
            ...
            progress.update(note=f"{status} phi={phi:.6f}")
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from typing import Callable, TextIO

BAR_WIDTH = 24


def format_duration(seconds: float) -> str:
    """``1.23s``, ``4.5min`` or ``2.01h``; ``?`` for an unknown (None, NaN, inf) duration."""
    if seconds is None or not seconds == seconds or seconds == float("inf"):
        return "?"
    if seconds < 60:
        return f"{seconds:.2f}s"
    if seconds < 3600:
        return f"{seconds / 60:.1f}min"
    return f"{seconds / 3600:.2f}h"


def format_rate(per_second: float | None) -> str:
    """Items per second, minute or hour, whichever gives a number >= 1 (3 digits)."""
    if per_second is None:
        return "?/s"
    for unit, scale in (("s", 1.0), ("min", 60.0)):
        if per_second >= 1.0 / scale:
            return f"{per_second * scale:.3g}/{unit}"
    return f"{per_second * 3600.0:.3g}/h"


class Progress:
    """Reporter of ``total`` items (see the module docstring).

    ``stream`` defaults to ``sys.stderr`` at construction; ``tty`` (default:
    ``stream.isatty()``) chooses the redrawn bar over one line per item; ``clock`` returns
    seconds (injectable for tests); ``min_interval`` throttles terminal redraws only.
    """

    def __init__(self, total: int, label: str, *, stream: TextIO | None = None,
                 tty: bool | None = None, clock: Callable[[], float] = time.perf_counter,
                 min_interval: float = 0.1):
        if total < 0:
            raise ValueError(f"total must be >= 0, got {total}")
        self.total = int(total)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        if tty is None:
            isatty = getattr(self.stream, "isatty", None)
            tty = bool(isatty and isatty())
        self.tty = tty
        self.clock = clock
        self.min_interval = min_interval
        self.start = clock()
        self.done = 0
        self.note = ""
        self._last_draw = None
        self._drawn = 0  # characters of the bar currently on the terminal line

    # ---------------------------------------------------------------- quantities

    @property
    def elapsed(self) -> float:
        return self.clock() - self.start

    def rate(self, elapsed: float | None = None) -> float | None:
        """Items per second so far; None before the first item or with no time elapsed."""
        elapsed = self.elapsed if elapsed is None else elapsed
        if self.done == 0 or elapsed <= 0:
            return None
        return self.done / elapsed

    def remaining(self, elapsed: float | None = None) -> float | None:
        """Estimated seconds left, (total - done) / rate; 0 when done, None when unknown."""
        if self.done >= self.total:
            return 0.0
        rate = self.rate(elapsed)
        return None if rate is None else (self.total - self.done) / rate

    # ---------------------------------------------------------------- formatting

    def line(self, elapsed: float | None = None) -> str:
        """The log line of the current state (non-terminal form)."""
        elapsed = self.elapsed if elapsed is None else elapsed
        note = f" {self.note}" if self.note else ""
        return (f"{self.label}: {self.done}/{self.total}{note} ({self._percent()}%, "
                f"{format_rate(self.rate(elapsed))}, elapsed {format_duration(elapsed)}, "
                f"ETA {format_duration(self.remaining(elapsed))})")

    def bar(self, elapsed: float | None = None) -> str:
        """The terminal form: a bar of ``BAR_WIDTH`` cells, then the same numbers."""
        elapsed = self.elapsed if elapsed is None else elapsed
        filled = BAR_WIDTH if self.total == 0 else BAR_WIDTH * self.done // self.total
        note = f" {self.note}" if self.note else ""
        return (f"{self.label} [{'#' * filled}{'-' * (BAR_WIDTH - filled)}] "
                f"{self.done}/{self.total} {self._percent()}% "
                f"{format_rate(self.rate(elapsed))} elapsed {format_duration(elapsed)} "
                f"ETA {format_duration(self.remaining(elapsed))}{note}")

    def _percent(self) -> int:
        return 100 if self.total == 0 else 100 * self.done // self.total

    # ---------------------------------------------------------------- reporting

    def update(self, n: int = 1, note: str = "") -> None:
        """Count ``n`` more items done; ``note`` (e.g. the item's status) joins the report."""
        self.done += n
        self.note = note
        now = self.clock()
        elapsed = now - self.start
        if not self.tty:
            self.stream.write(self.line(elapsed) + "\n")
            self.stream.flush()
            return
        last = self.done >= self.total
        if (not last and self._last_draw is not None
                and now - self._last_draw < self.min_interval):
            return
        self._last_draw = now
        # stay on one terminal row, or the carriage return cannot reach the start
        text = self.bar(elapsed)[: max(self._columns() - 1, 20)]
        self.stream.write("\r" + text + " " * max(self._drawn - len(text), 0))
        self.stream.flush()
        self._drawn = len(text)

    def _columns(self) -> int:
        """Width of the stream's terminal; $COLUMNS or 80 when it reports none."""
        try:
            columns = os.get_terminal_size(self.stream.fileno()).columns
        except (AttributeError, OSError, ValueError):
            columns = 0
        return columns if columns > 0 else shutil.get_terminal_size().columns

    def close(self) -> None:
        """End the terminal line (nothing to do in the per-line form)."""
        if self.tty and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = 0

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
