"""Morison viscous drag on the hull: nodes, KC-dependent heave-plate drag, Borgman linearisation.

Paper Section 3.3: column drag coefficient C_D = 0.4 for all designs and sea states; the heave
plates get a vertical drag force on their lower (keel) face only, with the plate's bottom area
and a drag coefficient that depends on the Keulegan-Carpenter number KC = v T / D (Tao & Dray
2008). The quadratic drag F = 1/2 rho C_D A |u| u is linearised by Borgman's method (Borgman
1965): for a zero-mean Gaussian relative velocity of standard deviation sigma,
F ~ 1/2 rho C_D A sqrt(8/pi) sigma u.

Nodes live in body coordinates (x downwind, z up, origin at still water on the centreline).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .hull import HullGeometry
from .parameters import GRAVITY, WATER_DENSITY
from .validation import InputError, check_range

COLUMN_DRAG_COEFFICIENT = 0.4  # [-] paper Section 3.3

# Solid heave plate, Tao & Dray (2008) Fig. as reproduced in LIFES50+ D4.2 Fig. 11, digitised
# +-0.3 (shared/reference/heave_plate_cd_vs_kc.csv); KC = 2 pi eta0 / D.
HEAVE_PLATE_KC = np.array([0.2, 0.4, 0.6, 0.8, 1.0, 1.2])
HEAVE_PLATE_CD_SOLID = np.array([15.5, 10.2, 8.6, 8.2, 7.0, 6.3])

BORGMAN_FACTOR = math.sqrt(8.0 / math.pi)


def heave_plate_drag_coefficient(kc: float | np.ndarray) -> np.ndarray:
    """Vertical drag coefficient of a solid heave plate for Keulegan-Carpenter number ``kc`` [-].

    Log-log interpolation of the Tao & Dray (2008) data; clipped to the data's ends outside
    KC 0.2-1.2 (no extrapolation of the steep low-KC rise)."""
    kc = np.clip(np.asarray(kc, dtype=float), HEAVE_PLATE_KC[0], HEAVE_PLATE_KC[-1])
    return np.exp(np.interp(np.log(kc), np.log(HEAVE_PLATE_KC), np.log(HEAVE_PLATE_CD_SOLID)))


def keulegan_carpenter(velocity_std: float, mean_period: float, diameter: float) -> float:
    """KC = v T / D with the equivalent amplitude v = sqrt(2) sigma_v [m/s] of a Gaussian velocity,
    its mean zero-crossing period T [s] and the plate diameter D [m].

    The amplitude is an estimate: the paper says only "velocity magnitude", and Tao & Dray's KC is
    that of a sinusoid (2 pi eta_0 / D), whose amplitude sqrt(2) sigma is. The significant
    amplitude 2 sigma would raise KC by sqrt(2) and lower C_D by about 15 % where the data apply;
    below KC = 0.2, where most load cases sit (docs/response.md), C_D is clipped either way."""
    return math.sqrt(2.0) * velocity_std * mean_period / diameter


@dataclass(frozen=True)
class DragNodes:
    """Morison drag nodes of the whole hull (arrays of equal length).

    position: (n, 3) body coordinates [m]; direction: 0 for horizontal (x) drag, 2 for vertical
    (z) drag; area: projected area [m^2]; drag_coefficient: C_D [-] (for KC-dependent nodes the
    value of the current iterate); kc_dependent: bool mask of heave-plate keel nodes;
    diameter: characteristic length D for KC [m]; member: label per node.
    """

    position: np.ndarray
    direction: np.ndarray
    area: np.ndarray
    drag_coefficient: np.ndarray
    kc_dependent: np.ndarray
    diameter: np.ndarray
    member: tuple[str, ...]

    @property
    def count(self) -> int:
        return int(self.area.size)

    def with_drag_coefficients(self, cd: np.ndarray) -> "DragNodes":
        return DragNodes(self.position, self.direction, self.area, np.asarray(cd, float), self.kc_dependent, self.diameter, self.member)

    def jacobian(self) -> np.ndarray:
        """(n, 3) map from platform velocities (surge, heave, pitch rate) to each node's velocity
        along its drag direction, linear about the upright position: horizontal u = x' + z beta',
        vertical w = z' - x beta'."""
        jac = np.zeros((self.count, 3))
        horizontal = self.direction == 0
        jac[horizontal, 0] = 1.0
        jac[horizontal, 2] = self.position[horizontal, 2]
        jac[~horizontal, 1] = 1.0
        jac[~horizontal, 2] = -self.position[~horizontal, 0]
        return jac


PLATE_POINTS = 4  # keel-face nodes per heave plate (see drag_nodes)


def drag_nodes(geometry: HullGeometry, segment_length: float = 2.0, initial_plate_cd: float = 8.0,
               plate_points: int = PLATE_POINTS) -> DragNodes:
    """Drag nodes for the hull: horizontal nodes along each column's submerged part and the
    heave plate's side (C_D = 0.4, area = diameter x segment), and vertical nodes on each heave
    plate's keel face (together the area pi r_hp^2, C_D from KC with D = 2 r_hp, starting at
    ``initial_plate_cd``).

    The keel face is a disc of radius a = r_hp: with ``plate_points`` = 4 its nodes sit at
    radius a / sqrt(2) on the x and y axes through the column centre, a quarter of the area each.
    That keeps the disc's area, first and second moments (int x^2 dA = A a^2 / 4: the plate's own
    lever arm in pitch, which a single node at the centre drops) and the average of the wave's
    phase across it to O((k a)^4) ((1 + cos(ka / sqrt 2)) / 2 = 1 - (ka)^2 / 8 + (ka)^4 / 192 - ..., as
    2 J1(ka) / (ka)); 1 puts one node at the
    column centre (the plate's pitch damping is then that of its area at the column's lever arm
    only, and the wave excitation that of the centre's velocity: at Tp 6-9 s 10-50 % too high for
    r_hp = 17.4 m).

    ``segment_length`` [m] sets the vertical spacing of the horizontal nodes."""
    check_range("segment_length", segment_length, 0.1, 20.0, unit="m")
    if plate_points not in (1, 4):
        raise InputError("plate_points", plate_points, "1 or 4 keel-face nodes per heave plate")
    ring = geometry.heave_plate_radius / math.sqrt(2.0)
    offsets = [(0.0, 0.0)] if plate_points == 1 else [(ring, 0.0), (0.0, ring), (-ring, 0.0), (0.0, -ring)]
    positions, directions, areas, cds, kc_mask, diameters, members = [], [], [], [], [], [], []
    for index, (xc, yc) in enumerate(geometry.column_centres()):
        for cyl in geometry.submerged():
            n = max(1, int(math.ceil(cyl.height / segment_length)))
            dz = cyl.height / n
            for k in range(n):
                z = cyl.z_bottom + (k + 0.5) * dz
                positions.append((xc, yc, z))
                directions.append(0)
                areas.append(2 * cyl.radius * dz)
                cds.append(COLUMN_DRAG_COEFFICIENT)
                kc_mask.append(False)
                diameters.append(2 * cyl.radius)
                members.append(f"column{index}")
        for dx, dy in offsets:
            positions.append((xc + dx, yc + dy, geometry.keel_z))
            directions.append(2)
            areas.append(math.pi * geometry.heave_plate_radius**2 / len(offsets))
            cds.append(initial_plate_cd)
            kc_mask.append(True)
            diameters.append(2 * geometry.heave_plate_radius)
            members.append(f"heave_plate{index}")
    return DragNodes(
        np.array(positions, float),
        np.array(directions, int),
        np.array(areas, float),
        np.array(cds, float),
        np.array(kc_mask, bool),
        np.array(diameters, float),
        tuple(members),
    )


def borgman_coefficients(nodes: DragNodes, velocity_std: np.ndarray, water_density: float = WATER_DENSITY) -> np.ndarray:
    """Linear drag coefficient per node b = 1/2 rho C_D A sqrt(8/pi) sigma_u [N s/m] from the
    standard deviation ``velocity_std`` [m/s] of each node's relative velocity (Borgman 1965)."""
    return 0.5 * water_density * nodes.drag_coefficient * nodes.area * BORGMAN_FACTOR * np.asarray(velocity_std)


