"""``python -m pipeline hydro``: Capytaine hydrodynamics of one design, written to a netCDF file."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from model.hull import design_platform, geometry_of
from model.hydrodynamics import (
    DEFAULT_MESH_SIZE, REFERENCE_OMEGA, REFERENCE_PERIOD, SITE_WATER_DEPTH, check_depth_for, check_water_depth,
    default_frequency_grid,
)
from model.parameters import GRAVITY
from model.hydrodynamics.mesh import MESH_SIZE_MIN, check_mesh_size
from model.validation import InputError

from ..output import panel_solve_progress, print_json
from .linearize import CACHE_DIR_HELP, HEIGHT_HELP, HULL_HELP, SPACING_HELP, cache_dir_flag


def register(sub) -> None:
    p = sub.add_parser("hydro", help="panel-code hydrodynamics (A, B, X, mean drift) of one design")
    p.add_argument("--spacing", type=float, required=True, help=SPACING_HELP)
    p.add_argument("--heave-plate-height", type=float, required=True, help=HEIGHT_HELP)
    p.add_argument("--hull", action="append", metavar="KEY=VALUE", help=HULL_HELP)
    p.add_argument("--out", required=True, help="output netCDF file (complex values split into re/im)")
    p.add_argument("--mesh-size", type=float, default=DEFAULT_MESH_SIZE, help=f"target panel size [m] (default {DEFAULT_MESH_SIZE}), from {MESH_SIZE_MIN:g} up to the "
                        "heave plate's overhang r_hp - r")
    p.add_argument("--water-depth", default=str(SITE_WATER_DEPTH), help="water depth [m] or 'inf' (default 130)")
    p.add_argument("--cache-dir", default=None, help=CACHE_DIR_HELP)
    p.add_argument("--no-cache", action="store_true", help="solve without reading or writing the cache")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="also draw A, B and |X| in surge, heave and pitch over omega (format from the suffix: .png, .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def summary(ds) -> dict:
    """Short summary: A33, A55 at the reference frequency, |X1|, |X3|, |X5| at the 10 s wave, the
    mesh, the solve time and the Green function's floating-point precision."""
    a = ds["reference_added_mass"]
    x = ds["reference_excitation_force"].sel(wave_direction=0.0)
    return {
        "panels": int(ds.attrs["nb_hull_faces"] + ds.attrs["nb_lid_faces"]),
        "hull_panels": int(ds.attrs["nb_hull_faces"]),
        "lid_panels": int(ds.attrs["nb_lid_faces"]),
        "frequencies": int(ds.sizes["omega"]),
        "solve_seconds": float(ds.attrs["solve_seconds"]),
        "green_function_precision": ds.attrs.get("green_function_precision", "an unrecorded precision"),
        "reference_omega": float(ds.attrs["reference_omega"]),
        "A33_ref": float(a.sel(influenced_dof="Heave", radiating_dof="Heave")),
        "A55_ref": float(a.sel(influenced_dof="Pitch", radiating_dof="Pitch")),
        "X1_abs_10s": float(abs(x.sel(influenced_dof="Surge"))),
        "X3_abs_10s": float(abs(x.sel(influenced_dof="Heave"))),
        "X5_abs_10s": float(abs(x.sel(influenced_dof="Pitch"))),
        "X3_min_omega": cancellation_frequency(ds, "Heave"),
        "X5_min_omega": cancellation_frequency(ds, "Pitch"),
    }


def resolution(ds, water_depth: float) -> dict:
    """What the mesh resolves and where the Green function is deep-water: the largest hull panel
    radius r [m] and the highest frequency it resolves (model.hydrodynamics.mesh.wave_resolution,
    recorded by the solve in the dataset's attributes) with how many solved frequencies lie above
    it; the lowest frequency solved with the deep-water Green function (None if none or if the
    water is deep everywhere)."""
    radius, resolved = float(ds.attrs["largest_panel_radius"]), float(ds.attrs["resolved_wave_omega"])
    omega = ds["omega"].values
    gf_depth = ds["green_function_depth"].values
    switched = np.isinf(gf_depth) & (not math.isinf(water_depth))
    return {"largest_panel_radius": radius, "resolved_omega": resolved,
            "frequencies_above_resolved": int(np.sum(omega > resolved)),
            "deep_water_green_function_from_omega": float(omega[switched].min()) if switched.any() else None}


