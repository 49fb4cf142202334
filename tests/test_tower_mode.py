"""Tower fore-aft mode: analytic cantilever limits, onshore DTU check, floating tower choice."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from model import tower
from model.turbine import DTU10MW, TowerSections, dtu10mw_onshore_tower


def _uniform(length=100.0, mu=5000.0, ei=5e11, n=11):
    z = np.linspace(0, length, n)
    return TowerSections(z, np.full(n, mu), np.full(n, ei), np.full(n, 6.0), np.full(n, 0.03))


def test_uniform_cantilever_without_tip_mass():
    L, mu, ei = 100.0, 5000.0, 5e11
    mode = tower.tower_mode(_uniform(L, mu, ei), 0.0, 0.0, 0.0, gravity=0.0)
    exact = 1.875104068711961**2 / (2 * math.pi) * math.sqrt(ei / (mu * L**4))
    assert mode.frequency == pytest.approx(exact, rel=1e-6)
    assert mode.tower_mass == pytest.approx(mu * L, rel=1e-12)
    assert mode.tower_cog_height == pytest.approx(L / 2, rel=1e-12)
    assert mode.tower_pitch_inertia == pytest.approx(mu * L**3 / 12, rel=1e-9)  # uniform rod about its centre
    # analytic first mode shape of a clamped-free beam, normalised at the tip
    b = 1.875104068711961 / L
    s = (math.cosh(b * L) + math.cos(b * L)) / (math.sinh(b * L) + math.sin(b * L))
    shape = lambda z: np.cosh(b * z) - np.cos(b * z) - s * (np.sinh(b * z) - np.sin(b * z))
    np.testing.assert_allclose(mode.phi, shape(mode.heights) / shape(L), atol=1e-5)


def test_uniform_cantilever_with_tip_mass():
    """Clamped-free beam with tip point mass M: 1 + cos cosh + r bL (cos sinh - sin cosh) = 0."""
    L, mu, ei, M = 100.0, 5000.0, 5e11, 4e5
    mode = tower.tower_mode(_uniform(L, mu, ei), M, 0.0, 0.0, gravity=0.0)
    r = M / (mu * L)
    g = lambda x: 1 + math.cos(x) * math.cosh(x) + r * x * (math.cos(x) * math.sinh(x) - math.sin(x) * math.cosh(x))
    x = brentq(g, 0.3, 1.875)
    exact = x**2 / (2 * math.pi) * math.sqrt(ei / (mu * L**4))
    assert mode.frequency == pytest.approx(exact, rel=1e-6)
    assert mode.generalized_mass > M


def test_onshore_dtu_tower_frequency_and_mass():
    mode = tower.onshore_tower_mode()
    assert mode.frequency == pytest.approx(0.25, abs=0.02)
    sections = dtu10mw_onshore_tower()
    assert mode.tower_mass == pytest.approx(628.4e3, rel=2e-3) and sections.mass == pytest.approx(628.4e3, rel=2e-3)
    assert mode.tower_cog_height == pytest.approx(47.46, abs=0.15)


def test_generalised_quantities_are_consistent():
    t = DTU10MW()
    mode = tower.floating_tower_mode(t)
    omega2 = (mode.elastic_stiffness + mode.gravity_stiffness) / mode.generalized_mass
    assert math.sqrt(omega2) / (2 * math.pi) == pytest.approx(mode.frequency, rel=1e-6)  # eigensolver precision
    assert mode.gravity_stiffness < 0 and mode.frequency < mode.frequency_no_gravity
    assert mode.phi[0] == 0 and mode.slope[0] == 0 and mode.phi[-1] == pytest.approx(1.0)
    assert np.all(np.diff(mode.phi) > 0)
    # coupling integrals by independent trapezoidal quadrature on the nodes
    z = mode.heights
    fine = np.linspace(0, z[-1], 4001)
    phi = np.interp(fine, z, mode.phi)
    mu = np.interp(fine, z, mode.mass_per_length)
    zc, top = t.rna_cog_above_tower_top, mode.phi[-1] + t.rna_cog_above_tower_top * mode.slope[-1]
    surge = np.trapezoid(mu * phi, fine) + t.rna_mass * top
    pitch = (np.trapezoid(mu * phi * fine, fine) + t.rna_mass * (z[-1] + zc) * top
             + (t.rna_pitch_inertia_tower_top - t.rna_mass * zc**2) * mode.slope[-1])
    assert mode.surge_coupling == pytest.approx(surge, rel=2e-3)
    assert mode.pitch_coupling == pytest.approx(pitch, rel=2e-3)
    refined = tower.tower_mode(tower.floating_tower_sections(), t.rna_mass, t.rna_cog_above_tower_top,
                               t.rna_pitch_inertia_tower_top, per_segment=16)
    assert refined.frequency == pytest.approx(mode.frequency, rel=1e-4)  # default mesh converged to 0.01 %


def test_floating_tower_clear_of_3p():
    mode = tower.floating_tower_mode()
    rated_3p = 3 * DTU10MW().rated_rotor_speed / (2 * math.pi)
    assert rated_3p == pytest.approx(0.48, abs=0.001)
    assert mode.frequency >= 0.5 > rated_3p
    assert mode.length == pytest.approx(105.63)
    assert 721e3 <= mode.tower_mass <= 880e3


def _critical_gravity(sections, rna_mass, zc, inertia, high):
    """Smallest gravity [m/s^2] at which the clamped tower loses its fore-aft stiffness (bisection)."""
    low = 0.0
    for _ in range(50):
        mid = 0.5 * (low + high)
        try:
            tower.tower_mode(sections, rna_mass, zc, inertia, gravity=mid)
            low = mid
        except ValueError:  # negative eigenvalue: buckled
            high = mid
    return low


def test_gravity_stiffness_buckles_at_the_classical_loads():
    """Independent checks of the geometric stiffness: a uniform column buckles under its own
    weight at (mu g L)_cr = 7.837 EI / L^2 (Greenhill) and under a tip load P (a point mass on a
    near-massless column) at pi^2 EI / (4 L^2) (Euler, clamped-free)."""
    from model.turbine import TowerSections

    L, mu, ei, n = 100.0, 5000.0, 5e11, 11
    z = np.linspace(0.0, L, n)
    uniform = lambda m: TowerSections(z, np.full(n, m), np.full(n, ei), np.full(n, 6.0), np.full(n, 0.03))  # noqa: E731
    g = _critical_gravity(uniform(mu), 0.0, 0.0, 0.0, high=10 * 7.837 * ei / L**2 / (mu * L))
    assert mu * g * L == pytest.approx(7.837 * ei / L**2, rel=1e-3)
    tip = 1e5
    g = _critical_gravity(uniform(1.0), tip, 0.0, 1e6, high=10 * math.pi**2 * ei / (4 * L**2) / tip)
    assert tip * g == pytest.approx(math.pi**2 * ei / (4 * L**2), rel=1e-3)
