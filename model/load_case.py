"""Load-case response of one design: environment on the response grid, drag <-> controller fixed
point per wind speed, output statistics and the tower-base DEL (paper Sections 3.5 and 5).

Per wind speed the controller is tuned on the linear model with the current drag linearisation
(a uniform initial one first); each of the wind speed's sea states (three Tp in paper Table 6) is
then solved to its own drag fixed point with those gains; the controller is retuned so that its
margins hold on every sea state's fixed-point drag at once, and so on until the gains and the
drag settle ("the viscous drag and the blade pitch controller gains are obtained iteratively",
Section 3.5). With ``controller="reference"`` the DTU 10 MW's own gains are used instead
(:func:`model.control.reference_gains`) and only the drag is iterated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from scipy import optimize

from . import environment, fatigue
from . import rotor as rotor_module
from .control import (
    ControllerGains, TuningMargins, check_controller_rule, closed_loop, controller_gains, margin_violations, reference_gains,
    structural_modes, tune_controller,
)
from .drag import HEAVE_PLATE_KC, DragNodes, borgman_coefficients, wave_particle_velocity
from .environment import LoadCase
from .frequency_domain import (
    FORCE_INPUTS, MIN_RELATIVE_TOLERANCE, RECORD_DURATION, CaseSolution, DragIteration, SeaAndWind, SlowDrift, check_response_grid,
    SecondOrderAero, plate_keulegan_carpenter, resonance_frequencies, response_frequency_grid, second_order_aero_psd,
    solve_drag_fixed_point, spectral_response, trapezoid_weights, with_linear_damping,
)
from .coupled import RotorQuadratic, rotor_quadratic
from .system import DesignModel, HydroCoefficients, linear_model
from .validation import InputError, check_count, check_range

WOHLER_EXPONENT = 4.0  # [-] tower base, paper Section 5.1
# Rounds of resonance refinement per case solve (model.frequency_domain.resonance_frequencies):
# one resolves a resonance that the drag fixed point on the refined grid leaves where it was;
# more are needed only where the fixed-point drag moves it out of its refined band.
MAX_GRID_REFINEMENTS = 3
MAX_OUTER_PASSES = 100  # drag <-> controller passes at most (the paper study settles in 2-4)
DEL_REFERENCE_DURATION = RECORD_DURATION  # [s] one-hour statistics, 1 Hz-equivalent DEL
# Wave-frequency grid of the slow-drift integral [rad/s]; it reaches 4 rad/s so the spectrum's
# energy is held (beyond the panel-code grid's 2.5 rad/s the drift coefficient is held at its
# last value, the short-wave reflection limit) and spectra are scaled by their exact integral.
NEWMAN_GRID = np.linspace(0.05, 4.0, 396)
# Rotor speed at which the turbulence is rotationally sampled (the 1P/3P/6P content of the
# rotor-effective wind): "operating", the operating point's own speed (6 rpm at 5-7.1 m/s, so
# 3P sits where the rotor puts it: the default), or "rated", 9.6 rpm at every wind speed (the
# paper's Sec. 5.2 "at the nominal rotor speed" read literally). docs/environment_fatigue.md.
ROTATIONAL_SAMPLING_RULES = ("operating", "rated")


def check_rotational_sampling(rule) -> str:
    """``rule`` if it is one of :data:`ROTATIONAL_SAMPLING_RULES`, else InputError naming them."""
    if rule not in ROTATIONAL_SAMPLING_RULES:
        raise InputError("rotational_sampling", rule, f"one of {', '.join(ROTATIONAL_SAMPLING_RULES)}")
    return rule


def sampling_rotor_speed(rule: str, operating_speed: float, rated_speed: float) -> float:
    """Rotor speed [rad/s] of the rotational sampling under ``rule``
    (:data:`ROTATIONAL_SAMPLING_RULES`): ``operating_speed`` or ``rated_speed``."""
    return operating_speed if check_rotational_sampling(rule) == "operating" else rated_speed


def newman_wave_spectrum(case: LoadCase, peak_enhancement: float = 1.0) -> np.ndarray:
    """JONSWAP S(omega) [m^2 s/rad] of ``case`` on NEWMAN_GRID, normalised on (0, inf), for the
    slow-drift and mean-drift sums."""
    return environment.jonswap_spectrum(NEWMAN_GRID, case.significant_wave_height, case.peak_period, peak_enhancement,
                                        normalise_on_grid=False)


def interpolate_complex(x_new, x, values):
    """Linear interpolation of complex ``values`` (n, ...) along the first axis; zero outside [x0, xn]."""
    values = np.asarray(values)
    flat = values.reshape(values.shape[0], -1)
    out = np.empty((np.size(x_new), flat.shape[1]), complex)
    for j in range(flat.shape[1]):
        out[:, j] = np.interp(x_new, x, flat[:, j].real, left=0.0, right=0.0) + 1j * np.interp(
            x_new, x, flat[:, j].imag, left=0.0, right=0.0
        )
    return out.reshape((np.size(x_new),) + values.shape[1:])


MAX_WAVE_ENERGY_ABOVE_PANEL_GRID = 0.10  # [-] Table 6's shortest sea state, Tp = 5 s, has 7.7 % above 2.5 rad/s
# Below the grid the heave excitation is near its largest (rho g A_wp): a tighter bound. Table 6's
# longest sea, Tp 15 s, has nothing measurable below the default 0.05 rad/s (1e-60).
MAX_WAVE_ENERGY_BELOW_PANEL_GRID = 0.01  # [-]
# Grid frequencies at least inside a sea state's 5-95 % energy band (Pierson-Moskowitz:
# 0.80-2.23 omega_p), so the interpolated forces vary across it: the tests' 8-point grid has 2-5
# for Table 6's Tp 5-12 s, ci.toml's 12 points 3-7, the default 40-point grid 10-24 (Tp 5-15 s).
MIN_PANEL_FREQUENCIES_IN_SEA = 2


@lru_cache(maxsize=1024)
def _energy_band(peak_period: float, peak_enhancement: float = 1.0) -> tuple[float, float]:
    """[rad/s] frequencies below which 5 % and 95 % of a JONSWAP sea's energy lies (cached: every
    case solve checks its sea against the panel-code grid)."""
    omega_p = 2 * math.pi / peak_period
    quantile = lambda q: optimize.brentq(  # noqa: E731
        lambda w: environment.jonswap_energy_above(w, peak_period, peak_enhancement) - (1 - q), 0.3 * omega_p, 10 * omega_p)
    return quantile(0.05), quantile(0.95)


def check_waves_within_hydrodynamics(peak_period: float, omega_max: float, peak_enhancement: float = 1.0,
                                     *, omega: np.ndarray | None = None) -> float:
    """Refuse a sea state whose spectrum puts more than :data:`MAX_WAVE_ENERGY_ABOVE_PANEL_GRID`
    of its energy above the panel-code grid's highest frequency ``omega_max`` [rad/s], where
    :func:`sea_and_wind` sets the first-order forces to zero (a 0.5 s sea on the default grid
    was solved "done" with nearly no wave force: user-level review, 2026-12-24). With the whole
    grid ``omega`` [rad/s] also one that puts more than :data:`MAX_WAVE_ENERGY_BELOW_PANEL_GRID`
    below its first frequency (forces zero there too), or that has fewer than
    :data:`MIN_PANEL_FREQUENCIES_IN_SEA` grid frequencies inside the band holding the central
    90 % of its energy, where the forces are interpolated linearly: a grid that cannot sample the
    sea at all (both were solved "done", 9 % and 4.6x off: review 2026-12-25; a guard, not an
    accuracy criterion, docs/hydrodynamics.md "Frequency grid"). Returns Tp [s]."""
    if omega is not None:
        grid = np.asarray(omega, float)
        below = 1.0 - environment.jonswap_energy_above(float(grid[0]), peak_period, peak_enhancement)
        if below > MAX_WAVE_ENERGY_BELOW_PANEL_GRID:
            raise InputError("peak_period", float(peak_period),
                             f"a sea state with at most {100 * MAX_WAVE_ENERGY_BELOW_PANEL_GRID:.0f} % of its energy below "
                             f"the hydrodynamic grid's first frequency {grid[0]:g} rad/s, where the panel-code forces are "
                             f"zero (this one puts {100 * below:.1f} % there; or solve the hydrodynamics from lower frequencies)")
        low, high = _energy_band(peak_period, peak_enhancement)
        inside = int(np.count_nonzero((grid >= low) & (grid <= high)))
        if inside < MIN_PANEL_FREQUENCIES_IN_SEA:
            raise InputError("peak_period", float(peak_period),
                             f"a sea state sampled by at least {MIN_PANEL_FREQUENCIES_IN_SEA} frequencies of the "
                             f"hydrodynamic grid inside the band of its central 90 % of energy, {low:.3g}-{high:.3g} rad/s "
                             f"(the grid has {inside} there: solve the hydrodynamics on a finer frequency grid)")
    fraction = environment.jonswap_energy_above(omega_max, peak_period, peak_enhancement)
    if fraction > MAX_WAVE_ENERGY_ABOVE_PANEL_GRID:
        excess = lambda tp: environment.jonswap_energy_above(omega_max, tp, peak_enhancement) - MAX_WAVE_ENERGY_ABOVE_PANEL_GRID  # noqa: E731
        longest = environment.PEAK_PERIOD_RANGE[1]
        if excess(longest) > 0:  # a grid ending below ~0.4 rad/s: no valid Tp fits it
            shortest = f"no Tp up to {longest:g} s fits a grid ending there"
        else:  # at 2 pi / Tp = 10 omega_max nearly all the energy is above it
            shortest = f"Tp >= {optimize.brentq(excess, 2 * math.pi / (10 * omega_max), longest):.2f} s"
        raise InputError("peak_period", float(peak_period),
                         f"a sea state with at most {100 * MAX_WAVE_ENERGY_ABOVE_PANEL_GRID:.0f} % of its energy above the "
                         f"hydrodynamic grid's {omega_max:g} rad/s, where the panel-code forces are zero: {shortest} "
                         f"(this one puts {100 * fraction:.0f} % there; or solve the hydrodynamics to higher frequencies)")
    return float(peak_period)


def sea_and_wind(
    case: LoadCase, hydro: HydroCoefficients | None, nodes: DragNodes | None, frequency: np.ndarray,
    *, waves: bool = True, slow_drift: bool = True, rotor_speed: float | None = None,
    peak_enhancement: float = 1.0, wind_psd: np.ndarray | None = None,
) -> SeaAndWind:
    """Environment of ``case`` on ``frequency`` [Hz]: rotor-effective wind with rotational
    sampling, JONSWAP waves, first-order forces interpolated from the panel-code grid (zero
    outside it: above the default 2.5 rad/s the spectrum holds up to 7.7 % of its energy at
    Tp = 5 s and < 1 % for Tp >= 8.5 s, but |X| there is <= 9 % (surge) and <= 1 % (heave,
    pitch) of its maximum on the grid, so the truncated force variance is < 0.1 %), Airy water
    velocity at the drag nodes, Newman slow-drift surge force. ``wind_psd`` [(m/s)^2/Hz] on ``frequency`` may be
    passed in when several sea states share one wind (it depends only on the wind speed and the
    rotor speed)."""
    f = np.asarray(frequency, float)
    omega = 2 * math.pi * f
    # Rotational sampling at the operating rotor speed (the paper samples at the nominal speed
    # of the operating point, so 3P sits where the rotor puts it).
    if wind_psd is None:
        wind = environment.rotor_effective_wind_spectrum(f, case.wind_speed, rotor_speed=rotor_speed)
    else:
        wind = np.asarray(wind_psd, float)
    if not waves or hydro is None:
        return replace(unit_wave_forcing(None, nodes, f), wind_psd=wind)
    check_waves_within_hydrodynamics(case.peak_period, float(hydro.omega[-1]), peak_enhancement, omega=hydro.omega)
    s_omega = environment.jonswap_spectrum(omega, case.significant_wave_height, case.peak_period, peak_enhancement)
    wave_psd = 2 * math.pi * s_omega  # [m^2/Hz]
    unit = unit_wave_forcing(hydro, nodes, f)
    drift = np.zeros((f.size, 3, 3))
    if slow_drift:
        s_newman = newman_wave_spectrum(case, peak_enhancement)
        coefficient = np.interp(NEWMAN_GRID, hydro.omega, hydro.mean_drift)  # held beyond the panel grid (NEWMAN_GRID)
        drift[:, 0, 0] = 2 * math.pi * environment.slow_drift_force_spectrum(omega, NEWMAN_GRID, s_newman, coefficient)
    return SeaAndWind(f, wind, wave_psd, unit.wave_force, unit.node_water_velocity, drift)


def unit_wave_forcing(hydro: HydroCoefficients | None, nodes: DragNodes | None, frequency: np.ndarray) -> SeaAndWind:
    """The wave inputs per unit wave amplitude on ``frequency`` [Hz], for transfer functions
    (:func:`model.frequency_domain.transfer_functions`): first-order forces interpolated from the
    panel-code grid (zero outside it) and Airy water velocity at the drag nodes; the spectra are
    zero. Without hydrodynamics (onshore) every input is zero."""
    f = np.asarray(frequency, float)
    omega = 2 * math.pi * f
    n_nodes = 0 if nodes is None else nodes.count
    zeros = np.zeros(f.size)
    if hydro is None:
        return SeaAndWind(f, zeros, zeros, np.zeros((f.size, 3), complex), np.zeros((f.size, n_nodes), complex),
                          np.zeros((f.size, 3, 3)))
    force = interpolate_complex(omega, hydro.omega, hydro.excitation)
    velocity = wave_particle_velocity(nodes, omega, hydro.water_depth) if n_nodes else np.zeros((f.size, 0), complex)
    return SeaAndWind(f, zeros, zeros, force, velocity, np.zeros((f.size, 3, 3)))


def drift_frequency_grid(panel_omega: np.ndarray) -> np.ndarray:
    """Wave frequencies [rad/s] on which the drift that follows the motion is evaluated: the
    panel-code grid and every Newman-grid point inside it (0.01 rad/s apart). The heave
    resonance, a few per cent damped, is 0.02-0.04 rad/s wide, narrower than the panel grid's
    0.063 rad/s step, so its drift peak needs the RAO on the finer grid; the first-order force
    and the quadratic form are smooth and are interpolated there (docs/hydrodynamics.md)."""
    panel_omega = np.asarray(panel_omega, float)
    inside = NEWMAN_GRID[(NEWMAN_GRID > panel_omega[0]) & (NEWMAN_GRID < panel_omega[-1])]
    return np.union1d(panel_omega, inside)


def slow_drift_following_motion(
    case: LoadCase, hydro: HydroCoefficients, nodes: DragNodes | None, frequency: np.ndarray,
    peak_enhancement: float = 1.0,
) -> SlowDrift | None:
    """The :class:`model.frequency_domain.SlowDrift` of ``case``: its drift re-evaluated with the
    closed loop's RAO on :func:`drift_frequency_grid` (None if ``hydro`` has no drift quadratic
    form). Until 2026-12-16 it was the panel-code grid, which missed the heave resonance's drift
    peak (the optimum's free-floating peak 7.2e4 N/m^2 at 0.390 rad/s appeared as 3.6e4 at
    0.364 rad/s; found in review)."""
    if hydro.drift_quadratic_form is None:
        return None
    omega = drift_frequency_grid(hydro.omega)
    quadratic_form = interpolate_complex(omega, hydro.omega, hydro.drift_quadratic_form)
    force = interpolate_complex(omega, hydro.omega, hydro.excitation)
    velocity = wave_particle_velocity(nodes, omega, hydro.water_depth) if nodes is not None and nodes.count else np.zeros((omega.size, 0), complex)
    s_newman = newman_wave_spectrum(case, peak_enhancement)
    return SlowDrift(omega, quadratic_form, force, velocity, NEWMAN_GRID, s_newman, np.asarray(frequency, float))


def mean_drift_force(case: LoadCase, hydro: HydroCoefficients, peak_enhancement: float = 1.0,
                     drift_coefficient: np.ndarray | None = None, drift_omega: np.ndarray | None = None) -> float:
    """Mean surge drift force 2 int S(w) D(w) dw [N] (JONSWAP with ``peak_enhancement``, as in
    :func:`sea_and_wind`); D on ``drift_omega`` (default ``hydro.omega``), by default the
    hydrodynamics' ``mean_drift``."""
    s = newman_wave_spectrum(case, peak_enhancement)
    d = hydro.mean_drift if drift_coefficient is None else drift_coefficient
    grid = hydro.omega if drift_omega is None else drift_omega
    return float(2 * np.trapezoid(s * np.interp(NEWMAN_GRID, grid, d), NEWMAN_GRID))