WAVE_BAND = (0.2, 1.6)  # [rad/s] wave-frequency band for the cancellation minimum (T = 4..31 s)


def cancellation_frequency(ds, dof: str) -> float | None:
    """Frequency [rad/s] of the first interior local minimum of |X_dof| inside :data:`WAVE_BAND`
    (paper Secs. 1.1, 6.1), or None if |X| is monotone there."""
    w = ds["omega"].values
    x = np.abs(ds["excitation_force"].sel(wave_direction=0.0, influenced_dof=dof).values)
    for j in range(1, w.size - 1):
        if WAVE_BAND[0] <= w[j] <= WAVE_BAND[1] and x[j] <= x[j - 1] and x[j] <= x[j + 1]:
            return float(w[j])
    return None


def run(args) -> int:
    from ..cli import check_directory, check_figure_path, check_not_empty, check_output_path
    from ..hydro_cache import cache_directory, cached_hydrodynamics, check_finite, is_cached, write_dataset

    try:
        depth = check_water_depth(args.water_depth)
    except InputError as err:  # named as the option the user gave
        raise InputError("--water-depth", args.water_depth, err.allowed) from None
    if math.isinf(depth) and args.water_depth.strip().lower().lstrip("+") not in {"inf", "infinity", "deep"}:
        # a number too large for a float (1e400) is not a request for deep water
        raise InputError("--water-depth", args.water_depth, "a finite depth [m] or 'inf' for deep water")
    check_output_path("--out", args.out, create_parents=True)  # before the solve (write_dataset makes parents)
    if args.cache_dir is not None:
        check_not_empty("--cache-dir", args.cache_dir)
        if args.no_cache:  # accepted silently until the CLI review of 2026-12-25
            print("note: --cache-dir ignored with --no-cache (the solve is neither read from nor written to a cache)",
                  file=sys.stderr)
    if args.plot is not None:
        check_figure_path("--plot", args.plot)  # as every --plot: its directory must exist
    from ..study import hull_parameters_from_options

    design = design_platform(args.spacing, args.heave_plate_height, hull_parameters_from_options(args.hull))
    if not args.no_cache and not is_cached(design, None, depth, args.mesh_size, cache_dir=args.cache_dir):
        # a read-only cache that holds the entry serves it (review 2026-12-25: it was refused)
        check_directory(cache_dir_flag(args.cache_dir), cache_directory(args.cache_dir))
    check_mesh_size(geometry_of(design), args.mesh_size)  # before announcing a solve
    # the depth against this hull's draft too (it was refused after the announcement; user review 2026-12-24)
    try:
        check_depth_for(design.draft, depth, np.union1d(default_frequency_grid(), [REFERENCE_OMEGA]), GRAVITY)
    except InputError as err:
        raise InputError("--water-depth" if err.field == "water_depth" else err.field, err.value, err.allowed) from None
    if args.no_cache or not is_cached(design, None, depth, args.mesh_size, cache_dir=args.cache_dir):
        where = "--no-cache" if args.no_cache else f"no entry in {cache_directory(args.cache_dir)}"
        print(f"solving the hydrodynamics of d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m at "
              f"{args.mesh_size:g} m panels ({where}; about 1-3 min on 2 cores at the default {DEFAULT_MESH_SIZE:g} m, "
              "much longer on finer meshes) ...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    progress = panel_solve_progress("panel solve")
    if args.no_cache:
        from model.hydrodynamics import solve_hydrodynamics

        ds = solve_hydrodynamics(design, None, depth, args.mesh_size, progress=progress)
        check_finite(ds, design, args.mesh_size)  # as a cached solve (it was written with status 0)
        ds.attrs["cache_hit"] = 0
    else:
        ds = cached_hydrodynamics(design, None, depth, args.mesh_size, cache_dir=args.cache_dir, progress=progress)
    wall = time.perf_counter() - t0
    write_dataset(ds, args.out)
    info = summary(ds)
    info["wall_seconds"] = wall
    info["cache_hit"] = bool(ds.attrs.get("cache_hit", 0))
    info["out"] = str(args.out)
    info.update(resolution(ds, depth))
    if args.plot is not None:
        from ..report import figure_hydrodynamics

        figure_hydrodynamics(ds, Path(args.plot), {"Heave": info["X3_min_omega"], "Pitch": info["X5_min_omega"]})
        info["plot"] = str(args.plot)
    if args.json:
        print_json(info)
        return 0
    depth_txt = "deep water" if math.isinf(depth) else f"water depth {depth:g} m"
    print(f"design d={design.spacing:g} m, h_hp={design.heave_plate_height:g} m, draft {design.draft:.2f} m, {depth_txt}")
    print(f"panels: {info['panels']} ({info['hull_panels']} hull + {info['lid_panels']} lid), "
          f"{ds.attrs['panels_around']} around each column, mesh size {ds.attrs['mesh_size']:g} m")
    src = "read from cache" if info["cache_hit"] else "solved"
    print(f"solve time: {info['solve_seconds']:.1f} s for {info['frequencies']} + 1 frequencies (the grid and the "
          f"reference 2 pi / {REFERENCE_PERIOD:g} s; {src}; wall {wall:.1f} s)")
    print(f"A33(w_ref = {info['reference_omega']:.4f} rad/s) = {info['A33_ref']:.4e} kg")
    print(f"A55(w_ref) = {info['A55_ref']:.4e} kg m^2")
    print(f"|X1|, |X3|, |X5| at T = {REFERENCE_PERIOD:g} s: {info['X1_abs_10s']:.4e} N/m, {info['X3_abs_10s']:.4e} N/m, "
          f"{info['X5_abs_10s']:.4e} N m/m")
    def fmt(v):
        return "none" if v is None else f"{v:.3f} rad/s"

    above = info["frequencies_above_resolved"]
    print(f"mesh resolves waves to {info['resolved_omega']:.2f} rad/s (largest panel radius {info['largest_panel_radius']:.2f} m, "
          f"wavelength >= 8 radii)" + (f"; {above} of {info['frequencies']} frequencies above it" if above else ""))
    precision = f"Green function in {info['green_function_precision']}"
    if info["deep_water_green_function_from_omega"] is not None and info["deep_water_green_function_from_omega"] <= float(
            np.min(ds["omega"].values)):  # e.g. --water-depth 1e300: "finite depth below" the grid's start said nothing
        print(f"{precision}: deep water at every frequency (k0 h >= 4 and k0 (h - draft) >= 3 from the lowest, "
              f"{info['deep_water_green_function_from_omega']:.3f} rad/s)")
    elif info["deep_water_green_function_from_omega"] is not None:
        print(f"{precision}: finite depth below {info['deep_water_green_function_from_omega']:.3f} rad/s, deep water from there "
              "(k0 h >= 4 and k0 (h - draft) >= 3)")
    else:
        print(f"{precision}: " + ("deep water" if math.isinf(depth) else "finite depth") + " at every frequency")
    print(f"wave cancellation (first minimum in {WAVE_BAND[0]:g}-{WAVE_BAND[1]:g} rad/s): |X3| at {fmt(info['X3_min_omega'])}, "
          f"|X5| at {fmt(info['X5_min_omega'])}")
    print(f"written: {args.out}" + (f", {args.plot}" if args.plot is not None else ""))
    return 0
