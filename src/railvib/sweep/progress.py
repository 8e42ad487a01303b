"""A one-line progress bar on a terminal (nothing at all when the stream is not a terminal)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """``Progress(total)``; ``update(n)`` after each chunk, ``close()`` at the end.

    Draws ``sweep  42% |########        | 4 200/10 000 points  3.1 s  1 350 points/s`` on ``stream``
    (stderr by default) when it is a terminal, at most ten times a second.
    """

    def __init__(self, total: int, stream: TextIO | None = None, enabled: bool | None = None, width: int = 24):
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)()) if enabled is None else enabled
        self.total, self.done, self.width = max(int(total), 0), 0, width
        self._t0 = time.perf_counter()
        self._last = 0.0

    def update(self, count: int) -> None:
        self.done += int(count)
        now = time.perf_counter()
        if self.enabled and (now - self._last > 0.1 or self.done >= self.total):
            self._last = now
            self._draw(now)

    def _draw(self, now: float) -> None:
        frac = self.done / self.total if self.total else 1.0
        fill = round(frac * self.width)
        dt = now - self._t0
        rate = self.done / dt if dt > 0 else 0.0
        self.stream.write(f"\rsweep {frac:4.0%} |{'#' * fill}{' ' * (self.width - fill)}| "
                          f"{self.done:,}/{self.total:,} points  {dt:.1f} s  {rate:,.0f} points/s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self._draw(time.perf_counter())
            self.stream.write("\n")
            self.stream.flush()
