"""``python -m pipeline indicators``: harmonic centre-line response and minimum control action."""

from __future__ import annotations

import math

import numpy as np

from model.control import closed_loop
from model.frequency_domain import with_linear_damping
from model.indicators import IndicatorScaling, centre_line_response, minimum_control_action, mode_shape_along, square_plant
from model.load_case import interpolate_complex, solve_wind_speed
from model.system import linear_model

from ..output import print_json
from .case import load_case_for
from .linearize import model_for

WAVE_PERIODS = np.linspace(5.0, 20.0, 16)  # [s]
WIND_FREQUENCIES = np.geomspace(0.005, 0.2, 40)  # [Hz]


def register(sub) -> None:
    p = sub.add_parser("indicators", help="harmonic centre-line response and minimum required control action")
    p.add_argument("--spacing", type=float, default=24.0, help="column spacing d [m]")
    p.add_argument("--heave-plate-height", type=float, default=4.5, help="heave-plate height h_hp [m]")
    p.add_argument("--wind-speed", type=float, default=13.9, help="hub-height mean wind speed [m/s]")
    p.add_argument("--cache-dir", default=None, help="hydrodynamics cache directory")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def compute(dm, wind_speed: float, case):
    """Indicators of a design model at one wind speed (drag and gains from the case's fixed point)."""
    result = solve_wind_speed(dm, [case]).cases[0]
    lin, _ = linear_model(dm, wind_speed)
    lin_d = with_linear_damping(lin, result.platform_damping)
    cl = closed_loop(lin_d, result.gains)
    t = dm.turbine
    # Keel to well above the hub: the optimum's centre of rotation lies near or above the hub.
    z = np.linspace(-dm.design.draft, 1.6 * t.hub_z, 600)
    shape = mode_shape_along(z, t.tower_base_z, t.tower_node_z, t.tower_node_phi)
    omega_wave = 2 * math.pi / WAVE_PERIODS
    force = interpolate_complex(omega_wave, dm.hydro.omega, dm.hydro.excitation)
    disturbance = np.zeros((omega_wave.size, cl.bd.shape[1]), complex)
    disturbance[:, 1:4] = force
    waves = centre_line_response(cl, disturbance, omega_wave, z, shape)
    omega_wind = 2 * math.pi * WIND_FREQUENCIES
    wind_in = np.zeros((omega_wind.size, cl.bd.shape[1]), complex)
    wind_in[:, 0] = 1.0
    wind = centre_line_response(cl, wind_in, omega_wind, z, shape)
    g, _, g_wave = square_plant(lin_d, omega_wave, force)
    u_wave = minimum_control_action(g, g_wave)
    gw, g_wind, _ = square_plant(lin_d, omega_wind, np.zeros((omega_wind.size, 3), complex))
    u_wind = minimum_control_action(gw, g_wind)
    return {
        "wave_periods": WAVE_PERIODS.tolist(),
        "center_of_rotation_z": waves.centre_of_rotation_z.tolist(),
        "surge_pitch_phase_deg": waves.surge_pitch_phase_deg.tolist(),
        "u_min_wave": u_wave.tolist(),
        "wind_frequencies_hz": WIND_FREQUENCIES.tolist(),
        "wind_center_of_rotation_z": wind.centre_of_rotation_z.tolist(),
        "u_min_wind": u_wind.tolist(),
        "system_cog_z": dm.design.system_cog_z,
        "buoyancy_centre_z": dm.design.buoyancy_centre_z,
        "scaling": vars(IndicatorScaling()),
    }, waves, wind


def run(args) -> int:
    if getattr(args, "onshore", False):
        from ..cli import UserError

        raise UserError("indicators need a floating design")
    args.onshore = False
    case = load_case_for(args)
    dm = model_for(args)
    out, _, _ = compute(dm, args.wind_speed, case)
    out = {"spacing": args.spacing, "heave_plate_height": args.heave_plate_height, "wind_speed": args.wind_speed, **out}
    if args.json:
        print_json(out)
    else:
        print(f"d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m, v = {args.wind_speed:g} m/s")
        print("  Tp [s]  centre of rotation z [m]  surge/pitch phase [deg]  U*min wave")
        for tp, zc, ph, u in zip(out["wave_periods"], out["center_of_rotation_z"], out["surge_pitch_phase_deg"], out["u_min_wave"]):
            print(f"  {tp:6.1f}  {zc:24.1f}  {ph:23.1f}  {u:10.3g}")
    return 0
