"""``python -m pipeline linearize``: static equilibrium, modes and tuned controller at one wind speed."""

from __future__ import annotations

import math
import sys

import numpy as np

from model.control import (
    CONTROLLER_RULES, TuningError, controller_gains, margin_violations, named_closed_loop_modes,
)
from model.coupled import modal_analysis
from model.drag import borgman_coefficients
from model.frequency_domain import MAX_VELOCITY_STD, DragIteration, with_linear_damping
from model.hull import HEAVE_PLATE_HEIGHT_MAX, SPACING_RANGE, design_platform
from model.parameters import HullParameters
from model.load_case import controller_region
from model.rotor import INDUCTION_CORRECTIONS, TRACKING_TSR_RANGE
from model.system import HydroCoefficients, design_model, linear_model, onshore_design_model
from model.validation import check_range

from ..output import format_fields, panel_solve_progress, print_json


def register(sub) -> None:
    p = sub.add_parser("linearize", help="equilibrium, modes and tuned PI gains of the coupled linear model")
    add_design_arguments(p)
    p.add_argument("--wind-speed", type=float, required=True, help="hub-height mean wind speed [m/s], 4..25 (cut-in to cut-out)")
    p.add_argument("--onshore", action="store_true", help="the fixed-base DTU 10 MW instead of a floating design")
    add_controller_argument(p)
    p.add_argument("--drag-velocity-std", type=float, default=DragIteration().initial_velocity_std,
                   help="nodal relative-velocity STD for the Borgman drag linearisation [m/s]; the tuned gains depend "
                        "strongly on it (the plates' drag damps the platform-pitch mode); the load-case command "
                        "iterates it to a sea's fixed point (default: the iteration's starting value)")
    p.add_argument("--cache-dir", default=None, help=CACHE_DIR_HELP)
    p.add_argument("--plot", metavar="FILE", help="draw the transfer functions from wind and waves to platform pitch, "
                   "rotor speed, tower-base moment and blade pitch (tuned and with the pitch loop open), the modes and "
                   "the pitch loop's sensitivity (format from the suffix: .png, .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


SPACING_HELP = f"column spacing d from the centreline [m], {SPACING_RANGE[0]:g}-{SPACING_RANGE[1]:g}"
HEIGHT_HELP = (f"heave-plate height h_hp [m], above twice the lid thickness ({2 * HullParameters().heave_plate_lid_thickness:g} m "
               f"by default), at most {HEAVE_PLATE_HEIGHT_MAX:g}")


def add_design_arguments(p, onshore: bool = True) -> None:
    """--spacing and --heave-plate-height, required unless the command runs --onshore (if it
    has that option, ``onshore``)."""
    when = " (required unless --onshore)" if onshore else " (required)"
    p.add_argument("--spacing", type=float, default=None, help=SPACING_HELP + when)
    p.add_argument("--heave-plate-height", type=float, default=None, help=HEIGHT_HELP + when)
    p.add_argument("--hull", action="append", metavar="KEY=VALUE", help=HULL_HELP)
    add_rotor_arguments(p)


def add_rotor_arguments(p) -> None:
    """--induction and --tracking-tsr: the rotor, as a study's [rotor] section sets it."""
    p.add_argument("--induction", choices=INDUCTION_CORRECTIONS, default="buhl",
                   help="the rotor's BEM momentum relation, as a study's [rotor] section sets it: buhl (default, the "
                        "committed table) or hawc2 (HAWC2's cubic; solved once, ~5 s); docs/turbine.md")
    p.add_argument("--tracking-tsr", type=float, metavar="TSR", default=None,
                   help=f"below-rated tip-speed ratio, {TRACKING_TSR_RANGE[0]:g}..{TRACKING_TSR_RANGE[1]:g} (default: the "
                        "Cp optimum; 8.5 is HAWCStab2's DTU 10 MW schedule)")


def rotor_choice(dm) -> dict:
    """The JSON record of the design model's rotor (what --induction / --tracking-tsr chose)."""
    return {"induction_correction": dm.rotor.induction_correction, "tracking_tsr": dm.rotor.tracking_tsr}


def rotor_for(args):
    """The model.rotor.RotorAerodynamics of ``--induction`` and ``--tracking-tsr``, checked."""
    from model.rotor import rotor_aerodynamics

    tracking = getattr(args, "tracking_tsr", None)
    if tracking is not None:
        check_range("--tracking-tsr", tracking, *TRACKING_TSR_RANGE)
    return rotor_aerodynamics(getattr(args, "induction", "buhl"), tracking)


def _hull_help() -> str:
    from ..study import HULL_OVERRIDES

    return ("a hull parameter other than the default, as a study's [hull] section sets it (repeatable; e.g. "
            f"target_c55=2.0e9; keys: {', '.join(HULL_OVERRIDES)})")


HULL_HELP = _hull_help()


def add_controller_argument(p) -> None:
    """--controller: how the above-rated PI gains are set (model.control.CONTROLLER_RULES)."""
    p.add_argument("--controller", choices=CONTROLLER_RULES, default="tuned",
                   help="above-rated PI gains: 'tuned' for this design (default) or 'reference', the DTU 10 MW "
                        "controller's gain-scheduled onshore gains")


CACHE_DIR_HELP = "hydrodynamics cache directory (default $FOWT_HYDRO_CACHE or ~/.cache/fowt-hullshape/hydro)"


def cache_dir_flag(cache_dir) -> str:
    """How an error names the cache directory: the option, or where its default came from."""
    if cache_dir is not None:
        return "--cache-dir"
    import os

    return "--cache-dir (default, from $FOWT_HYDRO_CACHE)" if os.environ.get("FOWT_HYDRO_CACHE") else "--cache-dir (default)"


def model_for(args):
    """The design model of ``args`` (or the onshore turbine), hydrodynamics from the cache. The
    design and the cache directory are checked first, and a cold panel solve is announced."""
    from ..study import hull_parameters_from_options

    params = hull_parameters_from_options(getattr(args, "hull", None))  # checked with --onshore too
    if getattr(args, "onshore", False):
        ignored = [flag for flag, value in (("--spacing", args.spacing), ("--heave-plate-height", args.heave_plate_height),
                                            ("--hull", getattr(args, "hull", None)))
                   if value is not None]
        if ignored:  # silently ignored until 2026-12-17 (walkthrough review)
            print(f"note: {' and '.join(ignored)} ignored with --onshore (the fixed-base turbine has no platform)",
                  file=sys.stderr)
        return onshore_design_model(rotor=rotor_for(args))
    from ..cli import UserError, check_directory, check_not_empty
    from ..hydro_cache import cache_directory, cached_hydrodynamics, is_cached

    if args.cache_dir is not None:
        check_not_empty("--cache-dir", args.cache_dir)

    missing = [flag for flag, value in (("--spacing", args.spacing), ("--heave-plate-height", args.heave_plate_height))
               if value is None]
    if missing:
        raise UserError(f"{' and '.join(missing)} {'is' if len(missing) == 1 else 'are'} required (the design)")
    design = design_platform(args.spacing, args.heave_plate_height, params)
    solve = not is_cached(design, cache_dir=args.cache_dir)
    if solve:  # checked only when a solve will write (a read-only cache holding the entry serves it)
        directory = check_directory(cache_dir_flag(args.cache_dir), cache_directory(args.cache_dir))
    rotor = rotor_for(args)  # --tracking-tsr before the panel solve (it was refused after it: review 2026-12-25)
    if solve:
        print(f"solving the hydrodynamics of d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m (no entry in "
              f"{directory}; about 1-3 min on 2 cores, cached afterwards) ...", file=sys.stderr, flush=True)
    ds = cached_hydrodynamics(design, cache_dir=args.cache_dir, progress=panel_solve_progress("panel solve"))
    return design_model(design, HydroCoefficients.from_dataset(ds), params=params, rotor=rotor)


def run(args) -> int:
    from model.system import check_operating_wind_speed

    check_operating_wind_speed(args.wind_speed, "--wind-speed")
    check_range("--drag-velocity-std", args.drag_velocity_std, 0.0, MAX_VELOCITY_STD, low_inclusive=False, unit="m/s")
    if args.plot is not None:
        from ..cli import check_figure_path

        check_figure_path("--plot", args.plot)  # before any solve
    dm = model_for(args)
    lin, op = linear_model(dm, args.wind_speed)
    node_damping = None
    if dm.nodes is not None:
        jac = dm.nodes.jacobian()
        node_damping = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, args.drag_velocity_std))
        lin = with_linear_damping(lin, jac.T @ (node_damping[:, None] * jac))
    region = controller_region(op, dm.rotor.rated_wind_speed())
    open_modes = modal_analysis(lin.a, lin.state_names, lin.mass_diagonal)
    out = {
        "spacing": None if args.onshore else args.spacing,
        "heave_plate_height": None if args.onshore else args.heave_plate_height,
        "wind_speed": args.wind_speed,
        "region": region,
        "rotor": rotor_choice(dm) | {"rotor_speed_rpm": op.rotor_speed * 30 / math.pi,
                                     "blade_pitch_deg": math.degrees(op.pitch), "thrust": op.thrust},
        "drag_velocity_std": args.drag_velocity_std,
        # how far apart, measured (new-user review 2026-12-25): the plates' drag damps the pitch mode
        # the sensitivity margin limits, so the tuned bandwidth follows the drag input closely
        "note": ("gains tuned with the drag linearised at drag_velocity_std, the iteration's starting value, not a "
                 "sea's: the tuned bandwidth follows the plates' drag closely, so they can be several times off a "
                 "load case's (docs/response.md, 'The tuning leans on the plates' drag'); `case --json` iterates drag "
                 "and gains to the sea's fixed point, as the study does" if args.controller == "tuned" else
                 "the DTU 10 MW controller's gains at this operating point's blade pitch, not tuned; margins "
                 "checked with the drag linearised at drag_velocity_std"),
        "mean_pitch_deg": math.degrees(lin.operating.mean_pitch),
        "mean_surge": lin.operating.mean_surge,
        "mean_heave": lin.operating.mean_heave,
        "mean_tower_deflection": lin.operating.mean_tower_deflection,
        "open_loop": {"frequencies_hz": {m.name: m.frequency_hz for m in open_modes},
                      "damping_ratios": {m.name: m.damping_ratio for m in open_modes}},
    }
    gains = None
    try:
        gains = controller_gains(args.controller, lin, op, region, dm.turbine.drivetrain_inertia)
    except TuningError as err:
        out.update(controller_status="cannot be stabilised with the required margins", controller_error=str(err), kp=None, ki=None)
        modes = open_modes
    else:
        out.update(controller_status="tuned" if args.controller == "tuned" else "reference gains",
                   controller=args.controller, kp=gains.kp, ki=gains.ki, torque_gain=gains.torque_gain,
                   bandwidth_rad_s=gains.bandwidth, sensitivity_peak=gains.sensitivity_peak,
                   bandwidth_limited_by=gains.limited_by or None, margins_violated=margin_violations(lin, gains) or None)
        if region == "above" and args.controller == "tuned" and gains.kp == 0.0:
            out["kp_note"] = ("K_p clipped at 0: at this bandwidth the rotor's own aerodynamic damping (-dQ/dOmega) "
                              "exceeds the rigid-rotor design's 2 zeta omega_c J, so the loop is integral only and its "
                              "speed mode better damped than designed (model.control.pole_placement_gains)")
        modes = named_closed_loop_modes(lin, gains)
        if args.controller == "reference" and min(m.damping_ratio for m in modes) <= 0:
            out["controller_status"] = "reference gains: closed loop unstable"
    out["frequencies_hz"] = {m.name: m.frequency_hz for m in modes}
    out["damping_ratios"] = {m.name: m.damping_ratio for m in modes}
    if args.plot is not None:
        _plot(args, dm, lin, op, region, gains, node_damping, out)
    if args.json:
        print_json({**out, "units": LINEARIZE_UNITS})  # as `turbine --json` and `case --json` carry theirs
    else:
        print("\n".join(format_fields(out, LINEARIZE_UNITS)))
    return 0 if out["controller_status"] in ("tuned", "reference gains") else 1


