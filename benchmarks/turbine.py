"""Speed of the turbine model: prints ONE JSON line of medians over repeated runs.

- ``surface_s``: full BEM Cp/Ct/Cq surface on the default grid (73 TSR x 71 pitch x 50 elements);
- ``surface_hawc2_s``: the same surface with HAWC2's induction relation (``induction_correction="hawc2"``),
  and ``hawc2_over_buhl``, its ratio to ``surface_s`` measured in the same run;
- ``operating_table_s``: the 23-point steady operating table with gradients (cached surfaces);
- ``aero_loads_10k_s``: one vectorised ``aero_loads`` call on 10,000 points;
- ``tower_modes_s``: onshore + floating tower modes;
- baseline of the surface, same run: ``point_loop_s``, the BEM solved one (TSR, pitch) point per
  call over ``point_loop_points`` points spread over the grid, and ``loop_ratio``, that time per
  point times the grid's points over ``surface_s`` (what the vectorised surface saves);
- ``machine``: the load the figures were measured under.

Targets (issue 3): surface < 10 s, operating table < 1 s (docs/acceptance.md).

Usage: ``.venv/bin/python benchmarks/turbine.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import machine  # noqa: E402
from _timing import median_time as _median_time  # noqa: E402

import numpy as np  # noqa: E402

from model import rotor, tower  # noqa: E402

LOOP_POINTS = 60  # (TSR, pitch) points of the per-point baseline (the full 73 x 71 grid would take minutes)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=5)
    n = p.parse_args().repeat
    model = rotor.default_rotor()
    hawc2 = rotor.build_rotor(rotor.dtu10mw_blade(), rotor.dtu10mw_polars(), induction_correction="hawc2")
    s = rotor.default_surfaces()
    rng = np.random.default_rng(0)
    v = rng.uniform(4, 25, 10_000)
    w = rng.uniform(0.6, 1.05, 10_000)
    th = rng.uniform(0, 0.4, 10_000)

    def table():
        rotor._optimum.cache_clear()
        rotor.operating_table(surfaces=s)

    surface = _median_time(lambda: rotor.compute_surfaces(model), n)
    surface_hawc2 = _median_time(lambda: rotor.compute_surfaces(hawc2), n)
    grid = [(t, p) for t in rotor.DEFAULT_TSR for p in np.radians(rotor.DEFAULT_PITCH_DEG)]
    points = [grid[k] for k in np.linspace(0, len(grid) - 1, LOOP_POINTS).astype(int)]
    loop = _median_time(lambda: [rotor.bem_coefficients(model, t, p) for t, p in points], max(1, n // 2))
    figures = {
        "surface_s": surface,
        "point_loop_s": loop,
        "point_loop_points": LOOP_POINTS,
        "loop_ratio": loop / LOOP_POINTS * len(grid) / surface,
        "surface_hawc2_s": surface_hawc2,
        "hawc2_over_buhl": surface_hawc2 / surface,
        "surface_grid": [int(rotor.DEFAULT_TSR.size), int(rotor.DEFAULT_PITCH_DEG.size), int(model.r.size)],
        "operating_table_s": _median_time(table, n),
        "aero_loads_10k_s": _median_time(lambda: rotor.aero_loads(s, v, w, th), n),
        "tower_modes_s": _median_time(lambda: (tower.onshore_tower_mode(), tower.floating_tower_mode()), n),
        "repeat": n,
    }
    figures = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in figures.items()}
    figures["machine"] = machine()
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
