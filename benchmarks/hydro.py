"""Benchmark: one design on the default mesh and frequency grid (acceptance: < 90 s on 2 cores).

Prints ONE JSON line. ``--repeat N`` runs the full solve N times (median reported; the default
is one run, 50-90 s each on this machine; docs/acceptance.md's median of three is ``--repeat 3``); the
Green-function tabulations are warmed up first so that they are not counted. The baseline, in the
same run and interleaved with it (alternating which runs first), is the same solve in double precision (``--baseline float64``,
the default; ``--baseline none`` skips it): ``speedup_vs_baseline`` and the largest difference of
the coefficients relative to each variable's largest value (docs/hydrodynamics.md, "Precision").
Run it with both cores (not with the workers' OMP_NUM_THREADS=1).
Usage: ``.venv/bin/python benchmarks/hydro.py [--spacing 24 --heave-plate-height 4.5] [--repeat 1]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import machine  # noqa: E402

from model.hull import design_platform, geometry_of  # noqa: E402
from model.hydrodynamics import GREEN_FUNCTION_PRECISION, default_frequency_grid, solve_hydrodynamics  # noqa: E402

COMPARED = ("added_mass", "radiation_damping", "excitation_force", "mean_drift_force", "reference_added_mass")


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--spacing", type=float, default=24.0)
    p.add_argument("--heave-plate-height", type=float, default=4.5)
    p.add_argument("--water-depth", type=float, default=130.0)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--baseline", choices=("float64", "none"), default="float64",
                   help="precision of the same-run baseline solve (default float64)")
    a = p.parse_args()
    design = design_platform(a.spacing, a.heave_plate_height)
    t0 = time.perf_counter()
    geometry = geometry_of(design)
    coarse = min(5.0, geometry.heave_plate_radius - geometry.column_radius)  # coarsest mesh this hull allows
    precisions = [GREEN_FUNCTION_PRECISION] + ([] if a.baseline == "none" else [a.baseline])
    for precision in precisions:  # warm-up: imports, each precision's tabulation
        solve_hydrodynamics(design, [0.6], float("inf"), coarse, precision=precision)
    warm = time.perf_counter() - t0
    walls = {p: [] for p in precisions}
    results = {}
    for repeat in range(a.repeat):
        for precision in (precisions if repeat % 2 == 0 else precisions[::-1]):  # alternate who runs first
            t = time.perf_counter()
            results[precision] = solve_hydrodynamics(design, None, a.water_depth, precision=precision)
            walls[precision].append(time.perf_counter() - t)
    ds = results[GREEN_FUNCTION_PRECISION]
    median = statistics.median(walls[GREEN_FUNCTION_PRECISION])
    baseline = {}
    if a.baseline != "none":
        ref = results[a.baseline]
        baseline = {
            "baseline_precision": a.baseline,
            "baseline_wall_seconds_median": statistics.median(walls[a.baseline]),
            "baseline_wall_seconds": walls[a.baseline],
            "speedup_vs_baseline": statistics.median(walls[a.baseline]) / median,
            "max_difference_vs_baseline": {
                v: float(np.max(np.abs(ds[v].values - ref[v].values)) / np.max(np.abs(ref[v].values))) for v in COMPARED},
        }
    import resource

    print(json.dumps({
        "benchmark": "hydro", "spacing": a.spacing, "heave_plate_height": a.heave_plate_height,
        "water_depth": a.water_depth, "frequencies": int(default_frequency_grid().size) + 1,
        "panels": int(ds.attrs["nb_hull_faces"] + ds.attrs["nb_lid_faces"]), "panels_around": int(ds.attrs["panels_around"]),
        "precision": GREEN_FUNCTION_PRECISION, "repeats": a.repeat, "wall_seconds_median": median,
        "wall_seconds": walls[GREEN_FUNCTION_PRECISION],
        "seconds_per_frequency": median / (default_frequency_grid().size + 1),
        "warmup_seconds": warm, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "limit_seconds": 90.0, **baseline, "machine": machine(),
    }))


if __name__ == "__main__":
    main()
