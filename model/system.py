"""One design's complete low-order model: hull, hydrodynamics, floating tower, rotor, drag nodes.

:func:`design_model` turns a hull design and its hydrodynamic Dataset (:mod:`model.hydrodynamics`)
into the inputs of the coupled model; :func:`linear_model` gives the linearised model at a wind
speed; :func:`onshore_design_model` is the same DTU 10 MW on a fixed foundation (platform
locked, onshore tower, no waves) for the paper's normalisation of loads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from . import rotor as rotor_module
from .coupled import LinearModel, TowerInput, build_floating_turbine, linearize, static_equilibrium
from .drag import DragNodes, drag_nodes
from .hull import PlatformDesign, geometry_of
from .parameters import HullParameters
from .structure import FloatingTurbine
from .tower import TowerMode, floating_tower_mode, onshore_tower_mode
from .turbine import DTU10MW
from .validation import check_range

HEAD_SEA_DOFS = ("Surge", "Heave", "Pitch")


@dataclass(frozen=True, eq=False)
class HydroCoefficients:
    """Head-sea (surge, heave, pitch) hydrodynamic coefficients in the Laplace convention.

    omega [rad/s]; reference_added_mass (3,3) [kg, kg m, kg m^2]; added_mass, radiation_damping
    (n_w,3,3); excitation (n_w,3) complex per unit wave amplitude [N/m, N m/m];
    mean_drift (n_w,) surge drift coefficient [N/m^2] of the hydrodynamics' free-floating,
    5 %-damped RAO; water_depth [m]; drift_quadratic_form (n_w, 4, 4) complex, the surge drift
    F = Re(psi^H Q psi) over psi = (1, surge, heave, pitch RAO) in Capytaine's e^{-i w t}
    convention about the still-water origin [N/m^2 per unit of psi^2] (None if the dataset has
    none), from which the load case re-evaluates the drift with the coupled model's own RAO."""

    omega: np.ndarray
    reference_added_mass: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    excitation: np.ndarray
    mean_drift: np.ndarray
    water_depth: float
    drift_quadratic_form: np.ndarray | None = None
    reference_radiation_damping: np.ndarray | None = None  # (3,3) B at the reference frequency

    @classmethod
    def from_dataset(cls, ds) -> "HydroCoefficients":
        """From a :func:`model.hydrodynamics.solve_hydrodynamics` Dataset (Capytaine layout)."""
        dofs = list(HEAD_SEA_DOFS)
        sel = dict(influenced_dof=dofs, radiating_dof=dofs)
        exc = ds["excitation_force"]
        if "wave_direction" in exc.dims:
            exc = exc.isel(wave_direction=0)
        drift = ds["mean_drift_force"]
        if "drift_dof" in drift.dims:
            drift = drift.sel(drift_dof="Surge")
        quadratic = None
        if "mean_drift_quadratic_form" in ds:
            terms = ["Diffraction", *dofs]
            quadratic = np.asarray(ds["mean_drift_quadratic_form"].sel(drift_term_i=terms, drift_term_j=terms)
                                   .transpose("omega", "drift_term_i", "drift_term_j").values, complex)
        return cls(
            omega=np.asarray(ds["omega"].values, float),
            reference_added_mass=_symmetric(ds["reference_added_mass"].sel(**sel).values),
            added_mass=_symmetric(ds["added_mass"].sel(**sel).transpose("omega", "influenced_dof", "radiating_dof").values),
            radiation_damping=_symmetric(ds["radiation_damping"].sel(**sel).transpose("omega", "influenced_dof", "radiating_dof").values),
            # Capytaine's time factor is e^{-i w t}; the linear model uses e^{+i w t}.
            excitation=np.conj(np.asarray(exc.sel(influenced_dof=dofs).transpose("omega", "influenced_dof").values)),
            mean_drift=np.asarray(drift.values, float),
            water_depth=float(ds.attrs.get("water_depth", ds.coords["water_depth"].values if "water_depth" in ds.coords else 130.0)),
            drift_quadratic_form=quadratic,
            reference_radiation_damping=(_symmetric(ds["reference_radiation_damping"].sel(**sel).values)
                                         if "reference_radiation_damping" in ds else None),
        )


