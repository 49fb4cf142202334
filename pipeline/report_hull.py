"""Drawings of hull designs: one design's plan and elevations (``design --plot``) and the shapes
of a whole design grid (``design --grid --plot`` and the report's ``hull_shapes.png``, paper
Fig. DesignSpace).

A design is drawn from the fields of :class:`model.hull.PlatformDesign` (a mapping: a design's
``to_dict()`` or a store's ``hull_*`` variables); the outline and the ballast cavities come from
:func:`model.hull.hull_geometry` with the default :class:`model.parameters.HullParameters`, the
parameters every study uses. Nothing is solved here: the draft and ballast level are the ones given.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from model.hull import heave_plate_radius, hull_geometry
from model.mooring import MooringDesign
from model.parameters import HullParameters
from model.tower import FLOATING_TOWER_LENGTH
from model.turbine import DTU10MW

WATER, CONCRETE, BALLAST, STEEL = "#d6e9f5", "0.75", "#8c6d46", "#4a6fa5"


def _geometry(design: Mapping, params: HullParameters = HullParameters()):
    return hull_geometry(float(design["spacing"]), float(design["heave_plate_height"]), float(design["draft"]), params)


def _column_outline(x: float, geometry) -> tuple[np.ndarray, np.ndarray]:
    """Closed outline (x, z) of one column with its heave plate, axis at ``x`` [m], in a vertical
    section through the axis (the elevation of a column seen from the side)."""
    plate, column = geometry.outer
    xs = [x - plate.radius, x + plate.radius, x + plate.radius, x + column.radius, x + column.radius,
          x - column.radius, x - column.radius, x - plate.radius, x - plate.radius]
    zs = [plate.z_bottom, plate.z_bottom, plate.z_top, plate.z_top, column.z_top, column.z_top, plate.z_top,
          plate.z_top, plate.z_bottom]
    return np.array(xs), np.array(zs)


def _draw_column_elevation(ax, x: float, geometry, ballast_top_z: float, label: bool,
                           ballast_density: float = HullParameters().ballast_density) -> None:
    xs, zs = _column_outline(x, geometry)
    ax.fill(xs, zs, color=CONCRETE, ec="k", lw=0.8, label="concrete column and heave plate" if label else None)
    first = label
    for cavity in geometry.cavities:
        ax.fill([x - cavity.radius, x + cavity.radius, x + cavity.radius, x - cavity.radius],
                [cavity.z_bottom, cavity.z_bottom, cavity.z_top, cavity.z_top], color="white", ec="0.5", lw=0.4)
        filled = cavity.clipped(-math.inf, ballast_top_z)
        if filled is not None:
            ax.fill([x - filled.radius, x + filled.radius, x + filled.radius, x - filled.radius],
                    [filled.z_bottom, filled.z_bottom, filled.z_top, filled.z_top], color=BALLAST,
                    label=f"ballast ({ballast_density:g} kg/m^3)" if first else None)
            first = False


def figure_hull(design: Mapping, path: Path, params: HullParameters = HullParameters(),
                turbine: DTU10MW = DTU10MW()) -> None:
    """Plan view, hull elevation and system elevation of one design [m].

    Plan: columns, heave plates, tripod struts, fairleads and the mooring lines' directions, the
    wave heading (+x). Hull elevation (the x-z plane, the two columns at 120 and 240 deg behind
    each other): concrete outline, ballast up to ``ballast_top_z``, still water, the centres of
    buoyancy, of the platform's mass and of the whole system's mass, the fairleads. System
    elevation: the same hull with the floating tower and the rotor disc to scale.
    """
    from .report import _legend, _plt, _save  # report imports this module: no import cycle at load time

    plt = _plt()
    geometry = _geometry(design, params)
    d, r, r_hp = geometry.spacing, geometry.column_radius, geometry.heave_plate_radius
    centres = geometry.column_centres()
    mooring = MooringDesign()
    fig, (plan, hull, system) = plt.subplots(1, 3, figsize=(15, 6.6), gridspec_kw={"width_ratios": [1.0, 1.25, 0.75]})

    # Plan view (looking down).
    strut = float(design.get("tripod_strut_width", 6.0))
    for k, (cx, cy) in enumerate(centres):
        length = math.hypot(cx, cy)
        ux, uy = cx / length, cy / length
        nx, ny = -uy * strut / 2, ux * strut / 2
        plan.fill([nx, cx + nx, cx - nx, -nx], [ny, cy + ny, cy - ny, -ny], color=STEEL, alpha=0.8, zorder=3,
                  label="steel tripod" if k == 0 else None)
        plan.add_patch(plt.Circle((cx, cy), r_hp, fc="none", ec="k", ls="--", lw=0.8,
                                  label=f"heave plate, r_hp = {r_hp:.2f} m" if k == 0 else None))
        plan.add_patch(plt.Circle((cx, cy), r, fc=CONCRETE, ec="k", lw=0.8, zorder=2,
                                  label=f"column, r = {r:.2f} m" if k == 0 else None))
    az = np.radians(np.asarray(mooring.azimuths_deg, float))
    fx, fy = mooring.fairlead_radius * np.cos(az), mooring.fairlead_radius * np.sin(az)
    reach = 1.25 * (d + r_hp)
    for k in range(az.size):
        plan.annotate("", xy=(reach * np.cos(az[k]), reach * np.sin(az[k])), xytext=(fx[k], fy[k]),
                      arrowprops={"arrowstyle": "->", "color": "tab:green", "lw": 1.0})
    plan.plot(fx, fy, "o", color="tab:green", ms=4, zorder=4, label=f"fairleads (radius {mooring.fairlead_radius:g} m)")
    plan.annotate("waves, wind (+x)", xy=(-0.35 * reach, -0.92 * reach), xytext=(-0.95 * reach, -0.92 * reach),
                  va="center", fontsize=8, arrowprops={"arrowstyle": "->", "color": "tab:blue"})
    plan.set_xlim(-reach, reach)
    plan.set_ylim(-reach, reach)
    plan.set_aspect("equal")
    plan.set_xlabel("x [m]")
    plan.set_ylabel("y [m]")
    plan.set_title("plan")
    _legend(plan, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)

    # Hull elevation (x-z), zoomed on the hull.
    keel, top = geometry.keel_z, geometry.freeboard
    xs_unique = sorted({round(float(cx), 9) for cx in centres[:, 0]})
    left, right = min(xs_unique) - 1.15 * r_hp, max(xs_unique) + 1.15 * r_hp
    bottom = keel - 0.12 * (top - keel)
    ax_top = top + strut + 10.0
    hull.fill_between([left, right], bottom, 0.0, color=WATER, zorder=0)
    hull.axhline(0.0, color="tab:blue", lw=0.8)
    for k, x in enumerate(xs_unique):
        _draw_column_elevation(hull, x, geometry, float(design["ballast_top_z"]), label=k == 0,
                               ballast_density=params.ballast_density)
    hull.fill([min(xs_unique), max(xs_unique), max(xs_unique), min(xs_unique)], [top, top, top + strut, top + strut],
              color=STEEL, alpha=0.8, label=f"tripod struts ({strut:.1f} m)")
    tower_base = params.tower_base_z
    hull.plot([0, 0], [tower_base, ax_top], color="0.3", lw=4, solid_capstyle="butt", label="tower")
    offset = 0.035 * (right - left)  # side by side: the centres can lie within a metre of each other
    for x, name, z, style in ((-offset, "centre of buoyancy", design["buoyancy_centre_z"], "o"),
                              (0.0, "platform centre of mass", design["platform_cog_z"], "s"),
                              (offset, "system centre of mass", design["system_cog_z"], "D")):
        hull.plot(x, float(z), style, ms=7, mfc="white" if style == "o" else "k", mec="k", zorder=5,
                  label=f"{name}, z = {float(z):.2f} m" + (" (all three on the centreline; drawn apart)" if x > 0 else ""))
    hull.plot(fx, np.full(fx.size, mooring.fairlead_z), "o", color="tab:green", ms=4)  # the two upwind ones coincide
    hull.annotate("", xy=(right - 0.02 * (right - left), keel), xytext=(right - 0.02 * (right - left), 0.0),
                  arrowprops={"arrowstyle": "<->", "color": "k", "lw": 0.8})
    hull.text(right - 0.04 * (right - left), keel / 2, f"draft\n{geometry.draft:.2f} m", ha="right", va="center", fontsize=8)
    hull.text(max(xs_unique), keel + geometry.heave_plate_height / 2, f"h_hp = {geometry.heave_plate_height:g} m",
              ha="center", va="center", fontsize=7)
    hull.set_xlim(left, right)
    hull.set_ylim(bottom, ax_top)
    hull.set_aspect("equal")
    hull.set_xlabel("x [m] (columns at 120 and 240 deg behind each other)")
    hull.set_ylabel("z [m] (still water at 0)")
    hull.set_title("hull elevation")
    _legend(hull, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)

    # System elevation to scale: hull, tower, rotor disc.
    tower_top = tower_base + FLOATING_TOWER_LENGTH
    hub_x, hub_z = -turbine.rotor_cog_upwind, turbine.hub_height
    radius = turbine.rotor_radius
    span = max(radius, d + r_hp) * 1.1
    system.fill_between([-span, span], keel - 10.0, 0.0, color=WATER, zorder=0)
    system.axhline(0.0, color="tab:blue", lw=0.8)
    for x in xs_unique:
        xs, zs = _column_outline(x, geometry)
        system.fill(xs, zs, color=CONCRETE, ec="k", lw=0.6)
    system.plot([0, 0], [tower_base, tower_top], color="0.3", lw=3)
    system.plot([0, hub_x], [tower_top, hub_z], color="0.3", lw=3)
    # The rotor plane is normal to the shaft, tilted nose-up: its top leans downwind (cone neglected).
    tilt_x, tilt_z = radius * math.sin(turbine.shaft_tilt), radius * math.cos(turbine.shaft_tilt)
    system.plot([hub_x - tilt_x, hub_x + tilt_x], [hub_z - tilt_z, hub_z + tilt_z], color="0.2", lw=1.5,
                label=f"rotor disc, R = {radius:.1f} m, shaft tilt {math.degrees(turbine.shaft_tilt):g} deg")
    system.plot(hub_x, hub_z, "o", color="0.2", ms=4)
    system.axhline(float(design["system_cog_z"]), color="k", lw=0.8, ls=":",
                   label=f"system centre of mass {float(design['system_cog_z']):.1f} m")
    system.text(hub_x + 4, hub_z, f"hub {hub_z:g} m", va="center", fontsize=7)
    system.set_xlim(-span, span)
    system.set_ylim(keel - 10.0, hub_z + radius + 10.0)
    system.set_aspect("equal")
    system.set_xlabel("x [m]")
    system.set_title("system elevation")
    _legend(system, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12))

    ballast = float(design["ballast_mass"]) / 1e3
    fig.suptitle(f"d = {d:g} m, h_hp = {geometry.heave_plate_height:g} m: draft {geometry.draft:.2f} m, platform "
                 f"{float(design['platform_mass']) / 1e3:,.0f} t (ballast {ballast:,.0f} t, tripod "
                 f"{float(design['tripod_mass']) / 1e3:,.0f} t), C55 {float(design['c55']):.4g} N m/rad, material "
                 f"cost {float(design['material_cost']) / 1e6:.2f} MEUR", fontsize=10)
    _save(fig, path)


def infeasible_mark(message: str, params: HullParameters = HullParameters()) -> str:
    """A short label (a few words, line-broken) for an InfeasibleDesignError's message, which
    names one of the design routines' failures (model.hull); anything else is 'infeasible'."""
    rules = (("with a draft up to", f"no draft\n<= {params.max_draft:g} m\nreaches C55"),
             ("too stiff", "C55 too high\nat every\ndraft"), ("too heavy", "too heavy:\nnegative\nballast"),
             ("cavities", "ballast\noverflows"))
    return next((mark for key, mark in rules if key in str(message)), "infeasible")


