"""Spectral (Dirlik, narrow-band) and rainflow DELs, lifetime combination, Gaussian synthesis."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy import integrate, signal
from scipy.special import gamma as gamma_function

from model import environment as env
from model import fatigue as fat
from model.validation import InputError

F = np.linspace(0.0, 1.0, 4001)  # [Hz]
HOURS = 3600.0


def _resonance(f, natural_frequency, damping_ratio):
    """|H|^2 of a unit-static-gain second-order oscillator [-]."""
    r = f / natural_frequency
    return 1.0 / ((1 - r**2) ** 2 + (2 * damping_ratio * r) ** 2)


def _read_only(function):
    """Compute a test PSD once per session; the cached array is read-only."""

    @functools.lru_cache(maxsize=None)
    def cached():
        array = function()
        array.setflags(write=False)
        return array

    return functools.wraps(function)(cached)


@_read_only
def wave_dominated_moment_psd():
    """Tower-base fore-aft moment PSD [(N m)^2/Hz] resembling a wave-dominated case (17.9 m/s bin).

    Waves: 2e7 N m per metre of elevation on JONSWAP Hs 4.3 m, Tp 10 s, gamma 3.3 (narrow peak at
    0.1 Hz); wind: 5e6 N m per m/s of rotor-effective wind (small thrust sensitivity above rated)
    through a platform-pitch resonance at 0.04 Hz (paper: damped pitch frequency ~0.04 Hz),
    10 % damping.
    """
    omega = 2 * math.pi * F
    _, waves = env.spectrum_per_hertz(omega, env.jonswap_spectrum(omega, 4.3, 10.0, 3.3))
    wind = env.rotor_effective_wind_spectrum(F, 17.9, rotational_sampling=False)
    return (2.0e7) ** 2 * waves + (5.0e6) ** 2 * wind * _resonance(F, 0.04, 0.10)


@_read_only
def wind_dominated_moment_psd():
    """Tower-base moment PSD resembling a wind-dominated case near rated (11.4 m/s): broad
    low-frequency turbulence response (2.85e7 N m per m/s of rotor-effective wind, pitch
    resonance 0.04 Hz, 15 % damping) plus the rotationally sampled 3P/6P wind (1.4e7 N m per m/s)
    through the tower fore-aft mode at 0.55 Hz (5 % damping). The 3P/6P part is sampled on the
    0.7 R ring (the strongest, most bimodal form; docs/environment_fatigue.md's table)."""
    disc = env.rotor_effective_wind_spectrum(F, 11.4, rotational_sampling=False)
    rotational = env.rotor_effective_wind_spectrum(F, 11.4, sampling_radius=0.7 * env.TurbulenceParameters().rotor_radius) - disc
    return (2.85e7) ** 2 * disc * _resonance(F, 0.04, 0.15) + (1.4e7) ** 2 * rotational * _resonance(F, 0.55, 0.05)


# ------------------------------------------------------------------------------- acceptance


@pytest.mark.parametrize("kind", ["wave-dominated", "wind-dominated"])
def test_dirlik_del_matches_rainflow_of_synthesised_series(kind):
    S = wave_dominated_moment_psd() if kind == "wave-dominated" else wind_dominated_moment_psd()
    p = fat.dirlik_parameters(F, S)

    def share(low, high):
        band = (F > low) & (F < high)
        return integrate.trapezoid(S[band], F[band]) / float(p.m0)

    # the two spectra are bimodal and differ in character
    if kind == "wave-dominated":
        assert share(0.07, 0.2) > 0.5 and share(0.0, 0.07) > 0.1
    else:
        assert share(0.0, 0.07) > 0.5 and 0.1 < share(0.4, 0.6) < 0.5
    assert 0.2 < float(p.irregularity) < 0.95
    dirlik = float(fat.dirlik_del(F, S))
    _, x = fat.synthesize_gaussian(F, S, 60 * HOURS, 0.05, seed=20240)
    rainflow = fat.rainflow_del(x, 0.05)
    assert dirlik == pytest.approx(rainflow, rel=0.05)
    # the narrow-band estimate is conservative for these broad-band processes
    assert float(fat.narrow_band_del(F, S)) > max(rainflow, dirlik)


@pytest.mark.slow
@pytest.mark.parametrize("wohler_exponent", [3.0, 4.0])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_dirlik_del_matches_rainflow_other_exponents_and_seeds(wohler_exponent, seed):
    for S in (wave_dominated_moment_psd(), wind_dominated_moment_psd()):
        _, x = fat.synthesize_gaussian(F, S, 60 * HOURS, 0.05, seed=seed)
        rainflow = fat.rainflow_del(x, 0.05, wohler_exponent)
        assert float(fat.dirlik_del(F, S, wohler_exponent)) == pytest.approx(rainflow, rel=0.05)


# ------------------------------------------------------------------------------- narrow band


def _narrow_band(f0=0.2, bandwidth=0.002, variance=4.0):
    f = np.linspace(0.0, 0.5, 50001)
    S = np.exp(-((f - f0) ** 2) / (2 * bandwidth**2))
    return f, S * variance / integrate.trapezoid(S, f)


@pytest.mark.parametrize("m", [3.0, 4.0, 5.0, 10.0])
def test_rayleigh_del_of_narrow_band_process_equals_closed_form(m):
    f0, sigma = 0.2, 2.0
    f, S = _narrow_band(f0, 0.002, sigma**2)
    # ranges 2a with Rayleigh amplitudes a (scale sigma), f0 cycles per second:
    # E[(2a)^m] = (2 sqrt(2) sigma)^m Gamma(1 + m/2); DEL_1Hz = (f0 E[S^m] / 1 Hz)^(1/m)
    closed = 2 * math.sqrt(2) * sigma * (f0 * gamma_function(1 + m / 2)) ** (1 / m)
    # the band's zero up-crossing rate is sqrt(f0^2 + bandwidth^2): a 5e-5 relative shift
    assert float(fat.narrow_band_del(f, S, m)) == pytest.approx(closed, rel=1e-4)
    # Dirlik's method tends to the same Rayleigh law for a narrow band
    assert float(fat.dirlik_del(f, S, m)) == pytest.approx(closed, rel=0.01)


def test_rainflow_of_narrow_band_series_is_close_to_rayleigh():
    f, S = _narrow_band(0.2, 0.004, 1.0)
    _, x = fat.synthesize_gaussian(f, S, 30 * HOURS, 0.1, seed=5)
    rayleigh = float(fat.narrow_band_del(f, S))
    rainflow = fat.rainflow_del(x, 0.1)
    assert rainflow == pytest.approx(rayleigh, rel=0.02)


@pytest.mark.parametrize("kind", ["wave", "wind", "white_band"])
@pytest.mark.parametrize("m", [3.0, 4.0, 8.0])
def test_dirlik_del_equals_the_flife_implementation(kind, m):
    """Dirlik's coefficients and damage against an independent implementation, FLife's
    (Zorman, Slavic & Boltezar 2023; a test dependency only). FLife counts stress amplitudes
    s_a with N s_a^k = C and returns the life 1 / damage rate; ranges are S = 2 s_a, so the 1 Hz
    DEL is 2 (life at C = 1)^(-1/m). Both integrate the moments by the trapezoid rule on the same
    grid, so they agree to rounding."""
    import FLife

    psd = {"wave": wave_dominated_moment_psd(), "wind": wind_dominated_moment_psd(),
           "white_band": np.where((F > 0.05) & (F < 0.6), 1.0, 0.0)}[kind]
    reference = FLife.Dirlik(FLife.SpectralData(input={"PSD": np.array(psd), "f": F}))
    g1, r, g2, g3, q = reference.coeff[[3, 4, 5, 6, 7]]
    ours = fat.dirlik_parameters(F, psd)
    assert (ours.d1, ours.d2, ours.d3, ours.r, ours.q) == pytest.approx((g1, g2, g3, r, q), rel=1e-10)
    life = reference.get_life(C=1.0, k=m)
    assert fat.dirlik_del(F, psd, m, duration=HOURS) == pytest.approx(2.0 * life ** (-1.0 / m), rel=1e-10)


def test_dirlik_closed_form_moment_equals_the_moment_of_its_density():
    """Consistency of two code paths (the closed-form E[S^m] through gamma functions against
    quadrature of the range density); it does not check Dirlik's coefficients themselves, which
    the rainflow tests above constrain."""
    S = wind_dominated_moment_psd()
    scale = math.sqrt(float(fat.dirlik_parameters(F, S).m0))
    total = integrate.quad(lambda s: float(fat.dirlik_range_density(s, F, S)), 0, 40 * scale, limit=400)[0]
    assert total == pytest.approx(1.0, rel=1e-8)  # a probability density
    for m in (2.0, 4.0, 6.5):
        numeric = integrate.quad(lambda s: s**m * float(fat.dirlik_range_density(s, F, S)), 0, 60 * scale, limit=400)[0]
        assert float(fat.dirlik_range_moment(F, S, m)) == pytest.approx(numeric, rel=1e-7)


def test_spectral_del_scaling_and_vectorisation():
    S = wave_dominated_moment_psd()
    one = float(fat.dirlik_del(F, S))
    # linear in the signal amplitude, independent of the duration for the 1 Hz-equivalent DEL
    assert float(fat.dirlik_del(F, 9.0 * S)) == pytest.approx(3.0 * one, rel=1e-12)
    assert float(fat.dirlik_del(F, S, duration=600.0)) == pytest.approx(one, rel=1e-12)
    # 20 years against N_eq = 1e7 cycles
    lifetime = 20 * 365.25 * 24 * HOURS
    assert float(fat.dirlik_del(F, S, duration=lifetime, equivalent_cycles=1e7)) == pytest.approx(
        one * (lifetime / 1e7) ** 0.25, rel=1e-12
    )
    stacked = np.stack([S, 4.0 * S, wind_dominated_moment_psd()], axis=1)
    dels = fat.spectral_del(F, stacked)
    assert dels.shape == (3,)
    np.testing.assert_allclose(dels, [one, 2 * one, float(fat.dirlik_del(F, wind_dominated_moment_psd()))], rtol=1e-12)
    nb = fat.spectral_del(F, stacked, method="narrow_band")
    np.testing.assert_allclose(nb[0], fat.narrow_band_del(F, S), rtol=1e-12)
    assert float(fat.dirlik_del(F, np.zeros_like(F))) == 0.0
    # linear over the whole floating-point range, at the steepest S-N slope too (review 2026-12-25:
    # (2 sqrt(m0))^m overflowed to inf at a 1e15 scale with m = 20, and a 1e-85 scale read 0)
    for method in ("dirlik", "narrow_band"):
        for m in (4.0, 20.0):
            unit = float(fat.spectral_del(F, S, m, method=method))
            for scale in (1e-85, 1e-40, 1e15, 1e60):
                assert float(fat.spectral_del(F, scale**2 * S, m, method=method)) == pytest.approx(scale * unit, rel=1e-9)


# ------------------------------------------------------------------------------- lifetime


def test_lifetime_combination():
    p = np.array([0.2, 0.5, 0.3])
    assert float(fat.lifetime_del([7.0, 7.0, 7.0], p)) == pytest.approx(7.0, rel=1e-14)
    # one case dominating: its DEL scaled by its probability^(1/m), well above the weighted mean
    dels = np.array([1.0, 1.0, 100.0])
    life = float(fat.lifetime_del(dels, p, 4.0))
    assert life == pytest.approx(100.0 * 0.3**0.25, rel=1e-6)
    assert life > 2.0 * float(p @ dels)
    # vectorised over trailing axes (e.g. designs)
    table = np.stack([dels, 2 * dels], axis=1)
    np.testing.assert_allclose(fat.lifetime_del(table, p), [life, 2 * life], rtol=1e-14)


def test_lifetime_combination_equals_rainflow_of_joined_series():
    # Two load cases of different severity, 6 h and 14 h: the lifetime DEL from the
    # per-case DELs equals the DEL of the joined record up to the cycles that span the join.
    f = F
    S1, S2 = wave_dominated_moment_psd(), 0.25 * wind_dominated_moment_psd()
    _, x1 = fat.synthesize_gaussian(f, S1, 6 * HOURS, 0.05, seed=11)
    _, x2 = fat.synthesize_gaussian(f, S2, 14 * HOURS, 0.05, seed=12)
    d1, d2 = fat.rainflow_del(x1, 0.05), fat.rainflow_del(x2, 0.05)
    joined = fat.rainflow_del(np.concatenate([x1, x2]), 0.05)
    assert float(fat.lifetime_del([d1, d2], [0.3, 0.7])) == pytest.approx(joined, rel=0.005)


# ------------------------------------------------------------------------------- rainflow


def test_rainflow_del_of_a_sine():
    amplitude, frequency, cycles = 3.0, 0.25, 500
    dt = 0.01
    t = np.arange(int(cycles / frequency / dt)) * dt
    x = amplitude * np.sin(2 * math.pi * frequency * t + 0.3)
    ranges, counts = fat.rainflow_cycles(x)
    assert np.sum(counts) == pytest.approx(cycles, abs=1.0)
    # N_eq = 1 Hz x duration: DEL = 2 A (f / 1 Hz)^(1/m)
    assert fat.rainflow_del(x, dt) == pytest.approx(2 * amplitude * frequency**0.25, rel=2e-3)
    assert fat.rainflow_del(x, dt, equivalent_cycles=cycles) == pytest.approx(2 * amplitude, rel=2e-3)


def test_rainflow_known_sequence():
    # ASTM E1049-85 Fig. 6 example: -2, 1, -3, 5, -1, 3, -4, 4, -2
    series = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]
    ranges, counts = fat.rainflow_cycles(series)
    got = sorted(zip(ranges.tolist(), counts.tolist()))
    expected = sorted([(3.0, 0.5), (4.0, 0.5), (4.0, 1.0), (8.0, 0.5), (9.0, 0.5), (8.0, 0.5), (6.0, 0.5)])
    assert got == expected