def _symmetric(matrices) -> np.ndarray:
    """(M + M^T) / 2 over the last two axes. Added mass and radiation damping are symmetric
    (Green's theorem on the radiation potentials); the panel solution's surge-pitch pair is not,
    by discretisation error: A15 and A51 of the paper designs differ by 0.04-5.5 % at the
    reference frequency (d = 24 m, h_hp = 1 m the most; 2.7 % of sqrt(A11 A55)), and an
    unsymmetric mass matrix would add a non-conservative surge-pitch coupling to the model
    (docs/hydrodynamics.md)."""
    m = np.asarray(matrices, float)
    return 0.5 * (m + np.swapaxes(m, -1, -2))


def tower_input(mode: TowerMode, damping_ratio: float = 0.01) -> TowerInput:
    """The coupled model's tower from a :class:`model.tower.TowerMode` (structural damping ratio
    estimate: 1 % of critical for the welded steel tower)."""
    return TowerInput(mode.heights, mode.node_mass, mode.phi, mode.slope, mode.elastic_stiffness, damping_ratio)


@lru_cache(maxsize=1)
def default_floating_tower() -> TowerMode:
    return floating_tower_mode()


@lru_cache(maxsize=1)
def default_onshore_tower() -> TowerMode:
    return onshore_tower_mode()


@dataclass(frozen=True, eq=False)
class DesignModel:
    """Everything needed to linearise one design at any wind speed."""

    design: PlatformDesign
    hydro: HydroCoefficients | None
    turbine: FloatingTurbine  # quadratic drag removed (linear models add Borgman damping)
    nodes: DragNodes | None
    tower: TowerMode
    onshore: bool = False
    # the rotor's surfaces and below-rated strategy (model.rotor.rotor_aerodynamics)
    rotor: rotor_module.RotorAerodynamics = field(default_factory=rotor_module.default_rotor_aerodynamics)


def _rotor_for(turbine: DTU10MW, rotor: rotor_module.RotorAerodynamics | None) -> rotor_module.RotorAerodynamics:
    """The given rotor (default :func:`model.rotor.default_rotor_aerodynamics`), refused if its
    schedule was made for another turbine than the structure's."""
    aero = rotor_module.default_rotor_aerodynamics() if rotor is None else rotor
    if aero.turbine != turbine:
        raise ValueError("the rotor's schedule is for another turbine than the design model's: build the rotor "
                         "(model.rotor.RotorAerodynamics) with the same turbine")
    return aero


def passive_damping(damping: np.ndarray) -> np.ndarray:
    """The nearest (Frobenius) positive semi-definite matrix to the symmetric part of a radiation
    damping matrix [SI]: the mean power a body moving with velocity amplitudes v radiates in
    waves, 1/2 v^T B v, is never negative, so negative eigenvalues are a panel model's numerical
    error. Returns the symmetric part itself when it has none."""
    sym = 0.5 * (np.asarray(damping, float) + np.asarray(damping, float).T)
    values, vectors = np.linalg.eigh(sym)
    if values.min() >= 0.0:
        return sym
    return (vectors * np.clip(values, 0.0, None)) @ vectors.T


def design_model(
    design: PlatformDesign, hydro: HydroCoefficients, *, include_radiation_damping: bool = False,
    params: HullParameters = HullParameters(), turbine: DTU10MW = DTU10MW(),
    rotor: rotor_module.RotorAerodynamics | None = None,
) -> DesignModel:
    """Assemble the coupled model of ``design`` with constant added mass at the hydrodynamic
    reference frequency; radiation damping neglected as in the paper unless requested (then the
    value solved at the same reference frequency, or, for data without it, at the grid frequency
    nearest 2 pi / 10 s). The hull's pressure-integrated B33 is under-resolved at the default mesh
    (docs/hydrodynamics.md, "Haskind"), which matters only with this option: near the heave
    excitation's cancellation it can come out slightly negative (six of the paper's designs at
    2 pi / 10 s, e.g. -8.4e4 N s/m for d = 24 m, h_hp = 1 m), which no passive body radiates. The
    matrix taken is therefore the panel one's projection onto the positive semi-definite matrices
    (its negative eigenvalues set to zero; :func:`passive_damping`), equal to it wherever it is
    already passive."""
    tower = default_floating_tower()
    damping = None
    if include_radiation_damping:
        if hydro.reference_radiation_damping is not None:
            damping = hydro.reference_radiation_damping
        else:
            i = int(np.argmin(np.abs(hydro.omega - 2 * math.pi / 10.0)))
            damping = hydro.radiation_damping[i]
        damping = passive_damping(damping)
    aero = _rotor_for(turbine, rotor)
    model = build_floating_turbine(design, hydro.reference_added_mass, tower_input(tower), aero.aero_loads, turbine, params, radiation_damping=damping)
    return DesignModel(design, hydro, model, drag_nodes(geometry_of(design, params)), tower, rotor=aero)