@dataclass(frozen=True)
class CaseResult:
    """Statistics of one load case: per-output STD and mean (OUTPUT_NAMES order), tower-base DEL
    (1 Hz-equivalent, m = 4) [N m], the spectra, convergence record.

    ``frequency`` [Hz] is the case's own grid: the response grid it was solved on plus
    ``added_frequencies`` points on the wind's 3P and 6P peaks
    (:func:`model.environment.rotational_sampling_frequencies`) and around the resonances
    narrower than it (:func:`model.frequency_domain.resonance_frequencies`), on which ``psd`` is
    given and every integral of the case (STDs, DEL, the drag nodes' velocity moments) is taken;
    :meth:`psd_on` gives the spectra on the response grid alone, e.g. a study's shared one."""

    case: LoadCase
    std: np.ndarray
    mean: np.ndarray
    del_tower_base: float
    frequency: np.ndarray
    psd: np.ndarray
    output_names: tuple[str, ...]
    gains: ControllerGains
    # drag fixed-point iterations of this case over all its drag <-> controller passes (and grid
    # refinements); until 2026-12-25 only the last, warm-started pass's (often 1; found in review)
    drag_iterations: int
    # largest relative change of a node's Borgman damping coefficient in the last iteration [-]
    drag_residual: float
    converged: bool
    message: str = ""
    drag_coefficients: np.ndarray | None = None  # C_D per drag node at the fixed point
    platform_damping: np.ndarray | None = None  # 3x3 Borgman drag damping at the fixed point
    node_damping: np.ndarray | None = None  # Borgman coefficient per drag node at the fixed point [N s/m]
    drift_coefficient: np.ndarray | None = None  # surge drift D(omega) on drift_omega [N/m^2]
    mean_drift_force: float = 0.0  # [N]
    # Closed-loop structural modes with the fixed-point drag: DoF -> Mode (model.control.structural_modes)
    modes: dict | None = None
    # Keulegan-Carpenter number of each heave-plate keel node at the fixed point (model.drag), and
    # whether it lies outside the Tao & Dray data (KC 0.2-1.2), where C_D is held at the end value
    heave_plate_kc: np.ndarray | None = None
    # the wave frequencies of drift_coefficient [rad/s]: drift_frequency_grid when the drift
    # follows the closed loop's motion, else the panel-code grid of the hydrodynamics' own drift
    drift_omega: np.ndarray | None = None
    # the second-order aerodynamic response included in std, mean, psd and DEL (None: linear only)
    second_order: SecondOrderAero | None = None
    added_frequencies: int = 0  # points added to the response grid: 3P/6P peaks, narrow resonances (all refinements)

    def psd_on(self, frequency: np.ndarray) -> np.ndarray:
        """``psd`` at the points of ``frequency`` [Hz], which must all be points of the case's grid
        (the response grid it was solved on is; the added points are not in it)."""
        f = np.asarray(frequency, float)
        index = np.minimum(np.searchsorted(self.frequency, f), self.frequency.size - 1)
        missing = self.frequency[index] != f
        if np.any(missing):
            raise ValueError(f"{int(missing.sum())} of {f.size} frequencies are not on the case's grid "
                             f"(first {f[missing][0]:.6g} Hz): psd_on selects, it does not interpolate")
        return self.psd[index]

    @property
    def heave_plate_clipped_fraction(self) -> float:
        """Share of the heave-plate nodes whose KC is outside the C_D data (C_D at its clip value)."""
        if self.heave_plate_kc is None or self.heave_plate_kc.size == 0:
            return float("nan")
        kc = self.heave_plate_kc
        return float(np.mean((kc < HEAVE_PLATE_KC[0]) | (kc > HEAVE_PLATE_KC[-1])))


