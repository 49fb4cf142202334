"""Benchmark: one design on the default mesh and frequency grid (acceptance: < 90 s on 2 cores).

Prints ONE JSON line. ``--repeat N`` runs the full solve N times (median reported); the
Green-function tabulation is warmed up first so that it is not counted.
Usage: ``.venv/bin/python benchmarks/hydro.py [--spacing 24 --heave-plate-height 4.5] [--repeat 1]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model.hull import design_platform, geometry_of  # noqa: E402
from model.hydrodynamics import default_frequency_grid, solve_hydrodynamics  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--spacing", type=float, default=24.0)
    p.add_argument("--heave-plate-height", type=float, default=4.5)
    p.add_argument("--water-depth", type=float, default=130.0)
    p.add_argument("--repeat", type=int, default=1)
    a = p.parse_args()
    design = design_platform(a.spacing, a.heave_plate_height)
    t0 = time.perf_counter()
    geometry = geometry_of(design)
    coarse = min(5.0, geometry.heave_plate_radius - geometry.column_radius)  # coarsest mesh this hull allows
    solve_hydrodynamics(design, [0.6], float("inf"), coarse)  # warm-up: imports, tabulation
    warm = time.perf_counter() - t0
    walls, ds = [], None
    for _ in range(a.repeat):
        t = time.perf_counter()
        ds = solve_hydrodynamics(design, None, a.water_depth)
        walls.append(time.perf_counter() - t)
    import resource

    print(json.dumps({
        "benchmark": "hydro", "spacing": a.spacing, "heave_plate_height": a.heave_plate_height,
        "water_depth": a.water_depth, "frequencies": int(default_frequency_grid().size) + 1,
        "panels": int(ds.attrs["nb_hull_faces"] + ds.attrs["nb_lid_faces"]), "panels_around": int(ds.attrs["panels_around"]),
        "repeats": a.repeat, "wall_seconds_median": statistics.median(walls), "wall_seconds": walls,
        "seconds_per_frequency": statistics.median(walls) / (default_frequency_grid().size + 1),
        "warmup_seconds": warm, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "limit_seconds": 90.0,
    }))


if __name__ == "__main__":
    main()
