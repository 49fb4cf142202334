"""Wave cancellation (paper Secs. 1.1, 6.1): the heave excitation of the 3-column hull with heave
plates passes through a deep minimum inside the wave-frequency band, where the waterplane
Froude-Krylov force and the opposing pressure on the heave-plate tops cancel."""

import math

import numpy as np
import pytest

from model.hull import design_platform, geometry_of
from model.hydrodynamics import hull_body, solve_body

OMEGAS = np.round(np.arange(0.30, 0.901, 0.05), 3)


def notch(spacing):
    body, _ = hull_body(geometry_of(design_platform(spacing, 4.5)), 4.0)
    ds = solve_body(body, OMEGAS, water_depth=math.inf, rho=1025.0, g=9.81, kochin=False)
    x3 = np.abs(ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values)
    i = next(j for j in range(1, x3.size - 1) if x3[j] <= x3[j - 1] and x3[j] <= x3[j + 1])
    return OMEGAS[i], x3[i], x3


@pytest.mark.parametrize("spacing,band", [(24.0, (0.45, 0.55)), (15.0, (0.5, 0.65))])
def test_heave_excitation_cancels_in_wave_band(spacing, band):
    w_min, x_min, x3 = notch(spacing)
    print(f"d={spacing:g}: min |X3| = {x_min:.3e} N/m at {w_min:.2f} rad/s (|X3(0.3)| = {x3[0]:.3e})")
    assert band[0] <= w_min <= band[1]
    assert x_min < 0.1 * x3[0]  # a column without heave plate decreases monotonically
