"""Timing shared by the benchmarks."""

from __future__ import annotations

import time


def best_of(fn, repeat: int = 3) -> tuple[float, object]:
    """The shortest of ``repeat`` runs of ``fn()`` (s) and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out
