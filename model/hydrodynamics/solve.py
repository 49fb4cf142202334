"""First-order wave loads of a body with Capytaine 3.0, frequency by frequency.

Workarounds for Capytaine 3.0.0 (measured, ``docs/hydrodynamics.md``):

- memory growth on symmetric meshes: ``NestedBlockCirculantMatrix.to_BlockCirculantMatrix`` is an
  ``lru_cache``-decorated method, so the class-level cache keeps every frequency's influence
  matrices alive (+66 MB per frequency at 2,100 panels). Each frequency is solved with a fresh
  ``BEMSolver`` and the cache is cleared after it (:func:`release_capytaine_caches`);
- finite depth costs ~2.5x the deep-water Green function. Where the sea bottom no longer
  matters, ``k0 h >= DEEP_WATER_KH`` (= 4, tanh(k h) > 0.9993) and ``k0 (h - T) >=
  DEEP_WATER_KEEL_KH`` (= 3, the keel at depth T: the bottom changes the incident pressure there
  by about exp(-2 k0 (h - T)) = 0.25 %), the deep-water Green function is used
  (:func:`green_function_depth`). The keel condition was added on 2026-12-24: with k0 h alone the
  deep drafts (d = 15 m: 51.5 m of water under the keel) switched at 0.549 rad/s, where the
  bottom still moved their heave excitation by tens of per cent (docs/hydrodynamics.md, "Finite
  depth"). The switch shows a numerical step between Capytaine's two Green-function
  implementations (0.35 % in A33 on the optimum, 0.5 % on the d = 15 m column; documented);
- the Green-function tabulation cache is written non-atomically (``np.savez_compressed`` to its
  final path) and the loader does not catch ``zipfile.BadZipFile``: a Dask worker that reads it
  while another worker is still writing it failed its design on a fresh machine. The Green
  function is built once per process (:func:`green_function`) and an unreadable tabulation is
  recomputed in memory (:func:`load_green_function`);
- the finite-depth Green function's Prony decomposition (fitted per k h) jitters its fitting
  domain with an unseeded module-level random generator
  (``capytaine.tools.prony_decomposition.RNG``), so each process fitted a slightly different
  decomposition and its solves differed by 2e-8 to 4e-7 (two studies' cache entries by up to
  3.6e-6, their stored numbers in the sixth digit). :func:`reproducible_delhommeau_class` seeds
  the jitter from k h itself: the same Capytaine algorithm, but the decomposition is a function
  of k h alone (docs/hydrodynamics.md, "Repeatability").

Precision: the Green function and the linear solve run in single precision
(:data:`GREEN_FUNCTION_PRECISION`, Capytaine's own ``floating_point_precision="float32"``,
capytaine/capytaine#224). Measured 2026-12-24 over the full default grid against double
precision on d = 15 m, d = 24 m and d = 21 m / h_hp = 1 m: added mass, damping, excitation and
mean drift agree to 1.6e-5 of each variable's largest value, three orders below the mesh's 3 %
discretisation error (entry by entry, for entries above 1e-3 of it: damping within 2.2e-4,
excitation 2.3e-5, drift 3.5e-5, two orders below), for 1.2-1.8x less solve time (the ratio
varies with the run as much as with the design); docs/hydrodynamics.md, "Precision".
"""

from __future__ import annotations

import functools
import math
import threading
import time
import warnings
import zipfile
from typing import Callable

import numpy as np
import xarray as xr

from ..validation import InputError, check_range
from .drift import kochin_directions, surge_drift_quadratic_form
from .mesh import RIGID_BODY_DOFS

DEEP_WATER_KH = 4.0  # [-] k0 h above which the deep-water Green function may be used
# [-] k0 (h - T) above which it is used: fitted (2026-12-24) to where the deep-water solution of a
# single column with its plate becomes the more accurate of the two against the exact
# finite-depth eigenfunction solution (d = 15 / 19 / 24 m columns: crossovers at k0 (h - T)
# 2.9-3.4 in heave, both within 0.5 % in surge); docs/hydrodynamics.md, "Finite depth".
DEEP_WATER_KEEL_KH = 3.0
# Capytaine's floating-point precision of the Green function and the BEM matrices (module docstring)
GREEN_FUNCTION_PRECISION = "float32"
GREEN_FUNCTION_PRECISIONS = ("float32", "float64")