@dataclass(frozen=True)
class WindSpeedResult:
    """All sea states of one wind speed. ``converged``: the drag <-> controller passes settled
    (the gains changed by less than the tolerance); each case's own ``converged`` says whether
    its drag fixed point converged with a stable loop."""

    wind_speed: float
    cases: tuple[CaseResult, ...]
    gains: ControllerGains
    outer_iterations: int
    converged: bool


def linearisation_warning(resp, mean: np.ndarray, region: str, min_pitch: float = 0.0) -> str:
    """A warning (else "") where the linear model's response leaves the range it was linearised
    for: above rated, a blade-pitch STD larger than the mean pitch's distance from the fine-pitch
    limit ``min_pitch`` [rad], so that the Gaussian response spends more than 16 % of the time
    below a limit the blades cannot pass. This happens just above rated wind, where dQ/dtheta
    tends to zero and the tuned gains and the pitch response grow without bound (onshore:
    blade-pitch STD 43 deg at 11.43 m/s, 5.4 deg about a 3.4 deg mean at 11.7 m/s; 3.8 about
    4.6 deg at 12 m/s, not flagged; found in review 2026-12-25): the statistics are the linear
    model's, which knows neither the limit nor how dQ/dtheta grows with the pitch."""
    if region != "above" or "blade_pitch" not in resp.output_names:
        return ""
    k = resp.output_names.index("blade_pitch")
    std, above_limit = float(resp.std[k]), float(mean[k]) - min_pitch
    if std <= above_limit:
        return ""
    return (f"blade-pitch STD {math.degrees(std):.3g} deg exceeds the mean pitch's {math.degrees(above_limit):.3g} deg "
            "above the fine-pitch limit: outside the linearisation's range (near rated wind)")


