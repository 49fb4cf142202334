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
    ("spacing_m", "d [m]", "spacing", 1.0, "{:g}"),
    ("heave_plate_height_m", "h_hp [m]", "heave_plate_height", 1.0, "{:g}"),
    ("draft_m", "draft [m]", "hull_draft", 1.0, "{:.1f}"),
    # How far the heave plates' tops lie below still water: near the edge of the design space
    # they come up to within a few metres, where the linear wave model is least safe (docs/response.md).
    ("heave_plate_top_depth_m", "plate top depth [m]", lambda ds, i: _value(ds, i, "hull_draft", 1.0) - float(ds["heave_plate_height"].values[i]),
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


def ranking(ds) -> tuple[list[dict], list[dict]]:
    """(rows of the ranked designs, least lifetime DEL first, each with ``rank`` and
    ``pareto``; rows of the designs left out, in store order, with what the store has of them
    (NaN where nothing) and ``reason``). ``ds`` masked."""
    from .report import _feasible

    n = ds.sizes["design"]
    dels = np.array([_value(ds, i, "lifetime_del", 1.0) for i in range(n)])
    costs = np.array([_value(ds, i, "hull_material_cost", 1.0) for i in range(n)])
    front = pareto_front(dels, costs)
    feasible = _feasible(ds)
    rows, left_out = [], []
    for i in range(n):
        row = {key: _value(ds, i, source, scale) for key, _, source, scale, _ in COLUMNS}
        if not feasible[i]:
            left_out.append(row | {"reason": "infeasible (no hull within the design bounds)"})
        elif not np.isfinite(dels[i]):
            status = int(ds["aggregate_status"].values[i]) if "aggregate_status" in ds else cube.PENDING
            left_out.append(row | {"reason": f"no lifetime aggregates ({'a case failed' if status == cube.FAILED else 'cases pending or failed'}, see Gaps)"})
        else:
            row["pareto"] = bool(front[i])
            rows.append(row)
    rows.sort(key=lambda r: r["lifetime_del_mnm"])
    for k, row in enumerate(rows, 1):
        row["rank"] = k
    return rows, left_out


def _label(row: dict) -> str:
    return f"d = {row['spacing_m']:g} m, h_hp = {row['heave_plate_height_m']:g} m"


def write_csv(rows: list[dict], path: Path, left_out: list[dict] = ()) -> None:
    """The ranking with full precision, one design per line, every column's unit in its name
    (``_m``, ``_t``, ``_meur``, ``_mnm``, ``_deg``, ``_rpm``, ``_mps2``; ``normalised_lifetime_del``
    is a ratio); then the designs left out, with an empty ``rank`` and ``pareto``, what the
    store has of them (empty where nothing) and ``not_ranked`` saying why, so that the file
    lists every design of the store."""
    keys = ["rank"] + [key for key, *_ in COLUMNS] + ["pareto", "not_ranked"]
    cell = lambda v: ("" if math.isnan(v) else repr(v)) if isinstance(v, float) else v
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: cell(row[k]) for k in keys[:-1]} | {"not_ranked": ""})
        for row in left_out:
            writer.writerow({"rank": "", "pareto": "", "not_ranked": row["reason"]}
                            | {key: cell(row[key]) for key, *_ in COLUMNS})


# [-] designs whose lifetime DEL lies within this of the best are not told apart by the study, a
# reading: the modelling choices measured in docs/response.md move a design's lifetime DEL
# against its neighbours' by 1-4 % (the heave-plate C_D below KC 0.2: +0.7-1.3 %, finding 5; the
# 3P/6P wind over the span instead of one ring moved d = 24 m, h_hp = 1 m from 2.8 % below the
# optimum to 1.3 % above it, 4.1 points, finding 6).
NOT_TOLD_APART = 0.03
PAPER_LARGEST_SPACING = 24.0  # [m] the paper grid's largest d, up to which feasible_edge.toml's pointer applies


