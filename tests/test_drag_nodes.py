"""Morison drag nodes and their linearisation (model/drag.py) against independent references:
the disc's area moments and wave-phase average, Gaussian expectations for Borgman's factor, the
Tao & Dray data file, closed-form Airy kinematics and the dispersion relation."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, optimize, special

from model.drag import (
    BORGMAN_FACTOR, borgman_coefficients, drag_nodes, heave_plate_drag_coefficient, keulegan_carpenter,
    wave_number, wave_particle_velocity,
)
from model.hull import design_platform, geometry_of
from model.validation import InputError

# A copy of shared/reference/heave_plate_cd_vs_kc.csv (Tao & Dray 2008, digitised), so a clean clone runs the test.
REFERENCE = Path(__file__).resolve().parent / "data" / "heave_plate_cd_vs_kc.csv"
G = 9.81


@pytest.fixture(scope="module")
def optimum():
    return geometry_of(design_platform(24.0, 4.5))


def _plate(nodes, index):
    return np.array([m == f"heave_plate{index}" for m in nodes.member])


def test_keel_nodes_carry_the_disc_area_and_its_second_moment(optimum):
    """Per heave plate: area pi a^2, centroid at the column centre and int x^2 dA = A a^2 / 4
    about it (the plate's own pitch lever arm); one node keeps the area and centroid only."""
    a = optimum.heave_plate_radius
    for points in (4, 1):
        nodes = drag_nodes(optimum, plate_points=points)
        for index, (xc, yc) in enumerate(optimum.column_centres()):
            plate = _plate(nodes, index)
            area, x, y = nodes.area[plate], nodes.position[plate, 0] - xc, nodes.position[plate, 1] - yc
            assert plate.sum() == points and np.all(nodes.direction[plate] == 2) and np.all(nodes.kc_dependent[plate])
            assert area.sum() == pytest.approx(math.pi * a**2, rel=1e-12)
            assert abs(area @ x) < 1e-9 * a * area.sum() and abs(area @ y) < 1e-9 * a * area.sum()
            second = area @ x**2 / area.sum()
            assert second == pytest.approx(a**2 / 4 if points == 4 else 0.0, abs=1e-9 * a**2)
            assert np.all(nodes.position[plate, 2] == optimum.keel_z)
            assert np.all(nodes.diameter[plate] == 2 * a)


def test_keel_nodes_average_the_wave_phase_like_the_disc(optimum):
    """The area-weighted mean of exp(-i k x) over the nodes against the disc's 2 J1(ka) / (ka):
    to 1e-3 for ka <= 1 with four nodes (one node: the centre's phase, 1 - (ka)^2/8 off)."""
    a = optimum.heave_plate_radius
    nodes = drag_nodes(optimum)
    xc, _ = optimum.column_centres()[0]
    plate = _plate(nodes, 0)
    x = nodes.position[plate, 0] - xc
    for ka in (0.2, 0.5, 1.0):
        mean = np.mean(np.exp(-1j * ka / a * x))
        assert abs(mean - 2 * special.j1(ka) / ka) < 1e-3 * ka**4 + 1e-12, ka


def test_bad_plate_points_named():
    with pytest.raises(InputError, match="plate_points"):
        drag_nodes(geometry_of(design_platform(24.0, 4.5)), plate_points=3)


def test_borgman_factor_is_the_gaussian_expectation():
    """b u minimises E[(|u| u - b u)^2] for Gaussian u: b = E[|u| u^2] / E[u^2] = sqrt(8/pi) sigma."""
    sigma = 0.37
    pdf = lambda u: math.exp(-0.5 * (u / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))
    third = integrate.quad(lambda u: abs(u) * u**2 * pdf(u), -12 * sigma, 12 * sigma)[0]
    assert third / sigma**2 == pytest.approx(BORGMAN_FACTOR * sigma, rel=1e-9)
    nodes = drag_nodes(geometry_of(design_platform(24.0, 4.5)))
    b = borgman_coefficients(nodes, np.full(nodes.count, sigma))
    np.testing.assert_allclose(b, 0.5 * 1025.0 * nodes.drag_coefficient * nodes.area * third / sigma**2, rtol=1e-9)


def test_heave_plate_cd_follows_the_tao_dray_data():
    with REFERENCE.open() as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    header, data = rows[0], np.array(rows[1:], float)
    kc, cd = data[:, 0], data[:, header.index("Cd_solid")]
    np.testing.assert_allclose(heave_plate_drag_coefficient(kc), cd, rtol=1e-12)
    # clipped, not extrapolated, outside the data
    assert heave_plate_drag_coefficient(0.01) == pytest.approx(cd[np.argmin(kc)])
    assert heave_plate_drag_coefficient(5.0) == pytest.approx(cd[np.argmax(kc)])


def test_keulegan_carpenter_of_a_sinusoid():
    """A sinusoidal velocity of amplitude v0 (sigma = v0 / sqrt 2) and period T: KC = v0 T / D."""
    assert keulegan_carpenter(2.0 / math.sqrt(2.0), 8.0, 34.8) == pytest.approx(2.0 * 8.0 / 34.8, rel=1e-12)


@pytest.mark.parametrize("depth", [130.0, 40.0])
def test_airy_kinematics_and_dispersion(depth, optimum):
    omega = np.array([0.2, 0.6, 1.2])
    k = wave_number(omega, depth)
    for w, kk in zip(omega, k):
        exact = optimize.brentq(lambda q: G * q * math.tanh(q * depth) - w**2, 1e-8, 10.0, xtol=1e-14)
        assert kk == pytest.approx(exact, rel=1e-9)
    nodes = drag_nodes(optimum)
    vel = wave_particle_velocity(nodes, omega, depth)
    x, z = nodes.position[:, 0], nodes.position[:, 2]
    for i, (w, kk) in enumerate(zip(omega, k)):
        u = w * np.cosh(kk * (z + depth)) / np.sinh(kk * depth) * np.exp(-1j * kk * x)
        v = 1j * w * np.sinh(kk * (z + depth)) / np.sinh(kk * depth) * np.exp(-1j * kk * x)
        np.testing.assert_allclose(vel[i], np.where(nodes.direction == 0, u, v), rtol=1e-10)


def test_wave_number_of_zero_frequency_is_zero():
    """omega = 0 gives k = 0, not the 0/0 of a Newton step (finite and deep water)."""
    for depth in (130.0, math.inf):
        k = wave_number(np.array([0.0, 0.5]), depth)
        assert k[0] == 0.0 and k[1] > 0.0

@pytest.mark.parametrize("depth", [130.0, math.inf])
def test_wave_particle_velocity_at_zero_frequency_is_the_long_wave_limit(depth, optimum):
    """At omega = 0 the velocities are the k -> 0 limits, not 0 / 0: in finite depth the
    shallow-water long wave u = a sqrt(g/h) at every elevation (which the lowest positive
    frequency approaches) and w = 0; in deep water both vanish."""
    nodes = drag_nodes(optimum)
    vel = wave_particle_velocity(nodes, np.array([0.0, 1e-5]), depth)
    assert np.all(np.isfinite(vel))
    horizontal = nodes.direction == 0
    expected = math.sqrt(G / depth) if math.isfinite(depth) else 0.0
    np.testing.assert_allclose(vel[0, horizontal], expected, atol=1e-15)
    np.testing.assert_allclose(vel[0, ~horizontal], 0.0, atol=1e-15)
    if math.isfinite(depth):
        np.testing.assert_allclose(vel[1, horizontal].real, expected, rtol=1e-6)



def test_jacobian_is_the_rigid_body_velocity_of_each_node(optimum):
    """Each node's velocity along its drag direction for platform rates (surge, heave, pitch),
    from finite differences of the rigid-body motion r(q) = (x_s, 0, z_h) + R_y(beta) r0 (a
    right-handed rotation about +y, Capytaine's Pitch), equals nodes.jacobian() @ q'. Every other
    test used jacobian() on both sides (test audit 2026-12-16: a sign flip of the plates' pitch
    lever changed pitch STD and DEL by 3 % unnoticed)."""
    nodes = drag_nodes(optimum)

    def positions(q):
        surge, heave, beta = q
        c, s = math.cos(beta), math.sin(beta)
        x, z = nodes.position[:, 0], nodes.position[:, 2]
        return np.stack([surge + c * x + s * z, nodes.position[:, 1], heave - s * x + c * z], axis=1)

    unit = np.zeros((nodes.count, 3))
    unit[np.arange(nodes.count), np.where(nodes.direction == 0, 0, 2)] = 1.0  # x for horizontal, z for vertical
    rates = np.array([0.7, -0.4, 0.03])
    h = 1e-6
    velocity = (positions(h * rates) - positions(-h * rates)) / (2 * h)
    along = np.sum(velocity * unit, axis=1)
    np.testing.assert_allclose(nodes.jacobian() @ rates, along, rtol=1e-8, atol=1e-9)
    assert np.any(nodes.direction != 0) and np.any(np.abs(nodes.position[nodes.direction != 0, 0]) > 1.0)


def test_quadratic_drag_force_is_morison():
    """One horizontal node at depth z and one vertical node at x: F = 1/2 rho C_D A |u| u along
    the node, the pitch moment z F_x - x F_z about the origin (r x F, y component)."""
    from model.drag import DragNodes, quadratic_drag_forces

    nodes = DragNodes(position=np.array([[3.0, 0.0, -7.0], [-12.0, 2.0, -20.0]]), direction=np.array([0, 2]),
                      area=np.array([4.0, 50.0]), drag_coefficient=np.array([0.4, 8.0]),
                      kc_dependent=np.array([False, True]), diameter=np.array([2.0, 8.0]), member=("column", "plate"))
    u = np.array([1.5, -0.3])
    rho = 1025.0
    fx = 0.5 * rho * 0.4 * 4.0 * 1.5 * 1.5
    fz = -0.5 * rho * 8.0 * 50.0 * 0.3 * 0.3
    expected = [fx, fz, -7.0 * fx - (-12.0) * fz]
    np.testing.assert_allclose(quadratic_drag_forces(nodes, u, rho), expected, rtol=1e-12)
