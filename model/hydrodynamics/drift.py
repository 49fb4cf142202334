"""Mean wave drift from Kochin functions (far-field momentum balance, Maruo 1960 / Newman 1967).

Capytaine 3.0.0's ``far_field_mean_drift_force`` uses finite-depth factors that make the drift
too small at low kh (-74 % at kh = 0.36 on a bottom-mounted cylinder, see
``docs/hydrodynamics.md``). Here the factors are derived from the far field of Capytaine's
finite-depth Green function, whose wave part behaves as
``-(i/2) K cosh k(z+h)/cosh kh cosh k(zeta+h)/cosh kh H0(kR)`` with

    K = k / (tanh kh (1 + 2kh / sinh 2kh))          (K = k in deep water).

A disturbance potential with Kochin function H(theta) (Capytaine's normalisation, sources
integrated with ``cosh k(z+h)/cosh kh exp(-i k x.e_theta) / 4 pi``) radiates the mean power
``P = 2 pi rho w K int |H|^2 dtheta``; its momentum flux is P / c with c = w / k. The mean surge
drift for unit incident amplitude and heading beta is then

    F_x = -(2 pi rho w / tanh kh) cos(beta) Im H_T(beta) - 2 pi rho k K int |H_T|^2 cos(theta) dtheta

with H_T = i (H_D + sum_j H_j xi_j) (diffraction plus radiation of the motion RAO xi), the same
structure as Capytaine's formula; in deep water both factors reduce to Capytaine's (2 pi rho w,
2 pi rho k^2). The first (interference) factor follows from the incident wave
-i g/w cosh k(z+h)/cosh kh exp(ikx): its cross flux with the disturbance does not depend on K,
so the coefficient is 2 pi rho g k / w = 2 pi rho w / tanh kh.

The drift is a Hermitian form in psi = (1, xi_Surge, ..., xi_Yaw):
F_x = Re(psi^H Q psi), Q stored per frequency so that the coupled model can re-evaluate the
drift with its own RAO (viscous heave-plate damping, mooring).
"""

from __future__ import annotations

import math

import numpy as np

N_THETA = 180  # Kochin directions over [0, 2 pi), periodic trapezoidal rule (spectral accuracy)


def kochin_directions(n: int = N_THETA) -> np.ndarray:
    """Equally spaced directions theta_j = 2 pi j / n [rad]."""
    return np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)


def drift_factors(omega: float, k: float, water_depth: float) -> tuple[float, float]:
    """(interference, quadratic) factors of the surge drift / rho [m^2/s, 1/m^2] (module doc)."""
    kh = k * water_depth
    if math.isinf(water_depth) or kh > 20.0:
        return 2.0 * math.pi * omega, 2.0 * math.pi * k**2
    t = math.tanh(kh)
    big_k = k / (t * (1.0 + 2.0 * kh / math.sinh(2.0 * kh)))
    return 2.0 * math.pi * omega / t, 2.0 * math.pi * k * big_k


def damping_from_kochin(kochin: np.ndarray, omega: float, k: float, water_depth: float, rho: float) -> float:
    """Radiation damping of a unit-displacement radiation problem from its Kochin function
    [N s/m]: B = 2 P / w^2 = (4 pi rho K / w) int |H|^2 dtheta (energy balance, module doc)."""
    _, quad = drift_factors(omega, k, water_depth)
    big_k = quad / (2.0 * math.pi * k)
    integral = np.mean(np.abs(kochin) ** 2) * 2.0 * math.pi
    return 4.0 * math.pi * rho * big_k / omega * integral


def surge_drift_quadratic_form(kochin: np.ndarray, theta: np.ndarray, omega: float, k: float,
                               water_depth: float, rho: float, beta: float = 0.0) -> np.ndarray:
    """Hermitian (n, n) matrix Q with F_x = Re(psi^H Q psi) [N/m^2 per (unit of psi)^2].

    Parameters
    ----------
    kochin : (n, n_theta) complex
        Row 0 the diffraction Kochin function H_D(theta), rows 1.. the radiation ones H_j.
    theta : (n_theta,) equally spaced directions over [0, 2 pi) [rad].
    beta : wave heading [rad]; must be one of ``theta``.
    """
    ib = int(np.argmin(np.abs(np.angle(np.exp(1j * (theta - beta))))))
    if abs(np.angle(np.exp(1j * (theta[ib] - beta)))) > 1e-9:
        raise ValueError("the wave heading must be one of the Kochin directions")
    interference, quadratic = drift_factors(omega, k, water_depth)
    h = np.asarray(kochin)  # H_T = i sum_a H_a psi_a
    dtheta = 2.0 * math.pi / theta.size
    m = (h.conj() * np.cos(theta)[None, :]) @ h.T * dtheta  # M_ab = int conj(H_a) H_b cos
    # -interference cos(beta) Im(i sum H_a(beta) psi_a) = Re(l^T psi), l_a = -interference cos(beta) H_a(beta)
    ell = -interference * math.cos(beta) * h[:, ib]
    e0 = np.zeros(h.shape[0])
    e0[0] = 1.0
    q = -quadratic * m + 0.5 * (np.outer(e0, ell) + np.outer(ell.conj(), e0))
    return rho * q


def drift_from_quadratic_form(q: np.ndarray, rao: np.ndarray) -> np.ndarray:
    """F_x(w) = Re(psi^H Q psi) with psi = (1, rao) [N/m^2]; q (n_w, n, n), rao (n_w, n - 1)."""
    rao = np.asarray(rao, dtype=complex)
    psi = np.concatenate([np.ones((rao.shape[0], 1), dtype=complex), rao], axis=1)
    return np.real(np.einsum("wi,wij,wj->w", psi.conj(), q, psi))


def motion_rao(omega, mass, added_mass, damping, stiffness, excitation) -> np.ndarray:
    """Motion RAO xi = X / (-w^2 (M + A) - i w B + C) for e^{-i w t} (Capytaine's convention).

    Shapes: omega (n_w,), mass/stiffness (6, 6), added_mass/damping (n_w, 6, 6) (damping includes
    any linear viscous part), excitation (n_w, 6). Returns (n_w, 6) [m/m, rad/m].
    """
    omega = np.asarray(omega)[:, None, None]
    impedance = -omega**2 * (mass[None] + added_mass) - 1j * omega * damping + stiffness[None]
    return np.linalg.solve(impedance, np.asarray(excitation)[..., None])[..., 0]
