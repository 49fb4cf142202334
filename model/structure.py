"""Nonlinear planar (2D) equations of motion of the floating wind turbine (paper Section 4, SLOW).

Six degrees of freedom: platform surge x_p, heave z_p and pitch beta (rigid body), the first
tower fore-aft mode x_t (generalised coordinate, tower-top modal deflection), the rotor speed
Omega and the blade-pitch actuator theta (second-order). The state vector is

    x = [x_p, z_p, beta, x_t, x_p', z_p', beta', x_t', Omega, theta, theta']

with inputs u = [M_g (generator torque, low-speed side), theta_c (blade-pitch demand)] and
disturbances d = [v (rotor-effective wind speed), F_1, F_3, F_5 (first-order wave forces on
surge, heave, pitch), plus optionally the water velocity at every drag node].

Kinematics (flexible multibody, planar): a material point at body coordinates (xi, zeta), with
xi = xi_0 + phi(zeta) x_t for the tower, sits at
X = x_p + xi cos(beta) + zeta sin(beta), Z = z_p - xi sin(beta) + zeta cos(beta)  (rotation R_y).
The equations follow from d'Alembert's principle projected on the generalised coordinates q =
[x_p, z_p, beta, x_t]: sum_i m_i J_i^T (J_i q'' + gamma_i) = sum_i J_i^T F_i, where J_i = dr_i/dq
and gamma_i = J_i' q' holds the centrifugal and Coriolis terms of the large rigid-body rotation
coupled with tower bending. Gravity acts on every mass point (so the moments of the tilted tower
and RNA are exact); the tower's geometric softening under its own weight and the RNA enters as
the P-delta stiffness -int N(s) phi'(s)^2 ds. The RNA carries its own pitch inertia, rotating
with beta + phi'(top) x_t. Gyroscopic moments of the spinning rotor act about yaw, outside the
plane, and are absent in 2D.

Hydrodynamics: constant added mass (paper: frequency-independent), linear hydrostatics of the
buoyancy (C33 heave, rho g (I_wp + V z_B) pitch; the weight's part of C55 comes from gravity on
the mass points), optional constant radiation damping, Morison drag (quadratic on nodal relative
velocities or its Borgman linearisation), quasi-static catenary mooring (:mod:`model.mooring`).

The RNA centre of mass and the hub sit at offsets (dx, dz) from the tower top that turn with
the tower-top slope phi'(top) x_t, to first order in x_t: xi = dx + x_t (1 + phi' dz),
zeta = top + dz - phi' dx x_t (the same RNA as the tower mode of :mod:`model.tower`), and the
second-order overturning of the raised RNA, -m_RNA g dz phi'^2, joins the P-delta stiffness.

Aerodynamics (quasi-static, :mod:`model.rotor` surfaces): the thrust acts along the shaft,
tilted by chi (5 deg, nose up) plus the platform pitch and the tower-top slope,
alpha = chi + beta + phi' x_t, at the hub: F = T (cos alpha, -sin alpha). The surfaces are
functions of the horizontal hub wind of the upright turbine (the steady schedule and its
HAWCStab2 check), so they are evaluated at the inflow along the shaft divided by cos chi:
v_eff = ((v - X'_hub) cos alpha + Z'_hub sin alpha) / cos chi, equal to v - X'_hub upright.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .drag import DragNodes
from .mooring import MooringDesign, mooring_loads
from .parameters import GRAVITY, WATER_DENSITY

STATE_NAMES = (
    "surge", "heave", "pitch", "tower", "surge_rate", "heave_rate", "pitch_rate", "tower_rate",
    "rotor_speed", "blade_pitch", "blade_pitch_rate",
)
INPUT_NAMES = ("generator_torque", "blade_pitch_demand")
DISTURBANCE_NAMES = ("wind_speed", "wave_force_surge", "wave_force_heave", "wave_moment_pitch")
N_Q = 4  # generalised coordinates x_p, z_p, beta, x_t


@dataclass(frozen=True)
class FloatingTurbine:
    """Everything the equations of motion need, in SI units, body coordinates (z up from still
    water, x downwind). Tower arrays are lumped nodal values along the tower (base to top)."""

    platform_mass: float  # [kg] hull + tripod + ballast
    platform_cog_z: float  # [m]
    platform_pitch_inertia: float  # [kg m^2] about the platform CoG
    buoyancy: float  # rho g V0 [N]
    heave_stiffness: float  # C33 = rho g A_wp [N/m]
    pitch_buoyancy_stiffness: float  # rho g (I_wp + V z_B) [N m/rad]
    added_mass: np.ndarray  # (3,3) surge/heave/pitch [kg, kg m, kg m^2]
    linear_damping: np.ndarray  # (3,3) radiation (optional, zero in the paper) + Borgman drag
    tower_node_z: np.ndarray  # (n,) node heights above still water [m]
    tower_node_mass: np.ndarray  # (n,) lumped masses [kg]
    tower_node_phi: np.ndarray  # (n,) mode shape, 1 at the top
    tower_modal_stiffness: float  # elastic generalised stiffness [N/m]
    tower_geometric_stiffness: float  # P-delta term (negative) [N/m]
    tower_modal_damping: float  # structural damping [N s/m]
    tower_top_slope: float  # phi'(top) [1/m]
    tower_top_z: float  # [m]
    tower_base_z: float  # [m]
    rna_mass: float  # [kg]
    rna_offset_x: float  # RNA CoG downwind of the tower axis [m]
    rna_offset_z: float  # RNA CoG above the tower top [m]
    rna_pitch_inertia: float  # about the RNA CoG [kg m^2]
    hub_offset_x: float  # hub downwind of the tower axis (negative: upwind overhang) [m]
    hub_z: float  # [m]
    drivetrain_inertia: float  # low-speed side [kg m^2]
    actuator_frequency: float  # [rad/s]
    actuator_damping: float  # [-]
    aero_loads: Callable  # (v_rel, Omega, theta) -> (thrust, torque)
    drag_nodes: DragNodes | None = None
    mooring: MooringDesign | None = field(default_factory=MooringDesign)
    platform_cog_x: float = 0.0  # [m] downwind; the ballast trim that levels the RNA's offset
    generator_efficiency: float = 0.94
    shaft_tilt: float = 0.0  # chi, nose up [rad] (DTU 10 MW: 5 deg, set by build_floating_turbine)
    locked_platform: bool = False  # onshore turbine: platform DoFs held at zero
    gravity: float = GRAVITY
    water_density: float = WATER_DENSITY

    @property
    def total_mass(self) -> float:
        return self.platform_mass + float(self.tower_node_mass.sum()) + self.rna_mass


def _point_kinematics(xi, zeta, phi, psi, q, qd):
    """Jacobians (rows of dX/dq and dZ/dq, shape (..., 4)) and convective accelerations of points
    at body coordinates (xi, zeta) that move with the tower mode as d xi / d x_t = phi,
    d zeta / d x_t = psi (linear in x_t)."""
    beta, xt_rate, beta_rate = q[2], qd[3], qd[2]
    c, s = math.cos(beta), math.sin(beta)
    xi = np.asarray(xi, float)
    zeta = np.asarray(zeta, float)
    phi = np.asarray(phi, float)
    psi = np.asarray(psi, float)
    # Filled column by column: np.stack costs more than the arithmetic for ~20 points.
    jx = np.zeros(xi.shape + (4,))
    jz = np.zeros(xi.shape + (4,))
    jx[..., 0] = 1.0
    jx[..., 2] = -xi * s + zeta * c
    jx[..., 3] = phi * c + psi * s
    jz[..., 1] = 1.0
    jz[..., 2] = -xi * c - zeta * s
    jz[..., 3] = -phi * s + psi * c
    gx = -beta_rate**2 * (xi * c + zeta * s) + 2 * xt_rate * beta_rate * (-phi * s + psi * c)
    gz = beta_rate**2 * (xi * s - zeta * c) - 2 * xt_rate * beta_rate * (phi * c + psi * s)
    return jx, jz, gx, gz


@dataclass(frozen=True)
class MassPoints:
    """Point masses (platform CoG, tower nodes, RNA) with their body coordinates at a state."""

    mass: np.ndarray
    xi: np.ndarray
    zeta: np.ndarray
    phi: np.ndarray  # d xi / d x_t
    psi: np.ndarray  # d zeta / d x_t


def _top_offset_rates(model: FloatingTurbine, dx: float, dz: float) -> tuple[float, float]:
    """(d xi / d x_t, d zeta / d x_t) of a point at (dx, dz) from the tower top, which turns with
    the top slope phi': (1 + phi' dz, -phi' dx)."""
    return 1.0 + model.tower_top_slope * dz, -model.tower_top_slope * dx


