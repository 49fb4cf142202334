"""``python -m pipeline design``: the hull design routines for one design or the paper's grid."""

from __future__ import annotations

import sys
from pathlib import Path

from model.hull import design_platform, paper_grid
from model.validation import InfeasibleDesignError

from ..cube import HULL_UNITS
from ..output import format_fields, format_table, print_json
from ..study import hull_parameters_from_options
from .linearize import HEIGHT_HELP, HULL_HELP, SPACING_HELP

TABLE_COLUMNS = [
    ("spacing", "d [m]", ".1f"),
    ("heave_plate_height", "h_hp [m]", ".1f"),
    ("column_radius", "r [m]", ".2f"),
    ("heave_plate_radius", "r_hp [m]", ".2f"),
    ("draft", "draft [m]", ".2f"),
    ("displaced_volume", "V [m3]", ".0f"),
    ("platform_mass", "m_ptfm [t]", ",.0f"),
    ("platform_cog_z", "z_G,ptfm [m]", ".2f"),
    ("ballast_mass", "ballast [t]", ",.0f"),
    ("tripod_mass", "tripod [t]", ",.0f"),
    ("c55", "C55 [Nm/rad]", ".4g"),
    ("material_cost", "cost [MEUR]", ".2f"),
]


def register(sub) -> None:
    p = sub.add_parser("design", help="hull design routines: draft, masses, hydrostatics, cost")
    p.add_argument("--spacing", type=float, help=SPACING_HELP)
    p.add_argument("--heave-plate-height", type=float, help=HEIGHT_HELP)
    p.add_argument("--grid", action="store_true", help="the paper's 30-design grid instead of one design")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--hull", action="append", metavar="KEY=VALUE", help=HULL_HELP)
    p.add_argument("--plot", metavar="FILE", help="draw the design (plan, hull and system elevations) or, with --grid, the "
                   "hull shapes of the grid (format from the suffix: .png, .pdf, .svg, ...)")
    p.set_defaults(func=run)


def _row(design) -> dict:
    return design.to_dict()


def _table_row(row: dict) -> dict:
    scaled = dict(row)
    for key in ("platform_mass", "ballast_mass", "tripod_mass"):
        scaled[key] = row[key] / 1e3
    scaled["material_cost"] = row["material_cost"] / 1e6
    return scaled


def run(args) -> int:
    from ..cli import UserError, check_figure_path

    if args.grid and (args.spacing is not None or args.heave_plate_height is not None):
        raise UserError("--grid runs the paper's 30 designs: give it without --spacing/--heave-plate-height")
    if args.plot is not None:
        check_figure_path("--plot", args.plot)  # before anything is drawn
    params = hull_parameters_from_options(args.hull)
    if args.grid:
        rows, failures, in_grid_order = [], [], []
        for d, h in paper_grid():
            try:
                rows.append(_row(design_platform(d, h, params)))
                in_grid_order.append(rows[-1])
            except InfeasibleDesignError as err:
                failures.append({"spacing": d, "heave_plate_height": h, "error": str(err)})
                in_grid_order.append(failures[-1])
        if args.json:
            print_json(in_grid_order)  # the grid's order, an infeasible design in its place
        else:
            print(format_table([_table_row(r) for r in rows], TABLE_COLUMNS))
            for f in failures:
                print(f"infeasible: d={f['spacing']:g} m, h_hp={f['heave_plate_height']:g} m: {f['error']}")
        if args.plot is not None:
            from ..report_hull import figure_hull_shapes, infeasible_mark

            marks = [(f["spacing"], f["heave_plate_height"], infeasible_mark(f["error"], params)) for f in failures]
            figure_hull_shapes(rows, Path(args.plot), marks, params)
            print(f"written: {args.plot} (hull shapes)", file=sys.stderr)
        return 0  # infeasible designs are results of the design routines, listed above
    if args.spacing is None or args.heave_plate_height is None:
        raise UserError("give --spacing and --heave-plate-height, or --grid")
    row = _row(design_platform(args.spacing, args.heave_plate_height, params))
    if args.json:
        print_json(row)
    else:
        print("\n".join(format_fields(row, HULL_UNITS)))
    if args.plot is not None:
        from ..report_hull import figure_hull

        figure_hull(row, Path(args.plot), params)
        print(f"written: {args.plot} (design drawing)", file=sys.stderr)
    return 0
