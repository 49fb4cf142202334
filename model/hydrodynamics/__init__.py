"""Hydrodynamics per hull design: Capytaine 3.0 panel model, reference added mass, mean drift.

Entry point :func:`solve_hydrodynamics` (pure: no file I/O of its own, no Dask; the on-disk cache
is :mod:`pipeline.hydro_cache`; Capytaine itself reads or, once per machine, writes its
Green-function tabulation in its cache directory, see :mod:`.solve`). Conventions are
Capytaine's: time factor e^{-i w t}, unit wave amplitude, waves travelling towards +x (heading
beta = 0), rigid-body DoFs Surge, Sway, Heave, Roll, Pitch, Yaw about the rotation centre (0, 0, 0) (still water on the
platform centreline), ``added_mass``/``radiation_damping`` dims (omega, influenced_dof,
radiating_dof), ``excitation_force`` = Froude-Krylov + diffraction, dims (omega,
wave_direction, influenced_dof). Notes, validation and disagreements: ``docs/hydrodynamics.md``.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np
import xarray as xr

from ..hull import HullGeometry, PlatformDesign, geometry_of
from ..parameters import GRAVITY, WATER_DENSITY
from ..validation import InputError, check_range
from .drift import N_THETA, drift_from_quadratic_form, motion_rao
from .mesh import (
    DEFAULT_MESH_SIZE, MESH_SCHEME, MIN_PANELS_AROUND, RIGID_BODY_DOFS, WATERLINE_GRADING_LENGTH,
    WATERLINE_PANEL_FRACTION, MeshInfo, check_mesh_size, cylinder_body, hull_body, mesh_hydrostatics,
    panels_around, wave_resolution,
)
from .solve import (
    DEEP_WATER_KEEL_KH, DEEP_WATER_KH, DRIFT_TERMS, GREEN_FUNCTION_PRECISION, capytaine_cache_size, check_depth_for,
    check_frequencies, check_precision, check_water_depth, drift_quadratic_form, release_capytaine_caches, solve_body,
)

SITE_WATER_DEPTH = 130.0  # [m] LIFES50+ Gulf of Maine site (paper Sec. 4, facts.md)
REFERENCE_PERIOD = 10.0  # [s] reference wave period: constant added mass and the CLI summary
REFERENCE_OMEGA = 2.0 * math.pi / REFERENCE_PERIOD  # [rad/s]
DRIFT_DAMPING_RATIO = 0.05  # [-] heave/pitch linear damping (fraction of critical) for the drift RAO, estimate
FORMAT_VERSION = 1  # bump when the Dataset layout changes (part of the cache key)
# The numerical settings a solve depends on besides its arguments; the pipeline's cache key
# holds them, so a change to any of them is never served a result of the old numerics (found in
# review 2026-12-16: only MESH_SCHEME and FORMAT_VERSION were in the key). "drift_rao" names the
# free-floating RAO model of the stored mean drift; change it with that model.
NUMERICS = {
    "mesh_scheme": MESH_SCHEME,
    "min_panels_around": MIN_PANELS_AROUND,
    "waterline_panel_fraction": WATERLINE_PANEL_FRACTION,
    "waterline_grading_length": WATERLINE_GRADING_LENGTH,
    "waterplane_lid": True,
    "deep_water_kh": DEEP_WATER_KH,
    "deep_water_keel_kh": DEEP_WATER_KEEL_KH,
    "green_function_precision": GREEN_FUNCTION_PRECISION,
    "kochin_directions": N_THETA,
    "drift_rao": "rigid body, no mooring, -rho g V z_G in C55, heave/pitch damping at DRIFT_DAMPING_RATIO",
}

_HEAD_SEA_DOFS = [0, 2, 4]  # Surge, Heave, Pitch: the only DoFs excited at beta = 0 (xOz symmetry)

UNITS = {
    "added_mass": "kg, kg m, kg m^2 (translation/rotation rows x columns)",
    "radiation_damping": "N s/m, N s, N m s/rad",
    "excitation_force": "N/m, N m/m (per metre of wave amplitude)",
    "Froude_Krylov_force": "N/m, N m/m",
    "diffraction_force": "N/m, N m/m",
    "reference_added_mass": "kg, kg m, kg m^2",
    "reference_radiation_damping": "N s/m, N s, N m s/rad",
    "reference_excitation_force": "N/m, N m/m",
    "hydrostatic_stiffness": "N/m, N, N m/rad",
    "mean_drift_force": "N/m^2 (per square metre of wave amplitude)",
    "mean_drift_quadratic_form": "N/m^2 per (unit of psi)^2, psi = (1, RAO [m/m, rad/m])",
    "inertia_matrix": "kg, kg m, kg m^2",
    "drift_linear_damping": "N s/m, N m s/rad",
    "drift_motion_rao": "m/m, rad/m",
}


def default_frequency_grid() -> np.ndarray:
    """40 equally spaced wave frequencies 0.05..2.5 rad/s (step 0.0628 rad/s) [rad/s].

    Linear interpolation between them was within 1.3 % on A, B11 and X of the optimum at the
    frequencies of capytaine-notes.md; at grid midpoints on a 4 m hull it is not: |X3| -3.7 %
    at 0.898 rad/s, |X1| -2 % at 1.34 rad/s, |X1|, |X3|, |X5| about -15 % at 2.47 rad/s
    (review 2026-12-16), where the wave spectra hold little energy. The drift of the lightly
    damped heave resonance is narrower than the step: docs/hydrodynamics.md, "Drift RAO".
    """
    return np.linspace(0.05, 2.5, 40)


def inertia_matrix(design: PlatformDesign) -> np.ndarray:
    """Rigid-body mass matrix of the whole system (platform + tower + RNA) about (0, 0, 0) [SI].

    M11 = M22 = M33 = m, M15 = M51 = m z_G, M24 = M42 = -m z_G, M44 = M55 = I_yy,G + m z_G^2
    (the 3-fold hull has I_xx = I_yy). I_zz is not modelled by the hull module and is NaN: the
    yaw DoF is not excited in head seas and never enters the head-sea RAO used here.
    """
    m, zg = design.system_mass, design.system_cog_z
    i_o = design.system_pitch_inertia + m * zg**2
    mm = np.diag([m, m, m, i_o, i_o, np.nan])
    mm[0, 4] = mm[4, 0] = m * zg
    mm[1, 3] = mm[3, 1] = -m * zg
    return mm


def _geometry(design_or_geometry) -> tuple[HullGeometry, PlatformDesign | None]:
    if isinstance(design_or_geometry, PlatformDesign):
        return geometry_of(design_or_geometry), design_or_geometry
    if isinstance(design_or_geometry, HullGeometry):
        return design_or_geometry, None
    raise InputError("design_or_geometry", type(design_or_geometry).__name__,
                     "a model.hull.PlatformDesign or HullGeometry")


def solve_hydrodynamics(
    design_or_geometry,
    omegas=None,
    water_depth: float = SITE_WATER_DEPTH,
    mesh_size: float = DEFAULT_MESH_SIZE,
    *,
    reference_omega: float = REFERENCE_OMEGA,
    rho: float = WATER_DENSITY,
    g: float = GRAVITY,
    drift_damping_ratio: float = DRIFT_DAMPING_RATIO,
    keep_kochin: bool = False,
    precision: str = GREEN_FUNCTION_PRECISION,
    progress: Callable[[int, int], None] | None = None,
) -> xr.Dataset:
    """First-order hydrodynamic coefficients and mean surge drift of one hull design.

    Parameters
    ----------
    design_or_geometry : PlatformDesign or HullGeometry
        From :func:`model.hull.design_platform` (or its :func:`~model.hull.geometry_of`). With a
        design the drift uses the free-floating RAO (system mass, CoG, pitch inertia); with a bare
        geometry the drift is that of the fixed hull.
    omegas : array_like, optional
        Wave frequencies [rad/s], > 0, increasing; default :func:`default_frequency_grid`.
    water_depth : float
        [m], ``math.inf`` for deep water; default the site's 130 m.
    mesh_size : float
        Target panel size [m] (:func:`model.hydrodynamics.mesh.hull_body`).
    reference_omega : float
        [rad/s] frequency of ``reference_added_mass`` (the constant added mass of the paper's
        low-order model, Sec. 4) and of ``reference_excitation_force``; default 2 pi / 10 s.
    drift_damping_ratio : float
        Linear heave and pitch damping of the drift RAO as a fraction of critical [-]
        (estimate standing in for the heave-plate drag of paper Sec. 3.3; the coupled model
        re-evaluates the drift from ``mean_drift_quadratic_form`` with its own RAO).
    keep_kochin : bool
        Also return the Kochin functions (large).
    precision : str
        Floating-point precision of Capytaine's Green function and solve, "float32" (default,
        :data:`GREEN_FUNCTION_PRECISION`) or "float64" (the double-precision reference;
        docs/hydrodynamics.md, "Precision"). The pipeline's cache solves with the default only.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frequency's panel solve (``total`` counts
        the reference frequency too); it does not change the result.

    Returns
    -------
    xarray.Dataset
        Capytaine-layout ``added_mass``, ``radiation_damping``, ``excitation_force``,
        ``Froude_Krylov_force``, ``diffraction_force`` over omega; ``reference_added_mass``,
        ``reference_radiation_damping`` (6x6) and ``reference_excitation_force`` at
        ``reference_omega``; ``hydrostatic_stiffness`` (6x6, buoyancy part from the mesh);
        ``mean_drift_force`` (omega, drift_dof = [Surge]) and ``mean_drift_quadratic_form``;
        coordinates ``rotation_center`` = (0, 0, 0), ``rho``, ``g``, ``water_depth``; units in
        each variable's ``units`` attribute, mesh and timing in ``attrs``.
    """
    geometry, design = _geometry(design_or_geometry)
    grid = default_frequency_grid() if omegas is None else check_frequencies(omegas)
    depth = check_water_depth(water_depth)
    w_ref = check_range("reference_omega", reference_omega, 0.0, None, low_inclusive=False, unit="rad/s")
    zeta = check_range("drift_damping_ratio", drift_damping_ratio, 0.0, 1.0, unit="(fraction of critical)")
    rho = check_range("rho", rho, 0.0, None, low_inclusive=False, unit="kg/m^3")
    g = check_range("g", g, 0.0, None, low_inclusive=False, unit="m/s^2")
    check_depth_for(geometry.draft, depth, np.union1d(grid, [w_ref]), g)
    check_precision(precision)
    body, info = hull_body(geometry, mesh_size)

    t0 = time.perf_counter()
    all_w = np.union1d(grid, [w_ref])
    raw = solve_body(body, all_w, water_depth=depth, rho=rho, g=g, kochin=True, precision=precision,
                     progress=progress)
    solve_seconds = time.perf_counter() - t0
    hydro = mesh_hydrostatics(body, rho, g)
    largest_panel_radius, resolved_wave_omega = wave_resolution(body, g)

    ds = raw.sel(omega=grid)
    ref = raw.sel(omega=w_ref)
    q = drift_quadratic_form(ds)
    out = ds[["added_mass", "radiation_damping", "Froude_Krylov_force", "diffraction_force", "excitation_force"]].copy()
    out["green_function_depth"] = ds["green_function_depth"]
    out["reference_added_mass"] = ref["added_mass"].drop_vars(["omega", "period", "wavenumber"])
    out["reference_radiation_damping"] = ref["radiation_damping"].drop_vars(["omega", "period", "wavenumber"])
    out["reference_excitation_force"] = ref["excitation_force"].drop_vars(["omega", "period", "wavenumber"])
    out["hydrostatic_stiffness"] = (("influenced_dof", "radiating_dof"), hydro.stiffness)
    out["mean_drift_quadratic_form"] = q

    x0 = ds["excitation_force"].sel(wave_direction=0.0).values  # (n_w, 6)
    rao = np.zeros_like(x0)
    if design is not None:
        mass = inertia_matrix(design)
        # Restoring: mesh buoyancy part + weight and mooring pull counted at the system CoG,
        # -rho g V z_G: the pull stands in for the lines this free-floating RAO leaves out
        # (design.c55 excludes it, -m g z_G; docs/hull.md).
        stiff = hydro.stiffness.copy()
        stiff[3, 3] -= rho * g * hydro.displaced_volume * design.system_cog_z
        stiff[4, 4] -= rho * g * hydro.displaced_volume * design.system_cog_z
        a_ref = out["reference_added_mass"].values
        lin = np.zeros((6, 6))
        for i in (2, 4):
            lin[i, i] = 2.0 * zeta * math.sqrt(max(stiff[i, i], 0.0) * (mass[i, i] + a_ref[i, i]))
        s = np.ix_(_HEAD_SEA_DOFS, _HEAD_SEA_DOFS)
        a = ds["added_mass"].values[:, _HEAD_SEA_DOFS][:, :, _HEAD_SEA_DOFS]
        b = ds["radiation_damping"].values[:, _HEAD_SEA_DOFS][:, :, _HEAD_SEA_DOFS] + lin[s][None]
        rao[:, _HEAD_SEA_DOFS] = motion_rao(grid, mass[s], a, b, stiff[s], x0[:, _HEAD_SEA_DOFS])
        out["inertia_matrix"] = (("influenced_dof", "radiating_dof"), mass)
        out["drift_linear_damping"] = (("influenced_dof", "radiating_dof"), lin)
        motion = (f"free-floating head-sea RAO (Surge, Heave, Pitch): system mass matrix, mesh restoring "
                  f"with -rho g V z_G, radiation damping + {zeta:g} of critical in heave and pitch, no mooring")
    else:
        motion = "fixed hull (no motion)"
    out["drift_motion_rao"] = (("omega", "radiating_dof"), rao)
    drift = drift_from_quadratic_form(q.values, rao)
    out["mean_drift_force"] = (("omega", "drift_dof"), drift[:, None])
    out = out.assign_coords(drift_dof=["Surge"])
    out["mean_drift_force"].attrs["motion"] = motion
    out["mean_drift_force"].attrs["method"] = ("far-field momentum from Kochin functions with finite-depth "
                                               "factors derived from energy flux (model/hydrodynamics/drift.py)")
    if keep_kochin:
        for name in ("kochin_radiation", "kochin_diffraction"):
            out[name] = ds[name]

    out = out.assign_coords(
        rotation_center=("space_coordinate", np.zeros(3)),
        space_coordinate=["x", "y", "z"],
        rho=rho, g=g, water_depth=depth,
    )
    for name, unit in UNITS.items():
        if name in out:
            out[name].attrs["units"] = unit
    out["reference_added_mass"].attrs["reference_omega"] = w_ref
    out["hydrostatic_stiffness"].attrs["note"] = ("buoyancy part rho g (int over waterplane, V z_B) about (0,0,0); "
                                                  "weight terms -m g z_G in C44, C55 not included")
    import capytaine

    out.attrs.update(
        title="First-order hydrodynamics of the 3-column semi-submersible (Capytaine)",
        format_version=FORMAT_VERSION,
        capytaine_version=capytaine.__version__,
        spacing=geometry.spacing, heave_plate_height=geometry.heave_plate_height, draft=geometry.draft,
        column_radius=geometry.column_radius, heave_plate_radius=geometry.heave_plate_radius,
        mesh_size=info.mesh_size, mesh_scheme=MESH_SCHEME, panels_around=info.panels_around,
        nb_hull_faces=info.nb_hull_faces, nb_lid_faces=info.nb_lid_faces,
        largest_panel_radius=largest_panel_radius, resolved_wave_omega=resolved_wave_omega,
        symmetry="dihedral D3 (3-fold rotation about z + mirror about x-z)",
        reference_omega=w_ref, deep_water_kh=DEEP_WATER_KH, deep_water_keel_kh=DEEP_WATER_KEEL_KH,
        green_function_precision=raw.attrs["green_function_precision"],
        solve_seconds=solve_seconds, seconds_per_frequency=solve_seconds / all_w.size,
        displaced_volume_mesh=hydro.displaced_volume, waterplane_area_mesh=hydro.waterplane_area,
        buoyancy_centre_z_mesh=hydro.buoyancy_centre[2],
        units="SI; forces per metre of wave amplitude; drift per square metre",
        time_convention="exp(-i omega t), Capytaine",
    )
    return out


__all__ = [
    "DEFAULT_MESH_SIZE", "MESH_SCHEME", "SITE_WATER_DEPTH", "REFERENCE_OMEGA", "REFERENCE_PERIOD", "RIGID_BODY_DOFS",
    "DRIFT_TERMS", "FORMAT_VERSION", "DEEP_WATER_KH", "DEEP_WATER_KEEL_KH", "GREEN_FUNCTION_PRECISION", "MeshInfo", "default_frequency_grid", "solve_hydrodynamics",
    "hull_body", "cylinder_body", "mesh_hydrostatics", "check_mesh_size", "panels_around", "inertia_matrix",
    "solve_body", "drift_quadratic_form", "drift_from_quadratic_form", "motion_rao", "check_frequencies",
    "check_water_depth", "release_capytaine_caches", "capytaine_cache_size",
]
