"""Shared set-up of the benchmarks: a design model with a coarse (fast) panel solve.

The case and linearisation timings do not depend on the panel resolution (the coefficients are
interpolated onto the response grid), so a 4 m mesh with 16 frequencies is used here."""

from __future__ import annotations

import os
import sys
from pathlib import Path

# The checkout the benchmark lies in, not whichever copy of the project is installed.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

# One BLAS thread: the small dense algebra of the low-order model is slower when threads
# oversubscribe the 2 cores (measured ~6x); the pipeline's workers use the same setting.
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402

from model.hull import design_platform  # noqa: E402
from model.hydrodynamics import solve_hydrodynamics  # noqa: E402
from model.system import HydroCoefficients, design_model  # noqa: E402


def coarse_model(spacing=24.0, heave_plate_height=4.5):
    design = design_platform(spacing, heave_plate_height)
    ds = solve_hydrodynamics(design, np.linspace(0.05, 2.5, 16), mesh_size=4.0)
    return design_model(design, HydroCoefficients.from_dataset(ds))
from _timing import machine, median_time, peak_alloc_mb  # noqa: E402,F401  (re-exported for the benchmarks)