def generalised_damping(nodes: DragNodes, coefficients: np.ndarray) -> np.ndarray:
    """3x3 linear damping on (surge, heave, pitch) [N s/m, N s, N m s/rad] from nodal coefficients."""
    jac = nodes.jacobian()
    return jac.T @ (coefficients[:, None] * jac)


def drag_wave_excitation(nodes: DragNodes, coefficients: np.ndarray, water_velocity: np.ndarray) -> np.ndarray:
    """Generalised force (surge, heave, pitch) of the linearised drag b u_w per unit wave amplitude,
    J^T diag(b) u_w, for nodal Borgman coefficients b [N s/m] and the water velocity along each
    node's direction ``water_velocity`` (n_omega, n_nodes) [m/s per m]; shape (n_omega, 3)."""
    return water_velocity @ (np.asarray(coefficients, float)[:, None] * nodes.jacobian())


def quadratic_drag_forces(nodes: DragNodes, relative_velocity: np.ndarray, water_density: float = WATER_DENSITY) -> np.ndarray:
    """Generalised forces (surge, heave, pitch) of F = 1/2 rho C_D A |u| u for nodal relative
    velocities ``relative_velocity`` (n,) [m/s] along each node's direction (water minus body)."""
    f = 0.5 * water_density * nodes.drag_coefficient * nodes.area * np.abs(relative_velocity) * relative_velocity
    return nodes.jacobian().T @ f


