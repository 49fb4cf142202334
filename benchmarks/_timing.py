"""The measuring helpers of the benchmarks: median wall time of repeated calls, peak allocation,
and what the machine was doing (the figures of a loaded machine are not a quiet one's)."""

from __future__ import annotations

import os
import statistics
import time
import tracemalloc


def median_time(fn, repeat: int = 7) -> float:
    """Median over ``repeat`` calls of ``fn()`` [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def peak_alloc_mb(fn) -> float:
    """Peak memory allocated while ``fn()`` runs, above what was allocated before it [MB]
    (tracemalloc, to which numpy reports its array buffers)."""
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        fn()
        return (tracemalloc.get_traced_memory()[1] - base) / 2**20
    finally:
        tracemalloc.stop()


def machine() -> dict:
    """The load the figures were measured under: the 1-minute load average (at the end of the run),
    the CPU count and the BLAS/OpenMP thread setting."""
    return {"load_avg_1min": round(os.getloadavg()[0], 2), "cpu_count": os.cpu_count(),
            "omp_num_threads": os.environ.get("OMP_NUM_THREADS", "")}
