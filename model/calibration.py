"""One-off calibration of the hull's unknown parameters to the paper's optimum design.

The paper gives the optimum (Section 6, "Parameters of optimum design"): d = 24 m, h_hp = 4.5 m,
draft 21.94 m, platform mass incl. ballast 3.115e7 kg, platform CoG 13.36 m below still water.
Two parameters are not published: the freeboard (column top above still water) and the vertical
pull of the mooring lines. The floating tower's mass comes from its section properties
(:mod:`model.tower`), so the vertical balance at the optimum's displaced volume fixes the mooring
pull from the platform mass; the freeboard is then the root of draft(freeboard) = 21.94 m. The
platform CoG is not fitted and serves as the check.

The results are stored as the defaults of :class:`model.parameters.HullParameters`;
``tests/test_hull_design.py`` re-runs this calibration and checks the defaults against it.
"""

from __future__ import annotations

import dataclasses

from scipy.optimize import brentq

from .hull import design_platform, hull_geometry, hydrostatics
from .parameters import HullParameters

OPTIMUM_SPACING = 24.0  # [m] paper Section 6
OPTIMUM_HEAVE_PLATE_HEIGHT = 4.5  # [m]
OPTIMUM_DRAFT = 21.94  # [m]
OPTIMUM_PLATFORM_MASS = 3.115e7  # [kg]
OPTIMUM_PLATFORM_COG_Z = -13.36  # [m]


def calibrate_freeboard_and_mooring_load(
    params: HullParameters = HullParameters(), freeboard_bracket: tuple[float, float] = (6.0, 14.0)
) -> tuple[float, float]:
    """(freeboard [m], mooring vertical load [N]) that reproduce the optimum's draft and platform
    mass for the tower and RNA masses in ``params``."""
    geom = hull_geometry(OPTIMUM_SPACING, OPTIMUM_HEAVE_PLATE_HEIGHT, OPTIMUM_DRAFT, params)
    volume = hydrostatics(geom, params).displaced_volume
    mooring_load = params.gravity * (
        params.water_density * volume - params.tower_mass - params.rna_mass - OPTIMUM_PLATFORM_MASS
    )

    def draft_error(freeboard: float) -> float:
        trial = dataclasses.replace(params, freeboard=freeboard, mooring_vertical_load=mooring_load)
        return design_platform(OPTIMUM_SPACING, OPTIMUM_HEAVE_PLATE_HEIGHT, trial).draft - OPTIMUM_DRAFT

    freeboard = brentq(draft_error, *freeboard_bracket, xtol=1e-8)
    return freeboard, mooring_load
