"""``python -m pipeline turbine``: DTU 10 MW steady operation, tower frequencies, Cp table."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from model import rotor, tower
from model.turbine import get_turbine
from model.validation import check_range

from ..output import format_fields, format_table, print_json

POINT_KEYS = (
    "wind_speed", "pitch_deg", "rotor_speed_rpm", "power", "thrust", "cp", "ct",
    "dthrust_dwind", "dthrust_drotor_speed", "dthrust_dpitch",
    "dtorque_dwind", "dtorque_drotor_speed", "dtorque_dpitch",
)
# the units of an operating point's fields (``turbine --json`` carries them as "point_units")
POINT_UNITS = {
    "wind_speed": "m/s", "pitch_deg": "deg", "rotor_speed_rpm": "rpm", "power": "W (electrical)", "thrust": "N",
    "cp": "-", "ct": "-", "dthrust_dwind": "N/(m/s)", "dthrust_drotor_speed": "N/(rad/s)", "dthrust_dpitch": "N/rad",
    "dtorque_dwind": "N m/(m/s)", "dtorque_drotor_speed": "N m/(rad/s)", "dtorque_dpitch": "N m/rad",
    "pitch": "rad", "rotor_speed": "rad/s", "generator_torque": "N m (low-speed shaft)", "torque": "N m (aerodynamic)",
}
TABLE_COLUMNS = [
    ("wind_speed", "v [m/s]", ".3f"),
    ("pitch_deg", "pitch [deg]", ".2f"),
    ("rotor_speed_rpm", "rotor [rpm]", ".3f"),
    ("power_mw", "P_el [MW]", ".3f"),
    ("thrust_kn", "T [kN]", ".0f"),
    ("cp", "Cp", ".4f"),
    ("ct", "Ct", ".4f"),
]


def register(sub) -> None:
    p = sub.add_parser("turbine", help="DTU 10 MW: BEM rotor, steady operation, tower mode, drivetrain")
    p.add_argument("--turbine", default="DTU10MW", help="turbine data set (DTU10MW)")
    p.add_argument("--wind-speed", type=float, action="append", help="wind speed(s) [m/s], 3..25 (repeatable; the coupled model's commands take 4..25)")
    p.add_argument("--cp-table", type=Path, metavar="FILE", help="write the Cp/Ct/Cq surfaces in ROSCO format")
    p.add_argument("--read-cp-table", type=Path, metavar="FILE", help="use a ROSCO Cp/Ct/Cq file instead of the default")
    p.add_argument("--induction", choices=rotor.INDUCTION_CORRECTIONS, default=None,
                   help="BEM momentum relation at high loading: buhl (the committed table, the coupled model's default) "
                        "or hawc2 (HAWC2's and HAWCStab2's cubic, Madsen et al. 2020; the surfaces are solved, ~5 s); "
                        "a study's [rotor] section or the design commands' --induction choose the coupled model's; "
                        "docs/turbine.md")
    p.add_argument("--tracking-tsr", type=float, metavar="TSR",
                   help=f"below rated, track this tip-speed ratio ({rotor.TRACKING_TSR_RANGE[0]:g}..{rotor.TRACKING_TSR_RANGE[1]:g}) "
                        "instead of the Cp optimum (e.g. 8.5, HAWCStab2's DTU 10 MW schedule)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--plot", metavar="FILE", help="draw the Cp surface with the operating trajectory, the steady schedule, "
                   "power and thrust, and the tower modes (format from the suffix: .png, .pdf, .svg, ...)")
    p.add_argument("--reference-schedule", type=Path, metavar="CSV",
                   help="with --plot: a steady schedule to draw beside this model's (columns wind_speed_mps, pitch_deg, "
                        "rotor_speed_rpm; e.g. tests/data/dtu10mw_steady_operation.csv, HAWCStab2)")
    p.set_defaults(func=run)


def point_dict(point: rotor.OperatingPoint) -> dict:
    """The CLI/JSON view of an operating point (SI; pitch in deg and rotor speed in rpm too)."""
    d = {k: getattr(point, k) for k in POINT_KEYS if hasattr(point, k)}
    d["pitch_deg"] = math.degrees(point.pitch)
    d["rotor_speed_rpm"] = point.rotor_speed * 60.0 / (2.0 * math.pi)
    d["pitch"] = point.pitch
    d["rotor_speed"] = point.rotor_speed
    d["generator_torque"] = point.generator_torque
    d["torque"] = point.torque
    return {k: d[k] for k in POINT_KEYS + ("pitch", "rotor_speed", "generator_torque", "torque")}


def summary(turbine_name: str = "DTU10MW", wind_speeds=None, surfaces=None, tracking_tsr: float | None = None,
            induction: str = "buhl") -> dict:
    """The ``turbine --json`` object. ``induction`` only labels where ``surfaces`` came from (the
    relation that solved them, or that they were read from a file)."""
    turbine = get_turbine(turbine_name)
    s = rotor.default_surfaces() if surfaces is None else surfaces
    table = rotor.operating_table(wind_speeds, s, turbine, tracking_tsr)
    floating = tower.floating_tower_mode(turbine)
    onshore = tower.onshore_tower_mode(turbine)
    return {
        "turbine": turbine.name,
        "operating_points": [point_dict(p) for p in table.points],
        "point_units": POINT_UNITS,
        "rated_wind_speed": table.rated_wind_speed,
        "max_cp": table.max_cp,
        "optimal_tsr": table.optimal_tsr,
        "optimal_pitch": table.optimal_pitch,
        "tracking_tsr": table.optimal_tsr if tracking_tsr is None else tracking_tsr,
        "induction_correction": induction,
        "tower_frequency_hz": floating.frequency,
        "onshore_tower_frequency_hz": onshore.frequency,
        "floating_tower_mass": floating.tower_mass,
        "floating_tower_cog_height_above_base": floating.tower_cog_height,
        "drivetrain_inertia": turbine.drivetrain_inertia,
        "air_density": s.air_density,
        "rotor_radius": s.radius,
        "units": SUMMARY_UNITS,  # of the fields above; the points' in point_units
    }


def run(args) -> int:
    from ..cli import UserError, check_figure_path, check_output_path

    for v in args.wind_speed or ():
        check_range("--wind-speed", v, *rotor.WIND_SPEED_RANGE, unit="m/s")
    if args.cp_table is not None:
        check_output_path("--cp-table", args.cp_table)
    if args.reference_schedule is not None and args.plot is None:
        raise UserError("--reference-schedule is drawn by --plot: give --plot FILE too")
    if args.plot is not None:
        if args.cp_table is not None:
            raise UserError("--plot draws the steady operation; give it without --cp-table")
        check_figure_path("--plot", args.plot)
    reference = None
    if args.reference_schedule is not None:
        from ..report_turbine import read_reference_schedule

        if not args.reference_schedule.is_file():
            what = "is a directory, give a file name" if args.reference_schedule.is_dir() else "no such file"
            raise UserError(f"--reference-schedule {args.reference_schedule}: {what}")

        try:
            reference = read_reference_schedule(args.reference_schedule)
        except ValueError as err:  # UnicodeDecodeError included
            raise UserError(f"--reference-schedule {args.reference_schedule}: {err}") from None
        except OSError as err:
            raise UserError(f"--reference-schedule {args.reference_schedule}: {err.strerror or err}") from None
    if args.read_cp_table is not None and not args.read_cp_table.is_file():
        what = "is a directory, give a file name" if args.read_cp_table.is_dir() else "no such file"
        raise UserError(f"--read-cp-table {args.read_cp_table}: {what}")
    if args.read_cp_table is not None and args.induction == "hawc2":
        raise UserError("--induction hawc2 solves the BEM surfaces; give it without --read-cp-table")
    if args.tracking_tsr is not None and args.cp_table is not None:
        raise UserError("--tracking-tsr sets the steady schedule, not the Cp table; give it without --cp-table")
    if args.cp_table is not None and (args.wind_speed or args.json):  # silently ignored until review 2026-12-25
        given = " and ".join(flag for flag, value in (("--wind-speed", args.wind_speed), ("--json", args.json)) if value)
        raise UserError(f"{given} select{'s' if ' and ' not in given else ''} the steady schedule's output, which "
                        "--cp-table does not print; give it without --cp-table")
    turbine = get_turbine(args.turbine)
    surfaces = None
    if args.read_cp_table is not None:
        try:
            text = args.read_cp_table.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:  # a binary file (a traceback until the review of 2026-12-24)
            raise UserError(f"--read-cp-table {args.read_cp_table}: not a text file (byte {err.start} is not UTF-8); "
                            "give a ROSCO Cp_Ct_Cq text table") from None
        surfaces = rotor.parse_rosco_table(text, f"--read-cp-table {args.read_cp_table}", turbine.rotor_radius)
    if args.tracking_tsr is not None:
        s = rotor.default_surfaces() if surfaces is None else surfaces  # a read table's range may be narrower
        check_range("--tracking-tsr", args.tracking_tsr, max(rotor.TRACKING_TSR_RANGE[0], float(s.tsr[0])),
                    min(rotor.TRACKING_TSR_RANGE[1], float(s.tsr[-1])))
    if args.induction == "hawc2":
        print("solving the BEM surfaces with the HAWC2 induction relation (about 5 s)", file=sys.stderr)
        surfaces = rotor.hawc2_surfaces()
    if args.cp_table is not None:
        s = rotor.default_surfaces() if surfaces is None else surfaces
        text = rotor.format_rosco_table(s)
        try:
            args.cp_table.write_text(text)
        except OSError as err:
            raise UserError(f"--cp-table {args.cp_table}: {err.strerror or err}") from None
        print(f"wrote {args.cp_table} ({s.tsr.size} TSR x {s.pitch.size} pitch)")
        return 0
    label = "from --read-cp-table" if args.read_cp_table is not None else (args.induction or "buhl")
    result = summary(turbine.name, args.wind_speed, surfaces, args.tracking_tsr, label)
    if args.plot is not None:
        from ..report_turbine import figure_turbine

        s = rotor.default_surfaces() if surfaces is None else surfaces
        figure_turbine(s, rotor.operating_table(args.wind_speed, s, turbine, args.tracking_tsr), tower.floating_tower_mode(turbine),
                       tower.onshore_tower_mode(turbine), Path(args.plot), reference,
                       args.reference_schedule.name if args.reference_schedule is not None else "reference")
        print(f"written: {args.plot} (turbine figure)", file=sys.stderr)
    if args.json:
        print_json(result)
        return 0
    rows = [dict(p, power_mw=p["power"] / 1e6, thrust_kn=p["thrust"] / 1e3) for p in result["operating_points"]]
    print(format_table(rows, TABLE_COLUMNS))
    below = [p["wind_speed"] for p in result["operating_points"] if p["wind_speed"] < turbine.cut_in_wind_speed]
    if below:  # the schedule is defined down to 3 m/s, the turbine runs from cut-in
        print(f"note: {', '.join(f'{v:g}' for v in below)} m/s below the {turbine.cut_in_wind_speed:g} m/s cut-in: the "
              "schedule continued (minimum rotor speed, best pitch); a negative power means the rotor would draw power "
              "there", file=sys.stderr)
    keys = ("rated_wind_speed", "max_cp", "optimal_tsr", "tracking_tsr", "induction_correction", "tower_frequency_hz", "onshore_tower_frequency_hz",
            "floating_tower_mass", "floating_tower_cog_height_above_base", "drivetrain_inertia")
    print("\n".join(format_fields({k: result[k] for k in keys}, SUMMARY_UNITS)))
    return 0


# The tower frequencies are of the tower alone, clamped at its base with the RNA on top (issue 3's
# definition); on the floater the coupled tower mode is higher (`linearize`: about 0.6 Hz).
SUMMARY_UNITS = {"rated_wind_speed": "m/s", "max_cp": "-", "optimal_tsr": "-", "tracking_tsr": "-", "induction_correction": "",
                 "tower_frequency_hz": "Hz (floating tower clamped at its base, with the RNA; the coupled mode on the "
                                       "platform: linearize)",
                 "onshore_tower_frequency_hz": "Hz (clamped, with the RNA)", "floating_tower_mass": "kg",
                 "floating_tower_cog_height_above_base": "m", "drivetrain_inertia": "kg m^2 (low-speed shaft)",
                 "optimal_pitch": "rad", "air_density": "kg/m^3", "rotor_radius": "m"}
