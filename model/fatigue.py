"""Fatigue: damage-equivalent loads from spectra and time series, Gaussian time-series synthesis.

The paper (Section 5.1) rates designs by the lifetime damage-equivalent load (DEL) of the
tower-base fore-aft bending moment with Woehler exponent m = 4, from frequency-domain response
spectra weighted over the load cases of Table 6. This module provides

- :func:`dirlik_del` (default) and :func:`narrow_band_del`: spectral DEL from a one-sided PSD
  (Dirlik 1985; Rayleigh narrow-band), :func:`spectral_del` dispatches between them;
- :func:`lifetime_del`: DEL_life = (sum_j p_j DEL_j^m)^(1/m) over load cases;
- :func:`rainflow_del`: DEL of a time series by ASTM E1049 rainflow counting (the ``rainflow``
  package from PyPI), the time-domain reference for the spectral methods;
- :func:`synthesize_gaussian`: a stationary Gaussian time series with a given one-sided spectrum
  (random phases, reproducible with a seed), for the checks and for the time-domain model.

Definitions. A load range S (peak to valley, twice the amplitude) with n cycles in an exposure
time T does the damage of N_eq cycles of the constant range
DEL = (sum n_i S_i^m / N_eq)^(1/m) (linear Palmgren-Miner, S-N curve N S^m = const). Unless given,
N_eq = f_eq T with f_eq = 1 Hz: the "1 Hz-equivalent" DEL, a damage *rate* independent of T.
Spectra are one-sided densities per Hz (:func:`model.environment.spectrum_per_hertz` converts
densities per rad/s); the DEL has the unit of the signal (e.g. N m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import integrate
from scipy.special import gamma as gamma_function

from .environment import check_frequency_grid
from .validation import InputError, check_range

WOHLER_EXPONENT_RANGE = (1.0, 20.0)  # [-] steel welds 3-5, composites ~10
SPECTRAL_METHODS = ("dirlik", "narrow_band")
REFERENCE_FREQUENCY = 1.0  # [Hz] 1 Hz-equivalent DEL


def _exponent(value: float) -> float:
    return check_range("wohler_exponent", value, *WOHLER_EXPONENT_RANGE)


def _psd(frequency: object, psd: object) -> tuple[np.ndarray, np.ndarray]:
    grid = check_frequency_grid("frequency", frequency)
    values = np.asarray(psd, dtype=float)
    if values.ndim < 1 or values.shape[0] != grid.shape[0]:
        raise InputError("psd", f"shape {values.shape}", f"an array whose first axis has the grid's {grid.size} points")
    if not np.all(np.isfinite(values)) or np.any(values < 0.0):
        raise InputError("psd", f"min {np.min(values):g}", "finite values >= 0")
    return grid, values


def _equivalent_cycles(duration: float, equivalent_cycles: float | None) -> tuple[float, float]:
    T = check_range("duration", duration, 0.0, low_inclusive=False, unit="s")
    if equivalent_cycles is None:
        return T, REFERENCE_FREQUENCY * T
    return T, check_range("equivalent_cycles", equivalent_cycles, 0.0, low_inclusive=False)


def _moments(grid: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, ...]:
    shape = (-1,) + (1,) * (values.ndim - 1)
    f = grid.reshape(shape)
    return tuple(integrate.trapezoid(values * f**n, grid, axis=0) for n in (0, 1, 2, 4))


@dataclass(frozen=True)
class DirlikParameters:
    """Spectral moments and Dirlik's coefficients of one PSD (Dirlik 1985, Ch. 6).

    ``m0`` [u^2], ``m1`` [u^2 Hz], ``m2`` [u^2 Hz^2], ``m4`` [u^2 Hz^4] for a signal of unit u;
    ``peak_rate`` E[P] = sqrt(m4/m2) [Hz]; ``zero_crossing_rate`` sqrt(m2/m0) [Hz];
    ``irregularity`` gamma = m2/sqrt(m0 m4) [-]; ``mean_frequency`` x_m = (m1/m0) sqrt(m2/m4) [-];
    ``d1``, ``d2``, ``d3``, ``q``, ``r`` [-]. Arrays for PSDs with trailing axes.
    """

    m0: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    m4: np.ndarray
    peak_rate: np.ndarray
    zero_crossing_rate: np.ndarray
    irregularity: np.ndarray
    mean_frequency: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    d3: np.ndarray
    q: np.ndarray
    r: np.ndarray


_NARROW_BAND_TOLERANCE = 1e-6  # 1 - gamma below which Dirlik's coefficients are singular


def dirlik_parameters(frequency: object, psd: object) -> DirlikParameters:
    """Moments and Dirlik coefficients of a one-sided PSD on ``frequency`` [Hz].

    x_m = (m1/m0) sqrt(m2/m4), gamma = m2 / sqrt(m0 m4),
    D1 = 2 (x_m - gamma^2) / (1 + gamma^2), R = (gamma - x_m - D1^2) / (1 - gamma - D1 + D1^2),
    D2 = (1 - gamma - D1 + D1^2) / (1 - R), D3 = 1 - D1 - D2, Q = 1.25 (gamma - D3 - D2 R) / D1
    (Dirlik 1985; Halfpenny 1999, Eq. 9). For a PSD with m0 = 0 the moments and rates are 0 and
    the coefficients those of the narrow band (gamma = x_m = 1, D3 = Q = R = 1, D1 = D2 = 0: the
    DEL is 0 either way); for a (numerically) narrow band, 1 - gamma < 1e-6, D3 = 1 and
    D1 = D2 = 0 (the Rayleigh limit).
    """
    grid, values = _psd(frequency, psd)
    m0, m1, m2, m4 = _moments(grid, values)
    with np.errstate(divide="ignore", invalid="ignore"):
        peak_rate = np.where(m2 > 0, np.sqrt(m4 / m2), 0.0)
        zero_rate = np.where(m0 > 0, np.sqrt(m2 / m0), 0.0)
        g = np.where(m0 * m4 > 0, m2 / np.sqrt(m0 * m4), 1.0)
        xm = np.where(m0 * m4 > 0, m1 / m0 * np.sqrt(m2 / m4), 1.0)
        d1 = 2.0 * (xm - g**2) / (1.0 + g**2)
        r = (g - xm - d1**2) / (1.0 - g - d1 + d1**2)
        d2 = (1.0 - g - d1 + d1**2) / (1.0 - r)
        d3 = 1.0 - d1 - d2
        q = 1.25 * (g - d3 - d2 * r) / d1
    narrow = (1.0 - g) < _NARROW_BAND_TOLERANCE
    zero = np.zeros_like(g)
    return DirlikParameters(
        m0=m0, m1=m1, m2=m2, m4=m4, peak_rate=peak_rate, zero_crossing_rate=zero_rate,
        irregularity=g, mean_frequency=xm,
        d1=np.where(narrow, zero, d1), d2=np.where(narrow, zero, d2), d3=np.where(narrow, 1.0, d3),
        q=np.where(narrow, 1.0, q), r=np.where(narrow, 1.0, r),
    )


def dirlik_range_density(stress_range: object, frequency: object, psd: object) -> np.ndarray:
    """Dirlik's probability density of rainflow ranges p(S) [1/u] for a 1-D PSD.

    With Z = S / (2 sqrt(m0)):
    p(S) = [D1/Q e^(-Z/Q) + D2 Z/R^2 e^(-Z^2/(2R^2)) + D3 Z e^(-Z^2/2)] / (2 sqrt(m0))
    (Dirlik 1985; Halfpenny 1999, Eq. 8). ``stress_range`` S [u], >= 0, any shape.
    """
    if np.ndim(psd) != 1:
        raise InputError("psd", f"shape {np.shape(psd)}", "a 1-D PSD")
    p = dirlik_parameters(frequency, psd)
    S = np.asarray(stress_range, dtype=float)
    if not np.all(np.isfinite(S)) or np.any(S < 0.0):
        raise InputError("stress_range", "negative or non-finite values", "finite ranges >= 0")
    if not p.m0 > 0:
        raise InputError("psd", "zero variance", "a PSD with m0 > 0")
    scale = 2.0 * math.sqrt(float(p.m0))
    z = S / scale
    d1, d2, d3, q, r = (float(v) for v in (p.d1, p.d2, p.d3, p.q, p.r))
    density = d3 * z * np.exp(-0.5 * z**2)
    if d1 != 0.0:
        density = density + d1 / q * np.exp(-z / q)
    if d2 != 0.0:
        density = density + d2 * z / r**2 * np.exp(-0.5 * z**2 / r**2)
    return density / scale


def dirlik_range_moment(frequency: object, psd: object, wohler_exponent: float = 4.0) -> np.ndarray:
    """E[S^m] of Dirlik's range density in closed form [u^m].

    E[S^m] = (2 sqrt(m0))^m [D1 Q^m Gamma(1+m) + 2^(m/2) Gamma(1+m/2) (D2 |R|^m + D3)]
    (Dirlik 1985; Halfpenny 1999, Eq. 10). Trailing axes of ``psd`` are kept.
    """
    m = _exponent(wohler_exponent)
    p = dirlik_parameters(frequency, psd)
    bracket = p.d1 * np.abs(p.q) ** m * gamma_function(1.0 + m) + 2.0 ** (m / 2.0) * gamma_function(1.0 + m / 2.0) * (
        p.d2 * np.abs(p.r) ** m + p.d3
    )
    return (2.0 * np.sqrt(p.m0)) ** m * bracket


def dirlik_del(
    frequency: object, psd: object, wohler_exponent: float = 4.0, *, duration: float = 3600.0,
    equivalent_cycles: float | None = None,
) -> np.ndarray:
    """Damage-equivalent load from a one-sided PSD by Dirlik's method [u].

    DEL = (E[P] T E[S^m] / N_eq)^(1/m): E[P] = sqrt(m4/m2) peaks per second,
    E[S^m] from :func:`dirlik_range_moment` (Dirlik 1985). With the default
    N_eq = 1 Hz x T this is the 1 Hz-equivalent DEL and does not depend on T.

    Parameters
    ----------
    frequency : array_like
        f [Hz], 1-D, >= 0, strictly increasing; must resolve the PSD up to where it vanishes
        (m4 weights the high-frequency tail).
    psd : array_like
        One-sided PSD [u^2/Hz], shape (n_f,) or (n_f, ...) for several signals.
    wohler_exponent : float
        S-N slope m [-], in [1, 20]; 4 in the paper (tower base).
    duration : float
        Exposure time T [s] the spectrum stands for.
    equivalent_cycles : float, optional
        N_eq [-]; default 1 Hz x ``duration``.

    Returns
    -------
    numpy.ndarray
        DEL [u], shape of the trailing axes of ``psd`` (0-d for a 1-D PSD).
    """
    m = _exponent(wohler_exponent)
    T, n_eq = _equivalent_cycles(duration, equivalent_cycles)
    scale, unit = _unit_variance(frequency, psd)
    p = dirlik_parameters(frequency, unit)
    moment = dirlik_range_moment(frequency, unit, m)
    return scale * (p.peak_rate * T * moment / n_eq) ** (1.0 / m)


def _unit_variance(frequency, psd) -> tuple[np.ndarray, np.ndarray]:
    """(sqrt(m0), psd / m0): a DEL is sqrt(m0) times that of the unit-variance spectrum, which
    keeps (2 sqrt(m0))^m inside floating point (fatigue review 2026-12-25: at m = 20 a 1e15 scale
    overflowed to inf, and a 1e-85 one underflowed to 0 without a word). A zero PSD stays zero."""
    grid, values = _psd(frequency, psd)
    m0 = _moments(grid, values)[0]
    return np.sqrt(m0), values / np.where(m0 > 0, m0, 1.0)


def narrow_band_del(
    frequency: object, psd: object, wohler_exponent: float = 4.0, *, duration: float = 3600.0,
    equivalent_cycles: float | None = None,
) -> np.ndarray:
    """Damage-equivalent load of the narrow-band (Rayleigh) approximation [u].

    Ranges S = 2 x amplitude with Rayleigh amplitudes at the zero up-crossing rate
    nu_0 = sqrt(m2/m0) (Bendat 1964; Wirsching & Light 1980):
    DEL = (nu_0 T 2^(3m/2) m0^(m/2) Gamma(1 + m/2) / N_eq)^(1/m).
    Conservative for broad-band processes; equal to Dirlik's in the narrow-band limit.
    Parameters as :func:`dirlik_del`.
    """
    m = _exponent(wohler_exponent)
    T, n_eq = _equivalent_cycles(duration, equivalent_cycles)
    scale, unit = _unit_variance(frequency, psd)  # m0 = 1 (or a zero PSD) from here
    grid, values = _psd(frequency, unit)
    m0, _, m2, _ = _moments(grid, values)
    with np.errstate(divide="ignore", invalid="ignore"):
        nu0 = np.where(m0 > 0, np.sqrt(m2 / m0), 0.0)
    moment = (2.0 * np.sqrt(2.0 * m0)) ** m * gamma_function(1.0 + m / 2.0)
    return scale * (nu0 * T * moment / n_eq) ** (1.0 / m)


def spectral_del(
    frequency: object, psd: object, wohler_exponent: float = 4.0, *, method: str = "dirlik",
    duration: float = 3600.0, equivalent_cycles: float | None = None,
) -> np.ndarray:
    """Spectral DEL [u] by ``method`` "dirlik" (default) or "narrow_band"; see :func:`dirlik_del`."""
    if method not in SPECTRAL_METHODS:
        raise InputError("method", method, f"one of {SPECTRAL_METHODS}")
    fn = dirlik_del if method == "dirlik" else narrow_band_del
    return fn(frequency, psd, wohler_exponent, duration=duration, equivalent_cycles=equivalent_cycles)


def lifetime_del(dels: object, probabilities: object, wohler_exponent: float = 4.0) -> np.ndarray:
    """Lifetime DEL from per-load-case DELs: DEL_life = (sum_j p_j DEL_j^m)^(1/m) [u].

    Miner's rule adds damage, which grows with DEL^m; the load cases therefore combine in the
    m-norm (e.g. IEC 61400-1 Ed. 3 Sec. 7.6.3; the paper weights with the Weibull probabilities
    "in the same way as Smilden et al. 2017"). A probability-weighted *mean* of DELs,
    sum p_j DEL_j, is smaller for m > 1 (power-mean inequality) and underestimates the damage,
    most where one severe case dominates.

    All DEL_j must refer to the same N_eq per unit time (e.g. 1 Hz-equivalent); DEL_life then
    refers to that rate over the lifetime. Probabilities summing to less than 1 (e.g.
    :func:`model.environment.paper_load_cases` with ``normalisation="none"``) leave the rest of
    the lifetime without damage.

    Parameters
    ----------
    dels : array_like
        DEL_j [u], >= 0, shape (n_cases, ...).
    probabilities : array_like
        p_j [-], shape (n_cases,), each >= 0, sum in (0, 1].
    wohler_exponent : float
        m [-].

    Returns
    -------
    numpy.ndarray
        DEL_life [u], shape of the trailing axes of ``dels``.
    """
    m = _exponent(wohler_exponent)
    d = np.asarray(dels, dtype=float)
    p = np.asarray(probabilities, dtype=float)
    if p.ndim != 1 or d.ndim < 1 or d.shape[0] != p.shape[0]:
        raise InputError("probabilities", f"shape {p.shape}", f"shape ({d.shape[0] if d.ndim else 0},) matching dels")
    if not np.all(np.isfinite(p)) or np.any(p < 0.0) or not (0.0 < p.sum() <= 1.0 + 1e-9):
        raise InputError("probabilities", f"sum {p.sum():g}", "values >= 0 with a sum in (0, 1]")
    if not np.all(np.isfinite(d)) or np.any(d < 0.0):
        raise InputError("dels", "negative or non-finite values", "finite values >= 0")
    weights = p.reshape((-1,) + (1,) * (d.ndim - 1))
    return np.sum(weights * d**m, axis=0) ** (1.0 / m)


# --------------------------------------------------------------------------------------------
# Time domain
# --------------------------------------------------------------------------------------------


def rainflow_cycles(series: object) -> tuple[np.ndarray, np.ndarray]:
    """Rainflow ranges [u] and counts [-] (1 full, 0.5 half cycle) of a time series.

    ASTM E1049-85 (2011) Sec. 5.4.4 via the ``rainflow`` package (PyPI); the residue is counted
    as half cycles. Only the turning points matter, so they are extracted first with numpy.
    """
    try:
        import rainflow
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("rainflow_cycles needs the 'rainflow' package (pip install rainflow)") from error
    x = np.asarray(series, dtype=float)
    if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)):
        raise InputError("series", f"shape {x.shape}", "a 1-D finite series of at least 2 samples")
    x = x[np.concatenate(([True], np.diff(x) != 0.0))]  # drop repeated samples
    if x.size > 2:
        slope = np.diff(x)
        turning = np.concatenate(([True], slope[1:] * slope[:-1] < 0.0, [True]))
        x = x[turning]
    cycles = list(rainflow.extract_cycles(x.tolist()))
    if not cycles:
        return np.zeros(0), np.zeros(0)
    data = np.asarray([(c[0], c[2]) for c in cycles], dtype=float)
    return data[:, 0], data[:, 1]


def rainflow_del(
    series: object, time_step: float, wohler_exponent: float = 4.0, *, equivalent_cycles: float | None = None
) -> float:
    """Damage-equivalent load of a time series by rainflow counting [u].

    DEL = (sum_i n_i S_i^m / N_eq)^(1/m) with ranges S_i and counts n_i from
    :func:`rainflow_cycles`; default N_eq = 1 Hz x (number of samples x ``time_step``).

    Parameters
    ----------
    series : array_like
        Signal samples [u], 1-D, equally spaced.
    time_step : float
        Sample interval [s], > 0.
    wohler_exponent : float
        m [-].
    equivalent_cycles : float, optional
        N_eq [-].
    """
    m = _exponent(wohler_exponent)
    dt = check_range("time_step", time_step, 0.0, low_inclusive=False, unit="s")
    x = np.asarray(series, dtype=float)
    _, n_eq = _equivalent_cycles(dt * max(x.size, 1), equivalent_cycles)
    ranges, counts = rainflow_cycles(x)
    return float((np.sum(counts * ranges**m) / n_eq) ** (1.0 / m))


def synthesize_gaussian(
    frequency: object, psd: object, duration: float, time_step: float, *, seed: int | None = None,
    random_amplitudes: bool = False, allow_truncation: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Stationary Gaussian time series with a given one-sided PSD (random-phase method).

    x(t_n) = sum_k a_k cos(2 pi f_k t_n + phi_k), f_k = k / T (k = 1 .. N/2 - 1),
    a_k = sqrt(2 S(f_k) df), df = 1/T, phases phi_k uniform on [0, 2 pi) (Shinozuka & Deodatis
    1991), evaluated by an inverse real FFT. S is interpolated linearly onto f_k (zero outside
    the given grid). With ``random_amplitudes`` the Fourier coefficients are complex Gaussian
    instead (Rayleigh amplitudes, the exactly Gaussian variant, Tucker et al. 1984). The series is
    periodic with period T; its variance is the Riemann sum of S on f_k (deterministic
    amplitudes: exactly).

    Parameters
    ----------
    frequency : array_like
        f [Hz] of the PSD, 1-D, >= 0, strictly increasing.
    psd : array_like
        One-sided PSD [u^2/Hz], 1-D.
    duration : float
        T [s], > 0; the frequency resolution is 1/T.
    time_step : float
        dt [s], > 0; the PSD must vanish above the Nyquist frequency 1/(2 dt) unless
        ``allow_truncation``.
    seed : int, optional
        Seed of ``numpy.random.default_rng``; the same seed gives the same series.
    random_amplitudes : bool
        Complex Gaussian Fourier coefficients instead of deterministic amplitudes.
    allow_truncation : bool
        Silently drop PSD content above the Nyquist frequency.

    Returns
    -------
    (time, series) : tuple of numpy.ndarray
        t_n = n dt [s] and x(t_n) [u], N = round(T / dt) samples, zero mean.
    """
    grid, values = _psd(frequency, psd)
    if values.ndim != 1:
        raise InputError("psd", f"shape {values.shape}", "a 1-D PSD")
    T = check_range("duration", duration, 0.0, low_inclusive=False, unit="s")
    dt = check_range("time_step", time_step, 0.0, low_inclusive=False, unit="s")
    n = int(round(T / dt))
    if n < 4:
        raise InputError("duration", T, f"at least 4 time steps of {dt:g} s")
    nyquist = 0.5 / dt
    beyond = grid > nyquist
    if not allow_truncation and np.any(values[beyond] > 0.0):
        f_max = float(grid[values > 0.0][-1])
        raise InputError(
            "time_step", dt, f"<= {0.5 / f_max:g} s so that the PSD (non-zero up to {f_max:g} Hz) is below Nyquist"
        )
    df = 1.0 / (n * dt)
    fk = np.arange(n // 2 + 1) * df
    S = np.interp(fk, grid, values, left=0.0, right=0.0)
    S[0] = 0.0
    if n % 2 == 0:
        S[-1] = 0.0  # the Nyquist bin has no phase freedom
    rng = np.random.default_rng(seed)
    if random_amplitudes:
        coefficient = np.sqrt(S * df) * (rng.standard_normal(fk.size) + 1j * rng.standard_normal(fk.size))
    else:
        coefficient = np.sqrt(2.0 * S * df) * np.exp(2j * math.pi * rng.random(fk.size))
    series = np.fft.irfft(0.5 * n * coefficient, n=n)
    return np.arange(n) * dt, series
