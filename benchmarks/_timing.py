"""The one timing helper of the benchmarks: median wall time of repeated calls."""

from __future__ import annotations

import statistics
import time


def median_time(fn, repeat: int = 7) -> float:
    """Median over ``repeat`` calls of ``fn()`` [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
