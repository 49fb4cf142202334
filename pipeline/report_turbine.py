"""The turbine figure of ``python -m pipeline turbine --plot``: the rotor's Cp surface with the
operating trajectory, the steady schedule (rotor speed, blade pitch, power, thrust) over the
wind speed, optionally against a reference schedule (e.g. the HAWCStab2 one of
``tests/data/dtu10mw_steady_operation.csv``), and the first fore-aft mode of both towers.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

REFERENCE_COLUMNS = ("wind_speed_mps", "pitch_deg", "rotor_speed_rpm")


def read_reference_schedule(path: Path) -> dict[str, np.ndarray]:
    """A steady schedule CSV (``#`` comment lines, then a header with at least
    wind_speed_mps, pitch_deg, rotor_speed_rpm; other columns are ignored). Raises ValueError
    naming what is wrong (a missing column, or the row and column of a bad value)."""
    text = Path(path).read_text(encoding="utf-8-sig")
    lines = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    reader = csv.DictReader(lines, skipinitialspace=True)
    rows = list(reader)
    if not rows:
        raise ValueError("no data rows")
    missing = [c for c in REFERENCE_COLUMNS if c not in (reader.fieldnames or [])]
    if missing:
        raise ValueError(f"missing column(s) {', '.join(missing)}; expected {', '.join(REFERENCE_COLUMNS)}")
    values = {c: [] for c in REFERENCE_COLUMNS}
    for n, row in enumerate(rows, 1):
        if None in row:  # csv puts the fields beyond the header's under the key None
            raise ValueError(f"data row {n} has more fields than the header's {len(reader.fieldnames)}")
        if any(v is None for v in row.values()):
            raise ValueError(f"data row {n} has fewer fields than the header's {len(reader.fieldnames)}")
        for c in REFERENCE_COLUMNS:
            try:
                x = float(row[c])
            except ValueError:
                raise ValueError(f"data row {n}, {c}: {row[c]!r} is not a number") from None
            if not math.isfinite(x):
                raise ValueError(f"data row {n}, {c}: {row[c]!r} is not finite")
            values[c].append(x)
    return {c: np.array(v) for c, v in values.items()}


def figure_turbine(surfaces, table, floating, onshore, path: Path, reference: dict | None = None,
                   reference_label: str = "reference") -> None:
    """Cp(TSR, pitch) contours with the steady operating points; rotor speed and blade pitch
    [rpm, deg], electrical power and thrust [MW, kN] over the wind speed [m/s] with the rated
    wind speed marked (and ``reference`` drawn as points: read_reference_schedule's dict); the
    floating and onshore towers' first fore-aft mode shapes with their frequencies [Hz]."""
    from .report import _legend, _plt, _save

    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    cp_ax, schedule, loads, modes = axes.ravel()
    points = table.points
    v = np.array([p.wind_speed for p in points])
    rpm = np.array([p.rotor_speed for p in points]) * 30.0 / math.pi
    pitch = np.degrees([p.pitch for p in points])

    cp = np.where(surfaces.cp > 0, surfaces.cp, np.nan)
    filled = cp_ax.contourf(surfaces.tsr, np.degrees(surfaces.pitch), cp.T, levels=np.linspace(0.0, 0.5, 11), cmap="viridis")
    fig.colorbar(filled, ax=cp_ax, label="Cp [-]")
    cp_ax.plot([p.tsr for p in points], pitch, "o-", color="white", mec="k", ms=4, lw=1, label="steady operation")
    cp_ax.plot(table.optimal_tsr, math.degrees(table.optimal_pitch), "*", color="tab:red", ms=12,
               label=f"Cp max {table.max_cp:.3f} at TSR {table.optimal_tsr:.2f}")
    cp_ax.set_xlabel("tip-speed ratio [-]")
    cp_ax.set_ylabel("blade pitch [deg]")
    cp_ax.set_ylim(np.degrees(surfaces.pitch[0]), min(np.degrees(surfaces.pitch[-1]), 30.0))
    cp_ax.set_title("power coefficient (BEM) and the operating trajectory")
    _legend(cp_ax, fontsize=8, loc="upper right")

    schedule.plot(v, rpm, ".-", color="tab:blue", label="rotor speed (this model)")
    twin = schedule.twinx()
    twin.plot(v, pitch, ".-", color="tab:orange", label="blade pitch (this model)")
    if reference is not None:
        schedule.plot(reference["wind_speed_mps"], reference["rotor_speed_rpm"], "o", mfc="none", color="tab:blue",
                      label=f"rotor speed ({reference_label})")
        twin.plot(reference["wind_speed_mps"], reference["pitch_deg"], "s", mfc="none", color="tab:orange",
                  label=f"blade pitch ({reference_label})")
    for ax in (schedule, loads):
        ax.axvline(table.rated_wind_speed, color="0.5", ls="--", lw=0.8)
        ax.set_xlabel("wind speed [m/s]")
        ax.grid(alpha=0.3)
    schedule.text(table.rated_wind_speed, 0.02, f" rated {table.rated_wind_speed:.2f} m/s", transform=schedule.get_xaxis_transform(),
                  fontsize=8, color="0.4")
    schedule.set_ylabel("rotor speed [rpm]", color="tab:blue")
    twin.set_ylabel("blade pitch [deg]", color="tab:orange")
    handles = schedule.get_legend_handles_labels()[0] + twin.get_legend_handles_labels()[0]
    schedule.legend(handles, [h.get_label() for h in handles], fontsize=8, loc="center right")
    schedule.set_title("steady schedule")

    loads.plot(v, np.array([p.power for p in points]) / 1e6, ".-", color="tab:green", label="electrical power")
    twin = loads.twinx()
    twin.plot(v, np.array([p.thrust for p in points]) / 1e3, ".-", color="tab:purple", label="rotor thrust")
    loads.set_ylabel("electrical power [MW]", color="tab:green")
    twin.set_ylabel("rotor thrust [kN]", color="tab:purple")
    loads.set_title("power and thrust")

    for mode, colour, name in ((floating, "tab:red", "floating tower"), (onshore, "0.3", "onshore tower")):
        modes.plot(mode.phi, mode.heights, color=colour, label=f"{name}: {mode.frequency:.3f} Hz, {mode.tower_mass / 1e3:,.0f} t")
    modes.set_xlabel("mode shape phi [-] (1 at the tower top)")
    modes.set_ylabel("height above the tower base [m]")
    modes.set_title("first fore-aft mode, clamped base, RNA on top")
    modes.grid(alpha=0.3)
    _legend(modes, fontsize=8, loc="upper left")
    _save(fig, path)