def mass_points(model: FloatingTurbine, tower_deflection: float) -> MassPoints:
    """Platform CoG, the tower nodes and the RNA as point masses at the current tower deflection."""
    phi_t = model.tower_node_phi
    mass = np.concatenate([[model.platform_mass], model.tower_node_mass, [model.rna_mass]])
    rna_phi, rna_psi = _top_offset_rates(model, model.rna_offset_x, model.rna_offset_z)
    phi = np.concatenate([[0.0], phi_t, [rna_phi]])
    psi = np.zeros_like(phi)
    psi[-1] = rna_psi
    xi0 = np.concatenate([[model.platform_cog_x], np.zeros_like(phi_t), [model.rna_offset_x]])
    zeta0 = np.concatenate([[model.platform_cog_z], model.tower_node_z, [model.tower_top_z + model.rna_offset_z]])
    return MassPoints(mass, xi0 + phi * tower_deflection, zeta0 + psi * tower_deflection, phi, psi)


def _rotation_row(model: FloatingTurbine) -> np.ndarray:
    """d(rotation of the RNA)/dq: beta + phi'(top) x_t."""
    return np.array([0.0, 0.0, 1.0, model.tower_top_slope])


def mass_matrix_and_convective(model: FloatingTurbine, q: np.ndarray, qd: np.ndarray, kinematics=None):
    """Mass matrix M(q) (4x4, incl. added mass) and convective forces h(q, q') with
    M q'' + h = Q. ``kinematics``: (points, jx, jz, gx, gz) already evaluated at (q, q')."""
    pts, jx, jz, gx, gz = _kinematics(model, q, qd) if kinematics is None else kinematics
    m = pts.mass
    mass = (jx * m[:, None]).T @ jx + (jz * m[:, None]).T @ jz
    h = jx.T @ (m * gx) + jz.T @ (m * gz)
    mass[2, 2] += model.platform_pitch_inertia
    r = _rotation_row(model)
    mass += model.rna_pitch_inertia * np.outer(r, r)
    mass[:3, :3] += model.added_mass
    return mass, h


