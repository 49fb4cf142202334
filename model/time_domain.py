"""Nonlinear time-domain simulation of one load case (paper Section 5.2: the nonlinear SLOW model).

The nonlinear equations of :mod:`model.structure` (large-angle kinematics, except the drag nodes,
which stay at the upright hull as in the frequency domain, docs/response.md; quadratic Morison drag
on the relative velocity at every node, catenary mooring, aerodynamic surfaces) are driven by

- a rotor-effective wind series with the spectrum of :func:`model.environment.rotor_effective_wind_spectrum`
  (rotational sampling included), synthesised by random phases (:func:`model.fatigue.synthesize_gaussian`);
- an irregular sea with the JONSWAP spectrum: random-phase components give the first-order wave
  forces through the panel-code excitation X(omega) and the water velocity at every drag node
  (Airy kinematics at the node's position with the body at rest, consistent with X(omega) about
  the still-water origin); the slow-drift surge force is Newman's
  difference-frequency sum F(t) = sum_ij a_i a_j (D_i + D_j)/2 cos(theta_i - theta_j)
  = Re[(sum_i a_i D_i e^{i theta_i}) (sum_j a_j e^{i theta_j})^*], theta = omega t + phi: the
  arithmetic-mean QTF of the frequency domain (:func:`model.environment.slow_drift_force_spectrum`),
  mean 2 int S D domega, valid for small difference frequencies (Newman), no sum-frequency
  part. The components are spaced at most 2 pi / (transient + duration) apart, so the sea
  does not repeat within the run and the difference frequencies resolve the lightly damped
  surge resonance; their amplitudes follow
  the spectrum normalised on (0, inf), as the frequency domain's (no energy folded into the
  truncated band);

with the same controller as the frequency domain plus its nonlinear switching (:class:`Controller`):
generator torque min(k Omega^2, P_rated / Omega) below rated speed with the blades at their
lowest pitch, rated torque above; the PI blade-pitch loop on Omega - Omega_rated in every
region, blade pitch limited to [theta_min, 90 deg] with anti-windup on the integrator, and the
actuator's rate limit. Above rated the PI has the case's gains and theta_min is the fine pitch;
below rated the pitch rests at the case's scheduled pitch (theta_min) and the PI, with the gains
tuned just above rated (:func:`rated_pitch_gains`), pitches only when a gust drives the rotor
past rated speed (until 2026-12-16 it never did: at 10.3 m/s the rotor reached 1.14 Omega_r and
11.4 MW; found in review). Integration: classical fixed-step Runge-Kutta 4.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import environment, fatigue
from .control import ControllerGains
from .coupled import OUTPUT_NAMES, outputs
from .drag import wave_particle_velocity
from .environment import LoadCase
from .load_case import CaseResult, interpolate_complex
from .rotor import OperatingPoint
from .structure import state_derivative
from .system import DesignModel
from .validation import InputError, check_range, check_seed


@dataclass(frozen=True)
class TimeSeries:
    """Simulated outputs after the transient: time [s] and (n_t, n_outputs) values."""

    time: np.ndarray
    values: np.ndarray
    output_names: tuple[str, ...] = OUTPUT_NAMES

    def std(self) -> np.ndarray:
        return self.values.std(axis=0)

    def mean(self) -> np.ndarray:
        return self.values.mean(axis=0)

    def max(self) -> np.ndarray:
        """Largest value of each output in the record (e.g. the rotor's overspeed)."""
        return self.values.max(axis=0)

    def min(self) -> np.ndarray:
        return self.values.min(axis=0)

    def series(self, name: str) -> np.ndarray:
        return self.values[:, self.output_names.index(name)]


def pitch_beyond_table_warning(series: TimeSeries, table_top_pitch: float) -> str:
    """A warning (else "") when the record's blade pitch went past the top of the Cp/Ct/Cq table
    [rad] (30 deg for the committed DTU 10 MW table): there the surfaces hold their edge values
    (:meth:`model.rotor.RotorSurfaces.coefficient` clips), so more pitch no longer sheds load and
    the pitch loop has no authority. Measured at 25 m/s, one hour, seed 1 (2026-12-25): largest
    pitch 28.4 deg on the optimum, 26.6 deg on d = 15 m, h_hp = 4.5 m, so the paper's cases stay
    inside the table; a stronger gust or another turbulence class may not."""
    pitch = series.series("blade_pitch")
    beyond = pitch > table_top_pitch
    if not beyond.any():
        return ""
    return (f"the blade pitch reached {math.degrees(float(pitch.max())):.1f} deg, beyond the Cp/Ct/Cq table's "
            f"{math.degrees(table_top_pitch):.4g} deg, for {100 * float(beyond.mean()):.3g} % of the record: the "
            "aerodynamic coefficients were held at the table's edge there (no pitch authority beyond it)")


@dataclass(frozen=True)
class WaveComponents:
    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray


WAVE_OMEGA_MIN = 0.05  # [rad/s] lowest wave component (no energy below it for Tp <= 20 s)


MIN_WAVE_COMPONENTS = 400  # resolves the spectrum's shape in short runs
MAX_DURATION = 86400.0  # [s] one day: run time grows with it (1 h: about 2 min on one core at 0.1 s steps)
CASE_TIME_STEP = 0.05  # [s] simulate_case's default RK4 step (the study's runs take 0.1 s: pipeline.study)
MIN_OUTPUT_SAMPLES = 10  # [-] a run's record at least: statistics and rainflow need a record, not a few samples
# [s] waves and turbulence fade in over this start (within the transient; docs/response.md "Start-up
# ramp"): switched on at full strength, the wave-frequency velocity the platform lacks at rest
# kicked the lightly damped surge mode by ~sigma_v / omega_surge (5 m on the optimum), which
# decays over ~1100 s, far into the record.
START_RAMP = 200.0


def wave_component_count(record_length: float, omega_max: float = 2.5) -> int:
    """Components on [WAVE_OMEGA_MIN, omega_max] spaced at most 2 pi / record_length [rad/s]
    (record_length [s]), so the random-phase sea does not repeat within the record, and at least
    MIN_WAVE_COMPONENTS."""
    return max(MIN_WAVE_COMPONENTS, int(math.ceil((omega_max - WAVE_OMEGA_MIN) * record_length / (2 * math.pi))) + 1)


def wave_components(case: LoadCase, n: int, seed: int, omega_max: float = 2.5) -> WaveComponents:
    """Random-phase components of the sea state on an equally spaced grid (deterministic per
    seed); amplitudes sqrt(2 S d omega) from the spectrum normalised on (0, inf)."""
    omega = np.linspace(WAVE_OMEGA_MIN, omega_max, n)
    d_omega = omega[1] - omega[0]
    s = environment.jonswap_spectrum(omega, case.significant_wave_height, case.peak_period, normalise_on_grid=False)
    rng = np.random.default_rng(seed)
    return WaveComponents(omega, np.sqrt(2 * s * d_omega), rng.uniform(0, 2 * np.pi, n))


def newman_slow_drift(phasor: np.ndarray, drift: np.ndarray) -> np.ndarray:
    """Newman's slow-drift force [N] with the arithmetic-mean QTF (module docstring):
    Re[(sum_i p_i D_i) conj(sum_j p_j)] for component phasors p = a e^{i(omega t + phi)} [m]
    (last axis: components; leading axes e.g. time) and mean drift coefficients D [N/m^2]."""
    return newman_from_sums(np.tensordot(phasor, drift, axes=(-1, 0)), phasor.sum(axis=-1))


def newman_from_sums(drift_sum, phasor_sum):
    """:func:`newman_slow_drift` from its two sums, sum_i p_i D_i and sum_j p_j [N]."""
    return (drift_sum * np.conj(phasor_sum)).real


class PhasorSums:
    """S_m = sum_k c_k exp(i omega_k m tau) for m = 0, 1, 2, ... on a uniform time grid tau [s],
    for components on an equally spaced frequency grid omega [rad/s] and coefficient columns
    c (n_components, n_columns): the wave forces, nodal velocities and slow-drift phasor sums
    of the whole run at every Runge-Kutta stage. Evaluated by chirp-z transforms
    (scipy.signal.czt: sum_k c'_k W^{k r}, W = exp(i d_omega tau)) over blocks of BLOCK time
    points, each block's start phase exp(i omega_k m_0 tau) applied exactly, so the error stays
    near 1e-11 of the sum (one transform over a whole hour: 2e-9 at its end), and only one block
    is held (memory does not grow with the duration). Until 2026-12-23 the sums were evaluated
    at every stage directly, O(n_components) per stage: with an hour's 1522 components a run
    took 1.3 times as long (benchmarks/time_domain.py: direct_sums_ratio 1.31, 2026-12-23;
    the commit that introduced this said "twice", a measurement on a loaded machine)."""

    BLOCK = 2048

    def __init__(self, omega: np.ndarray, coefficients: np.ndarray, tau: float):
        omega = np.asarray(omega, float)
        d_omega = np.diff(omega)
        if omega.size > 1 and not np.allclose(d_omega, d_omega[0], rtol=1e-9, atol=0.0):
            raise ValueError("PhasorSums needs an equally spaced frequency grid")
        self.omega, self.coefficients, self.tau = omega, np.asarray(coefficients, complex), float(tau)
        self._ratio = np.exp(1j * (d_omega[0] if omega.size > 1 else 0.0) * self.tau)
        self._start, self._block = -1, None

    def at(self, m: int) -> np.ndarray:
        """S_m, (n_columns,) complex."""
        start = (m // self.BLOCK) * self.BLOCK
        if start != self._start:
            from scipy.signal import czt

            r = np.arange(self.BLOCK)
            shifted = self.coefficients * np.exp(1j * self.omega * (start * self.tau))[:, None]
            self._block = czt(shifted, m=self.BLOCK, w=self._ratio, a=1.0, axis=0) * np.exp(
                1j * self.omega[0] * self.tau * r)[:, None]
            self._start = start
        return self._block[m - start]


@dataclass(frozen=True)
class Controller:
    """Nonlinear controller of the time domain (module docstring).

    torque_constant: k [N m s^2] of the below-rated law: the case's own M_g0 / Omega_0^2 for a
    below-rated case (the law the frequency domain linearises there), the schedule's tracking
    constant (:meth:`model.rotor.RotorAerodynamics.tracking_torque_constant`) above rated; min_pitch: the pitch the
    PI rests at [rad]."""

    gains: ControllerGains  # the PI's (region "above")
    rated_speed: float
    rated_torque: float
    torque_constant: float
    min_pitch: float
    pitch_rate_limit: float  # [rad/s]

    def torque(self, rotor_speed: float, blade_pitch: float) -> float:
        """Rated torque at or above rated speed or with the blades pitched off their minimum;
        else the below-rated law min(k Omega^2, P_rated / Omega). With the schedule's tracking k
        it is continuous at rated speed (P_rated / Omega_r = M_r; until 2026-12-16 the law above
        rated took k = M_r / Omega_r^2, 20 % below the schedule's, and switched at 0.98 Omega_r
        with a step). Where k Omega^2 > M_r (0.894-1 Omega_r with the tracking k) the law at
        minimum pitch exceeds M_r by up to 7.7 % (the schedule's constant-power band), so the
        torque steps by that much when the pitch leaves or reaches its minimum there; a
        below-rated case's own k (e.g. 0.94 M_r at Omega_r at 7.1 m/s) steps at rated speed."""
        if rotor_speed >= self.rated_speed or blade_pitch > self.min_pitch + 1e-3:
            return self.rated_torque
        return min(self.torque_constant * rotor_speed**2, self.rated_torque * self.rated_speed / rotor_speed)


def rated_pitch_gains(dm: DesignModel, platform_damping: np.ndarray | None = None, controller: str = "tuned",
                      margin_wind: float = 1.0) -> ControllerGains:
    """The PI gains a below-rated case's controller pitches with when a gust drives the rotor
    past rated speed: tuned (or the reference gains) at ``margin_wind`` [m/s] above the rated
    wind speed, the nearest above-rated point, with ``platform_damping`` (e.g. the case's
    fixed-point drag, 3x3) as the drag linearisation. A gain schedule ends at its above-rated
    points; this is the one next to rated."""
    from .control import check_controller_rule, controller_gains
    from .frequency_domain import with_linear_damping
    from .system import linear_model

    check_controller_rule(controller)
    lin, op = linear_model(dm, dm.rotor.rated_wind_speed() + margin_wind)
    if platform_damping is not None and dm.nodes is not None:
        lin = with_linear_damping(lin, platform_damping)
    return controller_gains(controller, lin, op, "above", dm.turbine.drivetrain_inertia)


def simulate(
    dm: DesignModel, case: LoadCase, op: OperatingPoint, gains: ControllerGains, *, duration: float = 3600.0,
    transient: float = 300.0, time_step: float = 0.05, seed: int = 1, n_wave_components: int | None = None,
    waves: bool = True, output_step: float | None = None, initial_state: np.ndarray | None = None,
    rated_speed: float, rated_torque: float, fine_pitch: float = 0.0, pitch_rate_limit: float = math.radians(10.0),
    drag_coefficients: np.ndarray | None = None, turbulence_scale: float = 1.0,
    drift_coefficient: np.ndarray | None = None, drift_omega: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None, pitch_gains: ControllerGains | None = None,
    torque_constant: float | None = None, ramp: float | None = None, sampling_rotor_speed: float | None = None,
) -> TimeSeries:
    """Integrate the nonlinear model for ``transient + duration`` seconds and return the outputs
    sampled every ``output_step`` [s] after the transient. ``drag_coefficients`` (per drag node,
    e.g. the frequency-domain fixed point's KC-dependent values) replace the nodes' defaults.
    ``turbulence_scale`` multiplies the wind-speed fluctuation (1: the case's turbulence, 0: a
    steady wind; small values give the linear limit). ``n_wave_components`` defaults to
    :func:`wave_component_count` of the whole run. ``drift_coefficient`` [N/m^2] on
    ``drift_omega`` [rad/s] (default ``dm.hydro.omega``) is the surge drift of Newman's slow
    drift, e.g. the frequency domain's (:attr:`model.load_case.CaseResult.drift_coefficient` on
    its ``drift_omega``); default the hydrodynamics' own. ``progress``, if given, is called with the
    simulated fraction of the run (0..1) about every 5 % (a minutes-long hour of RK4 steps).
    ``output_step`` defaults to ``time_step`` (a 0.25 s sampling took 1.6 % off the rainflow
    DEL). ``waves=False``: still water, and no quadratic hull drag (pass a model with linear
    damping for a wind-only run). ``pitch_gains``: the PI gains of a below-rated case (``gains``
    region "below"), required there, e.g. :func:`rated_pitch_gains`; ``torque_constant``: k of
    the below-rated torque law of an above-rated case, default the schedule's tracking constant.
    ``ramp`` [s]: the waves (first-order forces and water velocities; the slow drift, quadratic
    in the amplitude, with the ramp squared) and the wind's fluctuation fade in over the first
    ``ramp`` seconds (:func:`start_ramp`); default ``START_RAMP`` or the whole transient if
    shorter; at most the transient, so the record is never ramped. ``sampling_rotor_speed``
    [rad/s]: the rotor speed of the wind's rotational sampling, default ``op``'s."""
    turbulence_scale = check_range("turbulence_scale", turbulence_scale, 0.0)
    duration = check_range("duration", duration, 0.0, MAX_DURATION, low_inclusive=False, unit="s")
    transient = check_range("transient", transient, 0.0, unit="s")
    time_step = check_range("time_step", time_step, 0.0, 1.0, low_inclusive=False, unit="s")
    output_step = time_step if output_step is None else check_range("output_step", output_step, time_step, duration, unit="s")
    if duration < MIN_OUTPUT_SAMPLES * output_step:
        raise InputError("duration", duration, f"at least {MIN_OUTPUT_SAMPLES} output steps "
                                               f"({MIN_OUTPUT_SAMPLES * output_step:g} s at output_step = {output_step:g} s)")
    seed = check_seed(seed)
    ramp = min(START_RAMP, transient) if ramp is None else check_range("ramp", ramp, 0.0, transient,
                                                                        unit="s (within the transient)")
    total = transient + duration
    n_steps = int(round(total / time_step))
    # Wind: rotor-effective with rotational sampling, periodic over the total length.
    # The spectrum on the synthesis grid k / T itself: interpolated from a coarser grid it was
    # 1.8-4.2 % high below 0.02 Hz, where it is convex (found in review, 2026-12-16).
    f_wind = np.arange(n_steps // 2 + 1) / (n_steps * time_step)
    sampling_speed = op.rotor_speed if sampling_rotor_speed is None else check_range(
        "sampling_rotor_speed", sampling_rotor_speed, 0.0, low_inclusive=False, unit="rad/s")
    s_wind = environment.rotor_effective_wind_spectrum(f_wind, case.wind_speed, rotor_speed=sampling_speed)
    _, wind = fatigue.synthesize_gaussian(f_wind, s_wind, n_steps * time_step, time_step, seed=seed, allow_truncation=True)
    wind = np.concatenate([wind, wind[:1]]) * start_ramp(np.arange(n_steps + 1) * time_step, ramp)
    wind = case.wind_speed + turbulence_scale * wind
    use_waves = waves and dm.hydro is not None and not dm.onshore
    if use_waves:
        n_c = wave_component_count(total) if n_wave_components is None else int(
            check_range("n_wave_components", n_wave_components, 2))
        comp = wave_components(case, n_c, seed + 1000)
        force = interpolate_complex(comp.omega, dm.hydro.omega, dm.hydro.excitation)  # (n_c, 3)
        velocity = wave_particle_velocity(dm.nodes, comp.omega, dm.hydro.water_depth)  # (n_c, n_nodes)
        d = dm.hydro.mean_drift if drift_coefficient is None else np.asarray(drift_coefficient, float)
        d_omega = dm.hydro.omega if drift_omega is None else environment.check_frequency_grid("drift_omega", drift_omega)
        if d.shape != d_omega.shape or not np.all(np.isfinite(d)):
            raise InputError("drift_coefficient", f"shape {d.shape}", f"finite values on the {d_omega.size} frequencies of drift_omega")
        drift = np.interp(comp.omega, d_omega, d)
    above = gains.region == "above"
    if not above and (pitch_gains is None or pitch_gains.region != "above"):
        raise InputError("pitch_gains", pitch_gains, "the above-rated PI gains of a below-rated case "
                                                     "(model.time_domain.rated_pitch_gains)")
    if above and pitch_gains is not None:
        raise InputError("pitch_gains", "given", "None for an above-rated case (its own gains are the PI's)")
    if not above and torque_constant is not None:
        raise InputError("torque_constant", torque_constant, "None for a below-rated case (its law is the operating point's)")
    if not above:
        k = op.generator_torque / op.rotor_speed**2
    elif torque_constant is None:
        k = dm.rotor.tracking_torque_constant()
    else:
        k = check_range("torque_constant", torque_constant, 0.0, low_inclusive=False)
    ctrl = Controller(gains if above else pitch_gains, rated_speed, rated_torque, k,
                      fine_pitch if above else max(fine_pitch, op.pitch), pitch_rate_limit)
    base_pitch = op.pitch if above else ctrl.min_pitch  # the PI's output at zero error and integral
    speed_reference = op.rotor_speed if above else rated_speed  # the linearisation's; rated below
    pi = ctrl.gains
    model = dm.turbine if dm.nodes is None or not use_waves else _with_drag(dm, drag_coefficients)

    ramp_half_steps = start_ramp(np.arange(2 * n_steps + 1) * time_step / 2, ramp)
    if use_waves:  # the wave sums on the half-step grid of the Runge-Kutta stages
        sums = PhasorSums(comp.omega, (comp.amplitude * np.exp(1j * comp.phase))[:, None] * np.column_stack(
            [force, velocity, drift, np.ones_like(drift)]), time_step / 2)
        n_nodes = velocity.shape[1]

    def environment_at(m: int):
        """Wave forces (first order and Newman's slow drift) and nodal water velocities at
        t = m time_step / 2."""
        if not use_waves:
            return np.zeros(3), None
        row = sums.at(m)
        r = ramp_half_steps[m]
        f_wave = r * row[:3].real
        u_nodes = r * row[3 : 3 + n_nodes].real
        f_wave[0] += r * r * float(newman_from_sums(row[-2], row[-1]))  # quadratic in the amplitude
        return f_wave, u_nodes

    # Augmented state: structural state (11) + speed-error integral.
    x = np.concatenate([initial_state if initial_state is not None else _start_state(dm, op, case.wind_speed), [0.0]])
    integral_min = (ctrl.min_pitch - base_pitch) / pi.ki if pi.ki > 0 else -np.inf

    def rhs(m, xa, v):
        xs = xa[:-1]
        speed_error = xs[8] - speed_reference
        demand = base_pitch + pi.kp * speed_error + pi.ki * xa[-1]
        demand = min(max(demand, ctrl.min_pitch), math.radians(90.0))
        torque = ctrl.torque(xs[8], xs[9])
        f_wave, u_nodes = environment_at(m)
        dx = state_derivative(model, xs, [torque, demand], [v, *f_wave], u_nodes)
        dx[10] = np.clip(dx[10], -1e3, 1e3)
        rate = xs[10]
        if abs(rate) > pitch_rate_limit:  # actuator rate limit: no further acceleration outwards,
            dx[10] = min(dx[10], 0.0) if rate > 0 else max(dx[10], 0.0)
            dx[9] = math.copysign(pitch_rate_limit, rate)  # and the pitch moves at the limit (RK4 stages overshoot)
        d_int = speed_error
        if xa[-1] <= integral_min and speed_error < 0:  # anti-windup at fine pitch
            d_int = 0.0
        return np.concatenate([dx, [d_int]]), torque, demand

    every = max(1, int(round(output_step / time_step)))
    first = int(round(transient / time_step))
    times, values = [], []
    report_every = max(1, n_steps // 20)
    for k in range(n_steps):
        if progress is not None and k % report_every == 0:
            progress(k / n_steps)
        t = k * time_step
        v0, v1 = wind[k], wind[k + 1]
        vm = 0.5 * (v0 + v1)
        k1, torque, demand = rhs(2 * k, x, v0)
        if k >= first and (k - first) % every == 0:
            times.append(t - transient)
            f_wave, u_nodes = environment_at(2 * k)
            values.append(outputs(model, x[:-1], [torque, demand], [v0, *f_wave], u_nodes))
        k2, _, _ = rhs(2 * k + 1, x + time_step / 2 * k1, vm)
        k3, _, _ = rhs(2 * k + 1, x + time_step / 2 * k2, vm)
        k4, _, _ = rhs(2 * k + 2, x + time_step * k3, v1)
        x = x + time_step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        # anti-windup as a bound: a step that starts above it with a negative error could end
        # below it and stay there (the derivative is frozen only once at the bound; review)
        x[-1] = max(x[-1], integral_min)
        # the rate limit as a bound too: the outward acceleration is frozen only once the rate is
        # past it, and one step of the 1 Hz actuator overshoots it by up to omega^2 (theta_c -
        # theta) dt, which then stayed (49 deg/s with aggressive gains at 0.1 s steps; review)
        x[10] = min(max(x[10], -pitch_rate_limit), pitch_rate_limit)
        if not np.all(np.isfinite(x)):
            raise RuntimeError(f"time-domain simulation diverged at t = {t:.1f} s")
    if progress is not None:
        progress(1.0)
    return TimeSeries(np.array(times), np.array(values))


def start_ramp(t: np.ndarray, ramp: float) -> np.ndarray:
    """Raised-cosine ramp 0.5 (1 - cos(pi t / ramp)) for 0 <= t < ramp [s], 1 after (all 1 for
    ramp = 0) [-]: fades the waves and the turbulence in from the still-water equilibrium."""
    t = np.asarray(t, float)
    if ramp <= 0:
        return np.ones_like(t)
    return np.where(t < ramp, 0.5 * (1 - np.cos(np.pi * np.clip(t, 0.0, ramp) / ramp)), 1.0)


@dataclass(frozen=True)
class CaseRun:
    """A time-domain run of a solved load case: its outputs and, below rated, the PI gains that
    pitched the blades when a gust passed rated speed (None above rated: the case's own)."""

    series: TimeSeries
    pitch_gains: ControllerGains | None


def simulate_case(
    dm: DesignModel, result: CaseResult, *, controller: str = "tuned", duration: float = 3600.0,
    transient: float = 300.0, time_step: float = CASE_TIME_STEP, output_step: float | None = None, seed: int = 1,
    progress: Callable[[float], None] | None = None, rotational_sampling: str = "operating",
) -> CaseRun:
    """The time-domain run of a load case the frequency domain solved (``result``, from
    :func:`model.load_case.solve_wind_speed` on ``dm``): the same case, its controller gains,
    its fixed-point drag coefficients (not the nodes' initial C_D) and its closed-loop surge
    drift; the operating point of the linearisation (inflow at the mean platform pitch); rated
    speed and torque of the DTU 10 MW. Below rated the PI that wakes when a gust passes rated
    speed has the gains of :func:`rated_pitch_gains` with ``controller`` (``"tuned"`` or
    ``"reference"``, the frequency domain's rule) and the case's drag. The other arguments are
    :func:`simulate`'s; ``rotational_sampling`` is the frequency domain's rule for the wind's
    rotor speed (:data:`model.load_case.ROTATIONAL_SAMPLING_RULES`, pass the one the case was
    solved with). Raises :class:`model.control.TuningError` when those gains cannot be
    tuned. At ``time_step`` 0.1 s (``output_step`` 0.1 s) instead of 0.05 s a run takes about
    60 % of the time (41 s against 68 s for 1500 s); measured on the optimum at 13.9 m/s, Tp 9.5 s, 1200 s: platform pitch and
    rotor-speed STD within 0.01 %, tower-base moment STD -0.04 %, rainflow DEL -0.15 % (0.2 s:
    -0.23 % and -0.95 %)."""
    from .control import TuningError
    from .load_case import sampling_rotor_speed
    from .system import linear_model
    from .turbine import DTU10MW

    case = result.case
    turbine = DTU10MW()
    _, op = linear_model(dm, case.wind_speed)
    pitch_gains = None
    if result.gains.region != "above":
        damping = result.platform_damping if dm.nodes is not None else None
        try:
            pitch_gains = rated_pitch_gains(dm, damping, controller)
        except TuningError as err:
            raise TuningError(f"the time domain's PI gains for gusts past rated speed (tuned 1 m/s above rated "
                              f"wind): {err}") from None
    series = simulate(
        dm, case, op, result.gains, duration=duration, transient=transient, time_step=time_step, output_step=output_step,
        seed=seed, rated_speed=turbine.rated_rotor_speed,
        rated_torque=turbine.rated_power / turbine.generator_efficiency / turbine.rated_rotor_speed,
        drag_coefficients=result.drag_coefficients, drift_coefficient=result.drift_coefficient,
        drift_omega=result.drift_omega, progress=progress, pitch_gains=pitch_gains,
        sampling_rotor_speed=sampling_rotor_speed(rotational_sampling, op.rotor_speed, turbine.rated_rotor_speed),
    )
    return CaseRun(series, pitch_gains)


def _with_drag(dm: DesignModel, drag_coefficients=None):
    from dataclasses import replace

    nodes = dm.nodes if drag_coefficients is None else dm.nodes.with_drag_coefficients(drag_coefficients)
    return replace(dm.turbine, drag_nodes=nodes)


def _start_state(dm: DesignModel, op: OperatingPoint, wind_speed: float) -> np.ndarray:
    """The static equilibrium in the case's horizontal wind with the rotor at ``op``, the
    schedule at the tilted rotor's inflow (as :func:`model.system.linear_model` finds it). Until
    2026-12-16 the horizontal wind was taken as op's inflow, 0.1-1 % low: a start off equilibrium
    (found in review; the transient hid it)."""
    from .coupled import static_equilibrium

    return static_equilibrium(dm.turbine, wind_speed, op.rotor_speed, op.pitch, op.generator_torque).state


def rainflow_del(series: TimeSeries, name: str = "tower_base_moment", wohler_exponent: float = 4.0, time_step: float | None = None) -> float:
    """1 Hz-equivalent rainflow DEL of an output series."""
    dt = float(series.time[1] - series.time[0]) if time_step is None else time_step
    return float(fatigue.rainflow_del(series.series(name), dt, wohler_exponent))
