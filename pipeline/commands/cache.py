"""``python -m pipeline cache``: the hydrodynamics cache's entries, and removing those this code
can never read again (``--prune``)."""

from __future__ import annotations

import math

from ..output import format_table, print_json
from .linearize import CACHE_DIR_HELP


def register(sub) -> None:
    p = sub.add_parser("cache", help="list the hydrodynamics cache's entries; --prune removes those of other code")
    p.add_argument("--cache-dir", default=None, help=CACHE_DIR_HELP)
    p.add_argument("--prune", action="store_true",
                   help="remove entries written by other code (another version of this project's solver or cache code, "
                        "of Capytaine or of the numerical settings) and unreadable ones, with their digests, and writers' "
                        "temporary files older than an hour; lock files stay")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..cli import UserError, check_not_empty
    from ..hydro_cache import cache_directory, list_entries, prune

    if args.cache_dir is not None:
        check_not_empty("--cache-dir", args.cache_dir)
    directory = cache_directory(args.cache_dir)
    if directory.exists() and not directory.is_dir():
        raise UserError(f"--cache-dir {directory}: exists and is not a directory")
    removed = prune(directory) if args.prune else []
    rows = list_entries(directory) if directory.is_dir() else []
    if args.json:  # deep water as "inf" (JSON has no infinity; null is a missing attribute)
        rows_out = [{**r, "water_depth": "inf"} if isinstance(r.get("water_depth"), float) and math.isinf(r["water_depth"])
                    else r for r in rows]
        print_json({"cache_dir": str(directory), "entries": rows_out, "removed": removed})
        return 0
    print(f"hydrodynamics cache {directory}" + ("" if directory.is_dir() else " (does not exist yet)"))
    if removed:
        print(f"removed {len(removed)} entr{'y' if len(removed) == 1 else 'ies'} of other code or unreadable")
    if rows:
        columns = [("file", "file", ""), ("spacing", "d [m]", "g"), ("heave_plate_height", "h_hp [m]", "g"),
                   ("draft", "draft [m]", ".2f"), ("mesh_size", "mesh [m]", "g"), ("water_depth", "depth [m]", "g"),
                   ("frequencies", "frequencies", "d"), ("kB", "kB", ".0f"), ("modified", "written (UTC)", ""),
                   ("state", "state", "")]
        shown = []
        for r in rows:
            row = {k: ("-" if r.get(k) is None else r[k]) for k, _, _ in columns}  # an unreadable entry: its file only
            row["kB"] = r["bytes"] / 1e3
            if isinstance(row["water_depth"], float) and math.isinf(row["water_depth"]):
                row["water_depth"] = "deep"
            shown.append(row)
        print(format_table(shown, columns))
    other = [r for r in rows if r["state"] != "current"]
    total = sum(r["bytes"] for r in rows) / 1e6
    print(f"{len(rows)} entr{'y' if len(rows) == 1 else 'ies'}, {total:.1f} MB; "
          + (f"{len(other)} of other code or unreadable (never read by this code): --prune removes them"
             if other else "all written by this code"))
    return 0
