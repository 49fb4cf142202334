"""Printing helpers shared by the CLI commands: JSON, aligned tables, progress on stderr."""

from __future__ import annotations

import json
import math
import sys
import time
from typing import Iterable, Mapping


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        try:
            return _clean(value.item())
        except (ValueError, AttributeError):
            pass
    return value


def print_json(obj) -> None:
    """Print one JSON document (NaN/inf become null so the output stays valid JSON)."""
    print(json.dumps(_clean(obj), indent=2))


def format_table(rows: Iterable[Mapping[str, object]], columns: list[tuple[str, str, str]]) -> str:
    """Aligned text table; ``columns`` are (key, header, format spec). Numbers are right-aligned,
    a column of text only (names, descriptions) left-aligned."""
    rows = list(rows)
    cells = [[h for _, h, _ in columns]]
    for row in rows:
        cells.append([format(row[k], f) if isinstance(row[k], (int, float)) else str(row[k]) for k, _, f in columns])
    widths = [max(len(r[i]) for r in cells) for i in range(len(columns))]
    text = [bool(rows) and all(isinstance(row[k], str) for row in rows) for k, _, _ in columns]
    lines = ["  ".join(c.ljust(w) if left else c.rjust(w) for c, w, left in zip(r, widths, text)).rstrip() for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_fields(fields: Mapping[str, object], units: Mapping[str, str] | None = None, prefix: str = "") -> list[str]:
    """``name  value [unit]`` lines, nested mappings flattened as ``outer.inner`` (the unit of a
    nested entry is looked up by its full name, then by the outer name), numbers as 6 digits."""
    units = units or {}
    rows = []

    def walk(mapping, path, unit_of_parent):
        for key, value in mapping.items():
            name = f"{path}{key}"
            unit = units.get(name, unit_of_parent)
            if isinstance(value, Mapping):
                walk(value, f"{name}.", units.get(name, unit_of_parent))
                continue
            value = _clean(value)
            if isinstance(value, float):
                text = f"{value:.6g}"
            elif value is None:
                text = "-"
            else:
                text = str(value)
            rows.append((name, text + (f" [{unit}]" if unit and value is not None and not isinstance(value, str) else "")))

    walk(fields, prefix, "")
    width = max((len(n) for n, _ in rows), default=0)
    return [f"{n.ljust(width)}  {t}" for n, t in rows]


def panel_solve_progress(label: str, stream=None):
    """A ``progress(done, total)`` callback for a panel solve (model.hydrodynamics): one line on
    stderr after about every tenth of the frequencies and after the last, with the elapsed time
    and an estimate of what is left (stdout stays the result). The estimate uses the rate since
    the previous line: the low frequencies come first and, in finite depth, take about twice as
    long as the deep-water ones, so the rate from the start would overstate what is left."""
    stream = sys.stderr if stream is None else stream
    t0 = time.perf_counter()
    last = [0, t0]  # frequencies done and time at the previous line

    def report(done: int, total: int) -> None:
        if done < total and done - last[0] < max(1, total // 10):
            return
        now = time.perf_counter()
        rate = (now - last[1]) / (done - last[0]) if done > last[0] else 0.0
        last[:] = [done, now]
        left = f", about {rate * (total - done):.0f} s left" if done < total else ""
        print(f"{label}: {done}/{total} frequencies solved ({now - t0:.0f} s{left})", file=stream, flush=True)

    return report
