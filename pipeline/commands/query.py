"""``python -m pipeline query PATH [--var NAME ...] [--sel dim=value ...] [--format table|csv|json]``.

Without --var: the store's variables with their dimensions and units. With --var: the values,
one row per coordinate combination (the table's headers carry the units; CSV and JSON keep the
plain names). ``--sel`` takes dimension or coordinate names: design,
wind_speed, sea_state, output, frequency, and also spacing / heave_plate_height (select designs)
and peak_period (with wind_speed; only the matching (wind speed, sea state) rows are printed).
One name given several times selects each of its values (``--sel output=pitch --sel
output=surge``); different names all apply. Numeric values match a coordinate within 1e-5
relative (a value read off the table's six digits matches); strings match exactly; a value that
matches nothing is an error naming the nearest values. A dimension the selected variables do not
have (e.g. ``design`` of ``onshore_lifetime_del``) is an error naming the variables' dimensions.

Results whose status is not done (a failed or pending case, indicator, onshore case, time-domain
run or aggregate) read NaN, as the report masks them, with a note saying how many; ``--raw``
prints the stored payloads (a failed case keeps its numbers for diagnosis; ``--var case_status``
and ``case_message`` say why).
"""

from __future__ import annotations

import csv
import io
import json
import sys

import numpy as np

from ..cli import UserError
from ..output import _clean, format_table


def register(sub) -> None:
    p = sub.add_parser("query", help="print variables of a study store as a table, CSV or JSON")
    p.add_argument("store", help="Zarr store written by `submit`")
    p.add_argument("--var", action="append", default=[], metavar="NAME", help="variable (repeatable)")
    p.add_argument("--sel", action="append", default=[], metavar="DIM=VALUE",
                   help="selection (repeatable; a name repeated selects each of its values)")
    p.add_argument("--format", choices=("table", "csv", "json"), default="table",
                   help="output format (default table, whose headers carry the units; CSV and JSON keep the plain names "
                        "for programs, `query STORE` lists the units; a missing or non-finite value is NaN in the table, "
                        "empty in CSV, null in JSON)")
    p.add_argument("--raw", action="store_true",
                   help="print the stored values of results that are not done (failed or pending) instead of NaN")
    p.set_defaults(func=run)


def _parse_sel(items: list[str]) -> list[tuple[str, str]]:
    out = []
    for item in items:
        if "=" not in item:
            raise UserError(f"--sel {item!r}: expected DIM=VALUE")
        k, v = item.split("=", 1)
        out.append((k.strip(), v.strip()))
    return out


def _match(coord, text: str, name: str) -> np.ndarray:
    values = np.asarray(coord.values)
    if values.dtype.kind in "fiu":
        try:
            x = float(text)
        except ValueError:
            raise UserError(f"--sel {name}={text}: not a number") from None
        # 1e-5: the table prints six significant digits (rounding is at most 5e-6 relative)
        mask = np.isclose(values.astype(float), x, rtol=1e-5, atol=1e-12)
    else:
        mask = np.array([str(v) for v in values.ravel()]).reshape(values.shape) == text
    if not mask.any():
        unique = np.unique(values)
        if values.dtype.kind in "fiu" and unique.size > 20:  # e.g. 818 frequencies: the neighbours of the value
            k = int(np.searchsorted(unique, x))
            near = ", ".join(f"{v:.6g}" for v in unique[max(k - 2, 0):k + 2])
            raise UserError(f"--sel {name}={text}: no such value ({unique.size} values from {unique[0]:.6g} to "
                            f"{unique[-1]:.6g}; nearest: {near})")
        shown = ", ".join(map(str, unique[:20])) + (f", ... ({unique.size} values)" if unique.size > 20 else "")
        raise UserError(f"--sel {name}={text}: no such value (available: {shown})")
    return mask


MASK = "__sel_mask_{}"  # coordinate names of the row masks of 2-D selections (dropped from the output)


def select(ds, sel: list[tuple[str, str]], full=None, names: list[str] | None = None):
    """Apply ``--sel`` items to ``ds`` (the selected variables). 1-D coordinates select by index;
    a 2-D coordinate (peak_period over wind_speed x sea_state) keeps the wind speeds and sea
    states where it matches anywhere and adds a boolean row mask (coordinate ``MASK``) that
    :func:`rows_of` applies, so only matching (wind speed, sea state) rows are printed."""
    full = ds if full is None else full
    names = list(ds.data_vars) if names is None else names
    values: dict[str, list[str]] = {}
    for name, text in sel:  # a name repeated: any of its values
        values.setdefault(name, []).append(text)
    for k, (name, texts) in enumerate(values.items()):
        if name not in ds.coords and name not in ds.dims:
            if name in full.coords or name in full.dims:
                dims = ", ".join(dict.fromkeys(d for n in names for d in ds[n].dims)) or "none, a scalar"
                raise UserError(f"--sel {name}: {', '.join(names)} has no dimension or coordinate {name!r} "
                                f"(dimensions: {dims})")
            raise UserError(f"--sel {name}: unknown; use one of {', '.join(sorted(set(full.coords) | set(full.dims)))}")
        coord = ds[name]
        mask = np.logical_or.reduce([_match(coord, text, name) for text in texts])
        if coord.ndim == 1:
            ds = ds.isel({coord.dims[0]: np.nonzero(mask)[0]})
        else:  # e.g. peak_period(wind_speed, sea_state): keep the rows where it matches
            keep = {d: np.nonzero(mask.any(axis=tuple(a for a in range(mask.ndim) if a != n)))[0]
                    for n, d in enumerate(coord.dims)}
            mask = mask[np.ix_(*keep.values())]
            ds = ds.isel(keep).assign_coords({MASK.format(k): (coord.dims, mask)})
    return ds


