"""Which hull: the store's designs ranked by lifetime tower-base DEL, with their cost and
lifetime-weighted motions, and the DEL-cost trade-off (the report's ``ranking.csv``, its
"Designs ranked" table and ``tradeoff.png``).

Everything is read from the (masked) store. A design is on the DEL-cost Pareto front when no
other design has both a DEL and a material cost at most its own, one of them lower. Designs
without lifetime aggregates are listed after the ranked ones, with the reason.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from . import cube

# (csv column, table header, store variable, (weighted_std, output) or f(ds, i), scale, table format)
COLUMNS = (
    ("spacing", "d [m]", "spacing", 1.0, "{:g}"),
    ("heave_plate_height", "h_hp [m]", "heave_plate_height", 1.0, "{:g}"),
    ("draft", "draft [m]", "hull_draft", 1.0, "{:.1f}"),
    # How far the heave plates' tops lie below still water: near the edge of the design space
    # they come up to within a few metres, where the linear wave model is least safe (docs/response.md).
    ("heave_plate_top_depth", "plate top depth [m]", lambda ds, i: _value(ds, i, "hull_draft", 1.0) - float(ds["heave_plate_height"].values[i]),
     1.0, "{:.1f}"),
    ("platform_mass_t", "platform [t]", "hull_platform_mass", 1e-3, "{:,.0f}"),
    ("material_cost_meur", "cost [MEUR]", "hull_material_cost", 1e-6, "{:.2f}"),
    ("lifetime_del_mnm", "lifetime DEL [MN m]", "lifetime_del", 1e-6, "{:.1f}"),
    ("normalised_lifetime_del", "DEL / onshore", "normalised_lifetime_del", 1.0, "{:.3f}"),
    ("pitch_std_deg", "pitch STD [deg]", ("weighted_std", "pitch"), math.degrees(1.0), "{:.3f}"),
    ("tower_top_acceleration_std_mps2", "tower-top acc. STD [m/s^2]", ("weighted_std", "tower_top_acceleration"), 1.0, "{:.3f}"),
    ("rotor_speed_std_rpm", "rotor speed STD [rpm]", ("weighted_std", "rotor_speed"), 30.0 / math.pi, "{:.3f}"),
    ("blade_pitch_std_deg", "blade pitch STD [deg]", ("weighted_std", "blade_pitch"), math.degrees(1.0), "{:.3f}"),
)


def _value(ds, i: int, source, scale: float) -> float:
    if callable(source):
        return float(source(ds, i)) * scale
    if isinstance(source, tuple):
        name, output = source
        if name not in ds or "output" not in ds.coords or output not in list(ds["output"].values):
            return math.nan
        return float(ds[name].values[i, list(ds["output"].values).index(output)]) * scale
    if source not in ds and source not in ds.coords:
        return math.nan
    return float(ds[source].values[i]) * scale


def pareto_front(dels: np.ndarray, costs: np.ndarray) -> np.ndarray:
    """True where no other point has DEL <= and cost <= with one of them strictly lower."""
    d, c = np.asarray(dels, float), np.asarray(costs, float)
    ok = np.isfinite(d) & np.isfinite(c)
    front = np.zeros(d.shape, bool)
    for i in np.nonzero(ok)[0]:
        dominated = ok & (d <= d[i]) & (c <= c[i]) & ((d < d[i]) | (c < c[i]))
        front[i] = not dominated.any()
    return front


def ranking(ds) -> tuple[list[dict], list[str]]:
    """(rows of the ranked designs, least lifetime DEL first, each with ``rank`` and
    ``pareto``; lines naming the designs left out and why). ``ds`` masked."""
    from .report import _feasible

    n = ds.sizes["design"]
    dels = np.array([_value(ds, i, "lifetime_del", 1.0) for i in range(n)])
    costs = np.array([_value(ds, i, "hull_material_cost", 1.0) for i in range(n)])
    front = pareto_front(dels, costs)
    feasible = _feasible(ds)
    rows, left_out = [], []
    for i in range(n):
        label = f"d = {ds['spacing'].values[i]:g} m, h_hp = {ds['heave_plate_height'].values[i]:g} m"
        if not feasible[i]:
            left_out.append(f"{label}: infeasible (no hull within the design bounds)")
        elif not np.isfinite(dels[i]):
            status = int(ds["aggregate_status"].values[i]) if "aggregate_status" in ds else cube.PENDING
            left_out.append(f"{label}: no lifetime aggregates ({'a case failed' if status == cube.FAILED else 'cases pending or failed'}, see Gaps)")
        else:
            row = {key: _value(ds, i, source, scale) for key, _, source, scale, _ in COLUMNS}
            row["pareto"] = bool(front[i])
            rows.append(row)
    rows.sort(key=lambda r: r["lifetime_del_mnm"])
    for k, row in enumerate(rows, 1):
        row["rank"] = k
    return rows, left_out


def write_csv(rows: list[dict], path: Path) -> None:
    """The ranking with full precision, one design per line."""
    keys = ["rank"] + [key for key, *_ in COLUMNS] + ["pareto"]
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (repr(row[k]) if isinstance(row[k], float) else row[k]) for k in keys})


def section(rows: list[dict], left_out: list[str]) -> list[str]:
    """Markdown lines of the ranking table."""
    lines = ["Least lifetime tower-base DEL first; the weighted STDs are sqrt(sum p std^2) over the load "
             "cases; P: on the DEL-cost Pareto front (no design both cheaper and of lower DEL). "
             "Full precision in `ranking.csv`.", ""]
    if not rows:
        lines.append("No design has lifetime aggregates.")
    else:
        lines += ["| rank | " + " | ".join(header for _, header, *_ in COLUMNS) + " | P |",
                  "|" + "---|" * (len(COLUMNS) + 2)]
        for row in rows:
            cells = [fmt.format(row[key]) if np.isfinite(row[key]) else "n/a" for key, _, _, _, fmt in COLUMNS]
            lines.append(f"| {row['rank']} | " + " | ".join(cells) + f" | {'P' if row['pareto'] else ''} |")
    if left_out:
        lines += ["", "Not ranked:", ""] + [f"- {m}" for m in left_out]
    return lines


def figure_tradeoff(rows: list[dict], path: Path, params=None) -> None:
    """Lifetime DEL over onshore against the material cost, one marker per design (darker with
    h_hp, labelled with d), the Pareto front joined; ``params`` (HullParameters) gives the unit
    costs named on the axis."""
    from model.parameters import HullParameters

    params = HullParameters() if params is None else params
    from .report import _legend, _plt, _save, _shades

    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    heights = sorted({r["heave_plate_height"] for r in rows})
    y_key = "normalised_lifetime_del" if any(np.isfinite(r["normalised_lifetime_del"]) for r in rows) else "lifetime_del_mnm"
    for h, colour in zip(heights, _shades(len(heights), "Greys")):
        mine = [r for r in rows if r["heave_plate_height"] == h]
        ax.plot([r["material_cost_meur"] for r in mine], [r[y_key] for r in mine], "o", color=colour, mec="k",
                label=f"h_hp = {h:g} m")
        for r in mine:
            ax.annotate(f"{r['spacing']:g}", (r["material_cost_meur"], r[y_key]), textcoords="offset points",
                        xytext=(4, 3), fontsize=7)
    front = sorted((r for r in rows if r["pareto"]), key=lambda r: r["material_cost_meur"])
    if front:
        ax.plot([r["material_cost_meur"] for r in front], [r[y_key] for r in front], "-", color="tab:red", lw=1,
                label="Pareto front (DEL, cost)", zorder=0)
    ax.set_xlabel(f"material cost [MEUR] (concrete {params.concrete_cost:g} EUR/t, steel {params.steel_cost:g} EUR/t)")
    ax.set_ylabel("lifetime tower-base DEL / onshore [-]" if y_key == "normalised_lifetime_del" else "lifetime tower-base DEL [MN m]")
    ax.grid(alpha=0.3)
    _legend(ax, fontsize=8)
    ax.set_title("Fatigue against cost: labels are the column spacing d [m]")
    _save(fig, path)