def conclusion(rows: list[dict], spacings, heights, rule: str) -> list[str]:
    """Markdown lines: which hull (least lifetime DEL), how far the next ones are, whether the
    best lies on the grid's edge (and the DEL change from its inner neighbour at the same h_hp),
    the cheapest design on the DEL-cost front, and what the comparison includes (each design's
    own controller). ``spacings``, ``heights``: the study grid's values; ``rule``: the floating
    designs' controller rule. From the ranked rows only (a user review asked for a decision
    summary: the ranking table alone left the margins and the grid edge to the reader)."""
    from .report import _count

    if not rows:
        return ["No design has lifetime aggregates, so there is nothing to conclude yet (see Gaps)."]
    label = _label
    best = rows[0]
    over = lambda r: 100 * (r["lifetime_del_mnm"] / best["lifetime_del_mnm"] - 1)
    text = (f"**Least lifetime tower-base DEL: {label(best)}**, {best['lifetime_del_mnm']:.1f} MN m "
            f"({best['normalised_lifetime_del']:.2f} x the onshore turbine's)")
    if len(rows) > 1:
        text += "; next " + ", ".join(f"{label(r)} +{over(r):.1f} %" for r in rows[1:3])
    lines = [text + "."]
    close = [r for r in rows[1:] if r["lifetime_del_mnm"] <= (1 + NOT_TOLD_APART) * best["lifetime_del_mnm"]]
    if close:
        lines.append(f"Within {NOT_TOLD_APART:.0%} of it, inside the 1-4 % by which the modelling choices measured in "
                     f"docs/response.md (findings 5 and 6) move a design's DEL against its neighbours', the study does not "
                     f"tell {_count(len(close), 'design')} apart from it: " + "; ".join(label(r) for r in close) + ".")
    spacings, heights = np.unique(np.asarray(spacings, float)), np.unique(np.asarray(heights, float))
    edges = []
    if spacings.size > 1 and best["spacing_m"] in (spacings[0], spacings[-1]):
        inner = spacings[1] if best["spacing_m"] == spacings[0] else spacings[-2]
        neighbour = next((r for r in rows if r["spacing_m"] == inner and r["heave_plate_height_m"] == best["heave_plate_height_m"]), None)
        edge = f"the {'smallest' if best['spacing_m'] == spacings[0] else 'largest'} spacing of the grid"
        if neighbour is not None:
            edge += (f" (from d = {inner:g} m at the same h_hp the DEL changes by "
                     f"{100 * (best['lifetime_del_mnm'] / neighbour['lifetime_del_mnm'] - 1):+.1f} %)")
        edges.append(edge)
    if heights.size > 1 and best["heave_plate_height_m"] in (heights[0], heights[-1]):
        edges.append(f"the {'lowest' if best['heave_plate_height_m'] == heights[0] else 'highest'} heave-plate height of the grid")
    if edges:
        text = "It lies on " + " and on ".join(edges) + ": a design beyond the grid may be better still"
        if spacings.size > 1 and best["spacing_m"] == spacings[-1] and best["spacing_m"] <= PAPER_LARGEST_SPACING:
            text += (" (`workflows/feasible_edge.toml` walks from d = 23 m to where no hull meets the C55 target; beyond "
                     "the paper's d = 24 m it found lower DELs: docs/response.md, \"Beyond the paper's grid\")")
        lines.append(text + ".")
    front = [r for r in rows if r["pareto"]]
    cheapest = min(front, key=lambda r: r["material_cost_meur"]) if front else None
    if cheapest is not None and cheapest is not best:
        lines.append(f"Cheapest design on the DEL-cost front: {label(cheapest)}, material cost "
                     f"{100 * (cheapest['material_cost_meur'] / best['material_cost_meur'] - 1):+.1f} % against the best's, "
                     f"lifetime DEL +{over(cheapest):.1f} %.")
    if rule == "tuned":
        lines.append("Each design is compared with its own controller, tuned on it (the paper's procedure), so the "
                     "differences between hulls include their controllers' (docs/response.md finding 7: the blade-pitch "
                     "motion at the wave frequency follows the tuning, not the hull).")
    lines.append("Lifetime DEL: the 1 Hz-equivalent tower-base fore-aft DEL of a one-hour record (Wöhler exponent "
                 "m = 4, Dirlik), combined over the load cases as (sum p_j DEL_j^m)^(1/m); material cost: concrete "
                 "and steel at the study's prices (the paper's Table 2 unless its [hull] section sets them; the "
                 "ballast's is not counted).")
    return lines


def section(rows: list[dict], left_out: list[dict]) -> list[str]:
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
        lines += ["", "Not ranked:", ""] + [f"- {_label(row)}: {row['reason']}" for row in left_out]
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
    heights = sorted({r["heave_plate_height_m"] for r in rows})
    y_key = "normalised_lifetime_del" if any(np.isfinite(r["normalised_lifetime_del"]) for r in rows) else "lifetime_del_mnm"
    for h, colour in zip(heights, _shades(len(heights), "Greys")):
        mine = [r for r in rows if r["heave_plate_height_m"] == h]
        ax.plot([r["material_cost_meur"] for r in mine], [r[y_key] for r in mine], "o", color=colour, mec="k",
                label=f"h_hp = {h:g} m")
        for r in mine:
            ax.annotate(f"{r['spacing_m']:g}", (r["material_cost_meur"], r[y_key]), textcoords="offset points",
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
