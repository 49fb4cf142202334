"""Coarse hydrodynamic solves shared by the load-case tests (a 4 m mesh and 16 frequencies keep a
solve to a few seconds; the default mesh is used by the slow tests and the pipeline)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from model.hull import design_platform
from model.hydrodynamics import solve_hydrodynamics
from model.system import HydroCoefficients, design_model

COARSE_OMEGAS = np.linspace(0.05, 2.5, 16)
COARSE_MESH = 4.0


@lru_cache(maxsize=4)
def coarse_hydro_dataset(spacing: float, heave_plate_height: float):
    return solve_hydrodynamics(design_platform(spacing, heave_plate_height), COARSE_OMEGAS, mesh_size=COARSE_MESH)


@lru_cache(maxsize=2)
def default_design_model(spacing: float, heave_plate_height: float):
    """The design on the default mesh and frequency grid, as the pipeline and CLI solve it
    (about 90 s of panel solves: slow tests only)."""
    design = design_platform(spacing, heave_plate_height)
    return design_model(design, HydroCoefficients.from_dataset(solve_hydrodynamics(design)))


@lru_cache(maxsize=4)
def coarse_design_model(spacing: float, heave_plate_height: float):
    ds = coarse_hydro_dataset(spacing, heave_plate_height)
    return design_model(design_platform(spacing, heave_plate_height), HydroCoefficients.from_dataset(ds))