def wave_number(omega: np.ndarray, water_depth: float) -> np.ndarray:
    """Wave number k [rad/m] from the linear dispersion relation omega^2 = g k tanh(k h)
    (Newton iterations from the deep-water guess; h = inf gives k = omega^2/g)."""
    omega = np.asarray(omega, dtype=float)
    k = omega**2 / GRAVITY
    if math.isinf(water_depth):
        return k
    k = np.maximum(k, omega / math.sqrt(GRAVITY * water_depth))
    if not np.all(k > 0):  # omega = 0: k = 0 (the Newton step would be 0 / 0)
        positive = k > 0
        out = np.zeros_like(k)
        out[positive] = wave_number(omega[positive], water_depth)
        return out
    for _ in range(50):
        t = np.tanh(k * water_depth)
        f = GRAVITY * k * t - omega**2
        df = GRAVITY * (t + k * water_depth * (1 - t**2))
        step = f / df
        k = k - step
        if np.all(np.abs(step) < 1e-12 * np.maximum(k, 1e-12)):
            break
    return k


def wave_particle_velocity(nodes: DragNodes, omega: np.ndarray, water_depth: float) -> np.ndarray:
    """Complex water velocity along each node's drag direction per unit wave amplitude,
    (n_omega, n_nodes) [m/s per m], Airy theory, waves travelling along +x, Laplace convention
    eta = Re(a exp(i(omega t - k x))).

    u = omega a cosh(k(z+h))/sinh(kh) e^{-ikx}, w = i omega a sinh(k(z+h))/sinh(kh) e^{-ikx};
    deep water (h = inf) uses e^{kz}. At omega = 0 the limits are taken: finite depth
    u = a sqrt(g/h) (the shallow-water long wave), w = 0; deep water u = w = 0."""
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    k = wave_number(omega, water_depth)[:, None]
    x = nodes.position[None, :, 0]
    z = nodes.position[None, :, 2]
    phase = np.exp(-1j * k * x)
    if math.isinf(water_depth):
        horizontal = np.exp(k * z)
        vertical = horizontal
    else:
        # cosh(k(z+h))/sinh(kh) and sinh(k(z+h))/sinh(kh) in a form that cannot overflow.
        decay = np.exp(-2 * k * water_depth)
        still = k == 0  # omega = 0, where the ratios below are 0 / 0
        with np.errstate(invalid="ignore", divide="ignore"):
            horizontal = (np.exp(k * z) + np.exp(-k * (z + 2 * water_depth))) / (1 - decay)
            vertical = (np.exp(k * z) - np.exp(-k * (z + 2 * water_depth))) / (1 - decay)
        # At k = 0 the limits of omega times these ratios (omega = k sqrt(gh) there) are
        # sqrt(g/h) and 0: set below, after the product with omega = 0.
        horizontal = np.where(still, 0.0, horizontal)
        vertical = np.where(still, 0.0, vertical)
    w = omega[:, None]
    velocity = np.where(nodes.direction[None, :] == 0, w * horizontal * phase, 1j * w * vertical * phase)
    if not math.isinf(water_depth):
        horizontal_long_wave = (k == 0) & (nodes.direction[None, :] == 0)
        velocity = np.where(horizontal_long_wave, math.sqrt(GRAVITY / water_depth), velocity)
    return velocity