def _plot(args, dm, lin, op, region: str, gains, node_damping, out: dict) -> None:
    """The --plot figure (pipeline.report_linear): transfer functions with the controller and,
    above rated, with the blade-pitch loop open (the torque law kept); with a controller that
    cannot be stabilised, the open loop alone."""
    from pathlib import Path

    from model.control import ControllerGains, TuningMargins, closed_loop, sensitivity_magnitude, torque_law_gain
    from model.frequency_domain import transfer_functions
    from model.load_case import unit_wave_forcing

    from ..report_linear import figure_transfer_functions, transfer_frequency_grid

    f = transfer_frequency_grid(out["frequencies_hz"].values())
    env = unit_wave_forcing(dm.hydro, dm.nodes, f)
    unstable = gains is not None and min(out["damping_ratios"].values()) <= 0
    torque_gain = gains.torque_gain if gains is not None else torque_law_gain(lin, region)
    held = ControllerGains("below", 0.0, 0.0, torque_gain)  # the torque law alone: no pitch loop
    curves = []
    if gains is not None:
        label = "tuned controller" if args.controller == "tuned" else "reference controller"
        if unstable:  # |H| of an unstable loop is no steady response
            label += ": closed loop UNSTABLE, not a steady response"
        curves.append((transfer_functions(closed_loop(lin, gains), env, dm.nodes, node_damping),
                       label if region == "above" else "generator-torque law (below rated)"))
    if region == "above" or gains is None:
        curves.append((transfer_functions(closed_loop(lin, held), env, dm.nodes, node_damping),
                       "blade-pitch loop open (torque law kept)"))
    sensitivity = None
    if gains is not None and region == "above":
        sensitivity = (f, sensitivity_magnitude(lin, gains, 2 * math.pi * f))
    band = None if dm.hydro is None else (float(dm.hydro.omega[0]) / (2 * math.pi), float(dm.hydro.omega[-1]) / (2 * math.pi))
    where = "onshore" if args.onshore else f"d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m"
    title = (f"{where}, v = {args.wind_speed:g} m/s ({region} rated): transfer functions of the linear model"
             + ("" if dm.nodes is None else f" (drag linearised at {args.drag_velocity_std:g} m/s)"))
    figure_transfer_functions(curves, Path(args.plot), title, out["frequencies_hz"], band, sensitivity,
                              TuningMargins().max_sensitivity if sensitivity is not None else None,
                              "|S| (closed loop unstable: no robustness margin)" if unstable else "|S| of the pitch loop")
    print(f"written: {args.plot} (transfer-function figure)", file=sys.stderr)


LINEARIZE_UNITS = {
    "spacing": "m", "heave_plate_height": "m", "wind_speed": "m/s", "mean_pitch_deg": "deg", "mean_surge": "m",
    "mean_heave": "m", "mean_tower_deflection": "m (tower-top modal displacement)", "open_loop.frequencies_hz": "Hz",
    "open_loop.damping_ratios": "-", "frequencies_hz": "Hz", "damping_ratios": "-", "kp": "rad/(rad/s)", "ki": "rad/rad",
    "rotor.rotor_speed_rpm": "rpm", "rotor.blade_pitch_deg": "deg", "rotor.thrust": "N", "rotor.tracking_tsr": "-",
    "rotor.induction_correction": "",
    "kp_note": "", "torque_gain": "N m s/rad", "bandwidth_rad_s": "rad/s", "sensitivity_peak": "-", "bandwidth_limited_by": "", "margins_violated": "", "controller": "", "drag_velocity_std": "m/s",
}
