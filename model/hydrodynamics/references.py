"""Independent analytic references for the panel model (linear water waves, time factor e^{-i w t}).

Unit wave amplitude throughout; forces per metre of wave amplitude, drift per m^2.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import special
from scipy.optimize import brentq

from ..validation import InputError, check_range


def wavenumber(omega: float, water_depth: float, g: float = 9.81) -> float:
    """Root k of the dispersion relation w^2 = g k tanh(k h) [rad/m] (h = inf: k = w^2/g)."""
    omega = check_range("omega", omega, 0.0, None, low_inclusive=False, unit="rad/s")
    k0 = omega**2 / g
    if math.isinf(water_depth):
        return k0
    h = check_range("water_depth", water_depth, 0.0, None, low_inclusive=False, unit="m")
    if k0 * h > 20.0:
        return k0
    return brentq(lambda k: g * k * math.tanh(k * h) - omega**2, k0, max(k0 / math.tanh(k0 * h), k0) * 1.5 + 1e-12, xtol=1e-14)


def _depth_factor(k: float, water_depth: float) -> float:
    """1 + 2kh / sinh(2kh) = 2 c_g / c [-] (1 in deep water)."""
    kh = k * water_depth
    return 1.0 if (math.isinf(water_depth) or kh > 20.0) else 1.0 + 2.0 * kh / math.sinh(2.0 * kh)


def group_velocity(omega: float, water_depth: float, g: float = 9.81) -> float:
    """c_g = (w / 2k)(1 + 2kh / sinh 2kh) [m/s]."""
    k = wavenumber(omega, water_depth, g)
    return 0.5 * omega / k * _depth_factor(k, water_depth)


def maccamy_fuchs_surge(omega: float, radius: float, water_depth: float, rho: float = 1025.0, g: float = 9.81) -> float:
    """|X1| of a bottom-mounted vertical cylinder [N/m] (MacCamy & Fuchs 1954):
    |F| = 4 rho g tanh(kh) / (k^2 |H1^(1)'(ka)|)."""
    k = wavenumber(omega, water_depth, g)
    ka = k * radius
    dh1 = special.h1vp(1, ka)
    return 4.0 * rho * g * math.tanh(k * water_depth) / (k**2 * abs(dh1))


def cylinder_scattering_coefficients(ka: float, m_max: int | None = None) -> np.ndarray:
    """c_m = -J_m'(ka) / H_m^(1)'(ka), m = 0..m_max: scattered wave of a bottom-mounted cylinder
    phi_s = -i g/w Z(z) sum eps_m i^m c_m H_m(kr) cos(m theta)."""
    m_max = int(ka + 12 + 2 * ka**(1 / 3)) if m_max is None else m_max
    m = np.arange(m_max + 1)
    return -special.jvp(m, ka) / special.h1vp(m, ka)


def cylinder_mean_drift(omega: float, radius: float, water_depth: float, rho: float = 1025.0, g: float = 9.81) -> float:
    """Mean surge drift force on a bottom-mounted vertical cylinder [N/m^2] from the exact
    (MacCamy-Fuchs) scattered wave and Maruo's far-field momentum balance:

    F = rho g / (2 pi k) (1 + 2kh / sinh 2kh) int_0^2pi (1 - cos th) |sum_m eps_m c_m cos m th|^2 dth

    i.e. momentum flux = energy flux / phase speed of the scattered wave. Limits: short waves
    2/3 rho g a (1 + 2kh/sinh 2kh) (reflection from a circular wall; Longuet-Higgins' wall set-up
    factor in finite depth). Does not use any panel result.
    """
    k = wavenumber(omega, water_depth, g)
    c = cylinder_scattering_coefficients(k * radius)
    eps = np.where(np.arange(c.size) == 0, 1.0, 2.0)
    theta = np.linspace(0.0, 2.0 * np.pi, 2048, endpoint=False)
    amp = (eps[:, None] * c[:, None] * np.cos(np.outer(np.arange(c.size), theta))).sum(axis=0)
    integral = np.mean((1.0 - np.cos(theta)) * np.abs(amp) ** 2) * 2.0 * np.pi
    return rho * g / (2.0 * np.pi * k) * _depth_factor(k, water_depth) * integral


def haskind_damping_axisymmetric(omega: float, excitation: complex, dof: str, water_depth: float,
                                 rho: float = 1025.0, g: float = 9.81) -> float:
    """Radiation damping of an axisymmetric body from its excitation (Haskind-Newman relation
    B_jj = k / (8 pi rho g c_g) int_0^2pi |X_j(beta)|^2 dbeta, Newman 1962) [SI].

    Heave (X independent of beta): B33 = k |X3|^2 / (4 rho g c_g); surge/pitch (X ~ cos beta):
    B = k |X|^2 / (8 rho g c_g).
    """
    k = wavenumber(omega, water_depth, g)
    cg = group_velocity(omega, water_depth, g)
    factor = {"Heave": 2.0 * np.pi, "Surge": np.pi, "Pitch": np.pi, "Sway": np.pi, "Roll": np.pi}[dof]
    return k / (8.0 * np.pi * rho * g * cg) * factor * abs(excitation) ** 2


class CylinderRadiation(NamedTuple):
    """Radiation coefficients of one rigid-body mode from the eigenfunction solution [SI]:
    added mass, damping from the pressure on the body, and damping from the energy flux of the
    outgoing wave. The two dampings are equal for any number of modes (an identity of the
    method), so their agreement checks the force weights, the particular solutions and the Hankel
    factors, not the mode overlaps."""

    added_mass: float
    damping: float
    far_field_damping: float


def _open_water_modes(omega: float, water_depth: float, n_modes: int, g: float):
    """Depth eigenfunctions of the open-water region, normalised so that int_0^h Z_m^2 ds = 1
    (s = z + h): Z_0 = cosh(k_0 s) / sqrt(N_0) with w^2 = g k_0 tanh(k_0 h) (the propagating wave),
    Z_m = cos(k_m s) / sqrt(N_m) with w^2 = -g k_m tan(k_m h), m = 1..n_modes-1 (evanescent).
    Returns k_0, the k_m and the norms sqrt(N_0), sqrt(N_m)."""
    h = water_depth
    k0 = wavenumber(omega, h, g)
    if k0 * h > 300.0:
        raise InputError("water_depth", water_depth, f"k h <= 300 at omega = {omega} rad/s (k h = {k0 * h:.0f}; "
                         "a shallower depth is deep water long before)")
    nu_h = omega**2 / g * h
    km = np.array([brentq(lambda x: x * math.tan(x) + nu_h, (j - 0.5) * math.pi + 1e-12, j * math.pi - 1e-12,
                          xtol=1e-15) for j in range(1, n_modes)]) / h
    norm0 = math.sqrt(h / 2.0 * (1.0 + math.sinh(2.0 * k0 * h) / (2.0 * k0 * h)))
    norm_m = np.sqrt(h / 2.0 * (1.0 + np.sin(2.0 * km * h) / (2.0 * km * h)))
    return k0, km, norm0, norm_m


def _mode_overlaps(k0, km, norm0, norm_m, lam, gap):
    """G[m, n] = int_0^gap Z_m(s) cos(lam_n s) ds for the gap modes cos(n pi s / gap) under the body."""
    sign = np.cos(lam * gap)  # (-1)^n
    overlap = np.empty((km.size + 1, lam.size))
    overlap[0] = k0 * math.sinh(k0 * gap) * sign / ((k0**2 + lam**2) * norm0)
    k, lm = km[:, None], lam[None, :]
    overlap[1:] = 0.5 * gap * (np.sinc((k - lm) * gap / math.pi) + np.sinc((k + lm) * gap / math.pi)) / norm_m[:, None]
    return overlap


def _check_truncated_cylinder(omega, radius, draft, water_depth, n_modes):
    check_range("omega", omega, 0.0, None, low_inclusive=False, unit="rad/s")
    check_range("radius", radius, 0.0, None, low_inclusive=False, unit="m")
    check_range("water_depth", water_depth, 0.0, None, low_inclusive=False, high_inclusive=False, unit="m")
    check_range("draft", draft, 0.0, water_depth, low_inclusive=False, high_inclusive=False, unit="m")
    if int(n_modes) != n_modes or n_modes < 2:
        raise InputError("n_modes", n_modes, "an integer of at least 2")


def _two_region_setup(omega, radius, draft, water_depth, n_modes, g):
    """Shared by the plain cylinder's heave and surge: open-water modes, gap wavenumbers and overlaps."""
    _check_truncated_cylinder(omega, radius, draft, water_depth, n_modes)
    n = int(n_modes)
    gap = water_depth - draft
    k0, km, norm0, norm_m = _open_water_modes(omega, water_depth, n, g)
    lam = np.arange(n) * math.pi / gap
    return n, gap, k0, km, norm0, norm_m, lam, _mode_overlaps(k0, km, norm0, norm_m, lam, gap)


def _solve_two_regions(gap_norm, overlap, interior_slope, exterior_slope, rhs_gap, rhs_open):
    """Potential continuity on the gap modes, radial velocity on the open-water modes; returns the
    gap and open-water coefficients."""
    n = gap_norm.size
    system = np.zeros((2 * n, 2 * n), complex)
    system[:n, :n] = np.diag(gap_norm)
    system[:n, n:] = -overlap.T
    system[n:, :n] = -overlap * interior_slope[None, :]
    system[n:, n:] = np.diag(exterior_slope)
    solution = np.linalg.solve(system, np.concatenate((rhs_gap, rhs_open)).astype(complex))
    return solution[:n], solution[n:]


def truncated_cylinder_heave_radiation(omega: float, radius: float, draft: float, water_depth: float,
                                       rho: float = 1025.0, g: float = 9.81, n_modes: int = 400) -> CylinderRadiation:
    """Heave added mass [kg] and damping [N s/m] of a floating truncated vertical cylinder (flat
    bottom) in water of finite depth, by matched eigenfunction expansions (Yeung 1981, "Added mass
    and damping of a vertical cylinder in finite-depth waters", Appl. Ocean Res. 3(3)).

    Under the body (r < a, gap b = h - T) the potential is the particular solution
    ((z + h)^2 - r^2 / 2) / (2 b) plus sum_n C_n I0(lam_n r) / I0(lam_n a) cos(lam_n (z + h)),
    lam_n = n pi / b; outside, sum_m D_m R_m(r) / R_m(a) Z_m(z) with R_0 = H0^(1)(k_0 r) and
    R_m = K0(k_m r). Continuity of the potential is projected on the gap modes and of the radial
    velocity (zero on the wall) on the Z_m; ``n_modes`` of each. The pressure on the bottom gives
    A33 and B33. The added mass converges like n_modes^-1.3 (0.04 % from 200 to 400 modes at
    a = 5 m, T = 10 m, h = 30 m)."""
    a = radius
    n, gap, k0, km, norm0, norm_m, lam, overlap = _two_region_setup(omega, radius, draft, water_depth, n_modes, g)
    sign = np.cos(lam * gap)
    first = np.arange(n) == 0
    lam_safe = np.where(first, 1.0, lam)
    # projections of the particular solution at r = a on the gap modes, and of its radial velocity on Z_m
    particular = np.where(first, gap**2 / 6.0 - a**2 / 4.0, sign / lam_safe**2)
    particular_velocity = -a / (2.0 * gap) * overlap[:, 0]
    gap_norm = np.where(first, gap, gap / 2.0)
    x = lam_safe * a
    bessel_ratio = np.where(first, 0.0, special.ive(1, x) / special.ive(0, x))  # I1/I0
    interior_slope = lam * bessel_ratio  # d/dr of I0(lam r)/I0(lam a) at a
    exterior_slope = np.concatenate((
        [-k0 * special.hankel1(1, k0 * a) / special.hankel1(0, k0 * a)],
        -km * special.kve(1, km * a) / special.kve(0, km * a)))
    gap_coeff, open_coeff = _solve_two_regions(gap_norm, overlap, interior_slope, exterior_slope,
                                               -particular, particular_velocity)
    # int_0^a phi(r, -T) 2 pi r dr
    weights = np.where(first, math.pi * a**2, sign * 2.0 * math.pi * a * bessel_ratio / lam_safe)
    integral = math.pi / gap * (gap**2 * a**2 / 2.0 - a**4 / 8.0) + np.dot(gap_coeff, weights)
    far_field = 4.0 * rho * omega * abs(open_coeff[0]) ** 2 / abs(special.hankel1(0, k0 * a)) ** 2
    return CylinderRadiation(rho * integral.real, rho * omega * integral.imag, far_field)


def truncated_cylinder_surge_radiation(omega: float, radius: float, draft: float, water_depth: float,
                                       rho: float = 1025.0, g: float = 9.81, n_modes: int = 400) -> CylinderRadiation:
    """Surge added mass [kg] and damping [N s/m] of a floating truncated vertical cylinder in water
    of finite depth, by matched eigenfunction expansions (the cos(theta) mode of Yeung 1981's
    method, as in Sabuncu & Calisal 1981).

    Under the body sum_n C_n I1(lam_n r) / I1(lam_n a) cos(lam_n (z + h)) (the n = 0 term r / a);
    outside sum_m D_m R_m(r) / R_m(a) Z_m(z) with R_0 = H1^(1)(k_0 r), R_m = K1(k_m r); the radial
    velocity at r = a is 1 on the wall and that of the gap region below it. A11 and B11 from the
    pressure on the wall."""
    a, h = radius, water_depth
    n, gap, k0, km, norm0, norm_m, lam, overlap = _two_region_setup(omega, radius, draft, water_depth, n_modes, g)
    first = np.arange(n) == 0
    x = np.where(first, 1.0, lam * a)
    interior_slope = np.where(first, 1.0 / a, lam * (special.ive(0, x) / special.ive(1, x) - 1.0 / x))
    x0, xm = k0 * a, km * a
    exterior_slope = np.concatenate(([k0 * special.h1vp(1, x0) / special.hankel1(1, x0)],
                                     km * (-special.kve(0, xm) / special.kve(1, xm) - 1.0 / xm)))
    # int_gap^h Z_m ds: the wall's unit radial velocity projected on the open-water modes
    wall = np.concatenate(([(math.sinh(k0 * h) - math.sinh(k0 * gap)) / (k0 * norm0)],
                           (np.sin(km * h) - np.sin(km * gap)) / (km * norm_m)))
    gap_norm = np.where(first, gap, gap / 2.0)
    _, open_coeff = _solve_two_regions(gap_norm, overlap, interior_slope, exterior_slope, np.zeros(n), wall)
    integral = np.dot(open_coeff, wall)  # int over the wall of the potential's cos(theta) amplitude
    far_field = 2.0 * rho * omega * abs(open_coeff[0]) ** 2 / abs(special.hankel1(1, k0 * a)) ** 2
    return CylinderRadiation(-rho * math.pi * a * integral.real, -rho * omega * math.pi * a * integral.imag, far_field)


def haskind_excitation_axisymmetric(omega: float, damping: float, dof: str, water_depth: float,
                                    rho: float = 1025.0, g: float = 9.81) -> float:
    """|X_j| [N/m] of an axisymmetric body from its radiation damping, the inverse of
    :func:`haskind_damping_axisymmetric` (heave: |X3| = sqrt(4 rho g c_g B33 / k); surge, pitch:
    |X| = sqrt(8 rho g c_g B / k) at heading 0)."""
    unit = haskind_damping_axisymmetric(omega, 1.0, dof, water_depth, rho, g)
    return math.sqrt(damping / unit)


@functools.lru_cache(maxsize=8)
def _legendre_nodes(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1], kept: numpy's leggauss solves an n x n
    eigenproblem (3.4 s at the 3600 points of 200 modes), and every solve asks for the same n."""
    x, w = np.polynomial.legendre.leggauss(n)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _gauss_legendre(start: float, end: float, n: int):
    x, w = _legendre_nodes(int(n))
    return 0.5 * (end - start) * x + 0.5 * (end + start), 0.5 * (end - start) * w


def _depth_modes(omega: float, depth: float, n_modes: int, g: float):
    """The open-water depth eigenfunctions of a layer as a function Z(s) -> (n_modes, len(s))."""
    k0, km, norm0, norm_m = _open_water_modes(omega, depth, n_modes, g)

    def modes(s):
        out = np.empty((n_modes, s.size))
        out[0] = np.cosh(k0 * s) / norm0
        out[1:] = np.cos(km[:, None] * s[None, :]) / norm_m[:, None]
        return out

    return k0, km, modes


@dataclass(frozen=True)
class _SteppedRegions:
    """What the heave and surge solutions of the column on its plate share: the three regions'
    modes and their overlaps at r = c (s = z + h), and the assembly of the matching equations."""

    a: float
    c: float
    gap: float  # h - T, under the body
    layer: float  # T - h_p, above the plate
    k0: float
    km: np.ndarray
    q0: float
    qm: np.ndarray
    lam: np.ndarray  # gap wavenumbers n pi / gap
    layer_modes: object  # Z_j(u), u from the plate's top
    overlap_gap: np.ndarray  # (n3, n1) int_gap Z_m cos(lam_n s)
    overlap_layer: np.ndarray  # (n3, n2) int_layer Z_m Z_j
    s_gap: np.ndarray
    w_gap: np.ndarray
    gap_cos: np.ndarray  # (n_quad, n1) cos(lam_n s) at the gap's quadrature points
    s_layer: np.ndarray
    w_layer: np.ndarray
    open_on_gap: np.ndarray
    layer_on_layer: np.ndarray
    rim: np.ndarray  # int over the plate's rim of Z_m

    @classmethod
    def build(cls, omega, column_radius, plate_radius, draft, plate_height, water_depth, g, n_modes):
        a, c, t, hp, h = column_radius, plate_radius, draft, plate_height, water_depth
        check_range("column_radius", a, 0.0, None, low_inclusive=False, unit="m")
        check_range("plate_radius", c, a, None, low_inclusive=False, unit="m (larger than the column radius)")
        _check_truncated_cylinder(omega, c, t, h, n_modes)
        check_range("plate_height", hp, 0.0, t, low_inclusive=False, high_inclusive=False, unit="m (below the draft)")
        n = int(n_modes)
        gap, layer = h - t, t - hp
        plate_top = gap + hp
        k0, km, open_modes = _depth_modes(omega, h, 2 * n, g)
        q0, qm, layer_modes = _depth_modes(omega, layer, n, g)
        lam = np.arange(n) * math.pi / gap
        n_quad = max(1000, 18 * n)
        s_gap, w_gap = _gauss_legendre(0.0, gap, n_quad)
        s_lay, w_lay = _gauss_legendre(plate_top, h, n_quad)
        s_rim, w_rim = _gauss_legendre(gap, plate_top, max(200, 8 * n))
        open_on_gap = open_modes(s_gap)
        layer_on_layer = layer_modes(s_lay - plate_top)
        gap_cos = np.cos(np.outer(s_gap, lam))
        return cls(a, c, gap, layer, k0, km, q0, qm, lam, layer_modes,
                   (open_on_gap * w_gap) @ gap_cos,
                   (open_modes(s_lay) * w_lay) @ layer_on_layer.T,
                   s_gap, w_gap, gap_cos, s_lay, w_lay, open_on_gap, layer_on_layer, open_modes(s_rim) @ w_rim)

    @property
    def gap_norm(self) -> np.ndarray:
        return np.where(self.lam == 0, self.gap, self.gap / 2.0)

    def solve(self, gap_slope, layer_slope, open_slope, rhs_gap, rhs_layer, rhs_open):
        """Continuity of the potential on the gap's and the layer's modes, of the radial velocity on
        the open-water modes (the layer's modes are orthonormal, as the open-water ones).
        Returns the gap, layer and open-water coefficients."""
        n1, n2 = self.lam.size, self.qm.size + 1
        n = n1 + n2 + self.km.size + 1
        system = np.zeros((n, n), complex)
        system[:n1, :n1] = np.diag(self.gap_norm)
        system[:n1, n1 + n2:] = -self.overlap_gap.T
        system[n1:n1 + n2, n1:n1 + n2] = np.eye(n2)
        system[n1:n1 + n2, n1 + n2:] = -self.overlap_layer.T
        system[n1 + n2:, :n1] = -self.overlap_gap * gap_slope[None, :]
        system[n1 + n2:, n1:n1 + n2] = -self.overlap_layer * layer_slope[None, :]
        system[n1 + n2:, n1 + n2:] = np.diag(open_slope)
        solution = np.linalg.solve(system, np.concatenate((rhs_gap, rhs_layer, rhs_open)).astype(complex))
        return solution[:n1], solution[n1:n1 + n2], solution[n1 + n2:]


def stepped_cylinder_heave_radiation(omega: float, column_radius: float, plate_radius: float, draft: float,
                                     plate_height: float, water_depth: float, rho: float = 1025.0, g: float = 9.81,
                                     n_modes: int = 200) -> CylinderRadiation:
    """Heave added mass [kg] and damping [N s/m] of one column with its heave plate, alone: a vertical
    cylinder of radius ``column_radius`` standing on a plate (disc) of ``plate_radius`` and
    ``plate_height`` flush with the keel at ``draft``, in water of finite depth. Matched
    eigenfunction expansions in three regions (the method of Yeung 1981 extended to a stepped
    body, as for compound cylinders by Kokkinowrachos, Mavrakos & Asorakos 1986):

    - under the body (r < c, gap b = h - T): the particular solution ((z + h)^2 - r^2 / 2) / (2 b)
      plus gap modes I0(lam_n r) cos(lam_n (z + h)), lam_n = n pi / b;
    - above the plate (a < r < c, a layer of depth T - h_p with the plate as its bed): the
      particular solution z + g / w^2 (unit vertical velocity, free-surface condition) plus the
      layer's modes with radial functions of zero slope at the column wall (J0/Y0 for the
      propagating, I0/K0 for the evanescent modes);
    - outside (r > c): H0^(1)(k_0 r) and K0(k_m r) with the open-water modes.

    At r = c the potential is continuous on the gap and the layer (projected on their modes) and
    the radial velocity is continuous there and zero on the plate's rim (projected on the
    open-water modes); ``n_modes`` in the gap and in the layer, twice that outside. The overlap
    integrals are Gauss-Legendre quadratures. The force is the pressure on the keel minus that
    on the plate's top. Converged to about 0.15 % in B and 0.01 % in A at 200 modes (the optimum's
    column at 0.6 and 1.2 rad/s, 130 m; an axisymmetric finite-element solution in review agreed
    within 0.1 %)."""
    reg = _SteppedRegions.build(omega, column_radius, plate_radius, draft, plate_height, water_depth, g, n_modes)
    a, c, gap, layer, lam = reg.a, reg.c, reg.gap, reg.layer, reg.lam
    q0, qm, k0, km = reg.q0, reg.qm, reg.k0, reg.km
    nu = omega**2 / g
    first = lam == 0
    plate_top = gap + (draft - layer)
    particular_gap = ((reg.s_gap**2 - c**2 / 2.0) / (2.0 * gap) * reg.w_gap) @ reg.gap_cos
    particular_gap_velocity = -(c / (2.0 * gap)) * (reg.open_on_gap @ reg.w_gap)
    particular_layer = ((reg.s_layer - plate_top - layer + 1.0 / nu) * reg.w_layer) @ reg.layer_on_layer.T
    x = np.where(first, 1.0, lam * c)
    bessel_ratio = np.where(first, 0.0, special.ive(1, x) / special.ive(0, x))
    # layer radial functions R with R'(a) = 0, scaled to R(c) = 1: slope R'(c) and 2 pi int_a^c R r dr
    # (= -2 pi c R'(c) / q^2 for J0/Y0, +2 pi c R'(c) / q^2 for I0/K0, since R'(a) = 0)
    j_val = special.j0(q0 * c) * special.y1(q0 * a) - special.y0(q0 * c) * special.j1(q0 * a)
    j_slope = -q0 * (special.j1(q0 * c) * special.y1(q0 * a) - special.y1(q0 * c) * special.j1(q0 * a))
    decay = np.exp(-2.0 * qm * (c - a))  # the K terms relative to the I terms, scaled by e^{q (c - a)}
    i_val = special.ive(0, qm * c) * special.kve(1, qm * a) + special.kve(0, qm * c) * special.ive(1, qm * a) * decay
    i_slope = qm * (special.ive(1, qm * c) * special.kve(1, qm * a) - special.kve(1, qm * c) * special.ive(1, qm * a) * decay)
    layer_slope = np.concatenate(([j_slope / j_val], i_slope / i_val))
    layer_area = 2.0 * math.pi * c * layer_slope / np.concatenate(([-q0**2], qm**2))
    open_slope = np.concatenate(([-k0 * special.hankel1(1, k0 * c) / special.hankel1(0, k0 * c)],
                                 -km * special.kve(1, km * c) / special.kve(0, km * c)))
    gap_coeff, layer_coeff, open_coeff = reg.solve(lam * bessel_ratio, layer_slope, open_slope,
                                                   -particular_gap, -particular_layer, particular_gap_velocity)
    lam_safe = np.where(first, 1.0, lam)
    keel_weights = np.where(first, math.pi * c**2, np.cos(lam * gap) * 2.0 * math.pi * c * bessel_ratio / lam_safe)
    keel = math.pi / gap * (gap**2 * c**2 / 2.0 - c**4 / 8.0) + np.dot(gap_coeff, keel_weights)
    top = (1.0 / nu - layer) * math.pi * (c**2 - a**2) + np.dot(layer_coeff * reg.layer_modes(np.zeros(1))[:, 0], layer_area)
    integral = keel - top
    far_field = 4.0 * rho * omega * abs(open_coeff[0]) ** 2 / abs(special.hankel1(0, k0 * c)) ** 2
    return CylinderRadiation(rho * integral.real, rho * omega * integral.imag, far_field)


def _layer_radial_functions(q0: float, qm: np.ndarray, inner: float, outer: float):
    """cos(theta) radial functions of the layer above the plate (inner <= r <= outer), per mode: P with
    P(outer) = 1, P'(inner) = 0 and S with S(outer) = 0, S'(inner) = 1 (J1/Y1 for the propagating
    mode, I1/K1 for the evanescent ones, scaled so that nothing overflows). Returns P(inner),
    P'(outer), S(inner), S'(outer)."""
    a, c = inner, outer
    j, y = special.j1, special.y1
    jp, yp = (lambda z: special.jvp(1, z)), (lambda z: special.yvp(1, z))
    xa, xc = q0 * a, q0 * c
    det_p = j(xc) * yp(xa) - y(xc) * jp(xa)
    det_s = q0 * (jp(xa) * y(xc) - yp(xa) * j(xc))
    p_inner = [2.0 / (math.pi * xa) / det_p]  # Wronskian J1 Y1' - J1' Y1 = 2 / (pi x)
    p_slope = [q0 * (jp(xc) * yp(xa) - yp(xc) * jp(xa)) / det_p]
    s_inner = [(j(xa) * y(xc) - y(xa) * j(xc)) / det_s]
    s_slope = [-2.0 / (math.pi * c * det_s)]
    xa, xc = qm * a, qm * c
    i1, k1 = (lambda z: special.ive(1, z)), (lambda z: special.kve(1, z))  # I1 e^-x, K1 e^x
    i1p = lambda z: special.ive(0, z) - special.ive(1, z) / z  # I1' e^-x
    k1p = lambda z: -special.kve(0, z) - special.kve(1, z) / z  # K1' e^x
    far, far2 = np.exp(-qm * (c - a)), np.exp(-2.0 * qm * (c - a))
    det_p = i1(xc) * k1p(xa) - k1(xc) * i1p(xa) * far2  # times e^{q (c - a)}
    det_s = i1p(xa) * k1(xc) * far2 - k1p(xa) * i1(xc)  # times q e^{q (c - a)}
    p_inner = np.concatenate((p_inner, -far / (xa * det_p)))  # Wronskian I1 K1' - I1' K1 = -1 / x
    p_slope = np.concatenate((p_slope, qm * (i1p(xc) * k1p(xa) - k1p(xc) * i1p(xa) * far2) / det_p))
    s_inner = np.concatenate((s_inner, (i1(xa) * k1(xc) * far2 - k1(xa) * i1(xc)) / (qm * det_s)))
    s_slope = np.concatenate((s_slope, far / (c * qm * det_s)))
    return p_inner, p_slope, s_inner, s_slope


def stepped_cylinder_surge_radiation(omega: float, column_radius: float, plate_radius: float, draft: float,
                                     plate_height: float, water_depth: float, rho: float = 1025.0, g: float = 9.81,
                                     n_modes: int = 200) -> CylinderRadiation:
    """Surge added mass [kg] and damping [N s/m] of the column on its heave plate of
    :func:`stepped_cylinder_heave_radiation`, by the same three regions in the cos(theta) mode:
    gap modes I1(lam_n r) cos(lam_n (z + h)) under the body (n = 0: r); in the layer above the
    plate radial functions with the column wall's unit radial velocity at r = a (J1/Y1, I1/K1);
    outside H1^(1)(k_0 r) and K1(k_m r). At r = c the potential is continuous on the gap and the
    layer and the radial velocity is continuous there and 1 on the plate's rim. The force is the
    pressure on the column wall above the plate and on the rim. Converged to about 0.03 % at 200
    modes (the optimum's column at 0.6 and 1.2 rad/s, 130 m; a finite-element solution in review
    agreed within 0.02 %). The layer functions are scaled to 1 at r = c, so within about 1e-9 rad/s
    of an annulus resonance with P'(a) = 0 and P(c) = 0 (1.636 and 2.670 rad/s for the optimum) the
    solution is ill-conditioned."""
    reg = _SteppedRegions.build(omega, column_radius, plate_radius, draft, plate_height, water_depth, g, n_modes)
    a, c, lam, k0, km = reg.a, reg.c, reg.lam, reg.k0, reg.km
    first = lam == 0
    wall = reg.layer_on_layer @ reg.w_layer  # the column wall's unit velocity on the layer's modes
    x = np.where(first, 1.0, lam * c)
    gap_slope = np.where(first, 1.0 / c, lam * (special.ive(0, x) / special.ive(1, x) - 1.0 / x))
    p_inner, p_slope, s_inner, s_slope = _layer_radial_functions(reg.q0, reg.qm, a, c)
    open_slope = np.concatenate(([k0 * special.h1vp(1, k0 * c) / special.hankel1(1, k0 * c)],
                                 km * (-special.kve(0, km * c) / special.kve(1, km * c) - 1.0 / (km * c))))
    _, layer_coeff, open_coeff = reg.solve(gap_slope, p_slope, open_slope, np.zeros(lam.size), np.zeros(wall.size),
                                           reg.rim + reg.overlap_layer @ (wall * s_slope))
    integral = a * np.dot(layer_coeff * p_inner + wall * s_inner, wall) + c * np.dot(open_coeff, reg.rim)
    far_field = 2.0 * rho * omega * abs(open_coeff[0]) ** 2 / abs(special.hankel1(1, k0 * c)) ** 2
    return CylinderRadiation(-rho * math.pi * integral.real, -rho * omega * math.pi * integral.imag, far_field)