# ------------------------------------------------------------------------------- synthesis


def test_synthesis_variance_reproducibility_and_spectrum():
    S = wind_dominated_moment_psd()
    T, dt = 2 * HOURS, 0.1
    t, x = fat.synthesize_gaussian(F, S, T, dt, seed=3)
    n = int(round(T / dt))
    assert t.shape == x.shape == (n,)
    assert t[1] - t[0] == pytest.approx(dt)
    fk = np.arange(n // 2 + 1) / T
    riemann = np.sum(np.interp(fk[1:-1], F, S, right=0.0)) / T
    assert x.var() == pytest.approx(riemann, rel=1e-10)
    assert abs(x.mean()) < 1e-9 * x.std()
    _, same = fat.synthesize_gaussian(F, S, T, dt, seed=3)
    np.testing.assert_array_equal(x, same)
    _, other = fat.synthesize_gaussian(F, S, T, dt, seed=4)
    assert np.corrcoef(x, other)[0, 1] < 0.1
    # Welch estimate of the series reproduces the target around both peaks
    freq, welch = signal.welch(x, fs=1 / dt, nperseg=8192)
    for f0 in (0.04, 0.48):
        i = np.argmin(np.abs(freq - f0))
        band = slice(i - 3, i + 4)
        assert np.mean(welch[band]) == pytest.approx(np.mean(np.interp(freq[band], F, S)), rel=0.15)  # measured 0.91-1.09 over 7 seeds


def test_synthesis_random_amplitudes_is_gaussian():
    f, S = _narrow_band(0.2, 0.05, 1.0)
    _, x = fat.synthesize_gaussian(f, S, 10 * HOURS, 0.2, seed=8, random_amplitudes=True)
    assert x.var() == pytest.approx(1.0, rel=0.05)
    kurtosis = np.mean(x**4) / x.var() ** 2
    assert kurtosis == pytest.approx(3.0, abs=0.1)


# ------------------------------------------------------------------------------- bad inputs


def test_fatigue_rejects_bad_inputs():
    S = wave_dominated_moment_psd()
    with pytest.raises(InputError) as err:
        fat.dirlik_del(F, S, 0.0)
    assert err.value.field == "wohler_exponent"
    with pytest.raises(InputError) as err:
        fat.dirlik_del(F, -S)
    assert err.value.field == "psd"
    with pytest.raises(InputError) as err:
        fat.dirlik_del(F[::-1], S)
    assert err.value.field == "frequency"
    with pytest.raises(InputError) as err:
        fat.dirlik_del(F, S[:-1])
    assert err.value.field == "psd"
    with pytest.raises(InputError) as err:
        fat.dirlik_del(F, S, duration=0.0)
    assert err.value.field == "duration"
    with pytest.raises(InputError) as err:
        fat.spectral_del(F, S, method="lalanne")
    assert err.value.field == "method"
    with pytest.raises(InputError) as err:
        fat.lifetime_del([1.0, 2.0], [0.7, 0.7])
    assert err.value.field == "probabilities"
    with pytest.raises(InputError) as err:
        fat.lifetime_del([1.0, 2.0], [1.0])
    assert err.value.field == "probabilities"
    with pytest.raises(InputError) as err:  # PSD reaches 1 Hz, Nyquist of dt = 1 s is 0.5 Hz
        fat.synthesize_gaussian(F, S, 600.0, 1.0)
    assert err.value.field == "time_step"
    with pytest.raises(InputError) as err:
        fat.rainflow_del([1.0, 2.0], 0.0)
    assert err.value.field == "time_step"
