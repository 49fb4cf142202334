"""Quasi-static catenary mooring of the semi-submersible (paper Section 3.1.3, 4).

Three chain lines (two upwind, one downwind) with fairleads 8.7 m above still water and 26 m
from the centreline (paper) in the site's 130 m of water. The fairlead radius is the paper's
for every design, so it is not on a column's outer wall: the columns (centres at radius d, radius
0.45 d) reach 26 m only from d = 17.9 m, and for d < 17.9 m the fairleads sit up to 4.2 m outboard
of them (d = 15 m); the lines' loads act at those points (review 2026-12-22). For d > 17.9 m they
lie inside the column's footprint (d = 24 m: 8.8 m inboard of the outer wall, 0.55 m below the
column top), where a real line would pass through the concrete; the quasi-static loads do not
depend on where the line runs above the fairlead (review 2026-12-25). The line is an
estimate: the paper's mooring (TripleSpar, Lemmer 2016) is not public. The optimum's buoyancy surplus leaves
``HullParameters.mooring_vertical_load`` = 1.706 MN for the three lines (model.calibration),
0.569 MN each. The public LIFES50+ proxy chain (facts.md: 3200.6 N/m) cannot hang that little at
a useful pretension (0.57 MN is 178 m of it, a nearly slack line), so a lighter studless chain
is used: nominal 84 mm, 1195 N/m submerged (0.0199 d^2 kg/m in air, 13 % buoyancy loss),
EA = 8.54e10 d^2 = 6.0e8 N, 726 m long, anchors 725.75 m from the centreline: each line then
carries 0.569 MN vertically with 0.895 MN horizontal pretension and the surge stiffness is about
9.7e4 N/m (closed-loop surge modes of the paper study 0.0049-0.0069 Hz, periods 145-205 s).
``tests/test_mooring.py`` checks the vertical load against the hull's mass balance. Limitation
(found in review): the line is only 12.6 m longer than the straight fairlead-anchor line, so it
stiffens beyond the operational offsets. Downwind surge (the downwind line slackens, the two
upwind lines take the load), from ``mooring_stiffness`` and the line tensions:

| surge | K11 | tension downwind / each upwind |
|---|---|---|
| 0 m | 9.7e4 N/m | 1.06 / 1.06 MN |
| 17.5 m (near the optimum's mean offset at rated wind, 16.2 m) | 1.0e5 N/m | 0.48 / 1.96 MN |
| 20 m | 1.1e5 N/m | 0.44 / 2.17 MN |
| 30 m | 2.6e5 N/m | 0.34 / 3.65 MN |
| 40 m | 4.4e5 N/m | 0.28 / 6.94 MN |

An 84 mm R3 studless chain breaks at about 5.9 MN (0.0223 d^2 (44 - 0.08 d) kN, d in mm), which
the upwind lines reach near 37 m. The stiffening reaches into the operational band (review
2026-12-25): the upwind lines leave the seabed entirely near 24 m of surge, and the optimum's mean
surge +- 2 STD in the frequency domain (``case``, Tp 10 s) is 14.2 +- 9.0 m at 10.3 m/s and
11.9 +- 11.0 m at 13.9 m/s; K11 is 1.42e5 N/m at 23.6 m against 9.3e4 N/m at 14.6 m. The linear model takes K at the mean
offset, so it overstates the far tail of the surge excursion; the nonlinear time domain has the
catenary itself. An extreme-load case (DLC 6.1) needs a real mooring design. (Until 2026-12-16 this note quoted
7.1e5 / 8.0e5 N/m and ~6 MN at 20 / 30 m: one line's values with its span lengthened by the
whole offset, where an upwind line's span grows by about half of it.)

Each line is solved by MoorPy's quasi-static catenary (elastic, with seabed contact). The
fairlead forces over a grid of fairlead-to-anchor spans are tabulated once with smooth bicubic
splines, so the nonlinear model can evaluate the mooring thousands of times per second; the
tabulation error is checked against direct MoorPy solves in the tests. Against a central
difference of direct MoorPy solves at the optimum's rated offset (16.2 m, 3 deg) the tabulated
stiffness is within 1.4e-4 of the largest entry; K11 is 0.35 % off and the small surge-heave
coupling is 1.8 % asymmetric (K12 / K21 = 0.982, direct 1.000). Twice as many spans bring that
to 0.2 % for twice the tabulation time per process (0.6 -> 1.3 s); not worth it (review 2026-12-25).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from moorpy.Catenary import catenary
from scipy.interpolate import RectBivariateSpline

from .hull import COLUMN_AZIMUTHS_DEG
from .parameters import HullParameters
from .validation import check_range


@dataclass(frozen=True)
class MooringDesign:
    """Catenary mooring system [SI]. Line azimuths follow the columns (0 deg downwind)."""

    water_depth: float = 130.0  # [m] LIFES50+ Gulf of Maine site (facts.md)
    fairlead_z: float = HullParameters.fairlead_z  # [m] paper
    fairlead_radius: float = HullParameters.fairlead_radius  # [m] paper
    anchor_radius: float = 725.75  # [m] estimate, see module docstring
    line_length: float = 726.0  # [m] unstretched, estimate
    weight_per_length: float = 1195.0  # [N/m] submerged, 84 mm studless chain (estimate)
    axial_stiffness: float = 6.0e8  # [N] EA of that chain (estimate)
    azimuths_deg: tuple[float, ...] = COLUMN_AZIMUTHS_DEG

    def __post_init__(self):
        for name in ("water_depth", "anchor_radius", "line_length", "weight_per_length", "axial_stiffness"):
            check_range(f"mooring.{name}", getattr(self, name), 0.0, low_inclusive=False)
        check_range("mooring.fairlead_radius", self.fairlead_radius, 0.0, self.anchor_radius, high_inclusive=False, unit="m")
        check_range("mooring.fairlead_z", self.fairlead_z, -self.water_depth, None, low_inclusive=False, unit="m")

    @property
    def neutral_span(self) -> float:
        """Horizontal fairlead-to-anchor distance with the platform at rest [m]."""
        return self.anchor_radius - self.fairlead_radius

    @property
    def neutral_height(self) -> float:
        """Fairlead height above the anchor with the platform at rest [m]."""
        return self.water_depth + self.fairlead_z


def line_fairlead_forces(mooring: MooringDesign, span: float, height: float) -> tuple[float, float]:
    """Horizontal and vertical tension (H, V) [N] a line exerts on its fairlead, pulling towards
    the anchor and downwards, for a fairlead ``span`` [m] from the anchor and ``height`` [m]
    above it (MoorPy catenary, seabed contact without friction)."""
    out = catenary(
        span, height, mooring.line_length, mooring.axial_stiffness, mooring.weight_per_length, CB=0.0
    )
    # MoorPy returns (fAH, fAV, fBH, fBV): end A at the anchor, B at the fairlead; fB* are the
    # line's end forces at B, i.e. minus the pull on the fairlead.
    return -float(out[2]), -float(out[3])


@dataclass(frozen=True)
class MooringTable:
    """Bicubic splines of a line's (H, V) over (span, height) around the neutral position."""

    horizontal: RectBivariateSpline
    vertical: RectBivariateSpline
    span_range: tuple[float, float]
    height_range: tuple[float, float]