def figure_hull_shapes(designs: Sequence[Mapping], path: Path, marks: Sequence[tuple[float, float, str]] = (),
                       params: HullParameters = HullParameters()) -> None:
    """The hull shapes of a design grid (paper Fig. DesignSpace): one row per heave-plate height,
    in it one column of every spacing (its section through the axis: concrete, cavities and
    ballast), side by side in order of d and all to one scale, so that the draft falling and the
    column widening with d show. ``designs``: mappings of PlatformDesign fields (with
    ``ballast_top_z``); ``marks``: (d, h_hp, text) of designs without a hull (infeasible,
    pending, failed), the text written in their place; ``params`` the hull parameters the designs
    were made with (their walls and lids). Nothing to draw gives a figure saying so."""
    from .report import _legend, _plt, _save

    plt = _plt()
    heights = sorted({float(g["heave_plate_height"]) for g in designs} | {float(h) for _, h, _ in marks})
    if not heights:
        fig, ax = plt.subplots(figsize=(8, 3))
        ax.text(0.5, 0.5, "no design to draw", ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
        _save(fig, path)
        return
    geometries = [(_geometry(g, params), float(g.get("ballast_top_z", -math.inf))) for g in designs]
    spacings = sorted({g.spacing for g, _ in geometries} | {float(d) for d, _, _ in marks})
    gap = 4.0  # [m] between neighbouring sections
    widths = [2 * heave_plate_radius(d, params) for d in spacings]
    positions = np.cumsum([0.0] + [0.5 * (a + b) + gap for a, b in zip(widths[:-1], widths[1:])])
    where = dict(zip(spacings, positions))
    deepest = min((g.keel_z for g, _ in geometries), default=-40.0)
    fig, axes = plt.subplots(len(heights), 1, figsize=(max(8.0, 0.045 * (positions[-1] + widths[-1])), 2.0 + 2.4 * len(heights)),
                             sharex=True, squeeze=False)
    for row, (ax, h) in enumerate(zip(axes[:, 0], heights)):
        ax.fill_between([positions[0] - widths[0], positions[-1] + widths[-1]], deepest - 5, 0.0, color=WATER, zorder=0)
        ax.axhline(0.0, color="tab:blue", lw=0.8)
        first = row == 0
        for g, ballast_top in geometries:
            if math.isclose(g.heave_plate_height, h):
                _draw_column_elevation(ax, where[g.spacing], g, ballast_top, label=first,
                                       ballast_density=params.ballast_density)
                ax.text(where[g.spacing], g.keel_z - 1.5, f"{g.draft:.1f} m", ha="center", va="top", fontsize=7)
                first = False
        for d, hh, text in marks:
            if math.isclose(hh, h):
                ax.text(where[float(d)], 0.5 * deepest, text, ha="center", va="center", fontsize=7, color="tab:red")
        ax.set_ylabel(f"h_hp = {h:g} m\nz [m]")
        ax.set_aspect("equal")
        ax.set_ylim(deepest - 9, params.freeboard + 4)
        ax.grid(alpha=0.3, axis="y")
    axes[-1, 0].set_xticks(positions, [f"{d:g}" for d in spacings])
    axes[-1, 0].set_xlabel("column spacing d [m] (one column of each design, to scale; its draft below the keel)")
    _legend(axes[0, 0], fontsize=7, loc="lower right")
    fig.suptitle("Design space: hull shapes, draft solved for C55 (paper Fig. DesignSpace)")
    _save(fig, path)
