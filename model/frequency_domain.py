"""Frequency-domain response of the closed-loop linear model to turbulent wind and irregular waves,
with the Borgman drag linearisation iterated to a fixed point (paper Sections 3.3, 3.5, 4, 5).

Conventions: one-sided spectra over frequency f [Hz] (S(f) = 2 pi S(omega)); complex amplitudes
in the Laplace convention x(t) = Re(X e^{i omega t}) (Capytaine's e^{-i omega t} coefficients
are conjugated on the way in, :func:`hydro_forces_laplace`). Disturbance inputs of the linear
model are [v, F_1, F_3, F_5]: the rotor-effective wind and the generalised forces on surge, heave
and pitch, so first-order wave forces (Froude-Krylov + diffraction), the drag excitation and the
slow-drift forces all enter through the same force columns.

Linear drag damping enters the linear model exactly as a generalised force -B q': since the
force columns of the linear model are df/dQ and dy/dQ,
A(B) = A_0 - Bd_Q B T_v and C(B) = C_0 - Dd_Q B T_v, with T_v selecting the platform velocities.
This makes one drag iteration a few small matrix products instead of a re-linearisation.

Responses are computed for all frequencies at once by batched linear solves of
(i omega I - A) X = Bd; no Python loop over frequencies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import environment
from .control import ClosedLoop, ControllerGains, closed_loop
from .coupled import LinearModel, RotorQuadratic
from .drag import DragNodes, borgman_coefficients, drag_wave_excitation, heave_plate_drag_coefficient, keulegan_carpenter
from .hydrodynamics.drift import drift_from_quadratic_form
from .validation import InputError, check_count, check_range

PLATFORM_VELOCITY_STATES = ("surge_rate", "heave_rate", "pitch_rate")
FORCE_INPUTS = slice(1, 4)  # disturbance columns of F_1, F_3, F_5


# [s] every load case's statistics are those of a one-hour record (paper Section 5: DLC 1.2
# cases; the time domain simulates one hour): see :func:`record_window`.
RECORD_DURATION = 3600.0


def record_window(frequency: np.ndarray, duration: float = RECORD_DURATION) -> np.ndarray:
    """Share of a stationary process's spectral content at f [Hz] that the variance of one record
    of ``duration`` T [s], taken about the record's own mean, holds on average:
    1 - sinc^2(pi f T). The sample mean of a record has the variance int S(f) sinc^2(pi f T) df
    (S one-sided; e.g. Bendat & Piersol, *Random Data*, the variance of a time average), so
    E[record variance] = int S(f) (1 - sinc^2(pi f T)) df: content at periods much longer than the
    record is its drifting mean, not its fluctuation; at f = 1/T the window is 1, beyond it
    within 10 %. Every output spectrum, STD and DEL of a case carries it; the drag nodes'
    velocity moments do not (drag acts on the instantaneous velocity, slow part included; its
    content below 1/T is negligible there, the velocity spectrum being f^2 times the motion's).
    Until 2026-12-24 the grid was cut hard at 1/T instead, which drops about twice what a record
    loses (int_0^inf sinc^2(pi f T) df = 1/(2T)): the rotor-effective wind variance was 6.2 /
    2.3 / 1.3 % below the windowed one at 5 / 13.9 / 25 m/s, while the time domain's wind,
    periodic over transient + duration, holds content below 1/T (found in review;
    docs/response.md, "The one-hour record window")."""
    return 1.0 - np.sinc(np.asarray(frequency, float) * duration) ** 2


def record_std(frequency: np.ndarray, psd: np.ndarray, duration: float) -> np.ndarray:
    """STDs (n_y,) of a record of ``duration`` [s] from one-hour spectra ``psd`` (n_f, n_y) on
    ``frequency`` [Hz] (a case's, which carry :func:`record_window` at RECORD_DURATION): the
    ensemble spectra seen through this record's window instead, e.g. to compare with a time
    domain of another length."""
    f = np.asarray(frequency, float)
    ensemble = np.asarray(psd, float) / record_window(f)[:, None]
    return np.sqrt(trapezoid_weights(f) @ (ensemble * record_window(f, duration)[:, None]))


def response_frequency_grid(f_min: float = 0.2 / RECORD_DURATION, f_split: float = 0.08, f_max: float = 1.2, n_low: int = 257,
                            spacing: float = 0.002) -> np.ndarray:
    """Frequency grid [Hz] shared by every load case: ``n_low`` log-spaced points from f_min to
    f_split (slow drift, surge and pitch resonances), then a uniform ``spacing`` up to f_max.

    f_min = 1/(5 T), T the one-hour record (:data:`RECORD_DURATION`): below it the
    record window (:func:`record_window`, < 0.13 there) leaves about 0.1 % of the rotor-effective
    wind's record variance (5 m/s), so the STDs and DELs are those of a one-hour record, like the
    time domain's. The grid started at 0.002 Hz until 2026-12-16 (found in review): that dropped
    13-43 % of the rotor-effective wind variance (1.610 -> 1.264 (m/s)^2 at 13.9 m/s), which the
    below-rated rotor follows quasi-statically (rotor-speed STD +26-61 % at 5-10.3 m/s with the
    full band, tower-base DEL at 10.3 m/s +4-8 %); above rated the controller rejects most of it
    (0-2.5 %); from then until 2026-12-24 it started at 1/T with 200 log points, a hard cut.
    257 log points keep a 2.9 % step: it resolves the surge resonance (0.005-0.007 Hz) from about 4 %
    of critical damping; a case with a narrower resonance (surge 2-3 %, heave of the deep drafts
    0.23 % in small seas) adds points around it (:func:`resonance_frequencies`).

    The uniform part resolves 1P, 3P and 6P at any rotor speed of the DTU 10 MW (3P = 0.30 Hz at
    6 rpm: spacing <= 1 % of 3P, see :func:`check_response_grid`) and reaches 1.2 Hz to cover the
    floating tower's fore-aft mode (~0.62 Hz coupled) and 6P at rated speed (0.96 Hz), which the
    tower-base DEL feels. One grid for all cases keeps the spectra of a study on one dimension."""
    low = np.geomspace(f_min, f_split, n_low, endpoint=False)
    high = np.arange(f_split, f_max + 0.5 * spacing, spacing)
    return np.concatenate([low, high])


def check_response_grid(frequency: np.ndarray, rotor_speed: float) -> None:
    """Raise InputError if the grid does not reach beyond 6P (the rotationally sampled wind's
    second harmonic, which the tower-base DEL feels; the floating tower mode, 0.59-0.62 Hz, lies
    below it) or cannot resolve the 3P peak (spacing near 3P > 1 % of 3P). Until 2026-12-25 only
    3P was required, so a grid of the API ending between 3P and 6P silently dropped the 6P peak
    (frequency-domain review)."""
    f3p = 3 * rotor_speed / (2 * math.pi)
    f = np.asarray(frequency, float)
    if f.ndim != 1 or f.size < 10 or np.any(np.diff(f) <= 0) or f[0] <= 0:
        raise InputError("frequency", f"{f.size} points", "a strictly increasing positive grid of >= 10 points")
    if f[-1] < 1.05 * 2 * f3p:
        raise InputError("frequency", f"max {f[-1]:.3g} Hz", f"a grid reaching beyond 6P = {2 * f3p:.3g} Hz")
    near = np.abs(f - f3p) < 0.05 * f3p
    spacing = np.max(np.diff(f[near])) if near.sum() >= 2 else np.inf
    if spacing > 0.01 * f3p:
        raise InputError("frequency", f"spacing {spacing:.3g} Hz at 3P", f"a spacing <= {0.01 * f3p:.3g} Hz near 3P = {f3p:.3g} Hz")


# A resonance of half-power half-width gamma [Hz] is |1/(i omega - lambda)|^2 near its peak, a
# Lorentzian in f. Its trapezoid sum on a uniform grid of step h is its integral times
# sinh(b) / (cosh(b) - cos(2 pi s / h)), b = 2 pi gamma / h, s the peak's offset from a grid point
# (the Poisson sum of the Lorentzian's Fourier transform), so between tanh(b/2) - 1 and
# coth(b/2) - 1 of it: +-4.6e-4 at h = 0.75 gamma, +-0.4 % at gamma, -8 to +9 % at 2 gamma,
# -76 to +309 % at 12.6 gamma, the shared log grid's step at the heave resonance in the smallest
# seas (zeta 0.23 %). The uniform grid's errors at the peak and in the tails cancel, so points
# added at the peak alone make it worse (measured: +0.37 % in the surge variance of d = 15 m,
# h_hp = 8 m at 5 m/s from the tails left on the coarse grid); the added points are graded in the
# tails too: f = f_d + gamma sinh(u), u in steps eps, a spacing of eps sqrt(gamma^2 + (f - f_d)^2),
# out to where it reaches the grid's step. On a Lorentzian over a uniform grid, for 41 offsets of
# its peak (docs/response.md, "Narrow resonances: per-case grid refinement"), eps = 0.05 leaves
# at most 4.1e-4 of its variance for any h from 0.75 to 12.6 gamma.
RESONANCE_MAX_STEP = 0.75  # [gamma] the largest step of the response grid at a resonance left as it is
RESONANCE_GRADING = 0.05  # [-] eps, the step of u in f = f_d + gamma sinh(u)
# A refined grid still resolves a resonance whose spacing is within this factor of the grading's
# eps sqrt(gamma^2 + (f - f_d)^2) over the graded band: it may move by about one half-width, or
# narrow by a third, before it is graded again.
RESONANCE_SPACING_SLACK = 1.5


def resonance_frequencies(frequency: np.ndarray, a: np.ndarray, response_grid: np.ndarray | None = None) -> np.ndarray:
    """Frequencies [Hz] to add to ``frequency`` so that every resonance of the state matrix ``a``
    (closed loop) is resolved: empty if it already is.

    ``response_grid``: the grid ``frequency`` was refined from (default ``frequency`` itself,
    not yet refined). An eigenvalue lambda = -2 pi gamma + 2 pi i f_d (one of each conjugate
    pair; stable) inside it whose step h at f_d exceeds :data:`RESONANCE_MAX_STEP` gamma is graded
    with the points f_d + gamma sinh(u), u in steps of :data:`RESONANCE_GRADING` out to the
    spacing h (cosh(u) = h / (eps gamma)): 2 acosh(h / (eps gamma)) / eps points, 249 for the
    narrowest resonance of the paper study (the heave of d = 15 m, h_hp = 8 m at 5 m/s, Tp 5 s).
    They are returned unless every interval of ``frequency`` over that band is already within
    :data:`RESONANCE_SPACING_SLACK` of the grading's spacing, where that is below h (a grid
    refined around this resonance before, which it has not left). So a resonance that lies inside another's band, where
    the added points are graded for the other, is graded for itself."""
    f = np.asarray(frequency, float)
    base = f if response_grid is None else np.asarray(response_grid, float)
    lam = np.linalg.eigvals(np.asarray(a, float))
    extra = []
    for fd, g in zip(lam.imag / (2 * math.pi), -lam.real / (2 * math.pi)):
        if not (base[0] < fd < base[-1] and g > 0):
            continue
        i = int(np.searchsorted(base, fd))
        step = base[i] - base[i - 1]
        if step <= RESONANCE_MAX_STEP * g:
            continue
        u_max = math.acosh(step / (RESONANCE_GRADING * g))
        u = np.arange(-u_max, u_max + 0.5 * RESONANCE_GRADING, RESONANCE_GRADING)
        points = fd + g * np.sinh(u)
        points = points[(points > base[0]) & (points < base[-1])]
        lo, hi = np.searchsorted(f, points[0]), np.searchsorted(f, points[-1])
        band = f[max(lo - 1, 0):hi + 1]  # every interval that overlaps the graded band
        middle = 0.5 * (band[1:] + band[:-1])
        spacing = RESONANCE_SPACING_SLACK * RESONANCE_GRADING * np.sqrt(g**2 + (middle - fd) ** 2)
        # checked where the grading asks for less than the step it grades down from (at the band's
        # edges the response grid's own points take over, coarser on a log grid's upper side)
        finer = spacing < step
        if np.all(np.diff(band)[finer] <= spacing[finer]):
            continue
        extra.append(points)
    if not extra:
        return np.zeros(0)
    return np.setdiff1d(np.concatenate(extra), f)


def hydro_forces_laplace(excitation_capytaine: np.ndarray) -> np.ndarray:
    """Capytaine excitation (e^{-i omega t}) -> Laplace convention (e^{+i omega t}): conjugate."""
    return np.conj(excitation_capytaine)


@dataclass(frozen=True)
class SeaAndWind:
    """Environmental input of one load case on the response grid ``frequency`` [Hz].

    wind_psd: rotor-effective wind [(m/s)^2/Hz]; wave_psd: wave elevation [m^2/Hz];
    wave_force: first-order force per unit wave amplitude on (surge, heave, pitch), (n_f, 3)
    complex, Laplace convention [N/m, N/m, N m/m]; node_water_velocity: water velocity along each
    drag node's direction per unit amplitude (n_f, n_nodes) complex [m/s/m]; drift_psd: slow-drift
    generalised-force cross-spectra (n_f, 3, 3) [N^2/Hz] (zeros to neglect)."""

    frequency: np.ndarray
    wind_psd: np.ndarray
    wave_psd: np.ndarray
    wave_force: np.ndarray
    node_water_velocity: np.ndarray
    drift_psd: np.ndarray


def with_linear_damping(lin: LinearModel, damping: np.ndarray) -> LinearModel:
    """The linear model with an added 3x3 linear damping on (surge, heave, pitch) velocities
    (unchanged for zero damping, e.g. the onshore turbine without platform states)."""
    if not np.any(damping):
        return lin
    idx = [lin.state_names.index(n) for n in PLATFORM_VELOCITY_STATES]
    a = lin.a.copy()
    c = lin.c.copy()
    bq = lin.bd[:, FORCE_INPUTS]
    dq = lin.dd[:, FORCE_INPUTS]
    a[:, idx] -= bq @ damping
    c[:, idx] -= dq @ damping
    return replace(lin, a=a, c=c)


def _batched_response(a, b, omega):
    """(i w I - A)^-1 B for every w: (n_w, n_x, n_b)."""
    n = a.shape[0]
    lhs = 1j * omega[:, None, None] * np.eye(n)[None] - a[None]
    return np.linalg.solve(lhs, np.broadcast_to(b, (omega.size,) + b.shape))


@dataclass(frozen=True)
class Response:
    """Frequency-domain response of one load case.

    frequency [Hz]; psd: (n_f, n_y) one-sided output auto-spectra of a one-hour record's
    fluctuation about its mean (the ensemble spectra times :func:`record_window`) [unit^2/Hz];
    std: (n_y,) standard deviations, sqrt(int psd df); node_velocity_std: relative velocity STD per drag node [m/s];
    node_velocity_period: mean period of each node's relative velocity [s]."""

    frequency: np.ndarray
    psd: np.ndarray
    std: np.ndarray
    node_velocity_std: np.ndarray
    node_velocity_period: np.ndarray
    output_names: tuple[str, ...]


def _modal_form(a: np.ndarray, b: np.ndarray):
    """Eigen-decomposition A = V diag(lam) V^-1 and V^-1 B, or None when V is ill-conditioned
    (then the batched solve is used)."""
    lam, vec = np.linalg.eig(a)
    try:
        inverse = np.linalg.inv(vec)
    except np.linalg.LinAlgError:
        return None
    # 1-norm condition number: the inverse is needed anyway, an SVD is not.
    if np.linalg.norm(vec, 1) * np.linalg.norm(inverse, 1) > 1e10:
        return None
    return lam, vec, inverse @ b


class _Resolvent:
    """(i w I - A)^-1 applied to input vectors for all frequencies: modal form where well
    conditioned, batched linear solves otherwise. ``apply(u)`` maps per-frequency input vectors
    (n_f, n_b) or one vector (n_b,) to state amplitudes (n_f, n_x)."""

    def __init__(self, a: np.ndarray, b: np.ndarray, omega: np.ndarray, _modal=False):
        self.a, self.b, self.omega = a, b, omega
        self._decomposition = _modal_form(a, b) if _modal is False else _modal
        if self._decomposition is None:
            self.modal = None
            self.full = _batched_response(a, b, omega)  # (n_f, n_x, n_b)
        else:
            self.lam, self.vec, self.vinv_b = self._decomposition
            self.modal = 1.0 / (1j * omega[:, None] - self.lam[None, :])  # (n_f, n_x)

    def on(self, omega: np.ndarray) -> "_Resolvent":
        """The same resolvent on another frequency grid, reusing the eigen-decomposition."""
        if self.modal is None:
            return type(self)(self.a, self.b, omega)
        return _Resolvent(self.a, self.b, omega, self._decomposition)

    def apply(self, u: np.ndarray, states: list[int] | None = None) -> np.ndarray:
        """State amplitudes (n_f, n_x), or only the columns ``states`` (cheaper in modal form)."""
        u = np.asarray(u)
        if self.modal is None:
            x = np.einsum("fxb,fb->fx", self.full, np.broadcast_to(u, (self.omega.size, self.b.shape[1])))
            return x if states is None else x[:, states]
        # One input vector for all frequencies: project it once, not per frequency.
        projected = self.vinv_b @ u if u.ndim == 1 else u @ self.vinv_b.T
        z = self.modal * projected
        vec = self.vec if states is None else self.vec[states]
        return z @ vec.T


def trapezoid_weights(frequency: np.ndarray) -> np.ndarray:
    """Weights w with w @ y == numpy.trapezoid(y, frequency) for any y on the grid."""
    f = np.asarray(frequency, float)
    w = np.zeros_like(f)
    step = np.diff(f)
    w[:-1] += 0.5 * step
    w[1:] += 0.5 * step
    return w


@dataclass(frozen=True)
class _NodeSpectra:
    """What the nodal velocity moments of one load case need that the drag iteration does not
    change: trapezoid weights times f^0 and f^2 (2, n_f), and the moments of the incident
    water velocity alone, int f^k |u_n|^2 S_wave df (2, n_nodes), and u^T."""

    weights: np.ndarray
    water_velocity_moments: np.ndarray
    water_velocity_t: np.ndarray  # (n_nodes, n_f), contiguous for the per-iteration product

    @classmethod
    def of(cls, env: SeaAndWind) -> "_NodeSpectra":
        w = trapezoid_weights(env.frequency)
        weights = np.stack([w, w * env.frequency ** 2])
        water = (weights * env.wave_psd) @ np.abs(env.node_water_velocity) ** 2
        return cls(weights, water, np.ascontiguousarray(env.node_water_velocity.T))


def _node_moments(jac: np.ndarray, env: SeaAndWind, pre: _NodeSpectra, v_wind, v_wave, v_drift) -> np.ndarray:
    """Spectral moments m0, m2 (2, n_nodes) of each drag node's relative velocity.

    v_*: platform velocity amplitudes (n_f, 3) per unit wind, wave and drift input. With the
    relative velocity r_n = u_n - J_n v (waves) or -J_n v (wind, drift) the moments are
    int f^k |u_n|^2 S_w - 2 Re(J_n . int f^k u_n conj(v) S_w) + J_n G_k J_n^T, with the 3x3
    weighted velocity cross-spectra G_k: a few (n_f x 3) products instead of (n_f x n_nodes)
    arrays per iteration."""
    velocity = np.concatenate([v_wind, v_wave, v_drift])  # (3 n_f, 3)
    weighted = np.concatenate([pre.weights * env.wind_psd, pre.weights * env.wave_psd, pre.weights * env.drift_psd[:, 0, 0]], axis=1)
    gram = (velocity.T[None] * weighted[:, None, :]) @ velocity.conj()  # (2, 3, 3)
    n_f = env.frequency.size
    wave_weighted = (v_wave.conj()[:, None, :] * (pre.weights * env.wave_psd).T[:, :, None]).reshape(n_f, 6)
    cross = (pre.water_velocity_t @ wave_weighted).real.reshape(-1, 2, 3)  # (n_nodes, 2, 3)
    moments = (pre.water_velocity_moments - 2 * np.einsum("nj,nkj->kn", jac, cross)
               + np.einsum("ni,kij,nj->kn", jac, gram.real, jac))
    return np.maximum(moments, 0.0)  # round-off can leave a tiny negative where r ~ 0


def _wave_input(cl: ClosedLoop, env: SeaAndWind, nodes: DragNodes | None, node_damping: np.ndarray | None) -> np.ndarray:
    """Disturbance vector per unit wave amplitude (n_f, n_d): first-order force + the linearised
    drag's wave excitation J^T diag(b) u_w on the force columns."""
    wave_force = env.wave_force
    if nodes is not None and nodes.count > 0:
        wave_force = wave_force + drag_wave_excitation(nodes, node_damping, env.node_water_velocity)
    wave_input = np.zeros((env.frequency.size, cl.bd.shape[1]), complex)
    wave_input[:, FORCE_INPUTS] = wave_force
    return wave_input


@dataclass(frozen=True)
class TransferFunctions:
    """Closed-loop output amplitudes per unit disturbance on ``frequency`` [Hz], Laplace
    convention, each (n_f, n_y) complex in the outputs' units (model.coupled.OUTPUT_UNITS):
    ``wind`` per m/s of rotor-effective wind, ``wave`` per m of wave amplitude (first-order force
    and the linearised drag's wave excitation), ``drift`` per N of slow-drift surge force. The
    output spectra of :func:`spectral_response` are |H|^2 times each input's spectrum, summed
    (times the record window)."""

    frequency: np.ndarray
    wind: np.ndarray
    wave: np.ndarray
    drift: np.ndarray
    output_names: tuple[str, ...]

    def output(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(wind, wave, drift) transfer functions of output ``name``."""
        k = self.output_names.index(name)
        return self.wind[:, k], self.wave[:, k], self.drift[:, k]


def transfer_functions(cl: ClosedLoop, env: SeaAndWind, nodes: DragNodes | None = None,
                       node_damping: np.ndarray | None = None) -> TransferFunctions:
    """Transfer functions of the closed loop ``cl`` from wind, wave amplitude and slow-drift force
    to every output, on ``env.frequency`` (its spectra are not used; its wave forces and nodal
    water velocities per unit amplitude are), with the drag nodes' Borgman coefficients
    ``node_damping`` [N s/m] in the wave excitation (as in :func:`spectral_response`)."""
    omega = 2 * math.pi * env.frequency
    wave_input = _wave_input(cl, env, nodes, node_damping)
    resolvent = _Resolvent(cl.a, cl.bd, omega)
    unit = np.eye(cl.bd.shape[1])
    wind = resolvent.apply(unit[0]) @ cl.c.T + cl.dd[:, 0]
    wave = resolvent.apply(wave_input) @ cl.c.T + wave_input @ cl.dd.T
    drift = resolvent.apply(unit[1]) @ cl.c.T + cl.dd[:, 1]
    return TransferFunctions(env.frequency, wind, wave, drift, cl.output_names)


def spectral_response(
    cl: ClosedLoop, env: SeaAndWind, nodes: DragNodes | None, node_damping: np.ndarray | None, *,
    spectra: bool = True, node_spectra: _NodeSpectra | None = None, resolvent: _Resolvent | None = None,
) -> Response:
    """Output spectra and nodal relative-velocity statistics of the closed loop ``cl``.

    Wave forcing per unit amplitude = first-order force + drag excitation J^T diag(b) u_w; wind,
    waves and slow drift are mutually uncorrelated. With ``spectra=False`` only the nodal
    statistics are computed (the drag iteration's inner loop); ``node_spectra`` carries the
    case's iteration-invariant terms (computed here when not given); ``resolvent`` that of ``cl``
    on ``env.frequency`` if already built."""
    f = env.frequency
    omega = 2 * math.pi * f
    n_d = cl.bd.shape[1]
    has_nodes = nodes is not None and nodes.count > 0
    if has_nodes:
        jac = nodes.jacobian()
    if resolvent is None:
        resolvent = _Resolvent(cl.a, cl.bd, omega)
    unit = np.eye(n_d)
    wave_input = _wave_input(cl, env, nodes, node_damping)
    drift = env.drift_psd[:, 0, 0]
    # Only the platform velocities are needed for the drag statistics alone.
    states = None if spectra or not has_nodes else [cl.state_names.index(n) for n in PLATFORM_VELOCITY_STATES]
    x_wind = resolvent.apply(unit[0], states)
    x_wave = resolvent.apply(wave_input, states)
    x_drift = resolvent.apply(unit[1], states)  # slow drift acts on surge only
    if spectra:
        h_wind = x_wind @ cl.c.T + cl.dd[:, 0]
        h_wave = x_wave @ cl.c.T + wave_input @ cl.dd.T
        h_drift = x_drift @ cl.c.T + cl.dd[:, 1]
        psd = (np.abs(h_wind) ** 2 * env.wind_psd[:, None] + np.abs(h_wave) ** 2 * env.wave_psd[:, None]
               + np.abs(h_drift) ** 2 * drift[:, None]) * record_window(f)[:, None]
        std = np.sqrt(trapezoid_weights(f) @ psd)
    else:
        psd = np.zeros((f.size, 0))
        std = np.zeros(0)
    if not has_nodes:
        empty = np.zeros(0)
        return Response(f, psd, std, empty, empty, cl.output_names)
    if states is None:
        vel = [cl.state_names.index(n) for n in PLATFORM_VELOCITY_STATES]
        x_wind, x_wave, x_drift = x_wind[:, vel], x_wave[:, vel], x_drift[:, vel]
    pre = node_spectra if node_spectra is not None else _NodeSpectra.of(env)
    m0, m2 = _node_moments(jac, env, pre, x_wind, x_wave, x_drift)
    period = np.where(m2 > 0, np.sqrt(m0 / np.maximum(m2, 1e-300)), np.inf)
    return Response(f, psd, std, np.sqrt(m0), period, cl.output_names)


def quadratic_form_spectrum(frequency: np.ndarray, argument_csd: np.ndarray, hessian: np.ndarray,
                            resolution: float = 1.0 / RECORD_DURATION) -> np.ndarray:
    """One-sided cross-spectra (n_f, p, p) of q_a = 1/2 xi^T H_a xi for a zero-mean Gaussian
    process xi with one-sided cross-spectra ``argument_csd`` (n_f, m, m) on ``frequency`` [Hz];
    ``hessian`` (p, m, m) symmetric.

    Cross-spectra as X_i X_k^* of the complex amplitudes (the Fourier transform of
    R_ik(tau) = E[xi_i(t + tau) xi_k(t)]). By Isserlis' theorem the covariance
    E[q_a(t + tau) q_b(t)] is 1/2 sum H_a,ij H_b,kl R_ik(tau) R_jl(tau), so its two-sided spectrum is
    1/2 sum H_a,ij H_b,kl (S_ik * S_jl)(f), a convolution of the two-sided cross-spectra: the sum-
    and difference-frequency content of the quadratic term (as Newman's second-order wave force,
    Bendat & Piersol, Random Data, ch. 14 on square-law systems). Evaluated by FFT on a uniform
    grid of step ``resolution`` (the record's 1/3600 Hz by default) from 0 up to the last
    frequency, to which the cross-spectra are interpolated linearly and below the first one held
    at their first value (a spectrum flat towards f = 0, as the wind's; its value at f = 0 real,
    as a real process's); sum frequencies beyond the last one are dropped. (Until 2026-12-25 the
    uniform grid started at ``resolution`` with zero at f = 0, which dropped about 4 % of the
    rotor-effective wind's variance at 5 m/s from the argument: physics review.)"""
    f = np.asarray(frequency, float)
    g = np.asarray(argument_csd, complex)
    h = np.asarray(hessian, float)
    n_uniform = int(math.floor(f[-1] / resolution + 1e-9))
    fu = resolution * np.arange(0, n_uniform + 1)  # f = 0 first
    m = g.shape[1]
    flat = g.reshape(f.size, m * m)
    gu = np.stack([np.interp(fu, f, c.real, right=0.0) + 1j * np.interp(fu, f, c.imag, right=0.0)
                   for c in flat.T])  # (m m, n_u + 1); np.interp holds the first value below f[0]
    gu[:, 0] = gu[:, 0].real
    # two-sided on -n_u..n_u: S(f) = G(f) / 2, S(-f) = conj(S(f)), S(0) = G(0) / 2
    two = np.zeros((m * m, 2 * n_uniform + 1), complex)
    two[:, n_uniform:] = 0.5 * gu
    two[:, :n_uniform] = 0.5 * np.conj(gu[:, :0:-1])
    # A circular convolution of length > 3 n_u leaves the wanted indices 2 n_u + 1 .. 3 n_u of
    # the linear one (length 4 n_u + 1) free of wrap-around.
    size = 1 << int(math.ceil(math.log2(3 * n_uniform + 2)))
    transform = np.moveaxis(np.fft.fft(two, size, axis=1).reshape(m, m, size), 2, 0)  # (size, m, m)
    # sum_ijkl H_a,ij H_b,kl A_ik A_jl = sum_il (A H_b)_il (H_a A)_il per frequency: two GEMMs
    # per Hessian and an elementwise sum instead of batched 3 x 3 products
    right = [(transform.reshape(-1, m) @ hb).reshape(size, m, m) for hb in h]  # A H_b
    left = [np.tensordot(transform, ha, axes=([1], [1])).transpose(0, 2, 1) for ha in h]  # H_a A
    product = 0.5 * np.array([[np.sum(la * rb, axis=(1, 2)) for rb in right] for la in left])  # (p, p, size)
    convolved = np.fft.ifft(product, axis=2) * resolution  # index n <-> frequency (n - 2 n_u) resolution
    positive = convolved[:, :, 2 * n_uniform : 3 * n_uniform + 1]  # (p, p, n_u + 1) at fu
    one_sided = 2.0 * np.moveaxis(positive, 2, 0)
    out = np.empty((f.size,) + one_sided.shape[1:], complex)
    for a in range(h.shape[0]):
        for b in range(h.shape[0]):
            c = one_sided[:, a, b]
            out[:, a, b] = np.interp(f, fu, c.real, left=0.0, right=0.0) + 1j * np.interp(f, fu, c.imag, left=0.0, right=0.0)
    return out


@dataclass(frozen=True)
class SecondOrderAero:
    """Second-order aerodynamic response of one load case (:func:`second_order_aero_psd`).

    psd (n_f, n_y): output spectra added to the first-order ones, with the one-hour record
    window as those (:func:`record_window`) [unit^2/Hz, units of model.coupled.OUTPUT_UNITS];
    mean (n_y,): the outputs' mean shift [OUTPUT_UNITS];
    argument_covariance (3, 3): covariance of the rotor's arguments (inflow [m/s], rotor speed
    [rad/s], blade pitch [rad]) in the first-order response [(m/s)^2, (rad/s)^2, rad^2 and
    products]; load_psd (n_f, 2): spectra of the quadratic thrust [N^2/Hz] and torque
    [(N m)^2/Hz]; mean_loads (2,): their means [N, N m]."""

    psd: np.ndarray
    mean: np.ndarray
    argument_covariance: np.ndarray
    load_psd: np.ndarray
    mean_loads: np.ndarray


def second_order_aero_psd(cl: ClosedLoop, quadratic: RotorQuadratic, env: SeaAndWind, nodes: DragNodes | None,
                          node_damping: np.ndarray | None) -> SecondOrderAero:
    """Second-order (Volterra) response of the closed loop ``cl`` to the rotor's quadratic loads.

    The rotor's arguments xi = (inflow, rotor speed, blade pitch) of the first-order response are
    Gaussian (a linear system driven by Gaussian wind and waves); the quadratic term of the
    loads' Taylor series, 1/2 xi^T H xi (``quadratic.hessian``), is then a non-Gaussian force at
    the sum and difference frequencies of the response (:func:`quadratic_form_spectrum`), which
    drives the same closed loop through an additive thrust and torque; its response is
    uncorrelated with the first-order one (odd moments of a Gaussian vanish), so the spectra add.
    The drag linearisation and the controller tuning are not revisited with it. This is a
    correction beyond the paper's linear model (docs/response.md, "Second-order aerodynamic
    response").

    ``cl``: the closed loop with the case's fixed-point drag damping (plant states first, then
    the controller's, as :func:`model.control.closed_loop` orders them); ``quadratic``:
    :func:`model.coupled.rotor_quadratic` at the same operating state; ``env``: the case's
    inputs with its final slow-drift spectrum; ``nodes`` / ``node_damping``: the drag nodes and
    their Borgman coefficients [N s/m] (for the drag excitation of the waves; None onshore).
    The slow-drift part of xi is not Gaussian (a second-order wave force); it is treated as if
    it were: it carries 0.4-0.7 % of xi's variances (optimum, 13.9 m/s, Tp 9.5 s, coarse mesh)."""
    f = env.frequency
    omega = 2 * math.pi * f
    n_d = cl.bd.shape[1]
    n_x = quadratic.argument_rows.shape[1]
    n_cl = cl.a.shape[0]
    rows = np.zeros((3, n_cl))
    rows[:, :n_x] = quadratic.argument_rows  # closed-loop states: the plant's, then the controller's
    wave_input = _wave_input(cl, env, nodes, node_damping)
    unit = np.eye(n_d)
    resolvent = _Resolvent(cl.a, cl.bd, omega)
    csd = np.zeros((f.size, 3, 3), complex)
    for u, psd in ((unit[0], env.wind_psd), (wave_input, env.wave_psd), (unit[1], env.drift_psd[:, 0, 0])):
        xi = resolvent.apply(u) @ rows.T + np.broadcast_to(u, (f.size, n_d)) @ quadratic.argument_disturbance_rows.T
        csd += psd[:, None, None] * xi[:, :, None] * xi.conj()[:, None, :]
    covariance = np.real(np.einsum("f,fij->ij", trapezoid_weights(f), csd))
    load_csd = quadratic_form_spectrum(f, csd, quadratic.hessian)
    columns = np.zeros((n_cl, 2))
    columns[:n_x] = quadratic.load_columns
    load_resolvent = _Resolvent(cl.a, columns, omega)
    transfer = np.stack([load_resolvent.apply(np.eye(2)[k]) @ cl.c.T + quadratic.load_output_rows[:, k] for k in range(2)],
                        axis=2)  # (n_f, n_y, 2)
    psd = np.real(np.einsum("fya,fab,fyb->fy", transfer, load_csd, transfer.conj()))
    mean_loads = quadratic.loads_mean_shift(covariance)
    static = -cl.c @ np.linalg.solve(cl.a, columns) + quadratic.load_output_rows
    load_psd = np.real(np.stack([load_csd[:, 0, 0], load_csd[:, 1, 1]], axis=1))
    return SecondOrderAero(np.maximum(psd, 0.0) * record_window(f)[:, None], static @ mean_loads, covariance, load_psd, mean_loads)


PLATFORM_STATES = ("surge", "heave", "pitch")


@dataclass(frozen=True, eq=False)
class SlowDrift:
    """Newman slow drift of one sea state with the closed loop's own motion.

    The mean drift coefficient D(w) = Re(psi^H Q psi), psi = (1, surge, heave, pitch RAO), is a
    Hermitian form in the motion (far-field momentum, :mod:`model.hydrodynamics.drift`). The
    hydrodynamics evaluate it for a free-floating hull with 5 % of critical damping in heave
    and pitch; here the RAO is the closed loop's response to the wave forcing (first-order force
    plus drag excitation), with the drag, mooring, turbine and controller of the case, so the
    drift follows the drag fixed point. The slow-drift force spectrum follows from D as in
    :func:`model.environment.slow_drift_force_spectrum` (the mean force:
    :func:`model.load_case.mean_drift_force`).

    omega (n_w,) [rad/s] the grid D is evaluated on (the load cases use
    :func:`model.load_case.drift_frequency_grid`, finer than the panel code's); quadratic_form
    (n_w, 4, 4) (Capytaine convention) on it;
    wave_force (n_w, 3) first-order force per unit amplitude (Laplace convention);
    node_water_velocity (n_w, n_nodes); newman_omega, newman_spectrum: the wave spectrum
    [m^2 s/rad] on the integration grid of the Newman sums (D held beyond the panel-code grid);
    response_frequency [Hz], the grid of the force spectrum."""

    omega: np.ndarray
    quadratic_form: np.ndarray
    wave_force: np.ndarray
    node_water_velocity: np.ndarray
    newman_omega: np.ndarray
    newman_spectrum: np.ndarray
    response_frequency: np.ndarray

    def __post_init__(self):
        # Checked once; the correlation form's spectrum- and mu-only parts are built once too.
        mu = environment.check_frequency_grid("response_frequency", 2 * math.pi * np.asarray(self.response_frequency, float))
        grid = environment.check_frequency_grid("newman_omega", self.newman_omega)
        spectrum = environment.check_spectrum("newman_spectrum", self.newman_spectrum, grid)
        step = np.diff(grid)
        if not np.allclose(step, step[0], rtol=1e-9, atol=0.0):
            raise InputError("newman_omega", "a non-uniform grid", "a uniform wave-frequency grid [rad/s]")
        object.__setattr__(self, "_newman_sum", environment.UniformNewmanSum(mu, grid, spectrum))

    def coefficient(self, cl: ClosedLoop, nodes: DragNodes | None, node_damping: np.ndarray | None,
                    resolvent: _Resolvent | None = None) -> np.ndarray:
        """D(omega) [N/m^2] with the platform RAO of ``cl`` (drag coefficients ``node_damping``);
        ``resolvent``: one of ``cl`` on any grid, whose eigen-decomposition is reused."""
        force = self.wave_force
        if nodes is not None and nodes.count:
            force = force + drag_wave_excitation(nodes, node_damping, self.node_water_velocity)
        wave_input = np.zeros((self.omega.size, cl.bd.shape[1]), complex)
        wave_input[:, FORCE_INPUTS] = force
        states = [cl.state_names.index(n) for n in PLATFORM_STATES]
        resolvent = _Resolvent(cl.a, cl.bd, self.omega) if resolvent is None else resolvent.on(self.omega)
        rao = resolvent.apply(wave_input, states)  # Laplace convention
        return drift_from_quadratic_form(self.quadratic_form, np.conj(rao))

    def force_psd(self, coefficient: np.ndarray) -> np.ndarray:
        """Slow-drift generalised-force spectra (n_f, 3, 3) [N^2/Hz] (surge only) on the response grid."""
        out = np.zeros((self.response_frequency.size, 3, 3))
        out[:, 0, 0] = 2 * math.pi * self._newman_sum(np.interp(self.newman_omega, self.omega, coefficient))
        return out


# Upper end of a nodal relative-velocity STD a user may prescribe [m/s]: the paper study's converged
# ones stay near 1 m/s or below (its largest keel KC, 0.37, is about 1.1 m/s on the optimum's
# plates); 5 m/s would be the orbital velocity of a sea far beyond Table 6. Beyond it the
# linearised drag swamps the model (50 m/s gave overdamped pairs of real modes in review).
MAX_VELOCITY_STD = 5.0


# Bounds of the iteration settings: a relative tolerance below ~1e-12 is under the solves'
# round-off and can never be met; a limit past these only makes a run that never ends (a study
# with 1e-300 and 1e9 was accepted and ran on: review 2026-12-25).
MIN_RELATIVE_TOLERANCE = 1e-12
MAX_DRAG_ITERATIONS = 10_000


@dataclass(frozen=True)
class DragIteration:
    """Settings of the drag fixed point: under-relaxation on the nodal coefficients, tolerance
    on their largest relative change, iteration limit, and the uniform nodal relative-velocity
    STD [m/s] of the drag damping that the controller is first tuned with
    (:func:`model.load_case.solve_wind_speed`). A fixed point without a warm start begins from
    the incident flow, the nodal water velocity with the platform at rest."""

    relaxation: float = 0.8
    tolerance: float = 1e-3
    max_iterations: int = 60
    initial_velocity_std: float = 0.1

    def __post_init__(self):
        check_range("relaxation", self.relaxation, 0.0, 1.0, low_inclusive=False)
        check_range("tolerance", self.tolerance, MIN_RELATIVE_TOLERANCE, 1.0)
        check_range("initial_velocity_std", self.initial_velocity_std, 0.0, MAX_VELOCITY_STD, low_inclusive=False, unit="m/s")
        check_count("max_iterations", self.max_iterations, 1, MAX_DRAG_ITERATIONS)


@dataclass(frozen=True)
class CaseSolution:
    """Converged (or flagged) frequency-domain solution of one load case."""

    response: Response
    gains: ControllerGains
    node_damping: np.ndarray  # Borgman coefficient per node [N s/m]
    drag_coefficients: np.ndarray  # C_D per node at the fixed point
    platform_damping: np.ndarray  # 3x3 generalised drag damping
    iterations: int
    residual: float
    converged: bool
    drift_coefficient: np.ndarray | None = None  # D(omega) of the final RAO when the drift follows it
    drift_omega: np.ndarray | None = None  # [rad/s] its grid, the SlowDrift's


def plate_keulegan_carpenter(nodes: DragNodes, velocity_std: np.ndarray, velocity_period: np.ndarray) -> np.ndarray:
    """KC = sqrt(2) sigma_v T_z / D of the heave-plate keel nodes (``nodes.kc_dependent``), from
    every node's relative-velocity STD [m/s] and mean period [s]; 0 where the period is infinite."""
    mask = nodes.kc_dependent
    return np.array([keulegan_carpenter(s, t, d) if np.isfinite(t) else 0.0
                     for s, t, d in zip(velocity_std[mask], velocity_period[mask], nodes.diameter[mask])])


def update_drag_coefficients(nodes: DragNodes, velocity_std: np.ndarray, velocity_period: np.ndarray) -> np.ndarray:
    """C_D per node: constant for columns, Tao & Dray KC curve for heave-plate keel nodes
    (:func:`plate_keulegan_carpenter`)."""
    cd = nodes.drag_coefficient.copy()
    if np.any(nodes.kc_dependent):
        cd[nodes.kc_dependent] = heave_plate_drag_coefficient(plate_keulegan_carpenter(nodes, velocity_std, velocity_period))
    return cd


def solve_drag_fixed_point(
    lin: LinearModel, gains: ControllerGains, nodes: DragNodes, env: SeaAndWind,
    settings: DragIteration = DragIteration(), initial_damping: np.ndarray | None = None,
    slow_drift: SlowDrift | None = None,
) -> CaseSolution:
    """Iterate nodal relative-velocity STD -> KC, C_D -> Borgman coefficients -> response, with
    under-relaxation, until the coefficients change by less than ``settings.tolerance``
    (relative, max over nodes). ``lin`` must not contain drag damping yet. With ``slow_drift``
    the slow-drift spectrum of ``env`` is re-evaluated every iteration with the current closed
    loop's RAO (:class:`SlowDrift`), so drag and drift reach their fixed point together.

    The returned response is solved once more with the relaxed coefficients of the last
    iteration (not counted in ``iterations``); the returned C_D are those of that iteration's
    response, one step behind. Both lie within the tolerance's reach of the fixed point: measured
    on the optimum at 13.9 m/s, the coefficients, C_D and final response differ by at most 0.2
    tolerance (1.9e-5 at 1e-3), and the output STDs by 7e-6 from a 1e-9 tolerance (review
    2026-12-25)."""
    jac = nodes.jacobian()
    pre = _NodeSpectra.of(env)
    if initial_damping is None:
        # Start from the incident flow (platform at rest): closer to the fixed point than a
        # uniform guess, which saves one or two iterations (measured: 5 instead of 6-7).
        water_m0, water_m2 = pre.water_velocity_moments
        water_std = np.sqrt(water_m0)
        water_period = np.where(water_m2 > 0, np.sqrt(water_m0 / np.maximum(water_m2, 1e-300)), np.inf)
        current = nodes.with_drag_coefficients(update_drag_coefficients(nodes, water_std, water_period))
        b = borgman_coefficients(current, np.maximum(water_std, 1e-6))
    else:
        current = nodes
        b = np.asarray(initial_damping, float)
    residual = np.inf
    drift = None
    omega = 2 * math.pi * env.frequency

    def response(cl, spectra):
        """Response of ``cl``, with the drift first re-evaluated from its RAO (if it follows)."""
        nonlocal env, drift
        resolvent = _Resolvent(cl.a, cl.bd, omega)
        if slow_drift is not None:
            drift = slow_drift.coefficient(cl, current, b, resolvent)
            env = replace(env, drift_psd=slow_drift.force_psd(drift))
        return spectral_response(cl, env, current, b, spectra=spectra, node_spectra=pre, resolvent=resolvent)

    for iteration in range(1, settings.max_iterations + 1):
        damping = jac.T @ (b[:, None] * jac)
        cl = closed_loop(with_linear_damping(lin, damping), gains)
        resp = response(cl, spectra=False)
        current = current.with_drag_coefficients(update_drag_coefficients(current, resp.node_velocity_std, resp.node_velocity_period))
        target = borgman_coefficients(current, resp.node_velocity_std)
        residual = float(np.max(np.abs(target - b) / np.maximum(np.abs(target), 1e-12)))
        b = (1 - settings.relaxation) * b + settings.relaxation * target
        if residual < settings.tolerance:
            break
    damping = jac.T @ (b[:, None] * jac)
    resp = response(closed_loop(with_linear_damping(lin, damping), gains), spectra=True)
    converged = residual < settings.tolerance
    return CaseSolution(resp, gains, b, current.drag_coefficient, damping, iteration, residual, converged, drift,
                        None if drift is None else slow_drift.omega)
