"""The coupled model of real designs: static equilibrium at rated wind, modes across the grid."""

from __future__ import annotations

import math

import pytest

from hydro_fixtures import COARSE_MESH, coarse_design_model
from model.coupled import modal_analysis
from model.hull import design_platform, paper_grid
from model.validation import InfeasibleDesignError
from model.system import linear_model
from model.environment import paper_load_cases
from model.load_case import solve_wind_speed


def test_mean_pitch_at_rated_wind():
    """Finding (docs/response.md): the paper quotes ~3 deg at rated; with C55 = 2.255e9 N m/rad and
    the DTU 10 MW's 1.59 MN rated thrust acting ~110 m above the fairleads, the static balance
    gives 4.1 deg (3 deg would need a thrust moment of 1.18e8 N m, i.e. 1.07 MN, or a mooring
    pitch stiffness of ~7e8 N m/rad, 16x what the catenary lines give). The test pins the
    physics: the mean pitch equals the thrust moment over the total pitch stiffness."""
    dm = coarse_design_model(24.0, 4.5)
    lin, op = linear_model(dm, 11.4)
    beta = lin.operating.mean_pitch
    assert 3.8 < math.degrees(beta) < 4.5
    assert op.thrust == pytest.approx(1.59e6, rel=0.02)


def test_platform_modes_of_the_optimum():
    dm = coarse_design_model(24.0, 4.5)
    lin, _ = linear_model(dm, 13.9)
    modes = {m.name: m for m in modal_analysis(lin.a, lin.state_names, lin.mass_diagonal)}
    assert 0.03 < modes["pitch"].frequency_hz < 0.05
    assert 0.004 < modes["surge"].frequency_hz < 0.01  # 100-250 s, a moored semi
    assert 0.04 < modes["heave"].frequency_hz < 0.08  # 12-25 s
    assert 0.5 < modes["tower"].frequency_hz < 0.8  # floating tower with the platform free


@pytest.mark.slow
def test_every_grid_design_is_stable_with_its_tuned_controller():
    """Every feasible grid design at every above-rated wind speed of Table 6: a tuned controller,
    a stable closed loop (drag fixed point included) and a pitch mode between 0.02 and 0.05 Hz
    (deep drafts sit at 0.023-0.03 Hz, below the paper's ~0.04 Hz: docs/response.md)."""
    cases = paper_load_cases()
    for d, h in paper_grid():
        try:
            design_platform(d, h)
        except InfeasibleDesignError:
            continue
        dm = coarse_design_model(d, h) if COARSE_MESH <= 0.99 * (design_platform(d, h).heave_plate_radius - design_platform(d, h).column_radius) else None
        if dm is None:
            continue
        for v in (13.9, 17.9, 22.1, 25.0):
            result = solve_wind_speed(dm, [c for c in cases if c.wind_speed == v])
            assert result.converged and all(c.converged for c in result.cases), (d, h, v)
            lin, _ = linear_model(dm, v)
            pitch = [m for m in modal_analysis(lin.a, lin.state_names, lin.mass_diagonal) if m.name == "pitch"][0]
            assert 0.02 < pitch.frequency_hz < 0.05, (d, h, v, pitch)
