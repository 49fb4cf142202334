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
    np.testing.assert_allclose(covariance, expected, rtol=2e-3)  # measured 0.1 % (the grid's interpolation)
    assert np.allclose(q, np.conj(np.transpose(q, (0, 2, 1))))  # Hermitian cross-spectra


@pytest.mark.parametrize("corner, tolerance", [(0.01, 0.005), (0.002, 0.015)])
def test_quadratic_form_keeps_a_spectrum_flat_towards_zero_frequency(corner, tolerance):
    """A low-pass argument spectrum G = 1/(1 + (f/a)^2), flat towards f = 0 as the rotor-effective
    wind, on the study's response grid (from 5.6e-5 Hz): the variance of q = 1/2 h xi^2 against
    the closed form h^2 sigma^4 / 2 of the whole process (sigma^2 = a arctan(f_max / a)), within
    0.5 % (a = 0.01 Hz, measured -0.16 %) and 1.5 % (a = 0.002 Hz, measured -0.85 %). With a zero at
    f = 0 on the convolution's grid (until 2026-12-25) they were -2.6 % and -12.4 %."""
    from model.frequency_domain import response_frequency_grid

    f = response_frequency_grid()
    g = 1.0 / (1.0 + (f / corner) ** 2)
    q = quadratic_form_spectrum(f, g[:, None, None].astype(complex), np.array([[[2.0]]]))
    variance = float(np.real(trapezoid_weights(f) @ q[:, 0, 0]))
    sigma2 = corner * math.atan(f[-1] / corner)
    assert variance == pytest.approx(0.5 * 2.0 ** 2 * sigma2 ** 2, rel=tolerance)


def test_quadratic_form_spectrum_is_the_direct_double_sum():
    """Per frequency, with the cross-spectra's phases: the FFT evaluation against the direct sum
    S_q,ab(f) = 1/2 sum_ijkl H_a,ij H_b,kl sum_m S_ik(f_m) S_jl(f - f_m) df over the two-sided
    grid (numpy.convolve per index pair, no reduction identity), on the uniform grid itself."""
    df = 1 / 3600.0
    f = df * np.arange(1, 601)
    g1, g2 = _band_spectrum(f, 0.04, 0.02), _band_spectrum(f, 0.05, 0.02)
    delay = np.exp(-1j * 2 * math.pi * f * 11.0)
    x = np.stack([np.stack([np.ones_like(f), 0.6 * delay], 1), np.stack([0.3 * np.ones_like(f), np.ones_like(f)], 1)], 2)
    csd = np.einsum("fik,fk,fjk->fij", x, np.stack([g1, g2], 1), x.conj())  # (n_f, 2, 2), X_i X_j*
    hessian = np.array([[[1.0, -0.4], [-0.4, 2.0]], [[0.0, 1.5], [1.5, -1.0]]])
    q = quadratic_form_spectrum(f, csd, hessian, resolution=df)
    n = f.size
    two = np.zeros((2 * n + 1, 2, 2), complex)
    two[n + 1 :], two[:n] = 0.5 * csd, 0.5 * np.conj(csd[::-1])
    direct = np.zeros((n, 2, 2), complex)
    for a in range(2):
        for b in range(2):
            total = np.zeros(4 * n + 1, complex)
            for i, j, k, l in np.ndindex(2, 2, 2, 2):
                total += hessian[a, i, j] * hessian[b, k, l] * np.convolve(two[:, i, k], two[:, j, l])
            direct[:, a, b] = 2 * 0.5 * df * total[2 * n + 1 : 3 * n + 1]  # one-sided at f
    np.testing.assert_allclose(q, direct, rtol=1e-9, atol=1e-12 * np.abs(direct).max())
    # the phases are exercised: the cross-spectrum's imaginary part reaches 8.6 % of its modulus
    assert np.abs(direct[:, 0, 1].imag).max() > 0.05 * np.abs(direct[:, 0, 1]).max()


