"""Load cases of paper Table 6, wave spectra and Newman's slow-drift approximation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import integrate

from model import environment as env
from model.validation import InputError

OMEGA = np.linspace(0.0, 6.0, 6001)  # [rad/s]


# ------------------------------------------------------------------------------- load cases


def test_paper_load_cases_reproduce_table_6():
    cases = env.paper_load_cases()
    assert len(cases) == 21
    first = cases[0]
    assert (first.wind_speed, first.significant_wave_height, first.peak_period) == (5.0, 1.4, 5.0)
    assert first.probability == pytest.approx(0.148 / 0.929 / 3, rel=1e-12)
    last = cases[-1]
    assert (last.wind_speed, last.significant_wave_height, last.peak_period) == (25.0, 8.3, 14.0)
    speeds = sorted({c.wind_speed for c in cases})
    assert speeds == [5.0, 7.1, 10.3, 13.9, 17.9, 22.1, 25.0]
    # Tp1..Tp3 of the 13.9 m/s bin and their equal shares of the bin
    bin_139 = [c for c in cases if c.wind_speed == 13.9]
    assert [c.peak_period for c in bin_139] == [7.0, 9.5, 12.0]
    assert {c.significant_wave_height for c in bin_139} == {3.0}
    assert all(c.probability == pytest.approx(0.175 / 0.929 / 3, rel=1e-12) for c in bin_139)


def test_load_case_normalisation():
    operational = env.paper_load_cases()
    raw = env.paper_load_cases("none")
    assert sum(c.probability for c in operational) == pytest.approx(1.0, rel=1e-12)
    assert sum(c.probability for c in raw) == pytest.approx(0.929, rel=1e-12)
    for a, b in zip(operational, raw):
        assert a.probability == pytest.approx(b.probability / 0.929, rel=1e-12)
    with pytest.raises(InputError) as err:
        env.paper_load_cases("weibull")
    assert err.value.field == "normalisation"


@pytest.mark.parametrize(
    "field, value",
    [
        ("wind_speed", 0.0),
        ("wind_speed", 60.0),
        ("significant_wave_height", 0.0),
        ("significant_wave_height", -1.0),
        ("peak_period", 0.0),
        ("probability", -0.01),
        ("probability", 1.5),
        ("probability", float("nan")),
    ],
)
def test_load_case_rejects_bad_values(field, value):
    good = dict(wind_speed=10.3, significant_wave_height=2.2, peak_period=8.0, probability=0.1)
    good[field] = value
    with pytest.raises(InputError) as err:
        env.LoadCase(**good)
    assert err.value.field == field
    case = env.paper_load_cases()[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        case.probability = 0.5  # type: ignore[misc]


def test_breaking_steepness_limit():
    # Table 6's steepest case (Hs 8.3 m, Tp 10 s: S_p = 0.053) is admissible ...
    assert env.check_sea_state(8.3, 10.0) == (8.3, 10.0)
    # ... a 4 s period for the same height is not (S_p = 0.33 > 1/15).
    with pytest.raises(InputError) as err:
        env.LoadCase(25.0, 8.3, 4.0, 0.1)
    assert err.value.field == "peak_period"
    assert "steepness" in str(err.value)
    # the limit interpolates linearly between 1/15 (Tp <= 8 s) and 1/25 (Tp >= 15 s)
    assert env.max_wave_steepness(8.0) == pytest.approx(1 / 15)
    assert env.max_wave_steepness(11.5) == pytest.approx(0.5 * (1 / 15 + 1 / 25))
    assert env.max_wave_steepness(20.0) == pytest.approx(1 / 25)


# ------------------------------------------------------------------------------- waves


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
def test_wave_spectrum_reproduces_hs_on_grid(gamma):
    """The grid normalisation only rescales the continuous spectrum (its shape, checked against
    the closed forms elsewhere, is kept) by the inverse of the energy fraction the grid holds, so
    4 sqrt(m0) = Hs on the grid. (Until review 2026-12-25 only the last, which the normalisation
    sets by construction, was checked.)"""
    for case in env.paper_load_cases():
        hs, tp = case.significant_wave_height, case.peak_period
        S = env.jonswap_spectrum(OMEGA, hs, tp, gamma)
        continuous = env.jonswap_spectrum(OMEGA, hs, tp, gamma, normalise_on_grid=False)
        held = env.spectral_moment(OMEGA, continuous) / (hs**2 / 16)  # energy fraction on the grid
        assert 0.95 < held < 1.0
        np.testing.assert_allclose(S, continuous / held, rtol=1e-9, atol=1e-30 * S.max())  # denormals near 0
        assert env.significant_wave_height(OMEGA, S) == pytest.approx(hs, rel=1e-12)


def test_pierson_moskowitz_continuous_normalisation_truncation_is_analytic():
    # For gamma = 1 the energy below omega is exp(-5/4 (omega_p/omega)^4) exactly.
    hs, tp = 2.2, 5.0
    omega_p = 2 * math.pi / tp
    for omega_max in (3.0, 4.0, 6.0):
        grid = np.linspace(0.05, omega_max, 40001)
        S = env.pierson_moskowitz_spectrum(grid, hs, tp, normalise_on_grid=False)
        expected = hs**2 / 16 * (math.exp(-1.25 * (omega_p / omega_max) ** 4) - math.exp(-1.25 * (omega_p / 0.05) ** 4))
        assert env.spectral_moment(grid, S) == pytest.approx(expected, rel=2e-6)
    # and the continuous-normalised JONSWAP (quadrature scale) holds Hs on a wide fine grid
    grid = np.linspace(0.0, 60.0, 300001)
    S = env.jonswap_spectrum(grid, 4.3, 10.0, 3.3, normalise_on_grid=False)
    assert env.significant_wave_height(grid, S) == pytest.approx(4.3, rel=1e-5)


def test_pierson_moskowitz_matches_closed_form():
    hs, tp = 3.0, 9.5
    wp = 2 * math.pi / tp
    w = OMEGA[1:]
    closed = 5 / 16 * hs**2 * wp**4 * w**-5 * np.exp(-1.25 * (wp / w) ** 4)
    S = env.pierson_moskowitz_spectrum(w, hs, tp, normalise_on_grid=False)
    np.testing.assert_allclose(S, closed, rtol=1e-12, atol=1e-300)  # atol: subnormals near 0


def test_jonswap_amplitude_factor_close_to_dnv_approximation():
    # DNV-RP-C205 approximates the gamma-normalisation by A = 1 - 0.287 ln(gamma).
    hs, tp, gamma = 4.3, 10.0, 3.3
    grid = np.linspace(0.2, 3.0, 2001)
    exact = env.jonswap_spectrum(grid, hs, tp, gamma, normalise_on_grid=False)
    pm = env.pierson_moskowitz_spectrum(grid, hs, tp, normalise_on_grid=False)
    peak = np.argmin(np.abs(grid - 2 * math.pi / tp))
    a_exact = exact[peak] / (pm[peak] * gamma)
    assert a_exact == pytest.approx(1 - 0.287 * math.log(gamma), rel=0.01)


def test_jonswap_shape_against_the_dnv_formula():
    """S(w) / S_PM(w) = A gamma^exp(-(w - wp)^2 / (2 sigma^2 wp^2)), sigma = 0.07 below the peak
    and 0.09 above (DNV-RP-C205 3.5.5), at frequencies either side of the peak: the ratio of two
    points at equal distance below and above the peak tells the two widths apart (test audit
    2026-12-16: swapping them passed the suite)."""
    hs, tp, gamma = 4.3, 10.0, 3.3
    wp = 2 * math.pi / tp
    grid = wp * np.array([0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15])
    jonswap = env.jonswap_spectrum(grid, hs, tp, gamma, normalise_on_grid=False)
    pm = env.pierson_moskowitz_spectrum(grid, hs, tp, normalise_on_grid=False)
    sigma = np.where(grid <= wp, 0.07, 0.09)
    enhancement = gamma ** np.exp(-((grid - wp) ** 2) / (2 * sigma**2 * wp**2))
    ratio = jonswap / pm
    np.testing.assert_allclose(ratio / ratio[3], enhancement / gamma, rtol=1e-10)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0])
@pytest.mark.parametrize("tp", [5.0, 8.0, 12.5, 15.0])
def test_jonswap_peak_at_peak_frequency(gamma, tp):
    grid = np.linspace(0.01, 4.0, 40000)
    S = env.jonswap_spectrum(grid, 2.0, tp, gamma)
    assert grid[np.argmax(S)] == pytest.approx(2 * math.pi / tp, abs=grid[1] - grid[0])


def test_default_peak_enhancement():
    assert env.default_peak_enhancement(8.3, 10.0) == 5.0  # Tp/sqrt(Hs) = 3.47
    assert env.default_peak_enhancement(1.4, 11.0) == 1.0  # 9.3
    # continuous at both ends of the interpolation range (the standard's exp(5.75 - 1.15 * 3.6)
    # is 5.003, a 0.06 % step at Tp/sqrt(Hs) = 3.6)
    hs = 4.0
    assert env.default_peak_enhancement(hs, 3.6 * 2 * (1 + 1e-9)) == pytest.approx(5.0, rel=1e-3)
    assert env.default_peak_enhancement(hs, 5.0 * 2 * (1 - 1e-9)) == pytest.approx(1.0, rel=1e-6)
    assert env.default_peak_enhancement(hs, 8.6) == pytest.approx(math.exp(5.75 - 1.15 * 4.3))


def test_wave_spectrum_rejects_bad_inputs():
    with pytest.raises(InputError) as err:
        env.jonswap_spectrum(OMEGA, 2.0, 8.0, 0.5)
    assert err.value.field == "peak_enhancement"
    with pytest.raises(InputError) as err:
        env.jonswap_spectrum(OMEGA[::-1], 2.0, 8.0)
    assert err.value.field == "omega"
    with pytest.raises(InputError) as err:
        env.jonswap_spectrum(OMEGA, -2.0, 8.0)
    assert err.value.field == "significant_wave_height"
    with pytest.raises(InputError) as err:
        env.jonswap_spectrum(np.linspace(5.0, 6.0, 3), 2.0, 300.0)
    assert err.value.field == "peak_period"
    with pytest.raises(InputError) as err:  # grid far below the peak: no energy to normalise
        env.jonswap_spectrum(np.linspace(0.0, 0.05, 10), 2.0, 5.0)
    assert err.value.field == "omega"


def test_spectrum_per_hertz_preserves_variance():
    S = env.jonswap_spectrum(OMEGA, 3.0, 9.5, 3.3)
    f, Sf = env.spectrum_per_hertz(OMEGA, S)
    assert env.spectral_moment(f, Sf) == pytest.approx(env.spectral_moment(OMEGA, S), rel=1e-12)
    assert env.spectral_moment(OMEGA, S, 2) == pytest.approx((2 * math.pi) ** 2 * env.spectral_moment(f, Sf, 2))


# ------------------------------------------------------------------------------- slow drift


def _gaussian_band(omega, amplitude, centre, width):
    return amplitude * np.exp(-((omega - centre) ** 2) / (2 * width**2))


def test_newman_constant_drift_matches_analytic_gaussian_band():
    # S = A exp(-(w - w0)^2 / 2 s^2): integral S(w) S(w + mu) dw = A^2 sqrt(pi) s exp(-mu^2 / 4 s^2)
    A, w0, s, D = 2.0, 0.8, 0.06, 3.0e5
    omega = np.linspace(0.3, 1.3, 4001)
    S = _gaussian_band(omega, A, w0, s)
    mu = np.linspace(0.0, 0.3, 61)
    SF = env.slow_drift_force_spectrum(mu, omega, S, np.full_like(omega, D))
    analytic = 8 * D**2 * A**2 * math.sqrt(math.pi) * s * np.exp(-(mu**2) / (4 * s**2))
    np.testing.assert_allclose(SF, analytic, rtol=1e-5, atol=1e-9 * analytic[0])


def test_newman_forms_agree_for_linear_drift_and_variance_is_analytic():
    omega = np.linspace(0.05, 4.0, 3000)
    S = env.jonswap_spectrum(omega, 4.3, 10.0, 3.3)
    mu = np.linspace(0.0, 4.0, 2001)  # up to the widest difference frequency of the grid
    D = 1.0e5 + 4.0e5 * omega  # linear: (D_i + D_j)/2 == D((w_i + w_j)/2)
    a = env.slow_drift_force_spectrum(mu, omega, S, D, form="arithmetic")
    b = env.slow_drift_force_spectrum(mu, omega, S, D, form="midpoint")
    # atol: the arithmetic form's correlations are FFTs, whose round-off is relative to the
    # peak (~1e-15 of it); the far tail, down to subnormal numbers, is below that.
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-13 * b.max())
    # constant D: variance of the slow-drift force = 4 D^2 m0^2 (exponential envelope^2 law)
    Dc = 2.0e5
    SF = env.slow_drift_force_spectrum(mu, omega, S, np.full_like(omega, Dc))
    m0 = env.spectral_moment(omega, S)
    assert integrate.trapezoid(SF, mu) == pytest.approx(4 * Dc**2 * m0**2, rel=1e-6)
    assert float(env.mean_drift_force(omega, S, np.full_like(omega, Dc))) == pytest.approx(2 * Dc * m0, rel=1e-12)


def test_newman_cross_spectra_of_several_dofs():
    omega = np.linspace(0.05, 4.0, 800)
    S = env.jonswap_spectrum(omega, 3.0, 9.5)
    D1 = 1.0e5 * (1 + omega**2)
    D = np.stack([D1, -2.0 * D1], axis=1)  # e.g. surge force and a pitch moment per metre
    mu = np.linspace(0.0, 0.5, 11)
    matrix = env.slow_drift_force_spectrum(mu, omega, S, D)
    single = env.slow_drift_force_spectrum(mu, omega, S, D1)
    assert matrix.shape == (11, 2, 2)
    assert env.slow_drift_force_spectrum(mu, omega, S, D1[:, None]).shape == (11, 1, 1)  # 2-D D keeps its matrix shape
    np.testing.assert_allclose(matrix[:, 0, 0], single, rtol=1e-12)
    np.testing.assert_allclose(matrix[:, 0, 1], -2 * single, rtol=1e-12)
    np.testing.assert_allclose(matrix[:, 1, 1], 4 * single, rtol=1e-12)
    np.testing.assert_allclose(env.mean_drift_force(omega, S, D), np.array([1, -2]) * env.mean_drift_force(omega, S, D1))


def test_newman_rejects_bad_inputs():
    omega = np.linspace(0.1, 3.0, 50)
    S = env.jonswap_spectrum(omega, 2.0, 8.0)
    with pytest.raises(InputError) as err:
        env.slow_drift_force_spectrum([0.0, 0.1], omega, S, np.ones(49))
    assert err.value.field == "drift_coefficient"
    with pytest.raises(InputError) as err:
        env.slow_drift_force_spectrum([0.0, 0.1], omega, S, np.ones(50), form="geometric")
    assert err.value.field == "form"
    with pytest.raises(InputError) as err:
        env.slow_drift_force_spectrum([0.1, 0.0], omega, S, np.ones(50))
    assert err.value.field == "difference_frequency"
    with pytest.raises(InputError) as err:
        env.slow_drift_force_spectrum([0.0], omega, -S, np.ones(50))
    assert err.value.field == "wave_spectrum"


def test_spectral_moment_helpers():
    f = np.linspace(0.0, 2.0, 2001)
    S = np.where((f >= 0.5) & (f <= 1.5), 2.0, 0.0)
    assert env.spectral_moment(f, S) == pytest.approx(2.0, rel=2e-3)
    assert env.spectral_moment(f, S, 1) == pytest.approx(2.0, rel=2e-3)  # mean frequency 1
    assert env.standard_deviation(f, S) == pytest.approx(math.sqrt(2.0), rel=1e-3)
    with pytest.raises(InputError) as err:
        env.spectral_moment(f, S, -1)
    assert err.value.field == "order"


def test_newman_correlation_sum_equals_the_direct_sum():
    """On a uniform grid the one-DoF arithmetic form is evaluated as correlations
    (env.UniformNewmanSum, by FFT); it must equal the direct interpolate-and-integrate sum (the
    several-DoF path) between the grid's multiples, including the last interval where S drops to
    zero past the grid, and the plain sum 8 sum_i w_i S_i S_i+k ((D_i + D_i+k) / 2)^2 on them
    (there the direct sum's last term depends on round-off: w_n-1-k + mu lands on w_n-1), to
    1e-9 relative and 1e-13 of the peak (FFT round-off is relative to the largest terms)."""
    omega = np.linspace(0.05, 4.0, 396)
    step = (omega[-1] - omega[0]) / (omega.size - 1)
    weights = np.full(omega.size, step)
    weights[[0, -1]] *= 0.5
    off_grid = np.unique(np.concatenate([(np.arange(0, 420) + 0.37) * step, [3.9499]]))
    ks = np.array([0, 1, 2, 7, 60, 200, 394, 395])
    for tp in (5.5, 9.5, 15.0):
        S = env.jonswap_spectrum(omega, 2.0, tp, 3.3, normalise_on_grid=False)
        D = -1.0e5 * (1 + np.sin(3 * omega)) ** 2 + 2.0e4 * omega  # changes sign, not linear
        fast = env.slow_drift_force_spectrum(off_grid, omega, S, D)
        direct = env.slow_drift_force_spectrum(off_grid, omega, S, np.stack([D, D], axis=1))[:, 0, 0]
        np.testing.assert_allclose(fast, direct, rtol=1e-9, atol=1e-13 * direct.max())
        assert fast[off_grid > omega[-1] - omega[0]].max() <= 1e-13 * direct.max()  # zero to round-off
        on_grid = env.slow_drift_force_spectrum(ks * step, omega, S, D)
        plain = [8 * np.sum(weights[: omega.size - k] * S[: omega.size - k] * S[k:] * (0.5 * (D[: omega.size - k] + D[k:])) ** 2)
                 for k in ks]
        np.testing.assert_allclose(on_grid, plain, rtol=1e-9, atol=1e-13 * max(plain))


def test_energy_above_a_frequency_is_the_spectrum_s_tail():
    """jonswap_energy_above: the Pierson-Moskowitz closed form 1 - exp(-5/4 (w_p/w)^4) against
    the trapezoidal tail of the spectrum, and the JONSWAP quadrature against the same; Table 6's
    shortest sea (Tp = 5 s) puts 7.7 % above the panel-code grid's 2.5 rad/s."""
    grid = np.linspace(1e-3, 60.0, 600_001)
    for gamma in (1.0, 3.3):
        s = env.jonswap_spectrum(grid, 2.0, 5.0, gamma, normalise_on_grid=False)
        tail = integrate.trapezoid(np.where(grid >= 2.5, s, 0.0), grid) / (2.0**2 / 16)
        assert env.jonswap_energy_above(2.5, 5.0, gamma) == pytest.approx(tail, rel=2e-3), gamma
    assert env.jonswap_energy_above(2.5, 5.0) == pytest.approx(0.0767, abs=5e-4)
    assert env.jonswap_energy_above(2.5, 5.0, 1.0 + 1e-9) == pytest.approx(env.jonswap_energy_above(2.5, 5.0), rel=1e-6)


def test_a_sea_state_beyond_the_panel_code_grid_is_refused():
    """Above the hydrodynamic grid the first-order forces are zero: a sea with more than 10 % of
    its energy there is refused by name with the shortest Tp allowed, Table 6's are accepted."""
    from model.load_case import check_waves_within_hydrodynamics

    for case in env.paper_load_cases():
        check_waves_within_hydrodynamics(case.peak_period, 2.5)
    with pytest.raises(InputError, match=r"peak_period = 4.0 .* Tp >= 4.66 s \(this one puts 18 % there"):
        check_waves_within_hydrodynamics(4.0, 2.5)
    # a peak far above the cut (quad alone stepped over it: 0 %), and a grid no Tp fits (review)
    assert env.jonswap_energy_above(2.5, 1e-3, 3.3) == pytest.approx(1.0)
    with pytest.raises(InputError, match=r"Tp >= 4.1\d s \(this one puts 100 %"):
        check_waves_within_hydrodynamics(1.0, 2.5, 3.3)
    with pytest.raises(InputError, match="no Tp up to 30 s fits a grid ending there"):
        check_waves_within_hydrodynamics(10.0, 0.3)
