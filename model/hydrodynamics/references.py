"""Independent analytic references for the panel model (linear water waves, time factor e^{-i w t}).

Unit wave amplitude throughout; forces per metre of wave amplitude, drift per m^2.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special
from scipy.optimize import brentq

from ..validation import check_range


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
