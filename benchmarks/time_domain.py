"""Speed of the nonlinear time domain: `python benchmarks/time_domain.py` prints one JSON line.

A 200 s run (0.1 s steps, the study default of ``[time_domain]``) of the optimum at 13.9 m/s,
Tp 9.5 s, with the wave components of a one-hour run (1522, as a study's hour has), so its cost
per step is an hour's: run_200s_median_s (median of repeated runs), hour_estimate_s (that
scaled to 3900 s, transient included), and direct_sums_ratio: the same run with the wave sums
evaluated directly at every Runge-Kutta stage (the method until 2026-12-23, sum over the
components per stage) divided by run_200s_median_s (same process, same run). Memory: the peak
allocated during a 200 s and a 400 s run (tracemalloc); with ``--hour-memory`` also the peak of a
real one-hour run at the study's 0.1 s step (hour_peak_alloc_mb; about 3 minutes under
tracemalloc). The short runs' straight line does not predict the hour: it gave 125 MB where the
hour allocates 174 MB (2026-12-24), so the hour is measured, not extrapolated. Coarse 4 m mesh
(benchmarks/_common.py): the panel resolution does not change the time-stepping cost."""

from __future__ import annotations

import argparse
import json
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _common import coarse_model, machine, median_time, peak_alloc_mb  # noqa: E402

import numpy as np  # noqa: E402

import model.time_domain as td  # noqa: E402
from model.environment import paper_load_cases  # noqa: E402
from model.load_case import solve_wind_speed  # noqa: E402

SIMULATED = 200.0  # [s]
HOUR = 3900.0  # [s] one hour plus the 300 s transient


class _DirectSums(td.PhasorSums):
    """The baseline: sum over the components at every stage (O(n_components) each)."""

    def at(self, m: int) -> np.ndarray:
        return np.exp(1j * self.omega * (m * self.tau)) @ self.coefficients


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hour-memory", action="store_true", help="also measure the peak allocation of a one-hour run")
    args = p.parse_args()
    dm = coarse_model()
    case = [c for c in paper_load_cases() if c.wind_speed == 13.9][1]
    res = solve_wind_speed(dm, [case]).cases[0]
    n = td.wave_component_count(HOUR)
    real = td.simulate

    def with_hour_components(*args, **kwargs):
        return real(*args, **kwargs, n_wave_components=n)

    td.simulate = with_hour_components
    run = lambda: td.simulate_case(dm, res, duration=SIMULATED, transient=0.0, time_step=0.1, output_step=0.1, seed=1)
    fast_series = run().series
    fast = median_time(run, repeat=3)
    peak_200 = peak_alloc_mb(run)
    peak_400 = peak_alloc_mb(lambda: td.simulate_case(dm, res, duration=2 * SIMULATED, transient=0.0, time_step=0.1,
                                                     output_step=0.1, seed=1))
    blocked = td.PhasorSums
    td.PhasorSums = _DirectSums
    direct_series = run().series
    direct = median_time(run, repeat=3)
    td.PhasorSums = blocked
    td.simulate = real
    hour = None
    if args.hour_memory:
        hour = peak_alloc_mb(lambda: td.simulate_case(dm, res, duration=HOUR - 300.0, transient=300.0, time_step=0.1,
                                                      output_step=0.1, seed=1))
    scale = np.abs(direct_series.values).max(axis=0) + 1e-30
    print(json.dumps({
        "run_200s_median_s": round(fast, 3), "hour_estimate_s": round(fast * HOUR / SIMULATED, 1),
        "direct_sums_median_s": round(direct, 3), "direct_sums_ratio": round(direct / fast, 2),
        "wave_components": n, "peak_alloc_200s_mb": round(peak_200, 2), "peak_alloc_400s_mb": round(peak_400, 2),
        "hour_peak_alloc_mb": None if hour is None else round(hour, 1),
        "max_relative_difference": float(np.max(np.abs(fast_series.values - direct_series.values) / scale)),
        "machine": machine(),
    }))


if __name__ == "__main__":
    main()
