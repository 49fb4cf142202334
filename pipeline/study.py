"""Study definitions: a TOML file (``workflows/*.toml``) read into a validated :class:`Study`.

Schema (every key is required unless a default is given; unknown keys are errors)::

    [study]
    name = "ci"                          # label, non-empty
    description = "..."                  # optional

    [design_grid]                        # the designs are the outer product, h_hp outer, d inner
    spacing = [20.0, 24.0]               # d [m], paper Table 3 range
    heave_plate_height = [4.5, 8.0]      # h_hp [m]

    [load_cases]                         # one row per wind speed, n_sea_states columns
    wind_speed = [13.9, 17.9]                            # mean hub wind [m/s], increasing
    significant_wave_height = [3.0, 4.3]                 # Hs per wind speed [m]
    peak_period = [[7.0, 9.5, 12.0], [7.5, 10.0, 13.0]]  # Tp per wind speed and sea state [s]
    wind_probability = [0.75, 0.25]                      # per wind speed, >= 0, sum 1 over the study
    sea_state_probability = [[0.5, 0.3, 0.2], ...]       # per sea state of a wind speed, >= 0,
                                                         # sum 1 within each wind speed
    turbulence_class = "C"                               # IEC 61400-1 class of the model

    [spectral]                           # keyword arguments of
    f_min = 0.0000556                    # model.frequency_domain.response_frequency_grid;
    ...                                  # any subset, the others take the model's defaults

    [hydrodynamics]                      # pipeline.hydro_cache.cached_hydrodynamics
    mesh_size = 2.5                      # [m] target panel size
    omega_min = 0.05                     # [rad/s] wave-frequency grid: linspace(min, max, n)
    omega_max = 2.5
    n_omega = 40
    water_depth = 130.0                  # [m], or inf (deep water; hydrodynamics and wave
                                         # kinematics only, the mooring keeps the site's 130 m)

    [analysis]                           # optional: the case of the design indicators
    wind_speed = 13.9                    # [m/s] (harmonic response, minimum control action);
    significant_wave_height = 3.0        # [m] its drag fixed point and tuned controller are
    peak_period = 9.5                    # [s] the indicators' (default: Table 6, 13.9 m/s, Tp2)

    [controller]                         # optional: how the above-rated PI gains are set
    floating = "tuned"                   # "tuned" (per design and wind speed, the paper's
    onshore = "tuned"                    # procedure) or "reference" (the DTU 10 MW's own gains,
                                         # model.control.reference_gains); default "tuned"

    [response]                           # optional
    second_order_aero = false            # add the second-order response to the rotor's
                                         # quadratic loads (model.load_case.solve_wind_speed;
                                         # beyond the paper's linear model); default false
    rotational_sampling = "operating"    # rotor speed of the wind's rotational sampling:
                                         # "operating" (each operating point's, default) or
                                         # "rated" (9.6 rpm everywhere, the paper's "nominal")

    [rotor]                              # optional: the rotor model (model.rotor.rotor_aerodynamics)
    induction_correction = "hawc2"       # BEM momentum relation at high loading: "buhl" (the
                                         # committed table, default) or "hawc2" (HAWC2's cubic,
                                         # docs/turbine.md; solved once per worker, ~5 s)
    tracking_tsr = 8.5                   # below-rated tip-speed ratio (3..15; default: the Cp
                                         # optimum; 8.5 is HAWCStab2's DTU 10 MW schedule)

    [hull]                               # optional: fixed hull parameters other than the
    target_c55 = 2.0e9                   # defaults (model.parameters.HullParameters), any subset
    concrete_cost = 450.0                # of HULL_OVERRIDES (C55 target, draft bound, costs,
                                         # densities, wall and lid thicknesses: what leaves the
                                         # outer hull at a given draft to the design routines and
                                         # is not the tower's or the mooring's); default none

    [time_domain]                        # optional: the nonlinear time-domain model (paper
    spacing = [15.0, 24.0]               # Section 5.3) on the designs spacing x heave_plate_height,
    heave_plate_height = [4.5]           # each a value of design_grid; every case of theirs,
    seeds = [1]                          # once per seed (wind and waves; integers >= 0, default [1]),
    duration = 3600.0                    # [s] after the transient (default 3600, at most 86400)
    transient = 300.0                    # [s] simulated before the statistics (default 300)
    time_step = 0.1                      # [s] Runge-Kutta step and output sampling (default 0.1,
                                         # at most 0.2; model.time_domain.simulate_case)

    [iteration]                          # model.load_case.solve_wind_speed settings
    drag_relaxation = 0.8                # DragIteration.relaxation [-]
    drag_tolerance = 1e-3                # DragIteration.tolerance [-]
    drag_max_iterations = 60             # DragIteration.max_iterations
    drag_initial_velocity_std = 0.1      # nodal velocity STD of the first tuning pass [m/s]
    max_outer = 10                       # drag <-> controller passes
    gain_tolerance = 1e-3                # relative change of kp, ki that ends them

Probabilities. The probability of case (wind speed i, sea state j) is
``wind_probability[i] * sea_state_probability[i][j]``; the case probabilities then sum to 1 over
the study (the distribution given operation, ``paper_load_cases()``'s default normalisation).

Every field is checked with a message that names it (``load_cases.sea_state_probability[2]``);
the errors are :class:`StudyError` (a :class:`pipeline.cli.UserError`).
"""

from __future__ import annotations

