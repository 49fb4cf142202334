"""IEC 61400-1 turbulence, rotor-effective wind and rotationally sampled 3P forcing."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import integrate

from model import environment as env
from model.validation import InputError

P = env.TurbulenceParameters()
WIND_SPEEDS = [5.0, 11.4, 17.9, 25.0]


def test_parameters_follow_iec_class_c_and_dtu_rotor():
    assert P.turbulence_scale == pytest.approx(42.0)  # 0.7 * 60 m for hub heights above 60 m
    assert P.integral_length == pytest.approx(340.2)
    assert dataclasses.replace(P, hub_height=50.0).turbulence_scale == pytest.approx(35.0)
    assert P.rotor_radius == pytest.approx(178.3 / 2)
    assert 3 * P.rotor_frequency == pytest.approx(0.48)  # 3P at 9.6 rpm
    assert set(env.SOURCES) == {f.name for f in dataclasses.fields(P)}
    # NTM: sigma_1 = I_ref (0.75 V + 5.6); turbulence intensity falls with wind speed
    assert env.turbulence_standard_deviation(10.0) == pytest.approx(0.12 * 13.1)
    ti = [env.turbulence_standard_deviation(v) / v for v in WIND_SPEEDS]
    assert all(a > b for a, b in zip(ti, ti[1:]))


@pytest.mark.parametrize("wind_speed", WIND_SPEEDS)
def test_kaimal_integrates_to_turbulence_variance(wind_speed):
    sigma2 = env.turbulence_standard_deviation(wind_speed) ** 2

    def S(f):
        return float(env.kaimal_spectrum(f, wind_speed))

    total = integrate.quad(S, 0.0, 1.0, limit=200)[0] + integrate.quad(S, 1.0, np.inf, limit=200)[0]
    assert total == pytest.approx(sigma2, rel=1e-8)
    band = integrate.quad(S, 0.02, 0.5, limit=200)[0]
    assert env.kaimal_band_variance(0.02, 0.5, wind_speed) == pytest.approx(band, rel=1e-9)
    assert env.kaimal_band_variance(0.0, np.inf, wind_speed) == pytest.approx(sigma2, rel=1e-14)


def test_disc_distance_density():
    R = P.rotor_radius
    total = integrate.quad(lambda r: float(env.disc_distance_pdf(r, R)), 0.0, 2 * R)[0]
    mean = integrate.quad(lambda r: r * float(env.disc_distance_pdf(r, R)), 0.0, 2 * R)[0]
    assert total == pytest.approx(1.0, rel=1e-10)
    assert mean == pytest.approx(128 * R / (45 * math.pi), rel=1e-10)  # known mean distance
    assert env.disc_distance_pdf(2.5 * R, R) == 0.0


def test_rotor_coherence_factor_against_monte_carlo_disc_average():
    # independent check of the reduction of the double disc integral to one over distance
    rng = np.random.default_rng(1)
    n = 400_000
    R = P.rotor_radius
    radius = R * np.sqrt(rng.random((2, n)))
    angle = 2 * math.pi * rng.random((2, n))
    x, y = radius * np.cos(angle), radius * np.sin(angle)
    distance = np.hypot(x[0] - x[1], y[0] - y[1])
    for f in (0.0, 0.01, 0.05):
        k = float(env.coherence_decay_rate(f, 11.4))
        samples = np.exp(-k * distance)
        mc, error = samples.mean(), samples.std() / math.sqrt(n)
        assert float(env.rotor_coherence_factor(f, 11.4)) == pytest.approx(mc, abs=4 * error)


@pytest.mark.parametrize("wind_speed", WIND_SPEEDS)
def test_rotor_coherence_factor_against_quadrature(wind_speed):
    R = P.rotor_radius
    for f in (0.0, 0.003, 0.03, 0.3, 3.0):
        k = float(env.coherence_decay_rate(f, wind_speed))
        points = [min(1.0 / k, R)] if k > 0 else None
        exact = integrate.quad(
            lambda r: math.exp(-k * r) * float(env.disc_distance_pdf(r, R)), 0, 2 * R, points=points, limit=400,
            epsabs=0.0, epsrel=1e-12,
        )[0]
        assert float(env.rotor_coherence_factor(f, wind_speed)) == pytest.approx(exact, rel=1e-7)


@pytest.mark.parametrize("wind_speed", WIND_SPEEDS)
def test_rotor_effective_spectrum_below_point_and_limits(wind_speed):
    f = np.concatenate(([0.0], np.logspace(-5, 1, 300)))
    point = env.kaimal_spectrum(f, wind_speed)
    rotor = env.rotor_effective_wind_spectrum(f, wind_speed, rotational_sampling=False)
    assert np.all(rotor <= point)
    assert np.all(np.diff(rotor / point) <= 1e-15)  # coherence falls with frequency
    # Davenport form (no IEC low-frequency term): rotor average -> point spectrum as f -> 0
    davenport = env.rotor_effective_wind_spectrum(f, wind_speed, rotational_sampling=False, low_frequency_term=False)
    assert davenport[0] == pytest.approx(point[0], rel=1e-12)
    # ... linearly: 1 - chi ~ k(f) E[r], mean distance in the disc E[r] = 128 R / (45 pi)
    k = float(env.coherence_decay_rate(f[1], wind_speed, low_frequency_term=False))  # f = 1e-5 Hz
    mean_distance = 128 * P.rotor_radius / (45 * math.pi)
    assert davenport[1] / point[1] == pytest.approx(1.0 - k * mean_distance, abs=1e-5)
    # IEC form: the f -> 0 limit is the disc average of exp(-12 * 0.12 r / L_c) < 1
    chi0 = integrate.quad(
        lambda r: math.exp(-12 * 0.12 * r / P.coherence_length) * float(env.disc_distance_pdf(r, P.rotor_radius)),
        0, 2 * P.rotor_radius,
    )[0]
    assert rotor[0] / point[0] == pytest.approx(chi0, rel=1e-8)
    assert rotor[1] / point[1] == pytest.approx(chi0, rel=1e-3)
    # high frequencies: chi -> 2 / (k R)^2 (only small separations stay coherent)
    k = float(env.coherence_decay_rate(10.0, wind_speed))
    assert rotor[-1] / point[-1] == pytest.approx(2 / (k * P.rotor_radius) ** 2, rel=0.05)


def test_coherence_reduction_grows_with_rotor_size():
    f = np.array([0.0, 0.005, 0.02, 0.1, 0.5])
    chi = [env.rotor_coherence_factor(f, 11.4, radius=r) for r in (20.0, 45.0, 63.0, 89.15, 120.0)]
    for small, large in zip(chi, chi[1:]):
        assert np.all(large < small)


def test_ring_harmonics_against_quadrature():
    rb = P.sampling_radius
    for f in (0.0, 0.02, 0.3, 2.0):
        k = float(env.coherence_decay_rate(f, 11.4))
        orders = [0, 1, 3, 6, 9, 12]
        c = env.ring_coherence_harmonics(f, 11.4, orders, rb)[0]
        for order, value in zip(orders, c):
            exact = integrate.quad(
                lambda th: math.exp(-2 * k * rb * abs(math.sin(th / 2))) * math.cos(order * th), 0, 2 * math.pi,
                limit=400, epsabs=1e-14,
            )[0] / (2 * math.pi)
            assert value == pytest.approx(exact, rel=1e-8, abs=1e-12)


def test_ring_harmonics_partition_the_point_variance():
    # c_0 + 2 sum_{k>=1} c_k = Coh(0, f) = 1. For k >> kappa = 2 r_b k(f) the coefficients
    # decay as c_k ~ kappa / (2 pi k^2) (the kink of the coherence at zero separation), so the
    # tail beyond K is kappa / (pi (K + 1/2)) to leading order.
    f = np.array([0.0, 0.01, 0.1])
    K = 200
    c = env.ring_coherence_harmonics(f, 11.4, np.arange(0, K + 1), P.sampling_radius)
    kappa = 2 * P.sampling_radius * env.coherence_decay_rate(f, 11.4)
    partial = c[:, 0] + 2 * c[:, 1:].sum(axis=1)
    np.testing.assert_allclose(partial + kappa / (math.pi * (K + 0.5)), 1.0, atol=2e-5)
    assert np.all(c > 0.0)


def test_three_blade_average_has_3p_and_6p_peaks():
    f = np.linspace(0.0, 1.2, 12001)
    df = f[1] - f[0]
    S = env.rotor_effective_wind_spectrum(f, 11.4)
    S_disc = env.rotor_effective_wind_spectrum(f, 11.4, rotational_sampling=False)
    f3p = 3 * P.rotor_speed / (2 * math.pi)
    band = (f > 0.3) & (f < 0.7)
    assert f[band][np.argmax(S[band])] == pytest.approx(f3p, abs=df)
    band6 = (f > 0.8) & (f < 1.1)
    assert f[band6][np.argmax(S[band6])] == pytest.approx(2 * f3p, abs=df)
    # without rotational sampling the spectrum falls monotonically: no peak at all
    assert np.all(np.diff(S_disc) <= 0.0)
    # the 3P peak height is c_3(0) S_u(0), plus the (small) k = -3 and 6P tails at 3P
    peak = float(env.rotationally_sampled_spectrum(np.array([f3p]), 11.4, [3])[0])
    c3 = env.ring_coherence_harmonics(0.0, 11.4, [3], P.sampling_radius)[0, 0]
    S0 = float(env.kaimal_spectrum(0.0, 11.4))
    tail = float(env.ring_coherence_harmonics(2 * f3p, 11.4, [3], P.sampling_radius)[0, 0] * env.kaimal_spectrum(2 * f3p, 11.4))
    assert peak == pytest.approx(c3 * S0 + tail, rel=1e-12)


def test_3p_follows_the_rotor_speed():
    f = np.linspace(0.0, 1.0, 10001)
    omega = 6.0 * 2 * math.pi / 60  # minimum rotor speed 6 rpm: 3P at 0.3 Hz
    S = env.rotor_effective_wind_spectrum(f, 7.1, rotor_speed=omega, harmonics=(3,))
    band = (f > 0.15) & (f < 0.6)
    assert f[band][np.argmax(S[band])] == pytest.approx(0.3, abs=f[1])


def test_single_blade_sampling_keeps_point_variance():
    # One blade sees every azimuthal mode; rotation only moves variance in frequency. With all
    # modes up to K the variance is sum_k (2 - delta_k0) int c_k S_u df -> sigma_u^2 as K grows.
    f = np.linspace(0.0, 12.0, 12001)
    orders = np.arange(0, 13)
    S = env.rotationally_sampled_spectrum(f, 11.4, orders, radius=P.sampling_radius)
    variance = integrate.trapezoid(S, f)
    # the same sum without rotation, evaluated directly from the harmonics
    c = env.ring_coherence_harmonics(f, 11.4, orders, P.sampling_radius)
    weights = np.where(orders == 0, 1.0, 2.0)
    expected = integrate.trapezoid((c @ weights) * env.kaimal_spectrum(f, 11.4), f)
    assert variance == pytest.approx(expected, rel=2e-3)
    # More modes restore more of the point variance (0.73, 0.80, 0.86 of sigma_u^2 with K = 3,
    # 6, 12: the high azimuthal modes carry the small-scale turbulence), never more than all of it.
    sigma2 = env.turbulence_standard_deviation(11.4) ** 2
    fewer = [integrate.trapezoid(env.rotationally_sampled_spectrum(f, 11.4, np.arange(0, k + 1), radius=P.sampling_radius), f)
             for k in (3, 6)]
    assert fewer[0] < fewer[1] < variance < sigma2
    assert variance > 0.85 * sigma2


def test_wind_functions_reject_bad_inputs():
    f = np.linspace(0.0, 1.0, 11)
    with pytest.raises(InputError) as err:
        env.kaimal_spectrum(f, 0.0)
    assert err.value.field == "wind_speed"
    with pytest.raises(InputError) as err:
        env.kaimal_spectrum(-f, 10.0)
    assert err.value.field == "frequency"
    with pytest.raises(InputError) as err:
        env.rotor_coherence_factor(f, 10.0, radius=-3.0)
    assert err.value.field == "radius"
    with pytest.raises(InputError) as err:
        env.rotor_effective_wind_spectrum(f, 10.0, harmonics=(0, 3))
    assert err.value.field == "harmonics"
    with pytest.raises(InputError) as err:
        env.rotor_effective_wind_spectrum(f, 10.0, rotor_speed=0.0)
    assert err.value.field == "rotor_speed"
    with pytest.raises(InputError) as err:
        env.ring_coherence_harmonics(f, 10.0, [1.5], 60.0)
    assert err.value.field == "harmonics"
    with pytest.raises(InputError) as err:
        env.kaimal_band_variance(0.5, 0.1, 10.0)
    assert err.value.field == "high"


def test_disc_harmonics_zero_order_is_the_disc_average():
    # k = 0 of the area-weighted blade average is the disc average itself (two quadratures)
    f = np.array([0.0, 0.003, 0.05, 0.5, 3.0])
    for v in (5.0, 17.9):
        h = env.disc_coherence_harmonics(f, v, [0, 3, 6])
        np.testing.assert_allclose(h[:, 0], env.rotor_coherence_factor(f, v), rtol=1e-9)
        # each mode is a variance share of a positive-definite coherence: 0 < h_k < h_0
        assert np.all(h[:, 1:] > 0.0) and np.all(h[:, 1:] < h[:, :1])


def _disc_mode_by_nested_quadrature(q, order):
    # (1/A^2) integral Coh cos(k dpsi) dA1 dA2 on the unit disc, as nested adaptive integrals
    # over (r1, r2, theta), the kink of the coherence at r1 = r2 given to quad as a breakpoint
    def ring_pair(r1, r2):
        def coherence(theta):
            return math.exp(-q * math.sqrt(max(r1 * r1 + r2 * r2 - 2 * r1 * r2 * math.cos(theta), 0.0)))
        return integrate.quad(coherence, 0, math.pi, weight="cos", wvar=order, epsabs=1e-11, limit=200)[0] / math.pi

    def along_r2(r1):
        return integrate.quad(lambda r2: 4 * r1 * r2 * ring_pair(r1, r2), 0, 1, points=[r1], epsabs=1e-11, limit=200)[0]

    return integrate.quad(along_r2, 0, 1, epsabs=1e-11, limit=200)[0]


def test_disc_harmonics_against_a_nested_adaptive_integral():
    for f, order in ((0.0, 3), (0.0, 6), (0.05, 6)):
        q = float(env.coherence_decay_rate(f, 11.4)) * P.rotor_radius
        value = env.disc_coherence_harmonics(f, 11.4, [order])[0, 0]
        assert value == pytest.approx(_disc_mode_by_nested_quadrature(q, order), rel=1e-5), (f, order)


def test_disc_harmonics_limits():
    # small scales only (high frequency): every low mode carries the disc-average share
    h = env.disc_coherence_harmonics([2.0, 50.0], 11.4, [0, 3, 6])
    assert h[0, 1] / h[0, 0] == pytest.approx(1.0, abs=5e-3)
    assert h[1, 2] / h[1, 0] == pytest.approx(1.0, abs=1e-4)
    # against a single ring at 0.7 R the span average keeps much less of the azimuthal modes
    ring = env.ring_coherence_harmonics(0.0, 11.4, [3, 6], P.sampling_radius)[0]
    disc = env.disc_coherence_harmonics(0.0, 11.4, [3, 6])[0]
    assert 0.5 < disc[0] / ring[0] < 0.65 and 0.3 < disc[1] / ring[1] < 0.45
    with pytest.raises(InputError) as err:
        env.disc_coherence_harmonics(0.0, 11.4, [3, 24])
    assert err.value.field == "harmonics"


def test_rotor_effective_wind_takes_the_span_average_or_a_ring():
    f = np.linspace(0.0, 2.0, 4001)
    disc = env.rotor_effective_wind_spectrum(f, 13.9, rotational_sampling=False)
    span = env.rotor_effective_wind_spectrum(f, 13.9) - disc
    scale = float(span.max())  # the differences carry the rounding of the disc term
    np.testing.assert_allclose(span, env.rotationally_sampled_spectrum(f, 13.9, [3, 6], disc=True), atol=1e-12 * scale)
    ring = env.rotor_effective_wind_spectrum(f, 13.9, sampling_radius=P.sampling_radius) - disc
    np.testing.assert_allclose(ring, env.rotationally_sampled_spectrum(f, 13.9, [3, 6]), atol=1e-12 * scale)
    assert 1.8 < integrate.trapezoid(ring, f) / integrate.trapezoid(span, f) < 2.5
    with pytest.raises(InputError) as err:
        env.rotor_effective_wind_spectrum(f, 13.9, sampling_radius=100.0)
    assert err.value.field == "sampling_radius"