def green_function_depth(omega: float, water_depth: float, keel_depth: float, g: float) -> float:
    """Water depth [m] of the Green function at ``omega`` [rad/s]: ``water_depth`` (finite) unless
    both k0 h >= DEEP_WATER_KH and k0 (h - keel_depth) >= DEEP_WATER_KEEL_KH (k0 = omega^2 / g,
    keel_depth [m] the body's deepest point below still water), then inf (deep water)."""
    if math.isinf(water_depth):
        return math.inf
    k0 = omega**2 / g
    if k0 * water_depth >= DEEP_WATER_KH and k0 * (water_depth - keel_depth) >= DEEP_WATER_KEEL_KH:
        return math.inf
    return water_depth


DRIFT_TERMS = ("Diffraction",) + RIGID_BODY_DOFS


def check_precision(precision) -> str:
    """``precision`` must be one of :data:`GREEN_FUNCTION_PRECISIONS`."""
    if precision not in GREEN_FUNCTION_PRECISIONS:
        raise InputError("precision", precision, " or ".join(repr(p) for p in GREEN_FUNCTION_PRECISIONS))
    return precision


def load_green_function(tabulation_cache_dir: str | None = None, precision: str = GREEN_FUNCTION_PRECISION):
    """Capytaine's Delhommeau Green function in ``precision`` ("float32" or "float64"), its
    tabulation read from ``tabulation_cache_dir`` (default: Capytaine's cache directory) or
    computed there on first use (~25 s; one file per precision).

    A tabulation that cannot be read (truncated while another process writes it, corrupt) is
    recomputed in memory with the same parameters (identical values) and nothing is written, so a
    concurrent writer is not disturbed; a warning names the file's directory.
    """
    from capytaine.tools.cache_on_disk import cache_directory

    precision = check_precision(precision)
    directory = cache_directory() if tabulation_cache_dir is None else str(tabulation_cache_dir)
    delhommeau = reproducible_delhommeau_class()
    try:
        return delhommeau(tabulation_cache_dir=directory, floating_point_precision=precision)
    except (zipfile.BadZipFile, OSError, EOFError, ValueError, KeyError) as exc:
        warnings.warn(f"Capytaine's Green-function tabulation in {directory} is unreadable "
                      f"({type(exc).__name__}: {exc}); recomputing it in memory", RuntimeWarning,
                      stacklevel=2)
        return delhommeau(tabulation_cache_dir=None, floating_point_precision=precision)


# Capytaine's module-level generator is swapped for a seeded one while a decomposition is fitted;
# the lock keeps two threads of one process from swapping it under each other.
_PRONY_RNG_LOCK = threading.Lock()


def prony_seed(dimensionless_wavenumber: float) -> int:
    """Seed of the Prony fit's domain jitter at ``dimensionless_wavenumber`` k h [-]: the bits of
    its float64 value, so equal k h give equal fits in every process."""
    return int(np.float64(dimensionless_wavenumber).view(np.uint64))


@functools.cache
def reproducible_delhommeau_class():
    """The class ``ReproducibleDelhommeau`` (below), a subclass of Capytaine's ``Delhommeau``."""
    # built on first use: importing capytaine costs seconds, and solve.py is imported without it
    from capytaine.green_functions.delhommeau import Delhommeau
    from capytaine.tools import prony_decomposition

    class ReproducibleDelhommeau(Delhommeau):
        """Capytaine's Delhommeau Green function whose finite-depth Prony decomposition is a
        function of k h alone.

        Capytaine 3.0 fits the decomposition (``find_best_exponential_decomposition``) on
        ``[-0.1, 20 (1 + 0.01 U)]`` with ``U`` drawn from an unseeded module-level generator (so a
        sample point landing on the singular x = k h is not hit again on the next try). Here
        ``U`` comes from a generator seeded with :func:`prony_seed` (k h): the same algorithm and
        tolerance, the same decomposition in every process and in any order of frequencies.
        """

        @functools.lru_cache(maxsize=128)
        def find_best_exponential_decomposition(self, dimensionless_wavenumber, *, method=None):
            with _PRONY_RNG_LOCK:
                unseeded = prony_decomposition.RNG
                prony_decomposition.RNG = np.random.default_rng(prony_seed(dimensionless_wavenumber))
                try:
                    # past the parent's cache: the fit must run here, inside the seeded window
                    return Delhommeau.find_best_exponential_decomposition.__wrapped__(
                        self, dimensionless_wavenumber, method=method)
                finally:
                    prony_decomposition.RNG = unseeded

    return ReproducibleDelhommeau