import hashlib
import json
import math
import inspect
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from model.control import CONTROLLER_RULES
from model.environment import SIGNIFICANT_WAVE_HEIGHT_RANGE, LoadCase, check_sea_state
from model.frequency_domain import (MAX_DRAG_ITERATIONS, MAX_VELOCITY_STD, MIN_RELATIVE_TOLERANCE, DragIteration,
                                    check_response_grid, response_frequency_grid)
from model.hull import check_free_variables, column_radius, heave_plate_radius
from model.hydrodynamics import check_depth_for, check_frequencies, check_water_depth
from model.hydrodynamics.mesh import MESH_SIZE_MIN
from model.load_case import MAX_OUTER_PASSES, ROTATIONAL_SAMPLING_RULES, check_waves_within_hydrodynamics
from model.parameters import GRAVITY
from model.turbine import DTU10MW
from model.validation import InputError, check_range

from .cli import UserError

PROBABILITY_TOLERANCE = 1e-9  # |sum - 1| allowed for probability sums (TOML decimals)
MAX_RESPONSE_FREQUENCIES = 20_000  # [-] response grid size: psd 2 MB per case (761 by default)
SCHEMA_VERSION = 1
# IEC 61400-1 turbulence classes the model implements: model.environment.TurbulenceParameters is
# class C (I_ref = 0.12) and model.load_case.solve_wind_speed has no parameter to change it.
SUPPORTED_TURBULENCE_CLASSES = ("C",)

SCHEMA: dict[str, dict[str, bool]] = {  # section -> key -> required
    "study": {"name": True, "description": False},
    "design_grid": {"spacing": True, "heave_plate_height": True},
    "load_cases": {"wind_speed": True, "significant_wave_height": True, "peak_period": True,
                   "wind_probability": True, "sea_state_probability": True, "turbulence_class": True},
    "spectral": {},  # filled from response_frequency_grid's signature, see _spectral_defaults
    "hydrodynamics": {"mesh_size": True, "omega_min": True, "omega_max": True, "n_omega": True, "water_depth": True},
    "iteration": {"drag_relaxation": True, "drag_tolerance": True, "drag_max_iterations": True,
                  "drag_initial_velocity_std": True, "max_outer": True, "gain_tolerance": True},
    # The operating point of the design indicators (paper Section 6: 13.9 m/s); its sea state sets
    # the drag linearisation and the controller the harmonic response is computed with.
    "analysis": {"wind_speed": False, "significant_wave_height": False, "peak_period": False},
    "controller": {"floating": False, "onshore": False},
    "response": {"second_order_aero": False, "rotational_sampling": False},
    "time_domain": {"spacing": True, "heave_plate_height": True, "seeds": False, "duration": False,
                    "transient": False, "time_step": False},
    "hull": {},  # filled from HULL_OVERRIDES below
    "rotor": {"induction_correction": False, "tracking_tsr": False},
}
# [hull]: the HullParameters a study may set, with the range accepted and its unit. Left out on
# purpose: the freeboard and the column and heave-plate radius rules (they change the outer hull
# the panel code meshes, and the freeboard is the calibration's), the tower and RNA masses (they
# are the tower model's, model.tower), the mooring pull and fairleads (the mooring lines', which
# build_floating_turbine checks against them), the tripod's Table 3 end points, water density and
# gravity (the hydrodynamics' too).
HULL_OVERRIDES: dict[str, tuple[float, float, str]] = {
    "target_c55": (1.0e8, 1.0e11, "N m/rad"),
    "max_draft": (5.0, 125.0, "m"),
    "concrete_cost": (0.0, 1.0e5, "EUR/t"),
    "steel_cost": (0.0, 1.0e5, "EUR/t"),
    "concrete_density": (1000.0, 5000.0, "kg/m^3"),
    "steel_density": (5000.0, 9000.0, "kg/m^3"),
    "ballast_density": (1000.0, 8000.0, "kg/m^3"),
    "column_wall_thickness": (0.05, 3.0, "m"),
    "heave_plate_lid_thickness": (0.05, 3.0, "m"),
    "heave_plate_wall_thickness": (0.05, 3.0, "m"),
    "column_top_lid_thickness": (0.05, 3.0, "m"),
}
SCHEMA["hull"] = {key: False for key in HULL_OVERRIDES}
# every key of these has a default, except time_domain's designs (the section is optional, its designs are not)
OPTIONAL_SECTIONS = {"analysis", "spectral", "controller", "response", "time_domain", "hull", "rotor"}
# [rotor]: tracking_tsr None = the Cp optimum (TOML has no null: the key is left out)
ROTOR_DEFAULTS = {"induction_correction": "buhl", "tracking_tsr": None}
CONTROLLER_DEFAULTS = {"floating": "tuned", "onshore": "tuned"}
RESPONSE_DEFAULTS = {"second_order_aero": False, "rotational_sampling": "operating"}
SEED_MAX = 2**32 - 1  # largest time-domain seed (study and `case --seed`)
TIME_DOMAIN_DEFAULTS = {"seeds": (1,), "duration": 3600.0, "transient": 300.0, "time_step": 0.1}
MAX_TIME_STEP = 0.2  # [s] measured: rainflow DEL -0.95 % against 0.05 s (model.time_domain.simulate_case)
ANALYSIS_DEFAULTS = {"wind_speed": 13.9, "significant_wave_height": 3.0, "peak_period": 9.5}  # Table 6, Tp2


class StudyError(UserError):
    """A malformed or inconsistent study definition (the message names the field)."""

    def __init__(self, source: str, field: str, problem: str):
        self.field = field
        super().__init__(f"{source}: {field}: {problem}")