#: [-] rotor-speed STD over the operating speed above which a case is flagged: the DTU
#: controller's overspeed margin, 10 % of rated (as model.indicators.IndicatorScaling). The paper
#: study's cases reach at most 8.7 % (onshore 6.4 %; store of 2026-12-25).
ROTOR_SPEED_STD_LIMIT = 0.10


def rotor_speed_warning(resp, mean: np.ndarray, gains: ControllerGains) -> str:
    """A warning (else "") where the rotor-speed STD exceeds :data:`ROTOR_SPEED_STD_LIMIT` of the
    mean rotor speed above rated. Found in review (2026-12-25): in calm seas the drag that damps
    the platform-pitch mode is gone and the tuned PI drops to K_p = 0 to keep the sensitivity
    peak |S| <= 2 near that lightly damped mode (optimum, 13.9 m/s, Tp 9.5 s: Hs 0.01-1 m,
    omega_c 0.058 rad/s limited by the sensitivity, rotor-speed STD 13.7-14.0 % of rated, against
    5.1 % at Hs 2 m and 4.7 % at the Table 6 row's 3 m); the statistics are the model's, a turbine
    would trip on overspeed long before."""
    if gains.region != "above" or "rotor_speed" not in resp.output_names:
        return ""
    k = resp.output_names.index("rotor_speed")
    ratio = float(resp.std[k]) / max(abs(float(mean[k])), 1e-12)
    if ratio <= ROTOR_SPEED_STD_LIMIT:
        return ""
    limited = f", limited by {gains.limited_by}" if gains.limited_by else ""
    return (f"rotor-speed STD {100 * ratio:.3g} % of the operating speed exceeds the {100 * ROTOR_SPEED_STD_LIMIT:.0f} % "
            f"overspeed margin: the tuned PI is slow here (omega_c {gains.bandwidth:.3g} rad/s{limited})")