def test_square_law_spectrum_matches_a_gaussian_series():
    """Two quadratic forms of two correlated Gaussian series (complex normal Fourier amplitudes,
    a delayed cross-coupling): their auto- and cross-spectra (phase included) from the Welch
    estimates of 24 one-hour records, in the difference and sum bands, against
    quadratic_form_spectrum within 3 % (measured 0.5-2.0 %, 2026-12-23). With random phases and
    fixed amplitudes, as the time domain synthesises its inputs, the series is not Gaussian in
    its fourth moments and the bands of a single square law come out 3-5 % low."""
    from scipy.signal import csd as cross_spectrum

    dt, duration = 0.5, 3600.0
    n = int(duration / dt)
    f = np.fft.rfftfreq(n, dt)[1:]
    base = np.stack([_band_spectrum(f, 0.1, 0.06), _band_spectrum(f, 0.15, 0.06)], 1)
    mixing = np.zeros((f.size, 2, 2), complex)
    mixing[:, 0, 0], mixing[:, 0, 1], mixing[:, 1, 1] = 1.0, 0.5, 1.0
    mixing[:, 1, 0] = 0.8 * np.exp(-1j * 2 * math.pi * f * 3.0)
    csd = np.einsum("fik,fk,fjk->fij", mixing, base, mixing.conj())
    hessian = np.array([[[1.0, 0.7], [0.7, -0.5]], [[0.2, -1.0], [-1.0, 0.4]]])
    model = quadratic_form_spectrum(f, csd, hessian)
    rng = np.random.default_rng(7)
    estimate = {}
    for _ in range(24):
        # E|a_k|^2 = 2 G df (complex normal: a Gaussian process); X_k = N a_k / 2 in numpy's irfft
        amplitudes = np.sqrt(base * (f[1] - f[0])) * (rng.standard_normal(base.shape) + 1j * rng.standard_normal(base.shape))
        xi = np.fft.irfft(np.vstack([np.zeros((1, 2)), np.einsum("fik,fk->fi", mixing, amplitudes)]) * n / 2, n, axis=0)
        q = 0.5 * np.einsum("aij,ti,tj->ta", hessian, xi, xi)
        for a, b in ((0, 0), (1, 1), (0, 1)):
            fw, p = cross_spectrum(q[:, b], q[:, a], fs=1 / dt, nperseg=4096)  # conj(Q_b) Q_a: S_ab as X_a X_b*
            estimate[a, b] = estimate.get((a, b), 0.0) + p / 24
    for (a, b), p in estimate.items():
        m = np.interp(fw, f, model[:, a, b].real) + 1j * np.interp(fw, f, model[:, a, b].imag)
        for low, high in ((0.004, 0.1), (0.15, 0.4)):  # difference band, sum band
            band = (fw > low) & (fw < high)
            measured, predicted = np.trapezoid(p[band], fw[band]), np.trapezoid(m[band], fw[band])
            assert abs(measured - predicted) < 0.03 * abs(predicted), (a, b, low, high)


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
        # inflow: d2/dv2 [v^2 C(Omega R / v)] = 2C - 2 l C_l + l^2 C_ll (per v^2), and the mixed terms
        a = 0.5 * s.air_density * math.pi * R * R * scale
        assert quad.hessian[load, 0, 0] == pytest.approx(a * (2 * c(0, 0) - 2 * tsr * c(1, 0) + tsr**2 * c(2, 0)), rel=2e-3)
        assert quad.hessian[load, 0, 1] == pytest.approx(a * R * (c(1, 0) - tsr * c(2, 0)), rel=2e-3)
        assert quad.hessian[load, 0, 2] == pytest.approx(a * v * (2 * c(0, 1) - tsr * c(1, 1)), rel=2e-3)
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
    # the onshore model drops the platform states: rows and columns on its own states
    onshore = onshore_design_model()
    lin, op = linear_model(onshore, 13.9)
    quad = rotor_quadratic(onshore.turbine, lin.operating, lin.state_names)
    assert quad.argument_rows.shape[1] == quad.load_columns.shape[0] == lin.a.shape[0] == len(lin.state_names)
    gradient = np.array([op.dthrust_dwind, op.dtorque_dwind]) * quad.argument_disturbance_rows[0, 0]
    np.testing.assert_allclose(lin.bd[:, 0], quad.load_columns @ gradient, rtol=2e-3, atol=1e-9 * np.abs(lin.bd[:, 0]).max())


@pytest.fixture(scope="module")
def near_rated():
    dm = coarse_design_model(24.0, 4.5)
    cases = [c for c in paper_load_cases() if c.wind_speed == 13.9][1:2]  # Tp 9.5 s
    return solve_wind_speed(dm, cases), solve_wind_speed(dm, cases, second_order_aero=True)


def test_second_order_adds_variance_without_touching_gains_or_drag(near_rated):
    """The correction is post hoc: same gains and drag; the DEL grows; the rotor speed's mean
    does not move above rated (integral action)."""
    linear, second = near_rated
    assert second.gains == linear.gains
    names = linear.cases[0].output_names
    for a, b in zip(linear.cases, second.cases):
        assert a.second_order is None and b.second_order is not None
        np.testing.assert_array_equal(a.drag_coefficients, b.drag_coefficients)
        assert b.del_tower_base > a.del_tower_base
        assert b.mean[names.index("rotor_speed")] == pytest.approx(a.mean[names.index("rotor_speed")], abs=1e-9)
        # Regression values (coarse mesh, gains tuned on Tp 9.5 s alone, measured 2026-12-23; the
        # magnitude itself is checked against the one-hour time domain in the slow tests): a
        # change here is a change of the method and belongs in docs/response.md.
        for name, ratio in (("pitch", 1.121), ("tower_base_moment", 1.101), ("rotor_speed", 1.083)):
            assert b.std[names.index(name)] / a.std[names.index(name)] == pytest.approx(ratio, rel=0.01), name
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
