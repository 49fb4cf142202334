"""Second-order aerodynamic response: the square-law spectrum against closed forms and a Monte
Carlo Gaussian series, the rotor's quadratic term against the surfaces' own derivatives and the
linear model, and the load-case option end to end (docs/response.md, "Second-order aerodynamic
response")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydro_fixtures import coarse_design_model
from model import rotor
from model.coupled import rotor_quadratic
from model.environment import paper_load_cases
from model.frequency_domain import quadratic_form_spectrum, trapezoid_weights
from model.load_case import solve_wind_speed
from model.system import linear_model, onshore_design_model


def _band_spectrum(f, centre, width):
    """A smooth one-sided spectrum [1/Hz] concentrated in centre +- width (zero outside)."""
    x = (f - centre) / width
    return np.where(np.abs(x) < 1, np.cos(0.5 * math.pi * x) ** 2, 0.0)


def test_quadratic_form_variance_is_isserlis_closed_form():
    """Cov(q_a, q_b) = 1/2 tr(H_a Sigma H_b Sigma) for q = 1/2 xi^T H xi of a Gaussian xi (zero
    mean), with complex (frequency-dependent, correlated) cross-spectra; the grid reaches past
    the sum frequencies so none is dropped."""
    f = np.arange(1, 3001) / 3600.0  # to 0.83 Hz; content to 0.35 Hz, sums to 0.7 Hz
    base = np.stack([_band_spectrum(f, 0.1, 0.08), _band_spectrum(f, 0.2, 0.1), _band_spectrum(f, 0.25, 0.1)], axis=1)
    # xi = M(f) e with independent components e: M has a frequency-dependent phase
    phase = np.exp(1j * 2 * math.pi * f * 7.0)
    mix = np.array([[1.0, 0.3, 0.0], [0.5, 1.0, 0.2], [0.0, -0.4, 1.0]], complex)
    transfer = np.broadcast_to(mix, (f.size, 3, 3)).copy()
    transfer[:, 1, 0] *= phase
    transfer[:, 2, 1] *= np.conj(phase)
    csd = np.einsum("fik,fk,fjk->fij", transfer, base, transfer.conj())
    sigma = np.real(np.einsum("f,fij->ij", trapezoid_weights(f), csd))
    hessian = np.array([[[2.0, 0.5, -1.0], [0.5, -1.0, 0.3], [-1.0, 0.3, 0.7]],
                        [[0.1, 1.0, 0.0], [1.0, 0.0, -2.0], [0.0, -2.0, 1.5]]])
    q = quadratic_form_spectrum(f, csd, hessian)
    covariance = np.real(np.einsum("f,fab->ab", trapezoid_weights(f), q))
    expected = 0.5 * np.einsum("aij,jk,bkl,li->ab", hessian, sigma, hessian, sigma)
    np.testing.assert_allclose(covariance, expected, rtol=0.01)
    assert np.allclose(q, np.conj(np.transpose(q, (0, 2, 1))))  # Hermitian cross-spectra


def test_square_law_spectrum_matches_a_gaussian_series():
    """q = 1/2 h xi^2 of a Gaussian series (complex normal Fourier amplitudes): the Welch
    spectrum of q in its difference- and sum-frequency bands against quadratic_form_spectrum.
    24 one-hour records average the estimate to ~2 % (measured agreement 0.7 % and 1.1 %). With
    random phases and fixed amplitudes, as the time domain synthesises its inputs, the series
    is not Gaussian in its fourth moments and its square-law bands come out 5 % and 3 % low
    (measured 2026-12-23)."""
    from scipy.signal import welch

    dt, duration, h = 0.5, 3600.0, 3.0
    n = int(duration / dt)
    f = np.fft.rfftfreq(n, dt)[1:]
    spectrum = _band_spectrum(f, 0.12, 0.06)
    rng = np.random.default_rng(7)
    psd_q = 0.0
    for _ in range(24):
        # E|a_k|^2 = 2 G df (complex normal: a Gaussian process); X_k = N a_k / 2 in numpy's irfft
        amplitudes = np.sqrt(spectrum * (f[1] - f[0])) * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
        xi = np.fft.irfft(np.concatenate([[0.0], amplitudes]) * n / 2, n)
        fw, p = welch(0.5 * h * xi**2, fs=1 / dt, nperseg=4096)
        psd_q = psd_q + p / 24
    model = quadratic_form_spectrum(f, spectrum[:, None, None].astype(complex), np.array([[[h]]]))[:, 0, 0].real
    for low, high in ((0.004, 0.1), (0.15, 0.33)):  # difference band, sum band (2 x 0.12 Hz)
        band = (fw > low) & (fw < high)
        measured = np.trapezoid(psd_q[band], fw[band])
        predicted = np.trapezoid(np.interp(fw[band], f, model), fw[band])
        assert measured == pytest.approx(predicted, rel=0.05), (low, high)


def test_rotor_hessian_is_the_surfaces_second_derivatives():
    """d2T/dOmega2 = q v^2 (R/v)^2 Ct_ll, d2T/dtheta2 = q v^2 Ct_tt, d2T/dOmega dtheta =
    q v^2 (R/v) Ct_lt at the inflow (q = 1/2 rho pi R^2), the same for the torque with R Cq:
    with steps 1/20 of the default the central differences give the spline's own local
    derivatives (the default steps, 0.05 m/s, 0.002 rad/s, 0.002 rad, average the curvature over
    a few tenths of a degree, docs/response.md)."""
    from model.coupled import HESSIAN_STEPS

    dm = coarse_design_model(24.0, 4.5)
    lin, op = linear_model(dm, 13.9)
    quad = rotor_quadratic(dm.turbine, lin.operating, lin.state_names, steps=HESSIAN_STEPS / 20)
    s = rotor.default_surfaces()
    R = s.radius
    v, omega, pitch = op.wind_speed, op.rotor_speed, op.pitch
    assert lin.operating.state[8] == pytest.approx(omega) and lin.operating.state[9] == pytest.approx(pitch)
    tsr = omega * R / v
    q = 0.5 * s.air_density * math.pi * R * R * v * v
    for load, name, scale in ((0, "ct", 1.0), (1, "cq", R)):
        c = lambda dl, dt: float(s.coefficient(name, tsr, pitch, dtsr=dl, dpitch=dt))
        assert quad.hessian[load, 1, 1] == pytest.approx(q * scale * (R / v) ** 2 * c(2, 0), rel=2e-3)
        assert quad.hessian[load, 2, 2] == pytest.approx(q * scale * c(0, 2), rel=2e-3)
        assert quad.hessian[load, 1, 2] == pytest.approx(q * scale * (R / v) * c(1, 1), rel=2e-3)
    assert np.allclose(quad.hessian, quad.hessian.transpose(0, 2, 1))


def test_rotor_quadratic_rows_and_columns_reproduce_the_linear_model():
    """The wind column of the linear model is the additive-load columns times the loads' wind
    gradients through the inflow row (d inflow / d v ~ 1): Bd_v = B_load [dT/dv, dQ/dv] dv_in/dv."""
    dm = coarse_design_model(24.0, 4.5)
    lin, op = linear_model(dm, 13.9)
    quad = rotor_quadratic(dm.turbine, lin.operating, lin.state_names)
    dv = quad.argument_disturbance_rows[0, 0]
    assert dv == pytest.approx(1.0, abs=0.01)
    gradient = np.array([op.dthrust_dwind, op.dtorque_dwind])
    np.testing.assert_allclose(lin.bd[:, 0], quad.load_columns @ gradient * dv, rtol=2e-3, atol=1e-9 * np.abs(lin.bd[:, 0]).max())
    speed, pitch = lin.state_names.index("rotor_speed"), lin.state_names.index("blade_pitch")
    assert quad.argument_rows[1, speed] == pytest.approx(1.0) and quad.argument_rows[2, pitch] == pytest.approx(1.0)
    assert quad.argument_rows[0, lin.state_names.index("surge_rate")] == pytest.approx(-1.0, abs=0.01)


@pytest.fixture(scope="module")
def near_rated():
    dm = coarse_design_model(24.0, 4.5)
    cases = [c for c in paper_load_cases() if c.wind_speed == 13.9][1:2]  # Tp 9.5 s
    return solve_wind_speed(dm, cases), solve_wind_speed(dm, cases, second_order_aero=True)


def test_second_order_adds_variance_without_touching_gains_or_drag(near_rated):
    """The correction is post hoc: same gains and drag; every output's STD and the DEL grow
    (the spectra add); the rotor speed's mean does not move above rated (integral action)."""
    linear, second = near_rated
    assert second.gains == linear.gains
    names = linear.cases[0].output_names
    for a, b in zip(linear.cases, second.cases):
        assert a.second_order is None and b.second_order is not None
        np.testing.assert_array_equal(a.drag_coefficients, b.drag_coefficients)
        assert np.all(b.std >= a.std) and b.del_tower_base > a.del_tower_base
        assert b.mean[names.index("rotor_speed")] == pytest.approx(a.mean[names.index("rotor_speed")], abs=1e-9)
        assert b.std[names.index("pitch")] / a.std[names.index("pitch")] > 1.05  # measured 1.11
        assert b.converged


def test_second_order_is_small_far_from_rated():
    """At 25 m/s the thrust and torque surfaces are nearly linear over the response: the STDs
    move by < 1 % (measured 0.1-0.5 %); the onshore turbine takes the option too."""
    dm = coarse_design_model(24.0, 4.5)
    cases = [c for c in paper_load_cases() if c.wind_speed == 25.0][:1]
    a, b = solve_wind_speed(dm, cases).cases[0], solve_wind_speed(dm, cases, second_order_aero=True).cases[0]
    names = a.output_names
    for name in ("pitch", "tower_base_moment", "rotor_speed"):
        i = names.index(name)
        assert b.std[i] == pytest.approx(a.std[i], rel=0.01)
    onshore = onshore_design_model()
    cases = [c for c in paper_load_cases() if c.wind_speed == 13.9][:1]
    a, b = solve_wind_speed(onshore, cases).cases[0], solve_wind_speed(onshore, cases, second_order_aero=True).cases[0]
    assert b.del_tower_base > a.del_tower_base