@lru_cache(maxsize=8)
def mooring_table(
    mooring: MooringDesign = MooringDesign(), span_margin: float = 60.0, height_margin: float = 25.0
) -> MooringTable:
    """Tabulate one line's fairlead forces for spans within +-``span_margin`` [m] and heights
    within +-``height_margin`` [m] of the neutral position (once per process)."""
    spans = np.linspace(mooring.neutral_span - span_margin, mooring.neutral_span + span_margin, 49)
    heights = np.linspace(mooring.neutral_height - height_margin, mooring.neutral_height + height_margin, 21)
    h_grid = np.empty((spans.size, heights.size))
    v_grid = np.empty_like(h_grid)
    for i, s in enumerate(spans):
        for j, z in enumerate(heights):
            h_grid[i, j], v_grid[i, j] = line_fairlead_forces(mooring, s, z)
    return MooringTable(
        RectBivariateSpline(spans, heights, h_grid),
        RectBivariateSpline(spans, heights, v_grid),
        (float(spans[0]), float(spans[-1])),
        (float(heights[0]), float(heights[-1])),
    )


def mooring_loads(
    surge: float, heave: float, pitch: float, mooring: MooringDesign = MooringDesign()
) -> np.ndarray:
    """Mooring force and moment on the platform [Fx (N), Fz (N), My (N m)] for platform surge [m],
    heave [m] and pitch [rad] (2D, rotation R_y(pitch)); the moment is about the platform's
    reference point (the still-water origin carried with the platform), i.e. the generalised
    forces conjugate to (surge, heave, pitch).

    Raises ValueError if a fairlead leaves the tabulated range (an excursion beyond ~60 m)."""
    table = mooring_table(mooring)
    c, s = math.cos(pitch), math.sin(pitch)
    azimuth = np.radians(np.asarray(mooring.azimuths_deg, float))
    ca, sa = np.cos(azimuth), np.sin(azimuth)
    bx, by, bz = mooring.fairlead_radius * ca, mooring.fairlead_radius * sa, mooring.fairlead_z
    fx = surge + bx * c + bz * s  # fairlead positions after the motion
    fy = by
    fz = heave - bx * s + bz * c
    dx, dy = mooring.anchor_radius * ca - fx, mooring.anchor_radius * sa - fy
    span = np.hypot(dx, dy)
    height = fz + mooring.water_depth
    for sp, ht in zip(span, height):
        if not (table.span_range[0] <= sp <= table.span_range[1] and table.height_range[0] <= ht <= table.height_range[1]):
            raise ValueError(
                f"mooring: fairlead span {sp:.1f} m / height {ht:.1f} m outside the tabulated "
                f"range {table.span_range} / {table.height_range} (platform excursion too large)"
            )
    # All lines in one spline evaluation each (per-line calls dominated the cost).
    h = table.horizontal.ev(span, height)
    v = table.vertical.ev(span, height)
    f_x, f_z = h * dx / span, -v
    force = np.zeros(3)
    force[0] = f_x.sum()
    force[1] = f_z.sum()
    # Moment about the platform reference point (the generalised force conjugate to pitch):
    # M_y = z F_x - x F_z with the lever arm of the displaced body.
    force[2] = np.sum((fz - heave) * f_x - (fx - surge) * f_z)
    return force


def mooring_stiffness(
    surge: float = 0.0, heave: float = 0.0, pitch: float = 0.0, mooring: MooringDesign = MooringDesign()
) -> np.ndarray:
    """Linear mooring stiffness K = -d(Fx, Fz, My)/d(surge, heave, pitch) about the given offset,
    by central differences (1 cm, 1 mrad). Units by block: force per translation [N/m] (K11, K12,
    K21, K22), force per rotation [N/rad] (K13, K23), moment per translation [N m/m] (K31, K32),
    moment per rotation [N m/rad] (K33)."""
    steps = np.array([0.01, 0.01, 1e-3])
    q0 = np.array([surge, heave, pitch], dtype=float)
    k = np.empty((3, 3))
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = steps[j]
        k[:, j] = -(mooring_loads(*(q0 + dq), mooring) - mooring_loads(*(q0 - dq), mooring)) / (2 * steps[j])
    return k
