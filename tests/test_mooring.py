"""Quasi-static mooring: MoorPy catenary lines, the tabulated forces and the stiffness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from model.mooring import MooringDesign, line_fairlead_forces, mooring_loads, mooring_stiffness, mooring_table
from model.parameters import HullParameters

M = MooringDesign()


def test_vertical_pull_matches_the_hull_mass_balance():
    fx, fz, my = mooring_loads(0.0, 0.0, 0.0)
    assert -fz == pytest.approx(HullParameters().mooring_vertical_load, rel=5e-3)
    assert abs(fx) < 1.0 and abs(my) < 10.0  # symmetric spread


def test_table_matches_direct_catenary_solves():
    table = mooring_table(M)
    for span, height in [(M.neutral_span + 17.3, M.neutral_height - 3.1), (M.neutral_span - 41.0, M.neutral_height + 12.0)]:
        h, v = line_fairlead_forces(M, span, height)
        assert float(table.horizontal(span, height)[0, 0]) == pytest.approx(h, rel=2e-3)
        assert float(table.vertical(span, height)[0, 0]) == pytest.approx(v, rel=2e-3)


def test_stiffness_is_symmetric_and_restoring():
    k = mooring_stiffness()
    assert k[0, 0] > 0 and k[1, 1] > 0 and k[2, 2] > 0
    assert k[0, 2] == pytest.approx(k[2, 0], rel=1e-2)
    assert abs(k[0, 1]) < 1e-3 * k[0, 0]


def test_single_line_against_inextensible_catenary():
    """With negligible stretch, a line hanging freely from its touchdown point obeys
    V^2 = (w h)^2 + 2 w h H (catenary through the touchdown point)."""
    stiff = MooringDesign(axial_stiffness=1e14)
    h, v = line_fairlead_forces(stiff, stiff.neutral_span, stiff.neutral_height)
    w, z = stiff.weight_per_length, stiff.neutral_height
    assert v**2 == pytest.approx((w * z) ** 2 + 2 * w * z * h, rel=1e-4)


def test_excursion_beyond_the_table_is_an_error():
    with pytest.raises(ValueError, match="outside the tabulated range"):
        mooring_loads(120.0, 0.0, 0.0)


def _line_tensions(surge: float) -> list[float]:
    """Fairlead tension of each line [N] with the platform surged downwind by ``surge`` [m]."""
    import numpy as np

    design = MooringDesign()
    azimuth = np.radians(design.azimuths_deg)
    span = np.hypot(design.anchor_radius * np.cos(azimuth) - surge - design.fairlead_radius * np.cos(azimuth),
                    (design.anchor_radius - design.fairlead_radius) * np.sin(azimuth))
    return [float(np.hypot(*line_fairlead_forces(design, s, design.neutral_height))) for s in span]


def test_downwind_surge_loads_the_upwind_lines_within_the_chain_s_strength():
    """The mooring docstring's limitation table: under downwind surge the downwind line (azimuth
    0) slackens and the two upwind lines take the load; the stiffness rises 14 % by 20 m and
    2.7x by 30 m, where each upwind line carries 3.65 MN, 62 % of an 84 mm R3 studless chain's
    breaking load (0.0223 d^2 (44 - 0.08 d) kN = 5.87 MN). Symmetric lines at rest.
    The 3.65 MN and the stiffness ratios are regression pins of that table (computed by this
    model, not an independent reference; the catenary itself is checked against the closed form
    in test_single_line_against_inextensible_catenary); the breaking load is the chain formula."""
    breaking = 0.0223 * 84**2 * (44 - 0.08 * 84) * 1e3
    rest = _line_tensions(0.0)
    assert max(rest) == pytest.approx(min(rest), rel=1e-9)
    downwind, upwind, upwind_other = _line_tensions(30.0)
    assert downwind < rest[0] < upwind and upwind == pytest.approx(upwind_other, rel=1e-9)
    assert upwind == pytest.approx(3.65e6, rel=0.01) and upwind < 0.65 * breaking
    k0, k20, k30 = (mooring_stiffness(x, 0.0, 0.0)[0, 0] for x in (0.0, 20.0, 30.0))
    assert k20 / k0 == pytest.approx(1.14, abs=0.02)
    assert k30 / k0 == pytest.approx(2.73, abs=0.05)


def test_three_line_assembly_against_direct_catenary_solves():
    """mooring_loads (tabulated lines, 2D assembly) for a combined offset against an independent
    3D assembly: each fairlead rotated with R_y(pitch) and moved, each line solved directly by
    the catenary (no table), the forces summed and the moment taken as (r x F)_y about the moved
    reference point. Within 0.2 % of the largest component (the spline table's error); the lines'
    sway forces cancel (test audit 2026-12-16: the assembly was checked only against its own
    finite-difference stiffness)."""
    mooring = MooringDesign()
    surge, heave, pitch = 14.0, -1.5, math.radians(3.0)
    rotation = np.array([[math.cos(pitch), 0.0, math.sin(pitch)], [0.0, 1.0, 0.0], [-math.sin(pitch), 0.0, math.cos(pitch)]])
    origin = np.array([surge, 0.0, heave])
    total_force, total_moment = np.zeros(3), np.zeros(3)
    for azimuth in np.radians(mooring.azimuths_deg):
        direction = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
        lever = rotation @ (mooring.fairlead_radius * direction + np.array([0.0, 0.0, mooring.fairlead_z]))
        fairlead = origin + lever
        anchor = np.array([mooring.anchor_radius * math.cos(azimuth), mooring.anchor_radius * math.sin(azimuth),
                           -mooring.water_depth])
        towards_anchor = (anchor - fairlead)[:2]
        span = float(np.hypot(*towards_anchor))
        h, v = line_fairlead_forces(mooring, span, fairlead[2] - anchor[2])
        force = np.array([*(h * towards_anchor / span), -v])
        total_force += force
        total_moment += np.cross(lever, force)
    loads = mooring_loads(surge, heave, pitch, mooring)
    expected = np.array([total_force[0], total_force[2], total_moment[1]])
    scale = np.abs(expected).max()
    np.testing.assert_allclose(loads[:2], expected[:2], atol=2e-3 * np.abs(expected[:2]).max())
    assert loads[2] == pytest.approx(expected[2], abs=2e-3 * scale)
    assert abs(total_force[1]) < 1e-6 * scale


@pytest.mark.parametrize("field, value", [("water_depth", -5.0), ("line_length", 0.0), ("weight_per_length", float("nan")),
                                          ("axial_stiffness", -1.0), ("fairlead_radius", 800.0), ("fairlead_z", -140.0)])
def test_bad_mooring_input_names_the_field(field, value):
    """A mooring that cannot exist is refused where it is made, naming the field (review
    2026-12-25: a negative depth was only caught later as a vertical-pull mismatch)."""
    from model.validation import InputError

    with pytest.raises(InputError, match=f"mooring.{field}"):
        MooringDesign(**{field: value})