def controller_region(op: rotor_module.OperatingPoint, rated_wind: float) -> str:
    """'above' (PI blade pitch) above the rated wind speed with the blades pitched, else 'below'."""
    return "above" if op.wind_speed > rated_wind and op.pitch > 1e-4 else "below"


def _plate_kc(nodes: DragNodes | None, resp) -> np.ndarray | None:
    """KC = sqrt(2) sigma_v T_z / D of the heave-plate keel nodes for the response ``resp``."""
    if nodes is None or not np.any(nodes.kc_dependent) or resp.node_velocity_std.size != nodes.count:
        return None
    return plate_keulegan_carpenter(nodes, resp.node_velocity_std, resp.node_velocity_period)


def _case_result(case, lin, sol: CaseSolution, hydro, message="", settled=True, nodes: DragNodes | None = None,
                 margins: TuningMargins | None = None, quadratic: RotorQuadratic | None = None, env: SeaAndWind | None = None,
                 slow_drift: SlowDrift | None = None, min_pitch: float = 0.0) -> CaseResult:
    """The case's statistics; with ``quadratic`` its second-order
    aerodynamic response to ``env`` (the case's inputs; ``slow_drift`` re-evaluated at the fixed
    point's drift coefficient when the drift follows the motion) is included."""
    damped = with_linear_damping(lin, sol.platform_damping)
    cl = closed_loop(damped, sol.gains)
    resp = sol.response
    mean = lin.output_at_operating.copy()
    second_order = None
    if quadratic is not None:
        if slow_drift is not None and sol.drift_coefficient is not None:
            env = replace(env, drift_psd=slow_drift.force_psd(sol.drift_coefficient))
        second_order = second_order_aero_psd(cl, quadratic, env, nodes, sol.node_damping if nodes is not None else None)
        psd = resp.psd + second_order.psd  # uncorrelated with the first order: the spectra add
        resp = replace(resp, psd=psd, std=np.sqrt(trapezoid_weights(resp.frequency) @ psd))
        mean = mean + second_order.mean
    drift, drift_force, drift_omega = None, 0.0, None
    if hydro is not None:
        if sol.drift_coefficient is None:
            drift, drift_omega = hydro.mean_drift, hydro.omega
        else:
            drift, drift_omega = sol.drift_coefficient, sol.drift_omega
        drift_force = mean_drift_force(case, hydro, drift_coefficient=drift, drift_omega=drift_omega)
        # The mean drift (0.09-0.12 MN on the optimum) moves the mean through the linear model's
        # static gain; the mooring is not re-linearised at that offset (K11 +1.8-2.4 %, review 2026-12-25).
        dc = -cl.c @ np.linalg.solve(cl.a, cl.bd) + cl.dd
        mean = mean + dc[:, FORCE_INPUTS][:, 0] * drift_force
    k = resp.output_names.index("tower_base_moment")
    del_tb = float(fatigue.dirlik_del(resp.frequency, resp.psd[:, k], WOHLER_EXPONENT, duration=DEL_REFERENCE_DURATION))
    stable = bool(np.max(np.linalg.eigvals(cl.a).real) < 0)
    modes = structural_modes(damped, sol.gains) if damped.mass_diagonal is not None else None
    converged = sol.converged and stable and settled
    if not stable:
        message = (message + "; " if message else "") + "closed loop unstable with the fixed-point drag"
    elif margins is not None and (violated := margin_violations(damped, sol.gains, margins)):
        # A warning, not a failure: the response is the model's, the controller is below its margins here.
        message = (message + "; " if message else "") + f"controller margin not met with this case's drag: {violated}"
    if (warning := rotor_speed_warning(resp, mean, sol.gains)):
        message = (message + "; " if message else "") + warning
    if (warning := linearisation_warning(resp, mean, sol.gains.region, min_pitch)):
        message = (message + "; " if message else "") + warning
    if not sol.converged:
        message = (message + "; " if message else "") + f"drag fixed point not converged (residual {sol.residual:.2e})"
    return CaseResult(case, resp.std, mean, del_tb, resp.frequency, resp.psd, resp.output_names, sol.gains,
                      sol.iterations, sol.residual, converged, message, sol.drag_coefficients, sol.platform_damping,
                      sol.node_damping, drift, drift_force, modes, _plate_kc(nodes, sol.response), drift_omega, second_order)


