"""``python -m pipeline indicators``: harmonic centre-line response and minimum control action."""

from __future__ import annotations

import sys
from pathlib import Path

from model.control import closed_loop
from model.frequency_domain import with_linear_damping
from model.indicators import IndicatorScaling, design_indicators
from model.load_case import solve_wind_speed
from model.system import linear_model

from ..output import print_json
from .case import add_rotational_sampling_argument, load_case_for
from .linearize import CACHE_DIR_HELP, add_controller_argument, add_design_arguments, model_for, rotor_choice


INDICATOR_UNITS = {
    "spacing": "m", "heave_plate_height": "m", "wind_speed": "m/s", "wave_periods": "s",
    "centre_of_rotation_z": "m (z, up from still water)", "surge_pitch_phase_deg": "deg",
    "centre_of_rotation_residual": "- (amplitude left there / amplitude at still water level)",
    "u_min_wave": "- (scaled, paper Eq. 4)", "u_min_bound_wave": "- (scaled)", "wind_frequencies_hz": "Hz",
    "wind_centre_of_rotation_z": "m", "u_min_wind": "-", "u_min_bound_wind": "-", "system_cog_z": "m",
    "buoyancy_centre_z": "m", "controller.kp": "rad/(rad/s)", "controller.ki": "rad/rad",
    "drag_linearisation_case.significant_wave_height": "m", "drag_linearisation_case.peak_period": "s",
    "elevations": "m (z, up from still water)",
    "wave_amplitude": "m per m of wave amplitude (wave period x elevation; null below the keel)",
    "wind_amplitude": "m per m/s of wind (wind frequency x elevation; null below the keel)",
    # the largest allowed deviations that scale the plant (model.indicators.IndicatorScaling)
    "scaling.generator_torque": "N m (low-speed shaft)", "scaling.blade_pitch": "rad", "scaling.rotor_speed": "rad/s",
    "scaling.tower_deflection": "m", "scaling.wind": "m/s", "scaling.wave": "m (wave amplitude)",
}


def register(sub) -> None:
    p = sub.add_parser("indicators", help="harmonic centre-line response and minimum required control action")
    add_design_arguments(p, onshore=False)
    p.add_argument("--wind-speed", type=float, default=13.9, help="hub-height mean wind speed [m/s], 4..25 (default 13.9)")
    p.add_argument("--tp", type=float, help="peak period of the sea state that sets the drag linearisation [s] "
                   "(default: Tp2 of the paper's Table 6 row)")
    p.add_argument("--hs", type=float, help="its significant wave height [m] (default: the paper's Table 6 row)")
    add_controller_argument(p)
    add_rotational_sampling_argument(p)  # as the study's [response]: it sets the case's drag fixed point
    p.add_argument("--cache-dir", default=None, help=CACHE_DIR_HELP)
    p.add_argument("--plot", metavar="FILE", help="draw the centre-line responses and U*min (format from the suffix: "
                                                  ".png, .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..cli import check_figure_path

    args.onshore = False
    case = load_case_for(args)
    if args.plot is not None:
        check_figure_path("--plot", args.plot)  # before the solve
    dm = model_for(args)
    result = solve_wind_speed(dm, [case], controller=args.controller, rotational_sampling=args.rotational_sampling).cases[0]
    if not result.converged:  # e.g. the reference gains on a deep draft: an unstable closed loop
        print(f"error: d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m at {args.wind_speed:g} m/s "
              f"(controller {args.controller}): {result.message or 'the drag/controller fixed point did not converge'}; "
              "no indicators for this case", file=sys.stderr)
        return 1
    lin, _ = linear_model(dm, args.wind_speed)
    lin = with_linear_damping(lin, result.platform_damping)
    ind = design_indicators(dm, lin, closed_loop(lin, result.gains), node_damping=result.node_damping)
    out = {
        "spacing": args.spacing, "heave_plate_height": args.heave_plate_height, "wind_speed": args.wind_speed,
        "wave_periods": ind.wave_periods.tolist(),
        "centre_of_rotation_z": ind.centre_of_rotation_z.tolist(),
        "surge_pitch_phase_deg": ind.surge_pitch_phase_deg.tolist(),
        "centre_of_rotation_residual": ind.centre_of_rotation_residual.tolist(),
        "u_min_wave": ind.u_min_wave.tolist(),
        "u_min_bound_wave": ind.u_min_bound_wave.tolist(),
        "wind_frequencies_hz": ind.wind_frequencies.tolist(),
        "wind_centre_of_rotation_z": ind.wind_centre_of_rotation_z.tolist(),
        "u_min_wind": ind.u_min_wind.tolist(),
        "u_min_bound_wind": ind.u_min_bound_wind.tolist(),
        # the centre-line amplitudes of paper Fig. HarmonicResponse (the --plot figure's data)
        "elevations": ind.elevations.tolist(),
        "wave_amplitude": ind.wave_amplitude.tolist(),
        "wind_amplitude": ind.wind_amplitude.tolist(),
        "system_cog_z": dm.design.system_cog_z, "buoyancy_centre_z": dm.design.buoyancy_centre_z,
        "scaling": vars(IndicatorScaling()),
        "controller": {"rule": args.controller, "kp": result.gains.kp, "ki": result.gains.ki},
        "rotational_sampling": args.rotational_sampling,
        "rotor": rotor_choice(dm),
        "drag_linearisation_case": {"significant_wave_height": case.significant_wave_height, "peak_period": case.peak_period},
    }
    if args.plot is not None:
        from ..report import figure_design_indicators

        figure_design_indicators(ind, dm.design.system_cog_z, dm.design.buoyancy_centre_z, Path(args.plot),
                                 f"d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m at {args.wind_speed:g} m/s "
                                 f"(closed loop, {args.controller} controller; drag in Hs {case.significant_wave_height:g} m, "
                                 f"Tp {case.peak_period:g} s)")
        print(f"written: {args.plot} (indicators figure)", file=sys.stderr)
    if args.json:
        print_json({**out, "units": INDICATOR_UNITS})
    else:
        print(f"d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m, v = {args.wind_speed:g} m/s")
        print(f"  harmonic response (drag linearised in Hs {case.significant_wave_height:g} m, Tp {case.peak_period:g} s)")
        print("  wave period [s]  centre of rotation z [m]  amplitude there / at SWL [-]  surge/pitch phase [deg]"
              "  U*min wave [-]  bound [-]")
        for tp, zc, r, ph, u, b in zip(out["wave_periods"], out["centre_of_rotation_z"], out["centre_of_rotation_residual"],
                                       out["surge_pitch_phase_deg"], out["u_min_wave"], out["u_min_bound_wave"]):
            print(f"  {tp:15.1f}  {zc:24.1f}  {r:28.2f}  {ph:23.1f}  {u:14.3g}  {b:9.3g}")
        print("  harmonic wind (every 4th of the frequencies; --json has all)")
        print("  frequency [Hz]  centre of rotation z [m]  U*min wind [-]  bound [-]")
        for f, zc, u, b in list(zip(out["wind_frequencies_hz"], out["wind_centre_of_rotation_z"], out["u_min_wind"],
                                    out["u_min_bound_wind"]))[::4]:
            print(f"  {f:14.4f}  {zc:24.1f}  {u:14.3g}  {b:9.3g}")
        print("  U*min: ||G^-1 g_d|| (paper Eq. 4); bound: ||g_d|| / sigma_max(G) (strongest input combination)")
    return 0