def green_function(precision: str = GREEN_FUNCTION_PRECISION):
    """The process's shared Green function of ``precision`` (tabulation loaded once, not once per
    frequency)."""
    return _shared_green_function(check_precision(precision))


@functools.lru_cache(maxsize=len(GREEN_FUNCTION_PRECISIONS))
def _shared_green_function(precision: str):
    # one entry per precision, however green_function was called
    return load_green_function(precision=precision)


def release_capytaine_caches() -> None:
    """Drop Capytaine 3.0.0's class-level cache of converted block matrices (memory defect)."""
    from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix

    NestedBlockCirculantMatrix.to_BlockCirculantMatrix.cache_clear()


def capytaine_cache_size() -> int:
    """Number of block matrices currently held by the defective cache (0 after a solve here)."""
    from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix

    return NestedBlockCirculantMatrix.to_BlockCirculantMatrix.cache_info().currsize


def check_frequencies(omegas) -> np.ndarray:
    """Validate a frequency grid [rad/s]: 1-D, finite, > 0, strictly increasing."""
    try:
        w = np.asarray(omegas, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError("omegas", omegas, "a sequence of numbers [rad/s]") from None
    if w.size == 0:
        raise InputError("omegas", omegas, "at least one frequency [rad/s]")
    if not np.all(np.isfinite(w)) or np.any(w <= 0.0):
        raise InputError("omegas", omegas.tolist() if hasattr(omegas, "tolist") else omegas,
                         "finite frequencies > 0 rad/s (no negative or zero values)")
    if np.any(np.diff(w) <= 0.0):
        raise InputError("omegas", w.tolist(), "strictly increasing frequencies [rad/s]")
    return w


def check_water_depth(water_depth) -> float:
    """Water depth [m]: a finite value > 0, or ``inf`` for deep water."""
    if isinstance(water_depth, str) and water_depth.strip().lower() in {"inf", "infinity", "deep"}:
        return math.inf
    try:
        if math.isinf(float(water_depth)) and float(water_depth) > 0:
            return math.inf
    except (TypeError, ValueError):
        pass
    return check_range("water_depth", water_depth, 0.0, None, low_inclusive=False, unit="m (or inf)")


# Capytaine 3.0's finite-depth Green function (Delhommeau) refuses k h <= 0.1, and below
# k h = 0.1378 its Prony decomposition fails (bisected at 20, 130 and 500 m, 2026-12-16).
FINITE_DEPTH_MIN_KH = 0.14


def check_depth_for(draft: float, water_depth: float, omegas, g: float) -> None:
    """A finite ``water_depth`` [m] must exceed the hull's ``draft`` [m] (or the mesh reaches the
    sea bottom) and give k h >= FINITE_DEPTH_MIN_KH at the lowest of ``omegas`` [rad/s] (dispersion
    omega^2 = g k tanh(k h)), below which Capytaine's finite-depth Green function fails; raises
    InputError naming the water depth and the limit, before any panel is solved."""
    if math.isinf(water_depth):
        return
    if water_depth <= draft:
        raise InputError("water_depth", f"{water_depth:g} m", f"deeper than the hull's draft {draft:.2f} m")
    kh = FINITE_DEPTH_MIN_KH
    omega_min = math.sqrt(g * kh / water_depth * math.tanh(kh))
    lowest = float(np.min(omegas))
    if lowest < omega_min:
        raise InputError("omegas", f"lowest {lowest:g} rad/s at water_depth = {water_depth:g} m",
                         f">= {omega_min:.4f} rad/s (k h >= {FINITE_DEPTH_MIN_KH:g}, Capytaine's finite-depth limit), "
                         "or a deeper or infinite water depth")


def kochin_functions(results, theta) -> np.ndarray:
    """Kochin functions H(theta) of solved problems that share one body and frequency, as
    Capytaine's ``capytaine.post_pro.kochin.compute_kochin`` (reference point (0, 0)) computes
    each: H = sum over panels (lid included) of sigma A Z(z) exp(-i k (x cos theta + y sin theta))
    / (4 pi), Z = cosh k (z + h) / cosh k h (exp(k z) where k h >= 20 or h is infinite). The
    far-field kernel depends on the panels and the wavenumber only, so it is built once for all
    the problems of a frequency: Capytaine rebuilds it per problem, 20 % of a deep-water
    frequency's solve (measured 2026-12-24: 0.15-0.20 s of 0.9-2.4 s). Returns
    (len(results), len(theta)) complex."""
    first = results[0]
    mesh = first.body.mesh_including_lid
    k, h = first.wavenumber, first.water_depth
    if any(r.wavenumber != k or r.water_depth != h or r.body is not first.body for r in results):
        raise ValueError("kochin_functions: the problems must share one body, wavenumber and water depth")
    centres = mesh.faces_centers
    phase = centres[:, 0:2] @ np.array([np.cos(theta), np.sin(theta)])  # (faces, theta)
    depth_factor = np.cosh(k * (centres[:, 2] + h)) / np.cosh(k * h) if 0 <= k * h < 20 else np.exp(k * centres[:, 2])
    kernel = (depth_factor * mesh.faces_areas)[None, :] * np.exp(-1j * k * phase.T)  # (theta, faces)
    sources = np.stack([np.asarray(r.sources) for r in results], axis=1)  # (faces, problems)
    return (kernel @ sources).T / (4 * np.pi)


def solve_body(body, omegas, *, water_depth: float, rho: float, g: float, wave_directions=(0.0,),
               kochin: bool = True, n_theta: int | None = None, precision: str = GREEN_FUNCTION_PRECISION,
               progress: Callable[[int, int], None] | None = None) -> xr.Dataset:
    """Radiation (all DoFs of ``body``) and diffraction problems at each frequency.

    Returns a Dataset in Capytaine's layout: ``added_mass``, ``radiation_damping``
    (omega, influenced_dof, radiating_dof), ``Froude_Krylov_force``, ``diffraction_force``,
    ``excitation_force`` (omega, wave_direction, influenced_dof), the coordinates
    ``wavenumber``/``period``, and with ``kochin`` the Kochin functions ``kochin_radiation``
    (omega, radiating_dof, theta) and ``kochin_diffraction`` (omega, wave_direction, theta);
    ``green_function_depth`` records which depth was used for the Green function.
    ``precision`` is Capytaine's floating-point precision of the Green function and the solve
    (default :data:`GREEN_FUNCTION_PRECISION`; "float64" for a double-precision reference).
    ``progress``, if given, is called as ``progress(done, total)`` after each frequency (a panel
    solve takes minutes; the caller decides what to show).
    """
    import capytaine as cpt
    from capytaine.bem.airy_waves import froude_krylov_force

    omegas = check_frequencies(omegas)
    depth = check_water_depth(water_depth)
    precision = check_precision(precision)
    dofs = list(body.dofs)
    betas = [float(b) for b in np.atleast_1d(wave_directions)]
    theta = kochin_directions() if n_theta is None else kochin_directions(n_theta)
    nw, nd, nb = omegas.size, len(dofs), len(betas)
    forces = np.zeros((nw, nd, nd), dtype=complex)
    fk = np.zeros((nw, nb, nd), dtype=complex)
    diff = np.zeros((nw, nb, nd), dtype=complex)
    h_rad = np.zeros((nw, nd, theta.size), dtype=complex)
    h_diff = np.zeros((nw, nb, theta.size), dtype=complex)
    k = np.zeros(nw)
    gf_depth = np.zeros(nw)
    seconds = np.zeros(nw)
    keel_depth = -float(np.min(body.mesh.vertices[:, 2]))
    for i, w in enumerate(omegas):
        t0 = time.perf_counter()
        gf_depth[i] = green_function_depth(float(w), depth, keel_depth, g)
        # fresh engine per frequency (no cross-frequency caches), shared Green function
        solver = cpt.BEMSolver(green_function=green_function(precision))
        common = dict(body=body, omega=float(w), water_depth=gf_depth[i], rho=rho, g=g)
        solved = []
        for j, dof in enumerate(dofs):
            res = solver.solve(cpt.RadiationProblem(radiating_dof=dof, **common), keep_details=kochin,
                               _check_wavelength=False)
            forces[i, :, j] = [res.forces[d] for d in dofs]
            solved.append(res)
            k[i] = res.wavenumber
        for b, beta in enumerate(betas):
            pb = cpt.DiffractionProblem(wave_direction=beta, **common)
            res = solver.solve(pb, keep_details=kochin, _check_wavelength=False)
            diff[i, b] = [res.forces[d] for d in dofs]
            fkd = froude_krylov_force(pb)
            fk[i, b] = [fkd[d] for d in dofs]
            solved.append(res)
        if kochin:
            h_all = kochin_functions(solved, theta)
            h_rad[i], h_diff[i] = h_all[:nd], h_all[nd:]
        del solver, res, solved
        release_capytaine_caches()
        seconds[i] = time.perf_counter() - t0
        if progress is not None:
            progress(i + 1, nw)
    coords = {
        "omega": ("omega", omegas, {"units": "rad/s", "long_name": "Angular frequency"}),
        "period": ("omega", 2 * np.pi / omegas, {"units": "s"}),
        "wavenumber": ("omega", k, {"units": "rad/m"}),
        "radiating_dof": ("radiating_dof", dofs),
        "influenced_dof": ("influenced_dof", dofs),
        "wave_direction": ("wave_direction", np.asarray(betas), {"units": "rad"}),
    }
    ds = xr.Dataset(coords=coords)
    ds["added_mass"] = (("omega", "influenced_dof", "radiating_dof"), forces.real / omegas[:, None, None] ** 2)
    ds["radiation_damping"] = (("omega", "influenced_dof", "radiating_dof"), forces.imag / omegas[:, None, None])
    ds["Froude_Krylov_force"] = (("omega", "wave_direction", "influenced_dof"), fk)
    ds["diffraction_force"] = (("omega", "wave_direction", "influenced_dof"), diff)
    ds["excitation_force"] = ds["Froude_Krylov_force"] + ds["diffraction_force"]
    ds["green_function_depth"] = ("omega", gf_depth, {"units": "m", "long_name": "water depth of the Green function"})
    ds["solve_seconds"] = ("omega", seconds, {"units": "s"})
    if kochin:
        ds.coords["theta"] = ("theta", theta, {"units": "rad"})
        ds["kochin_radiation"] = (("omega", "radiating_dof", "theta"), h_rad)
        ds["kochin_diffraction"] = (("omega", "wave_direction", "theta"), h_diff)
    ds.attrs.update(rho=rho, g=g, water_depth=depth, green_function_precision=precision)
    return ds


def drift_quadratic_form(ds: xr.Dataset, wave_direction: float = 0.0) -> xr.DataArray:
    """Hermitian form Q(omega) of the mean surge drift (``drift.py``) from a :func:`solve_body`
    dataset with Kochin functions; terms (Diffraction, Surge, ..., Yaw)."""
    rho = ds.attrs["rho"]
    depths = ds["green_function_depth"].values  # the Kochin functions were built with this depth
    theta = ds["theta"].values
    hd = ds["kochin_diffraction"].sel(wave_direction=wave_direction).values
    hr = ds["kochin_radiation"].sel(radiating_dof=list(RIGID_BODY_DOFS)).values
    q = np.stack([
        surge_drift_quadratic_form(np.vstack([hd[i][None], hr[i]]), theta, float(w), float(kk), float(h), rho, wave_direction)
        for i, (w, kk, h) in enumerate(zip(ds["omega"].values, ds["wavenumber"].values, depths))
    ])
    return xr.DataArray(q, dims=("omega", "drift_term_i", "drift_term_j"),
                        coords={"omega": ds["omega"], "drift_term_i": list(DRIFT_TERMS), "drift_term_j": list(DRIFT_TERMS)})