@dataclass(frozen=True)
class Study:
    """A validated study definition (all numbers as floats/ints, lists as tuples)."""

    name: str
    description: str
    spacing: tuple[float, ...]
    heave_plate_height: tuple[float, ...]
    wind_speed: tuple[float, ...]
    significant_wave_height: tuple[float, ...]
    peak_period: tuple[tuple[float, ...], ...]
    wind_probability: tuple[float, ...]
    sea_state_probability: tuple[tuple[float, ...], ...]
    turbulence_class: str
    spectral: tuple[tuple[str, float | int], ...]  # (name, value) of every grid parameter
    mesh_size: float
    omega_min: float
    omega_max: float
    n_omega: int
    water_depth: float
    drag_relaxation: float
    drag_tolerance: float
    drag_max_iterations: int
    drag_initial_velocity_std: float
    max_outer: int
    gain_tolerance: float
    analysis_wind_speed: float = ANALYSIS_DEFAULTS["wind_speed"]
    analysis_significant_wave_height: float = ANALYSIS_DEFAULTS["significant_wave_height"]
    analysis_peak_period: float = ANALYSIS_DEFAULTS["peak_period"]
    floating_controller: str = CONTROLLER_DEFAULTS["floating"]  # model.control.CONTROLLER_RULES
    onshore_controller: str = CONTROLLER_DEFAULTS["onshore"]
    second_order_aero: bool = RESPONSE_DEFAULTS["second_order_aero"]
    # [time_domain]: empty spacing = no time-domain runs
    time_domain_spacing: tuple[float, ...] = ()
    time_domain_heave_plate_height: tuple[float, ...] = ()
    time_domain_seeds: tuple[int, ...] = TIME_DOMAIN_DEFAULTS["seeds"]
    time_domain_duration: float = TIME_DOMAIN_DEFAULTS["duration"]
    time_domain_transient: float = TIME_DOMAIN_DEFAULTS["transient"]
    time_domain_time_step: float = TIME_DOMAIN_DEFAULTS["time_step"]
    hull: tuple[tuple[str, float], ...] = ()  # [hull] overrides of HullParameters, sorted by name
    induction_correction: str = ROTOR_DEFAULTS["induction_correction"]  # [rotor]
    tracking_tsr: float | None = ROTOR_DEFAULTS["tracking_tsr"]
    # [response] rotational_sampling (model.load_case.ROTATIONAL_SAMPLING_RULES)
    rotational_sampling: str = RESPONSE_DEFAULTS["rotational_sampling"]

    def analysis_case(self) -> LoadCase:
        """The sea state and wind of the design indicators."""
        return LoadCase(self.analysis_wind_speed, self.analysis_significant_wave_height, self.analysis_peak_period, 1.0)

    # ---- derived -------------------------------------------------------------------------
    @property
    def designs(self) -> list[tuple[float, float]]:
        """(d, h_hp) of every design, h_hp outer and d inner (as model.hull.paper_grid)."""
        return [(d, h) for h in self.heave_plate_height for d in self.spacing]

    @property
    def has_time_domain(self) -> bool:
        return bool(self.time_domain_spacing)

    @property
    def time_domain_designs(self) -> list[int]:
        """Indices (into :attr:`designs`) of the designs the time domain runs, in design order."""
        chosen = {(d, h) for h in self.time_domain_heave_plate_height for d in self.time_domain_spacing}
        return [i for i, dh in enumerate(self.designs) if dh in chosen]

    def time_domain_options(self) -> dict:
        """Keyword arguments of model.time_domain.simulate_case (besides the model, the case and the seed)."""
        return dict(controller=self.floating_controller, duration=self.time_domain_duration,
                    transient=self.time_domain_transient, time_step=self.time_domain_time_step,
                    output_step=self.time_domain_time_step, rotational_sampling=self.rotational_sampling)

    @property
    def n_sea_states(self) -> int:
        return len(self.peak_period[0])

    def case_probability(self) -> np.ndarray:
        """(n_wind, n_sea) probabilities of the cases, p_wind * p_sea|wind, normalised to sum to 1:
        validation accepts each given sum within PROBABILITY_TOLERANCE of 1, and the product of
        two such sums may exceed what ``model.fatigue.lifetime_del`` accepts (review 2026-12-16)."""
        p = np.array(self.wind_probability)[:, None] * np.array(self.sea_state_probability)
        return p / p.sum()

    def load_cases(self, i_wind: int) -> list[LoadCase]:
        """The cases of wind speed ``i_wind`` (one per sea state)."""
        p = self.case_probability()[i_wind]
        return [LoadCase(self.wind_speed[i_wind], self.significant_wave_height[i_wind], tp, float(pj))
                for tp, pj in zip(self.peak_period[i_wind], p)]

    def omegas(self) -> np.ndarray:
        return np.linspace(self.omega_min, self.omega_max, self.n_omega)

    def frequency(self) -> np.ndarray:
        return response_frequency_grid(**dict(self.spectral))

    def drag_iteration(self) -> DragIteration:
        return DragIteration(self.drag_relaxation, self.drag_tolerance, self.drag_max_iterations,
                             self.drag_initial_velocity_std)

    def solver_options(self, onshore: bool = False) -> dict:
        """Keyword arguments of model.load_case.solve_wind_speed (besides the cases), for the
        floating designs or (``onshore``) the onshore reference."""
        return dict(frequency=self.frequency(), drag=self.drag_iteration(), max_outer=self.max_outer,
                    gain_tolerance=self.gain_tolerance,
                    controller=self.onshore_controller if onshore else self.floating_controller,
                    second_order_aero=self.second_order_aero, rotational_sampling=self.rotational_sampling)

    def hull_parameters(self):
        """The model.parameters.HullParameters of the study: the defaults with [hull] applied."""
        return _hull_parameters(self.hull)

    def rotor_aerodynamics(self):
        """The model.rotor.RotorAerodynamics of the study ([rotor] applied; cached per process)."""
        from model.rotor import rotor_aerodynamics

        return rotor_aerodynamics(self.induction_correction, self.tracking_tsr)

    def to_dict(self) -> dict:
        """The study as a TOML-shaped dict (sections as in the file)."""
        return {
            "study": {"name": self.name, "description": self.description},
            "design_grid": {"spacing": list(self.spacing), "heave_plate_height": list(self.heave_plate_height)},
            "load_cases": {
                "wind_speed": list(self.wind_speed), "significant_wave_height": list(self.significant_wave_height),
                "peak_period": [list(r) for r in self.peak_period], "wind_probability": list(self.wind_probability),
                "sea_state_probability": [list(r) for r in self.sea_state_probability],
                "turbulence_class": self.turbulence_class,
            },
            "spectral": dict(self.spectral),
            "hydrodynamics": {"mesh_size": self.mesh_size, "omega_min": self.omega_min, "omega_max": self.omega_max,
                              "n_omega": self.n_omega, "water_depth": self.water_depth},
            "iteration": {"drag_relaxation": self.drag_relaxation, "drag_tolerance": self.drag_tolerance,
                          "drag_max_iterations": self.drag_max_iterations,
                          "drag_initial_velocity_std": self.drag_initial_velocity_std,
                          "max_outer": self.max_outer, "gain_tolerance": self.gain_tolerance},
            "analysis": {"wind_speed": self.analysis_wind_speed,
                         "significant_wave_height": self.analysis_significant_wave_height,
                         "peak_period": self.analysis_peak_period},
            "controller": {"floating": self.floating_controller, "onshore": self.onshore_controller},
            "response": {"second_order_aero": self.second_order_aero, "rotational_sampling": self.rotational_sampling},
            "hull": dict(self.hull),
            "rotor": {"induction_correction": self.induction_correction}
            | ({} if self.tracking_tsr is None else {"tracking_tsr": self.tracking_tsr}),
        } | ({"time_domain": {  # only with time-domain runs (its designs are required)
            "spacing": list(self.time_domain_spacing), "heave_plate_height": list(self.time_domain_heave_plate_height),
            "seeds": list(self.time_domain_seeds), "duration": self.time_domain_duration,
            "transient": self.time_domain_transient, "time_step": self.time_domain_time_step}}
            if self.has_time_domain else {})

    def canonical_json(self) -> str:
        """Everything that determines the results (name and description excluded), as JSON."""
        d = self.to_dict()
        d.pop("study")
        if d["controller"] == CONTROLLER_DEFAULTS:
            d.pop("controller")  # the digest of a study without the section is the one it had before it existed
        # a default option is no change: a study's digest is the one it had before the option existed
        d["response"] = {k: v for k, v in d["response"].items() if v != RESPONSE_DEFAULTS[k]}
        if not d["response"]:
            d.pop("response")  # likewise
        defaults = _hull_parameters(())
        d["hull"] = {k: v for k, v in d["hull"].items() if v != getattr(defaults, k)}  # a default given is no change
        if not d["hull"]:
            d.pop("hull")  # likewise
        if d["rotor"] == {"induction_correction": ROTOR_DEFAULTS["induction_correction"]}:
            d.pop("rotor")  # likewise
        d["schema_version"] = SCHEMA_VERSION
        return json.dumps(d, sort_keys=True, separators=(",", ":"))

    def digest(self) -> str:
        """SHA-256 of :meth:`canonical_json`: a store is tied to it."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()


# ---- validation helpers -------------------------------------------------------------------

class _Checker:
    def __init__(self, source: str):
        self.source = source

    def fail(self, field: str, problem: str):
        raise StudyError(self.source, field, problem)

    def number(self, field: str, value, *, integer: bool = False, low=None, high=None, low_open=False,
               unit: str = "") -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (integer and not isinstance(value, int)):
            shown = ("true" if value else "false") if isinstance(value, bool) else repr(value)  # as TOML writes it
            self.fail(field, f"{shown} is not {'an integer' if integer else 'a number'}")
        try:
            finite = math.isfinite(value)
        except OverflowError:  # an int beyond a float's range (TOML integers are unbounded)
            self.fail(field, f"an integer of {len(str(abs(value)))} digits is beyond the range of a number here")
        if not finite:
            self.fail(field, f"{value!r} is not finite")
        below = low is not None and (value <= low if low_open else value < low)
        if below or (high is not None and value > high):  # the whole allowed range, with its unit
            lo = "-inf" if low is None else f"{low:g}"
            hi = "inf" if high is None else f"{high:g}"
            bracket = f"{'(' if low_open or low is None else '['}{lo}, {hi}{')' if high is None else ']'}"
            self.fail(field, f"{value!r}{' ' + unit if unit else ''} is outside the allowed range {bracket}"
                             f"{' ' + unit if unit else ''}")
        return int(value) if integer else float(value)

    def vector(self, field: str, value, *, min_len: int = 1, **kw) -> tuple[float, ...]:
        if not isinstance(value, list):
            self.fail(field, f"{value!r} is not a list")
        if len(value) < min_len:
            self.fail(field, "is empty" if min_len == 1 and not value else f"needs at least {min_len} values")
        return tuple(self.number(f"{field}[{i}]", v, **kw) for i, v in enumerate(value))

    def model(self, field: str, fn, *args, **kwargs):
        """Run a model validator; its InputError becomes a StudyError naming ``field``."""
        try:
            return fn(*args, **kwargs)
        except InputError as err:
            self.fail(field, str(err))


def _spectral_defaults() -> dict[str, float | int]:
    """Numeric keyword parameters of model.frequency_domain.response_frequency_grid and their defaults."""
    out = {}
    for name, par in inspect.signature(response_frequency_grid).parameters.items():
        if isinstance(par.default, (int, float)) and not isinstance(par.default, bool):
            out[name] = par.default
    return out


def _check_keys(c: _Checker, raw: dict) -> None:
    if not isinstance(raw, dict):
        c.fail("(top level)", "not a TOML table")
    for section in raw:
        if section not in SCHEMA:
            c.fail(section, f"unknown section (allowed: {', '.join(SCHEMA)})")
    for section, keys in SCHEMA.items():
        if section not in raw and section in OPTIONAL_SECTIONS:
            continue
        if section not in raw:
            c.fail(section, "missing section")
        table = raw[section]
        if not isinstance(table, dict):
            c.fail(section, "is not a table")
        allowed = _spectral_defaults() if section == "spectral" else keys
        for key in table:
            if key not in allowed:
                c.fail(f"{section}.{key}", f"unknown key (allowed: {', '.join(allowed)})")
        for key, required in keys.items():
            if required and key not in table:
                c.fail(f"{section}.{key}", "missing")


def _check_unique_increasing(c: _Checker, field: str, values: tuple[float, ...]) -> None:
    if any(b <= a for a, b in zip(values, values[1:])):
        c.fail(field, f"{list(values)} must be strictly increasing (no duplicates)")


def _check_spectral(c: _Checker, spectral: dict) -> None:
    """The response grid's keys in order and its size bounded (checked before it is built: a
    1e-8 Hz spacing took 2 GB to validate and would give 12 GB spectra per case), then the
    grid checked as every case checks it (model.frequency_domain.check_response_grid: beyond 6P and
    around 3P) at the DTU 10 MW's lowest and rated rotor speeds, so a grid the model rejects is
    refused here rather than failing every case at run time (review 2026-12-16)."""
    defaults = _spectral_defaults()
    order = [k for k in ("f_min", "f_split", "f_max") if k in spectral]
    for lo, hi in zip(order, order[1:]):
        if not spectral[lo] < spectral[hi]:
            # name the key the study set (the other is its default), the lower one if both
            key = hi if spectral[lo] == defaults.get(lo) and spectral[hi] != defaults.get(hi) else lo
            c.fail(f"spectral.{key}", f"{spectral[key]!r}: spectral.{lo} ({spectral[lo]!r}) must be < spectral.{hi} ({spectral[hi]!r})")
    if spectral.get("n_low", 0) > MAX_RESPONSE_FREQUENCIES:
        c.fail("spectral.n_low", f"{spectral['n_low']!r} must be <= {MAX_RESPONSE_FREQUENCIES}")
    if {"f_split", "f_max", "spacing"} <= set(spectral):
        uniform = (spectral["f_max"] - spectral["f_split"]) / spectral["spacing"]
        if uniform + spectral.get("n_low", 0) > MAX_RESPONSE_FREQUENCIES:
            c.fail("spectral.spacing", f"{spectral['spacing']!r} Hz gives {uniform:.3g} frequencies from f_split to f_max; "
                                       f"the grid may have at most {MAX_RESPONSE_FREQUENCIES}")
    try:
        grid = response_frequency_grid(**spectral)
    except (InputError, ValueError, TypeError) as err:
        c.fail("spectral", f"response_frequency_grid({spectral}) failed: {err}")
    if grid.ndim != 1 or grid.size < 10 or not np.all(np.isfinite(grid)) or np.any(np.diff(grid) <= 0) or grid[0] <= 0:
        c.fail("spectral", f"gives {grid.size} frequencies, need a strictly increasing positive grid of >= 10")
    for speed in (DTU10MW.min_rotor_speed, DTU10MW.rated_rotor_speed):
        try:
            check_response_grid(grid, speed)
        except InputError as err:
            key = "f_max" if str(err.value).startswith("max") else "spacing" if "spacing" in str(err.value) else ""
            if key == "spacing" and spectral["f_split"] > 0.95 * 3 * speed / (2 * math.pi):
                key = "f_split"  # 3P in the log-spaced part: its split, not the uniform spacing
            c.fail(f"spectral.{key}" if key else "spectral", str(err))


def study_from_dict(raw: dict, source: str = "study") -> Study:
    """Validate a TOML-shaped dict (see the module docstring) and build the :class:`Study`."""
    c = _Checker(source)
    _check_keys(c, raw)
    s, g, lc, hy, it = (raw[k] for k in ("study", "design_grid", "load_cases", "hydrodynamics", "iteration"))
    sp = raw.get("spectral", {})

    name = s["name"]
    if not isinstance(name, str) or not name.strip():
        c.fail("study.name", "must be a non-empty string")
    description = s.get("description", "")
    if not isinstance(description, str):
        c.fail("study.description", "must be a string")

    hull = _hull_section(c, raw.get("hull", {}))
    params = _hull_parameters(hull)

    spacing = c.vector("design_grid.spacing", g["spacing"])
    heights = c.vector("design_grid.heave_plate_height", g["heave_plate_height"])
    _check_unique_increasing(c, "design_grid.spacing", spacing)
    _check_unique_increasing(c, "design_grid.heave_plate_height", heights)
    for i, d in enumerate(spacing):
        for k, h in enumerate(heights):
            try:
                check_free_variables(d, h, params)
            except InputError as err:
                which = f"heave_plate_height[{k}]" if err.field == "heave_plate_height" else f"spacing[{i}]"
                # a moved lower bound names the [hull] key that moved it
                c.fail(f"design_grid.{which}", str(err).replace("twice heave_plate_lid_thickness",
                                                                 "twice hull.heave_plate_lid_thickness"))
    if heights and not params.max_draft > max(heights) + 0.05:
        c.fail("hull.max_draft", f"{params.max_draft:g} m must exceed the largest heave_plate_height + 0.05 m "
                                 f"({max(heights) + 0.05:g} m)")

    # model.system.linear_model's range: the DTU 10 MW's cut-in to cut-out
    wind = c.vector("load_cases.wind_speed", lc["wind_speed"], low=DTU10MW.cut_in_wind_speed, high=DTU10MW.cut_out_wind_speed,
                    unit="m/s")
    _check_unique_increasing(c, "load_cases.wind_speed", wind)
    n_wind = len(wind)

    def rows(field: str, value, length: int, **kw):
        if not isinstance(value, list) or len(value) != length:
            c.fail(field, f"needs one entry per wind speed ({length}), got "
                          f"{len(value) if isinstance(value, list) else repr(value)}")
        return value

    hs = c.vector("load_cases.significant_wave_height", rows("load_cases.significant_wave_height", lc["significant_wave_height"], n_wind))
    for i, h in enumerate(hs):  # its own range first, so a bad Hs is not blamed on a peak period
        c.model(f"load_cases.significant_wave_height[{i}]", lambda x: check_range(
            "significant_wave_height", x, *SIGNIFICANT_WAVE_HEIGHT_RANGE, low_inclusive=False, unit="m"), h)
    tp_raw = rows("load_cases.peak_period", lc["peak_period"], n_wind)
    tp = tuple(c.vector(f"load_cases.peak_period[{i}]", r) for i, r in enumerate(tp_raw))
    n_sea = len(tp[0])
    for i, r in enumerate(tp):
        if len(r) != n_sea:
            c.fail(f"load_cases.peak_period[{i}]", f"has {len(r)} sea states, the first wind speed has {n_sea}: "
                                                   "every wind speed needs the same number")
        _check_unique_increasing(c, f"load_cases.peak_period[{i}]", r)
        for j, t in enumerate(r):
            c.model(f"load_cases.peak_period[{i}][{j}]", check_sea_state, hs[i], t)
    pw = c.vector("load_cases.wind_probability", rows("load_cases.wind_probability", lc["wind_probability"], n_wind), low=0.0, high=1.0)
    if abs(sum(pw) - 1.0) > PROBABILITY_TOLERANCE:
        c.fail("load_cases.wind_probability", f"sums to {sum(pw):.12g}, must sum to 1 over the study")
    ps_raw = rows("load_cases.sea_state_probability", lc["sea_state_probability"], n_wind)
    ps = []
    for i, r in enumerate(ps_raw):
        field = f"load_cases.sea_state_probability[{i}]"
        row = c.vector(field, r, low=0.0, high=1.0)
        if len(row) != n_sea:
            c.fail(field, f"has {len(row)} values, wind speed {wind[i]:g} m/s has {n_sea} sea states")
        if abs(sum(row) - 1.0) > PROBABILITY_TOLERANCE:
            c.fail(field, f"sums to {sum(row):.12g}, the sea states of wind speed {wind[i]:g} m/s must sum to 1")
        ps.append(row)
    turbulence = lc["turbulence_class"]
    if turbulence not in SUPPORTED_TURBULENCE_CLASSES:
        c.fail("load_cases.turbulence_class", f"{turbulence!r} is not supported; the model implements {SUPPORTED_TURBULENCE_CLASSES}")

    spectral = {}
    for key, default in _spectral_defaults().items():
        value = sp.get(key, default)
        spectral[key] = c.number(f"spectral.{key}", value, integer=isinstance(default, int), low=0.0, low_open=True)
    _check_spectral(c, spectral)

    mesh = c.number("hydrodynamics.mesh_size", hy["mesh_size"], low=MESH_SIZE_MIN, unit="m")
    # model.hydrodynamics.mesh.check_mesh_size: at most the heave-plate overhang r_hp - r, which
    # depends on d only; the smallest spacing has the smallest overhang.
    overhang = min(heave_plate_radius(d) - column_radius(d) for d in spacing)
    if mesh > overhang:
        c.fail("hydrodynamics.mesh_size", f"{mesh!r} m exceeds the heave-plate overhang r_hp - r = {overhang:.3f} m "
                                          f"of the smallest spacing {min(spacing):g} m")
    w_min = c.number("hydrodynamics.omega_min", hy["omega_min"], low=0.0, low_open=True, unit="rad/s")
    w_max = c.number("hydrodynamics.omega_max", hy["omega_max"], low=0.0, low_open=True, unit="rad/s")
    if w_max <= w_min:  # both named (the range alone blamed omega_max: CLI review 2026-12-25)
        c.fail("hydrodynamics.omega_max", f"{w_max:g} rad/s must exceed hydrodynamics.omega_min = {w_min:g} rad/s")
    n_w = c.number("hydrodynamics.n_omega", hy["n_omega"], integer=True, low=2, high=1000)
    omegas = np.linspace(w_min, w_max, n_w)  # the panel-code grid (Study.omegas)
    c.model("hydrodynamics.omega_min", check_frequencies, omegas)
    raw_depth = hy["water_depth"]
    # deep water (TOML ``inf``) as ``pipeline hydro --water-depth inf``; the mooring keeps the site's depth
    depth = math.inf if isinstance(raw_depth, float) and raw_depth == math.inf else c.number(
        "hydrodynamics.water_depth", raw_depth, low=0.0, low_open=True, unit="m")
    c.model("hydrodynamics.water_depth", check_water_depth, depth)
    # Capytaine's finite-depth limit at the lowest frequency (each design's draft is checked by its solve)
    c.model("hydrodynamics.water_depth", check_depth_for, 0.0, depth, [w_min], GRAVITY)
    # every sea state inside the panel-code grid (beyond it the first-order forces are zero)
    for i, row in enumerate(tp):
        for j, t in enumerate(row):
            c.model(f"load_cases.peak_period[{i}][{j}]", check_waves_within_hydrodynamics, t, w_max,
                    omega=omegas)

    relax = c.number("iteration.drag_relaxation", it["drag_relaxation"], low=0.0, high=1.0, low_open=True)
    tol = c.number("iteration.drag_tolerance", it["drag_tolerance"], low=MIN_RELATIVE_TOLERANCE, high=1.0)
    n_drag = c.number("iteration.drag_max_iterations", it["drag_max_iterations"], integer=True, low=1, high=MAX_DRAG_ITERATIONS)
    v0 = c.number("iteration.drag_initial_velocity_std", it["drag_initial_velocity_std"], low=0.0, low_open=True,
                  high=MAX_VELOCITY_STD, unit="m/s")
    n_outer = c.number("iteration.max_outer", it["max_outer"], integer=True, low=1, high=MAX_OUTER_PASSES)
    gtol = c.number("iteration.gain_tolerance", it["gain_tolerance"], low=MIN_RELATIVE_TOLERANCE, high=1.0)

    an = raw.get("analysis", {})
    a_wind = c.number("analysis.wind_speed", an.get("wind_speed", ANALYSIS_DEFAULTS["wind_speed"]),
                      low=DTU10MW.cut_in_wind_speed, high=DTU10MW.cut_out_wind_speed, unit="m/s")
    a_hs = c.number("analysis.significant_wave_height", an.get("significant_wave_height", ANALYSIS_DEFAULTS["significant_wave_height"]), low=0.0, low_open=True, unit="m")
    a_tp = c.number("analysis.peak_period", an.get("peak_period", ANALYSIS_DEFAULTS["peak_period"]), low=0.0, low_open=True, unit="s")
    c.model("analysis.significant_wave_height", lambda x: check_range(  # its own range first, as for the load cases
        "significant_wave_height", x, *SIGNIFICANT_WAVE_HEIGHT_RANGE, low_inclusive=False, unit="m"), a_hs)
    c.model("analysis.peak_period", check_sea_state, a_hs, a_tp)
    c.model("analysis.peak_period", check_waves_within_hydrodynamics, a_tp, w_max, omega=omegas)

    ctl = raw.get("controller", {})
    rules = {}
    for key, default in CONTROLLER_DEFAULTS.items():
        rules[key] = ctl.get(key, default)
        if rules[key] not in CONTROLLER_RULES:
            c.fail(f"controller.{key}", f"{rules[key]!r} is not one of {', '.join(map(repr, CONTROLLER_RULES))}")

    second_order = raw.get("response", {}).get("second_order_aero", RESPONSE_DEFAULTS["second_order_aero"])
    if not isinstance(second_order, bool):
        c.fail("response.second_order_aero", f"{second_order!r} is not true or false")
    sampling = raw.get("response", {}).get("rotational_sampling", RESPONSE_DEFAULTS["rotational_sampling"])
    if sampling not in ROTATIONAL_SAMPLING_RULES:
        c.fail("response.rotational_sampling", f"{sampling!r} is not one of {', '.join(map(repr, ROTATIONAL_SAMPLING_RULES))}")

    td = _time_domain_section(c, raw.get("time_domain"), spacing, heights)

    ro = raw.get("rotor", {})
    induction = ro.get("induction_correction", ROTOR_DEFAULTS["induction_correction"])
    from model.rotor import INDUCTION_CORRECTIONS, TRACKING_TSR_RANGE

    if induction not in INDUCTION_CORRECTIONS:
        c.fail("rotor.induction_correction", f"{induction!r} is not one of {', '.join(map(repr, INDUCTION_CORRECTIONS))}")
    tracking = ro.get("tracking_tsr")
    if tracking is not None:
        tracking = c.number("rotor.tracking_tsr", tracking, low=TRACKING_TSR_RANGE[0], high=TRACKING_TSR_RANGE[1])

    return Study(name.strip(), description, spacing, heights, wind, hs, tp, pw, tuple(ps), turbulence,
                 tuple(sorted(spectral.items())), mesh, w_min, w_max, n_w, depth, relax, tol, n_drag, v0, n_outer, gtol,
                 a_wind, a_hs, a_tp, rules["floating"], rules["onshore"], bool(second_order), *td, hull=hull,
                 induction_correction=induction, tracking_tsr=tracking, rotational_sampling=sampling)


def _hull_section(c: _Checker, table: dict) -> tuple[tuple[str, float], ...]:
    """The [hull] overrides, each checked against its HULL_OVERRIDES range (keys by _check_keys)."""
    out = []
    for key in sorted(table):
        low, high, unit = HULL_OVERRIDES[key]
        out.append((key, c.number(f"hull.{key}", table[key], low=low, high=high, low_open=low == 0.0, unit=unit)))
    return tuple(out)


def hull_parameters_from_options(options: list[str] | None, source: str = "--hull"):
    """HullParameters from ``KEY=VALUE`` strings (the CLI's ``--hull``), checked as a [hull]
    section is; raises StudyError naming the option and the key."""
    c = _Checker(source)
    table = {}
    for text in options or []:
        key, sep, value = text.partition("=")
        key = key.strip()
        if not sep or key not in HULL_OVERRIDES:
            c.fail(f"hull.{key or text}", f"give KEY=VALUE with KEY one of {', '.join(HULL_OVERRIDES)}")
        if key in table:
            c.fail(f"hull.{key}", "given twice")
        try:
            table[key] = float(value)
        except ValueError:
            c.fail(f"hull.{key}", f"{value.strip()!r} is not a number")
    return _hull_parameters(_hull_section(c, table))


def _hull_parameters(hull: tuple[tuple[str, float], ...]):
    import dataclasses

    from model.parameters import HullParameters

    return dataclasses.replace(HullParameters(), **dict(hull))


def _time_domain_section(c: _Checker, td: dict | None, spacing: tuple[float, ...], heights: tuple[float, ...]) -> tuple:
    """The Study fields of the optional [time_domain] section (empty designs without it)."""
    if td is None:
        return ((), (), *TIME_DOMAIN_DEFAULTS.values())
    from model.time_domain import MAX_DURATION, MIN_OUTPUT_SAMPLES as MIN_TIME_DOMAIN_SAMPLES

    chosen = []
    for key, grid in (("spacing", spacing), ("heave_plate_height", heights)):
        values = c.vector(f"time_domain.{key}", td[key])
        _check_unique_increasing(c, f"time_domain.{key}", values)
        for k, v in enumerate(values):
            if v not in grid:
                c.fail(f"time_domain.{key}[{k}]", f"{v!r} is not one of design_grid.{key} {list(grid)}")
        chosen.append(values)
    seeds = td.get("seeds", list(TIME_DOMAIN_DEFAULTS["seeds"]))
    seeds = tuple(int(x) for x in c.vector("time_domain.seeds", seeds, integer=True, low=0, high=SEED_MAX))
    if len(set(seeds)) != len(seeds):
        c.fail("time_domain.seeds", f"{list(seeds)} has duplicates (each seed is one simulation per case)")
    duration = c.number("time_domain.duration", td.get("duration", TIME_DOMAIN_DEFAULTS["duration"]), low=0.0,
                        low_open=True, high=MAX_DURATION, unit="s")
    transient = c.number("time_domain.transient", td.get("transient", TIME_DOMAIN_DEFAULTS["transient"]), low=0.0,
                         high=MAX_DURATION, unit="s")
    step = c.number("time_domain.time_step", td.get("time_step", TIME_DOMAIN_DEFAULTS["time_step"]), low=0.0,
                    low_open=True, high=MAX_TIME_STEP, unit="s")
    if duration < MIN_TIME_DOMAIN_SAMPLES * step:  # statistics and rainflow need a record, not a few samples
        c.fail("time_domain.duration", f"{duration!r} s must be at least {MIN_TIME_DOMAIN_SAMPLES} time steps "
                                       f"({MIN_TIME_DOMAIN_SAMPLES * step:g} s at time_domain.time_step = {step!r} s)")
    return (*chosen, seeds, duration, transient, step)


def load_study(path: str | Path) -> Study:
    """Read and validate a study TOML file; raises :class:`StudyError` (names the field)."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"study file {path} is a directory, give a study TOML file (e.g. workflows/ci.toml)")
    if not path.is_file():
        raise UserError(f"study file {path} does not exist")
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as err:
        raise StudyError(str(path), "(encoding)", f"not UTF-8 text as TOML requires ({err.reason} at byte {err.start})") from None
    except tomllib.TOMLDecodeError as err:
        raise StudyError(str(path), "(syntax)", str(err)) from None
    except ValueError as err:  # an integer of more than 4300 digits: Python's int-string limit (review)
        problem = "an integer of more than 4300 digits, longer than Python reads" if "digits" in str(err) else str(err)
        raise StudyError(str(path), "(syntax)", problem) from None
    study = study_from_dict(raw, str(path))
    _check_depth_against_drafts(study, str(path))
    return study


def _check_depth_against_drafts(study: Study, source: str) -> None:
    """A finite water depth must exceed every feasible design's draft (the hull would stand on
    the sea bottom): checked when a study file is loaded (30 design solves, < 1 s), so such a
    study is refused before it runs rather than failing every design."""
    if math.isinf(study.water_depth):
        return
    from model.hull import design_platform
    from model.validation import InfeasibleDesignError

    deepest = None
    for d, h in study.designs:
        try:
            draft = design_platform(d, h, study.hull_parameters()).draft
        except InfeasibleDesignError:
            continue  # reported as failed by its own solve
        if deepest is None or draft > deepest[0]:
            deepest = (draft, d, h)
    if deepest is not None and study.water_depth <= deepest[0]:
        raise StudyError(source, "hydrodynamics.water_depth",
                         f"{study.water_depth:g} m is not deeper than the draft {deepest[0]:.2f} m of d = {deepest[1]:g} m, "
                         f"h_hp = {deepest[2]:g} m")


def study_from_json(text: str, source: str = "store") -> Study:
    """Rebuild a study from the JSON kept in a store's attributes."""
    return study_from_dict(json.loads(text), source)