def solve_wind_speed(
    dm: DesignModel, cases: list[LoadCase], *, frequency: np.ndarray | None = None,
    margins: TuningMargins = TuningMargins(), drag: DragIteration = DragIteration(),
    max_outer: int = 10, gain_tolerance: float = 1e-3, slow_drift: bool = True, drift_follows_motion: bool = True,
    controller: str = "tuned", second_order_aero: bool = False, refine_grid: bool = True,
    rotational_sampling: str = "operating",
) -> WindSpeedResult:
    """Solve all ``cases`` of one wind speed with the drag <-> controller iteration.

    ``drift_follows_motion``: evaluate each case's mean and slow drift with the closed loop's own
    RAO inside the drag fixed point (:class:`model.frequency_domain.SlowDrift`); False keeps the
    hydrodynamics' 5 %-damped free-floating drift. ``controller``: "tuned" (tune_controller, per
    design and wind speed) or "reference" (the DTU 10 MW's gains, reference_gains; one pass, the
    cases' margins checked and reported like the tuned rule's). ``second_order_aero``: add the
    second-order response to the rotor's quadratic loads to every case's spectra, STDs, means
    and DEL (:func:`model.frequency_domain.second_order_aero_psd`; beyond the paper's linear
    model, off by default). ``refine_grid``: each case's grid is ``frequency`` with graded
    points on the wind's rotationally sampled 3P and 6P peaks
    (:func:`model.environment.rotational_sampling_frequencies`), and each case is solved again on
    it refined around the closed loop's resonances that are narrower than ``frequency``
    (:func:`model.frequency_domain.resonance_frequencies`, up to :data:`MAX_GRID_REFINEMENTS`
    times); False keeps ``frequency`` alone, e.g. to measure what the refinement changes.
    ``rotational_sampling``: the rotor speed of the wind's rotational sampling,
    "operating" (the operating point's) or "rated" (:data:`ROTATIONAL_SAMPLING_RULES`)."""
    check_controller_rule(controller)
    check_rotational_sampling(rotational_sampling)
    check_range("gain_tolerance", gain_tolerance, MIN_RELATIVE_TOLERANCE, 1.0)
    check_count("max_outer", max_outer, 1, MAX_OUTER_PASSES)
    speeds = {c.wind_speed for c in cases}
    if len(speeds) != 1:
        raise ValueError(f"solve_wind_speed needs cases of one wind speed, got {sorted(speeds)}")
    v = speeds.pop()
    lin, op = linear_model(dm, v)
    quadratic = rotor_quadratic(dm.turbine, lin.operating, lin.state_names) if second_order_aero else None
    f = response_frequency_grid() if frequency is None else np.asarray(frequency, float)
    sampling_speed = sampling_rotor_speed(rotational_sampling, op.rotor_speed, dm.rotor.turbine.rated_rotor_speed)
    check_response_grid(f, sampling_speed)
    rated = dm.rotor.rated_wind_speed()
    region = controller_region(op, rated)
    inertia = dm.turbine.drivetrain_inertia
    # The cases' grid: the response grid and graded points on the rotationally sampled 3P and 6P
    # peaks of the wind (environment.rotational_sampling_frequencies).
    grid = np.union1d(f, environment.rotational_sampling_frequencies(f, v, sampling_speed)) if refine_grid else f
    wind = environment.rotor_effective_wind_spectrum(grid, v, rotor_speed=sampling_speed)  # shared by the sea states
    follow = slow_drift and drift_follows_motion and not dm.onshore and dm.hydro is not None
    drifts = [slow_drift_following_motion(c, dm.hydro, dm.nodes, grid) if follow else None for c in cases]
    # A drift that follows the motion is set by the fixed point's first iteration: no static one.
    envs = [sea_and_wind(c, dm.hydro, dm.nodes, grid, waves=not dm.onshore, slow_drift=slow_drift and not dm.onshore and d is None,
                         rotor_speed=sampling_speed, wind_psd=wind) for c, d in zip(cases, drifts)]

    unresolved = [False] * len(cases)
    drag_iterations = [0] * len(cases)  # per case, over every pass

    def solve_case(k: int, gains: ControllerGains, start: np.ndarray | None) -> CaseSolution:
        """Case k's solution with ``gains``, on a grid refined until its resonances are resolved
        (``envs`` and ``drifts`` keep each case's refined grid for the next pass)."""
        iterations = 0
        for refinement in range(MAX_GRID_REFINEMENTS + 1):
            if dm.nodes is None:
                sol = CaseSolution(spectral_response(closed_loop(lin, gains), envs[k], None, None), gains, np.zeros(0),
                                   np.zeros(0), np.zeros((3, 3)), 0, 0.0, True)
            else:
                sol = solve_drag_fixed_point(lin, gains, dm.nodes, envs[k], drag, start, drifts[k])
                start = sol.node_damping
            iterations += sol.iterations
            drag_iterations[k] += sol.iterations
            if not refine_grid:
                break
            extra = resonance_frequencies(envs[k].frequency, closed_loop(with_linear_damping(lin, sol.platform_damping), gains).a, f)
            unresolved[k] = extra.size > 0
            if not unresolved[k] or refinement == MAX_GRID_REFINEMENTS:
                break
            refined = np.union1d(envs[k].frequency, extra)
            drifts[k] = slow_drift_following_motion(cases[k], dm.hydro, dm.nodes, refined) if drifts[k] is not None else None
            envs[k] = sea_and_wind(cases[k], dm.hydro, dm.nodes, refined, waves=not dm.onshore,
                                   slow_drift=slow_drift and not dm.onshore and drifts[k] is None, rotor_speed=sampling_speed)
        return replace(sol, iterations=iterations)

    def result(k: int, sol: CaseSolution, message: str = "", settled: bool = True) -> CaseResult:
        """Case k's statistics (:func:`_case_result`) with its count of added frequencies."""
        if unresolved[k]:  # a warning: the statistics are those of the grid it has
            message = (message + "; " if message else "") + (
                f"a resonance is still narrower than the grid after {MAX_GRID_REFINEMENTS} refinements")
        sol = replace(sol, iterations=drag_iterations[k])  # the case's count over all passes
        res = _case_result(cases[k], lin, sol, dm.hydro, message, settled, nodes=dm.nodes, margins=margins,
                           quadratic=quadratic, env=envs[k], slow_drift=drifts[k], min_pitch=dm.rotor.turbine.min_pitch)
        return replace(res, added_frequencies=res.frequency.size - f.size)

    if dm.nodes is None:  # onshore: no drag, one tuning
        gains = controller_gains(controller, lin, op, region, inertia, margins)
        # the tuned rule meets the margins; the reference's are checked
        return WindSpeedResult(v, tuple(result(k, solve_case(k, gains, None)) for k in range(len(cases))), gains, 1, True)

    if controller == "reference":  # fixed gains: the drag fixed points alone
        gains = reference_gains(lin, op.pitch, region)
        sols = [solve_case(k, gains, None) for k in range(len(cases))]
        # the sensitivity peak on every case's fixed-point drag (the gains themselves do not change)
        gains = reference_gains([with_linear_damping(lin, s.platform_damping) for s in sols], op.pitch, region)
        sols = [replace(s, gains=gains) for s in sols]
        return WindSpeedResult(v, tuple(result(k, s) for k, s in enumerate(sols)), gains, 1, True)

    jac = dm.nodes.jacobian()
    b_tune = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, drag.initial_velocity_std))
    previous = None
    starts = [None] * len(cases)
    # First pass: one model with a uniform initial drag; then the margins must hold on every
    # sea state's own fixed-point drag (the controller, scheduled on the wind speed, cannot know
    # the sea state). Tuning on their probability-weighted mean (until 2026-12-16) left cases
    # below the pitch-damping margin: d = 23 m, h_hp = 1 m, 17.9 m/s, Tp 7.5 s at 0.020.
    tune_on = [with_linear_damping(lin, jac.T @ (b_tune[:, None] * jac))]
    same = lambda g, h: h is not None and abs(g.kp - h.kp) <= gain_tolerance * max(abs(h.kp), 1e-12) and abs(
        g.ki - h.ki) <= gain_tolerance * max(abs(h.ki), 1e-12)
    before_previous = None
    for outer in range(1, max_outer + 1):
        gains = tune_controller(tune_on, op.dtorque_drotor_speed, op.dtorque_dpitch, inertia, region, margins)
        note = ""
        if same(gains, before_previous) and not same(gains, previous):
            # A two-cycle between neighbouring grid bandwidths (each drag admits the other's
            # gains): keep the slower, whose drag admitted the faster one, and stop.
            slower = min(gains, previous, key=lambda g: g.bandwidth)
            note = (f"drag <-> controller alternated between omega_c {previous.bandwidth:.3g} and {gains.bandwidth:.3g} rad/s; "
                    f"the slower kept")
            gains = previous = slower
        sols = [solve_case(k, gains, start) for k, start in enumerate(starts)]
        starts = [s.node_damping for s in sols]
        if region == "below" or same(gains, previous):
            return WindSpeedResult(v, tuple(result(k, s, note) for k, s in enumerate(sols)), gains, outer, True)
        before_previous, previous = previous, gains
        tune_on = [with_linear_damping(lin, s.platform_damping) for s in sols]
    msg = f"drag <-> controller iteration not settled after {max_outer} passes"
    return WindSpeedResult(v, tuple(result(k, s, msg, settled=False) for k, s in enumerate(sols)), gains, max_outer, False)