def onshore_design_model(turbine: DTU10MW = DTU10MW(), rotor: rotor_module.RotorAerodynamics | None = None) -> DesignModel:
    """The DTU 10 MW on its onshore tower, clamped at the ground (platform locked, no waves);
    ``rotor`` as in :func:`design_model` (default the committed surfaces)."""
    tower = default_onshore_tower()
    params = replace(HullParameters(), tower_base_z=0.0)
    dummy = _OnshoreFoundation()
    aero = _rotor_for(turbine, rotor)
    model = build_floating_turbine(dummy, np.zeros((3, 3)), tower_input(tower), aero.aero_loads, turbine, params)
    # A rigid ground carries the RNA's offset itself: no ballast trim (build_floating_turbine's
    # trim divides by the inert 1 kg foundation).
    model = replace(model, locked_platform=True, mooring=None, buoyancy=0.0, heave_stiffness=0.0, pitch_buoyancy_stiffness=0.0,
                    platform_cog_x=0.0)
    return DesignModel(dummy, None, model, None, tower, onshore=True, rotor=aero)


@dataclass(frozen=True)
class _OnshoreFoundation:
    """A rigid ground: the fields build_floating_turbine reads, all inert."""

    platform_mass: float = 1.0
    platform_cog_z: float = 0.0
    platform_pitch_inertia: float = 1.0
    displaced_volume: float = 0.0
    c33: float = 0.0
    waterplane_inertia: float = 0.0
    buoyancy_centre_z: float = 0.0
    spacing: float = float("nan")
    heave_plate_height: float = float("nan")
    # what the default lines carry, so the assembly's mooring check passes; the model drops them
    mooring_vertical_load: float = HullParameters.mooring_vertical_load


def check_operating_wind_speed(wind_speed, field: str = "wind_speed") -> float:
    """Hub-height mean wind speed [m/s] within the turbine's operating range, cut-in..cut-out
    (4..25 m/s, the range :func:`linear_model` linearises); InputError naming ``field`` (a CLI
    gives its option, ``--wind-speed``) and the range."""
    return check_range(field, wind_speed, DTU10MW.cut_in_wind_speed, DTU10MW.cut_out_wind_speed, unit="m/s")


def linear_model(dm: DesignModel, wind_speed: float) -> tuple[LinearModel, rotor_module.OperatingPoint]:
    """Static equilibrium and linear model at the horizontal hub wind ``wind_speed`` [m/s], in
    the turbine's operating range from cut-in to cut-out (4..25 m/s for the DTU 10 MW).

    The rotor's operating point (rotor speed, blade pitch, generator torque) is that of the
    inflow it sees at the equilibrium: the tilted shaft turns with the mean platform pitch and
    tower-top slope, so the inflow is v cos(alpha) / cos(chi) (:class:`model.structure.Hub`),
    0.1-1 % below v, and the controller holds rated power at that inflow. Found by
    fixed-point iteration of equilibrium and schedule (to 1e-5 v, 2-3 passes); without it the
    linearisation point would not be a torque balance (the rotor would accelerate there). Below
    cut-in that inflow can leave the schedule's 3..25 m/s (at 3 m/s it is 2.99 m/s), so the
    range starts at cut-in (until 2026-12-16 it was 3 m/s with the inflow clipped to the
    schedule, which left a 0.5 % torque imbalance there; found in review)."""
    from .structure import N_Q, hub_kinematics

    v = check_operating_wind_speed(wind_speed)
    op = dm.rotor.steady_operation(v)
    guess = None
    for _ in range(20):
        eq = static_equilibrium(dm.turbine, v, op.rotor_speed, op.pitch, op.generator_torque, guess)
        guess = eq.state[:N_Q]
        inflow = hub_kinematics(dm.turbine, eq.state[:N_Q], np.zeros(N_Q)).inflow(v, dm.turbine.shaft_tilt)
        if abs(inflow - op.wind_speed) <= 1e-5 * v:
            break
        op = dm.rotor.steady_operation(inflow)
    else:
        raise RuntimeError(f"rotor inflow at the equilibrium did not settle at {v:g} m/s")
    return linearize(dm.turbine, eq), op
