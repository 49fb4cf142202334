"""Tower first fore-aft bending mode (clamped base, rotor-nacelle assembly on top).

Finite-element Euler-Bernoulli beam: two-node Hermite-cubic elements (deflection u and slope
u' per node), consistent mass and stiffness matrices integrated with 4-point Gauss quadrature
on the section properties (mass per length mu(z), bending stiffness EI(z)) interpolated linearly
within each tower can. The RNA is a rigid body at the tower top: mass m and, about the tower-top
node, first moment m z_c (z_c = RNA centre of mass above the top) and pitch inertia J_top:

    M_top = [[m, m z_c], [m z_c, J_top]]   on (u_top, u'_top).

Gravity: the axial compression N(z) = g (m_RNA + int_z^L mu dz) gives the geometric
(softening) stiffness K_G = -int N phi' phi'^T dz, plus the RNA's overturning term
-m g z_c u'_top^2 at the top. The mode is the lowest eigenvector of (K_E + K_G) x = w^2 M x
(clamped base); phi is normalised to 1 at the top. Generalised quantities (phi^T M phi, ...)
follow from the same matrices, so they are consistent with the eigenvalue.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .parameters import GRAVITY
from .turbine import DTU10MW, TowerSections, dtu10mw_onshore_tower
from .validation import check_range

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)

# Floating tower (see docs/turbine.md): onshore DTU tower stations mapped onto 105.63 m,
# outer diameter x 1.6 at the base varying linearly to x 1.15 at the top, wall thickness x 1.05:
# clamped first fore-aft 0.50 Hz with the RNA (clear of 3P 0.30-0.48 Hz), 853 t, CoG 40.8 m.
FLOATING_TOWER_LENGTH = 105.63  # [m] base 10.0 m above still water, top 115.63 m (hub 119 m)
FLOATING_DIAMETER_FACTOR_BASE = 1.6
FLOATING_DIAMETER_FACTOR_TOP = 1.15
FLOATING_WALL_FACTOR = 1.05


@dataclass(frozen=True, eq=False)
class TowerMode:
    """First fore-aft mode of a clamped tower with the RNA on top (SI units).

    heights above the tower base (FE nodes) [m]; phi: mode shape, 1 at the top [-]; slope:
    dphi/dz [1/m]; mass_per_length mu [kg/m] and bending_stiffness EI [N m^2] at the nodes (at
    a can joint, where mu jumps, the value of the can above); node_mass: the elements' masses
    lumped to the nodes [kg], each element's split so that its mass and first moment are kept
    (sum = tower_mass exactly; mass-weighted height = tower_cog_height to 0.1 mm, the 1 mm steps
    between cans shifting the node heights);
    generalized_mass = int mu phi^2 dz + RNA terms [kg]; elastic_stiffness = int EI phi''^2 dz
    [N/m]; gravity_stiffness = -int N phi'^2 dz - m_RNA g z_c phi'_top^2 [N/m] (negative);
    surge_coupling = int mu phi dz + m_RNA (phi_top + z_c phi'_top) [kg]; pitch_coupling =
    int mu phi z dz + m_RNA (L + z_c)(phi_top + z_c phi'_top) + J_cg phi'_top [kg m], the RNA as
    the same rigid body (CoG z_c above the top, J_cg = J_top - m_RNA z_c^2) as in
    generalized_mass; tower_mass [kg]; tower_cog_height above
    the base [m]; tower_pitch_inertia: int mu (z - z_cog)^2 dz, the tower's own pitch inertia
    about its centre of mass [kg m^2]; frequency: clamped natural frequency with gravity [Hz];
    frequency_no_gravity [Hz].
    """

    heights: np.ndarray
    phi: np.ndarray
    slope: np.ndarray
    mass_per_length: np.ndarray
    bending_stiffness: np.ndarray
    node_mass: np.ndarray
    generalized_mass: float
    elastic_stiffness: float
    gravity_stiffness: float
    surge_coupling: float
    pitch_coupling: float
    tower_mass: float
    tower_cog_height: float
    tower_pitch_inertia: float
    rna_mass: float
    frequency: float
    frequency_no_gravity: float

    @property
    def length(self) -> float:
        return float(self.heights[-1])


def _lumped_node_masses(elems) -> np.ndarray:
    """Node masses [kg] of elements (z_a, z_b, mu_a, mu_b, ...) with mu linear along each: an
    element's h (2 mu_a + mu_b) / 6 to its lower node and h (mu_a + 2 mu_b) / 6 to its upper one,
    which keeps its mass h (mu_a + mu_b) / 2 and its first moment. (Sampling mu at the nodes
    instead loses the lower can's end value at every can joint: 0.7 % of the floating tower.)"""
    nodes = np.zeros(len(elems) + 1)
    for i, (za, zb, ma, mb, *_rest) in enumerate(elems):
        h = zb - za
        nodes[i] += h * (2 * ma + mb) / 6
        nodes[i + 1] += h * (ma + 2 * mb) / 6
    return nodes


def _hermite(xi: np.ndarray, h: float):
    """Hermite shape functions N and their first/second z-derivatives at xi in [0, 1]."""
    n = np.stack([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, h * (-(xi**2) + xi**3)])
    d1 = np.stack([(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h, -2 * xi + 3 * xi**2])
    d2 = np.stack([(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h])
    return n, d1, d2


def _segments(sections: TowerSections, per_segment: int):
    """Element end heights and end values (mu, EI) with properties linear inside each can."""
    z, mu, ei = sections.height, sections.mass_per_length, sections.bending_stiffness
    elems = []
    for k in range(z.size - 1):
        if z[k + 1] - z[k] < 0.01:  # a 1 mm step between cans: property jump, no element
            continue
        for j in range(per_segment):
            a, b = j / per_segment, (j + 1) / per_segment
            elems.append((z[k] + a * (z[k + 1] - z[k]), z[k] + b * (z[k + 1] - z[k]),
                          mu[k] + a * (mu[k + 1] - mu[k]), mu[k] + b * (mu[k + 1] - mu[k]),
                          ei[k] + a * (ei[k + 1] - ei[k]), ei[k] + b * (ei[k + 1] - ei[k])))
    return elems


def tower_mode(
    sections: TowerSections,
    rna_mass: float,
    rna_cog_above_top: float,
    rna_inertia_top: float,
    gravity: float = GRAVITY,
    per_segment: int = 4,
) -> TowerMode:
    """First fore-aft mode of the clamped tower ``sections`` with the RNA on top.

    Parameters
    ----------
    rna_mass : m_RNA [kg]; rna_cog_above_top : z_c [m]; rna_inertia_top : pitch inertia of the
    RNA about the tower top J_top [kg m^2]; per_segment : FE elements per tower can.
    """
    check_range("rna_mass", rna_mass, 0.0, unit="kg")
    check_range("rna_inertia_top", rna_inertia_top, 0.0, unit="kg m^2")
    check_range("per_segment", per_segment, 1, 100)
    elems = _segments(sections, int(per_segment))
    z0 = sections.height[0]
    nodes = np.array([e[0] for e in elems] + [elems[-1][1]]) - z0
    n_dof = 2 * nodes.size
    M = np.zeros((n_dof, n_dof))
    KE = np.zeros_like(M)
    KG = np.zeros_like(M)
    s_vec = np.zeros(n_dof)  # int mu N dz
    p_vec = np.zeros(n_dof)  # int mu N z dz
    tower_mass = sum(0.5 * (e[2] + e[3]) * (e[1] - e[0]) for e in elems)
    above = rna_mass + tower_mass  # mass above the current element's base
    xi = 0.5 * (_GAUSS_X + 1)
    w = 0.5 * _GAUSS_W
    moment = second_moment = 0.0
    for i, (za, zb, ma, mb, ea, eb) in enumerate(elems):
        h = zb - za
        n, d1, d2 = _hermite(xi, h)
        mu = ma + (mb - ma) * xi
        ei = ea + (eb - ea) * xi
        m_el = h * (ma + mb) / 2
        # compression at xi: weight of everything above that point
        below_in_el = h * (ma * xi + 0.5 * (mb - ma) * xi**2)
        axial = gravity * (above - below_in_el)
        idx = slice(2 * i, 2 * i + 4)
        M[idx, idx] += (n * (w * mu * h)) @ n.T
        KE[idx, idx] += (d2 * (w * ei * h)) @ d2.T
        KG[idx, idx] -= (d1 * (w * axial * h)) @ d1.T
        s_vec[idx] += n @ (w * mu * h)
        p_vec[idx] += n @ (w * mu * h * (za - z0 + xi * h))
        moment += float(np.sum(w * mu * h * (za - z0 + xi * h)))
        second_moment += float(np.sum(w * mu * h * (za - z0 + xi * h) ** 2))
        above -= m_el
    top = slice(n_dof - 2, n_dof)
    M[top, top] += np.array([[rna_mass, rna_mass * rna_cog_above_top], [rna_mass * rna_cog_above_top, rna_inertia_top]])
    KG[n_dof - 1, n_dof - 1] -= rna_mass * gravity * rna_cog_above_top
    free = slice(2, n_dof)  # clamped base: u = u' = 0 at node 0
    freq = []
    vecs = []
    for K in (KE + KG, KE):
        vals, vec = eigh(K[free, free], M[free, free], subset_by_index=[0, 0])
        freq.append(math.sqrt(vals[0]) / (2 * math.pi))
        vecs.append(vec[:, 0])
    x = np.concatenate([[0.0, 0.0], vecs[0]])
    x /= x[-2]
    length = float(nodes[-1])
    rna_cog_displacement = x[-2] + rna_cog_above_top * x[-1]  # the RNA turns with the top slope
    return TowerMode(
        heights=nodes,
        phi=x[0::2],
        slope=x[1::2],
        mass_per_length=np.array([e[2] for e in elems] + [elems[-1][3]]),
        bending_stiffness=np.array([e[4] for e in elems] + [elems[-1][5]]),
        node_mass=_lumped_node_masses(elems),
        generalized_mass=float(x @ M @ x),
        elastic_stiffness=float(x @ KE @ x),
        gravity_stiffness=float(x @ KG @ x),
        surge_coupling=float(s_vec @ x + rna_mass * rna_cog_displacement),
        pitch_coupling=float(p_vec @ x + rna_mass * (length + rna_cog_above_top) * rna_cog_displacement
                             + (rna_inertia_top - rna_mass * rna_cog_above_top**2) * x[-1]),
        tower_mass=float(tower_mass),
        tower_cog_height=moment / tower_mass,
        tower_pitch_inertia=second_moment - moment**2 / tower_mass,
        rna_mass=float(rna_mass),
        frequency=freq[0],
        frequency_no_gravity=freq[1],
    )


def scaled_sections(
    sections: TowerSections, length: float, diameter_factor_base: float, diameter_factor_top: float, wall_factor: float
) -> TowerSections:
    """Tower sections mapped linearly onto ``length`` [m] with scaled diameter and wall.

    The diameter factor varies linearly with height from ``diameter_factor_base`` to
    ``diameter_factor_top``; the wall-thickness factor is uniform. Thin-walled tube:
    mu ~ D t and EI ~ D^3 t, so mu' = mu f_D(z) f_t and EI' = EI f_D(z)^3 f_t.
    """
    check_range("length", length, 10.0, 200.0, unit="m")
    check_range("diameter_factor_base", diameter_factor_base, 0.5, 3.0)
    check_range("diameter_factor_top", diameter_factor_top, 0.5, 3.0)
    check_range("wall_factor", wall_factor, 0.2, 5.0)
    z = sections.height - sections.height[0]
    f_d = diameter_factor_base + (diameter_factor_top - diameter_factor_base) * z / z[-1]
    return TowerSections(
        z * length / z[-1],
        sections.mass_per_length * f_d * wall_factor,
        sections.bending_stiffness * f_d**3 * wall_factor,
        sections.diameter * f_d,
        sections.wall_thickness * wall_factor,
    )


def floating_tower_sections(
    diameter_factor_base: float = FLOATING_DIAMETER_FACTOR_BASE,
    diameter_factor_top: float = FLOATING_DIAMETER_FACTOR_TOP,
    wall_factor: float = FLOATING_WALL_FACTOR,
) -> TowerSections:
    """The floating tower: the onshore DTU tower on 105.63 m, diameter and wall scaled."""
    return scaled_sections(
        dtu10mw_onshore_tower(), FLOATING_TOWER_LENGTH, diameter_factor_base, diameter_factor_top, wall_factor
    )


def _rna_args(turbine: DTU10MW):
    return turbine.rna_mass, turbine.rna_cog_above_tower_top, turbine.rna_pitch_inertia_tower_top


def onshore_tower_mode(turbine: DTU10MW = DTU10MW()) -> TowerMode:
    """First fore-aft mode of the onshore DTU 10 MW tower (115.63 m, clamped) with the RNA."""
    return tower_mode(dtu10mw_onshore_tower(), *_rna_args(turbine))


def floating_tower_mode(turbine: DTU10MW = DTU10MW(), **factors) -> TowerMode:
    """First fore-aft mode of the floating tower (clamped at its base) with the RNA."""
    return tower_mode(floating_tower_sections(**factors), *_rna_args(turbine))