def rows_of(sub, names: list[str]) -> list[dict]:
    """One dict per coordinate combination of the selected variables (rows masked out by a 2-D
    selection dropped)."""
    if all(sub[n].ndim == 0 for n in names):
        return [{n: _clean(sub[n].values.item()) for n in names}]
    frame = sub.to_dataframe().reset_index()
    masks = [c for c in frame.columns if str(c).startswith(MASK.format(""))]
    if masks:
        frame = frame[frame[masks].astype(bool).all(axis=1)]
    dims = {d for n in names for d in sub[n].dims}  # a scalar among them is repeated on every row
    keep = [c for c in frame.columns if c not in masks and (c in dims or c in names or c in sub.coords)]
    return [{k: _clean(v) for k, v in r.items()} for r in frame[keep].to_dict(orient="records")]


def run(args) -> int:
    from ..store import damaged_store_errors, open_dataset, open_store

    open_store(args.store)
    with damaged_store_errors(args.store):
        ds = open_dataset(args.store)  # reads the coordinates
    if not args.var:
        if args.sel:
            raise UserError("--sel needs --var (without --var, query lists the variables)")
        # the data variables, then the coordinates (also --var and --sel names, e.g. probability, output_unit)
        rows = [{"variable": n, "kind": kind, "dims": ",".join(ds[n].dims) or "()", "units": ds[n].attrs.get("units", ""),
                 "description": ds[n].attrs.get("long_name", "")}
                for kind, names in (("data", sorted(ds.data_vars)), ("coordinate", sorted(ds.coords))) for n in names]
        return _emit(rows, ["variable", "kind", "dims", "units", "description"], args.format)
    for name in args.var:
        if name not in ds.variables:
            raise UserError(f"--var {name}: unknown variable; `query {args.store}` lists them")
    sel = _parse_sel(args.sel)
    with damaged_store_errors(args.store):
        stored = select(ds[args.var], sel, ds, args.var).load()
        sub = stored if args.raw else select(_masked(ds)[args.var], sel, ds, args.var).load()
    hidden = sum(int(np.sum(np.isnan(sub[n].values) & ~np.isnan(stored[n].values)))
                 for n in args.var if sub[n].dtype.kind == "f")
    if hidden:
        print(f"note: {hidden} value(s) of results not done (failed or pending) read NaN; --raw prints what the store "
              "holds, --var case_status (or the variable's own *_status) says which", file=sys.stderr)
    rows = rows_of(sub, args.var)
    all_dims = {d for n in args.var for d in sub[n].dims}
    repeated = [n for n in args.var if set(sub[n].dims) < all_dims]
    if repeated and len(rows) > 1:  # joined on one table: a sum over its rows would count them again
        for n in repeated:
            print(f"note: {n} does not depend on {', '.join(sorted(all_dims - set(sub[n].dims)))}: its value repeats "
                  "over them in these rows (query it alone for one value per row)", file=sys.stderr)
    columns = list(rows[0]) if rows else args.var
    units = {c: str(sub[c].attrs.get("units", "")) for c in columns if c in sub.variables}
    return _emit(rows, columns, args.format, units)


def _masked(ds):
    """The store with every result that is not done set to NaN (:func:`pipeline.report.masked`,
    which needs the status variables alongside)."""
    from ..report import masked

    return masked(ds)


def _emit(rows: list[dict], columns: list[str], fmt: str, units: dict[str, str] | None = None) -> int:
    """Rows as JSON or CSV (plain variable names, for programs; `query STORE` lists the units) or
    as a table whose headers carry the units (``name [unit]``)."""
    units = units or {}
    if fmt == "json":
        print(json.dumps(rows, indent=2, default=str))
    elif fmt == "csv":
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
        sys.stdout.write(buf.getvalue())
    else:
        # per-output variables: the unit of the rows' output_unit column if they share one, else
        # the header names that column (a bare "psd" beside output_unit "m" read as metres; review 2026-12-25)
        shared = {r.get("output_unit") for r in rows}
        per_output = shared.pop() if len(shared) == 1 and None not in shared else "output_unit"
        def resolved(unit: str) -> str:  # e.g. psd's "(output unit)^2/Hz" -> "(rad)^2/Hz" for output=pitch
            if unit == "see output_unit":
                return per_output
            if "output unit" in unit:
                return unit.replace("output unit", per_output)
            return unit

        units = {c: resolved(u) for c, u in units.items()}
        headers = [f"{c} [{units[c]}]" if units.get(c) and units[c] not in ("1", "-") else c for c in columns]
        print(format_table([{k: ("NaN" if r.get(k) is None else r.get(k)) for k in columns} for r in rows],
                           [(c, h, ".6g") for c, h in zip(columns, headers)]))
    return 0