def _kinematics(model: FloatingTurbine, q, qd):
    """The mass points at q and their Jacobians and convective accelerations at (q, q')."""
    pts = mass_points(model, q[3])
    return (pts, *_point_kinematics(pts.xi, pts.zeta, pts.phi, pts.psi, q, qd))


@dataclass(frozen=True)
class Hub:
    """Hub position (x, z) [m], velocity (x', z') [m/s], Jacobians dX/dq, dZ/dq, and the shaft
    angle alpha = chi + beta + phi' x_t [rad] (nose up) in the world frame."""

    x: float
    z: float
    velocity_x: float
    velocity_z: float
    jx: np.ndarray
    jz: np.ndarray
    shaft_angle: float

    def inflow(self, wind: float, shaft_tilt: float) -> float:
        """Wind speed argument of the rotor surfaces: the relative inflow along the shaft over
        cos chi (module docstring) [m/s]."""
        a = self.shaft_angle
        return ((wind - self.velocity_x) * math.cos(a) + self.velocity_z * math.sin(a)) / math.cos(shaft_tilt)

    def thrust_forces(self, thrust: float) -> np.ndarray:
        """Generalised forces (4,) of the thrust along the shaft at the hub."""
        return thrust * (math.cos(self.shaft_angle) * self.jx - math.sin(self.shaft_angle) * self.jz)


def hub_kinematics(model: FloatingTurbine, q: np.ndarray, qd: np.ndarray) -> Hub:
    """The hub (:class:`Hub`): at (hub_offset_x, hub_z - top) from the tower top, turning with it."""
    dx, dz = model.hub_offset_x, model.hub_z - model.tower_top_z
    rate_xi, rate_zeta = _top_offset_rates(model, dx, dz)
    xi = dx + rate_xi * q[3]
    zeta = model.hub_z + rate_zeta * q[3]
    c, s = math.cos(q[2]), math.sin(q[2])
    jx = np.array([1.0, 0.0, -xi * s + zeta * c, rate_xi * c + rate_zeta * s])
    jz = np.array([0.0, 1.0, -xi * c - zeta * s, -rate_xi * s + rate_zeta * c])
    angle = model.shaft_tilt + q[2] + model.tower_top_slope * q[3]
    return Hub(q[0] + xi * c + zeta * s, q[1] - xi * s + zeta * c, float(jx @ qd), float(jz @ qd), jx, jz, angle)


def generalised_forces(model: FloatingTurbine, q, qd, rotor_speed, blade_pitch, wind, wave_force, node_water_velocity=None, kinematics=None):
    """Generalised forces Q on q = [x_p, z_p, beta, x_t] and the aerodynamic torque [N m].

    wave_force: (3,) first-order wave forces on surge, heave, pitch; node_water_velocity: water
    velocity along each drag node's direction (None: still water); ``kinematics`` as in
    :func:`mass_matrix_and_convective` (only the points and Jacobians, which depend on q, are used)."""
    g = model.gravity
    pts, jx, jz, _, _ = _kinematics(model, q, np.zeros(4)) if kinematics is None else kinematics
    force = -g * (jz.T @ pts.mass)  # gravity on every point
    # Hydrostatics of the buoyancy (linear about the upright, zero-heave position).
    force[1] += model.buoyancy - model.heave_stiffness * q[1]
    force[2] -= model.pitch_buoyancy_stiffness * math.sin(q[2])
    force[:3] -= model.linear_damping @ qd[:3]
    force[:3] += np.asarray(wave_force, float)
    # Tower elasticity, P-delta softening and structural damping.
    force[3] -= (model.tower_modal_stiffness + model.tower_geometric_stiffness) * q[3] + model.tower_modal_damping * qd[3]
    if model.mooring is not None:
        force[:3] += mooring_loads(q[0], q[1], q[2], model.mooring)
    if model.drag_nodes is not None:
        from .drag import quadratic_drag_forces

        body = model.drag_nodes.jacobian() @ qd[:3]
        water = 0.0 if node_water_velocity is None else node_water_velocity
        force[:3] += quadratic_drag_forces(model.drag_nodes, water - body, model.water_density)
    hub = hub_kinematics(model, q, qd)
    thrust, torque = model.aero_loads(hub.inflow(wind, model.shaft_tilt), rotor_speed, blade_pitch)
    force += hub.thrust_forces(float(thrust))
    return force, float(torque), float(thrust)


def state_derivative(model: FloatingTurbine, x, u, d, node_water_velocity=None) -> np.ndarray:
    """x' = f(x, u, d) of the nonlinear model (the time integrator and the linearisation share it).

    x: (11,) state (STATE_NAMES); u: (2,) [M_g, theta_c]; d: (4,) [v, F_1, F_3, F_5]."""
    x = np.asarray(x, float)
    q, qd = x[:N_Q], x[N_Q : 2 * N_Q]
    rotor_speed, blade_pitch, blade_pitch_rate = x[8], x[9], x[10]
    kinematics = _kinematics(model, q, qd)  # shared: the Jacobians depend on q only
    mass, h = mass_matrix_and_convective(model, q, qd, kinematics)
    force, torque, _ = generalised_forces(model, q, qd, rotor_speed, blade_pitch, d[0], d[1:4], node_water_velocity, kinematics)
    if model.locked_platform:
        qdd = np.zeros(N_Q)
        qdd[3] = (force[3] - h[3]) / mass[3, 3]
    else:
        qdd = np.linalg.solve(mass, force - h)
    rotor_acc = (torque - u[0]) / model.drivetrain_inertia
    w, z = model.actuator_frequency, model.actuator_damping
    pitch_acc = w * w * (u[1] - blade_pitch) - 2 * z * w * blade_pitch_rate
    return np.concatenate([qd, qdd, [rotor_acc, blade_pitch_rate, pitch_acc]])


def tower_base_moment(model: FloatingTurbine, x, u, d, node_water_velocity=None, accelerations=None) -> float:
    """Tower-base fore-aft bending moment [N m] from the equilibrium of everything above the tower
    base (tower nodes, RNA with its rotary inertia, rotor thrust); positive when the tower bends
    downwind. M = sum (Z_i - Z_b)(F_x,i - m a_x,i) - (X_i - X_b)(F_z,i - m a_z,i) - J_RNA alpha.
    ``accelerations``: q'' at this state if already known (from :func:`state_derivative`)."""
    x = np.asarray(x, float)
    q, qd = x[:N_Q], x[N_Q : 2 * N_Q]
    qdd = state_derivative(model, x, u, d, node_water_velocity)[N_Q : 2 * N_Q] if accelerations is None else accelerations
    pts = mass_points(model, q[3])
    above = slice(1, None)  # all but the platform
    jx, jz, gx, gz = _point_kinematics(pts.xi[above], pts.zeta[above], pts.phi[above], pts.psi[above], q, qd)
    ax, az = jx @ qdd + gx, jz @ qdd + gz
    c, s = math.cos(q[2]), math.sin(q[2])
    xb, zb = q[0] + model.tower_base_z * s, q[1] + model.tower_base_z * c
    X = q[0] + pts.xi[above] * c + pts.zeta[above] * s
    Z = q[1] - pts.xi[above] * s + pts.zeta[above] * c
    m = pts.mass[above]
    fx = -m * ax
    fz = -m * (az + model.gravity)
    moment = float(np.sum((Z - zb) * fx - (X - xb) * fz))
    moment -= model.rna_pitch_inertia * float(_rotation_row(model) @ qdd)
    hub = hub_kinematics(model, q, qd)
    thrust, _ = model.aero_loads(hub.inflow(d[0], model.shaft_tilt), x[8], x[9])
    fx_hub, fz_hub = float(thrust) * math.cos(hub.shaft_angle), -float(thrust) * math.sin(hub.shaft_angle)
    moment += (hub.z - zb) * fx_hub - (hub.x - xb) * fz_hub
    return moment
