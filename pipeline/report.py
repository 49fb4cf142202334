"""Report of a study store: the paper's figures (PNG) and a Markdown page with a claims table.

Everything is read from the store (``pipeline.store.open_dataset``); nothing is recomputed.
Missing or failed cases are NaN in the store: they leave gaps in the curves and are listed on
the page. Figures (paper numbering in brackets):

- ``design_space.png`` column radius, draft and material cost vs d per h_hp [Fig. 3];
- ``hull_shapes.png`` one column of every design to scale, per h_hp, with its ballast [Fig. 3's
  hull sketches] (:mod:`pipeline.report_hull`; the outline from the stored draft);
- ``weighted_response.png`` lifetime tower-base DEL and weighted STDs of rotor speed, platform
  pitch and blade pitch normalised by the onshore turbine, vs d per h_hp [Fig. BruteForceWeighted];
- ``spectra.png`` response spectra of the deep- and shallow-draft designs [Fig. d15vsd24];
- ``harmonic_response.png`` centre-line amplitude under harmonic wind and waves for the deep,
  medium and shallow designs with the CoM and CoB [Fig. HarmonicResponse];
- ``ranking.csv``, ``tradeoff.png`` the designs ranked by lifetime DEL with cost and weighted
  STDs, and DEL against material cost with the Pareto front (:mod:`pipeline.report_ranking`);
- ``u_min.png`` minimum required control action over frequency [Fig. Umin_designspace];
- ``modes.png`` closed-loop natural frequencies and damping of the reference designs over the
  wind speed, the tower mode against the 3P and 6P bands of the rotor speed the wind is sampled at (the
  paper's "modal properties");
- ``time_domain.png`` (a study with a [time_domain] section only) the linear model against the
  nonlinear time-domain model over d and per wind speed [Fig. BruteForceWeightedFast, without
  FAST] (:mod:`pipeline.report_time_domain`).

The claims table judges the paper's statements from the store: the DEL and design-indicator claims
here, Section 5.1's weighted-STD, cost and spectra claims in :mod:`pipeline.report_response`, the
time-domain ones in :mod:`pipeline.report_time_domain`.

Results of cases, indicators or the onshore reference whose status is not done are masked to
NaN before anything is drawn or compared (:func:`masked`): a failed case keeps its payload in
the store for diagnosis, never in a figure. A claim that compares designs is "not available"
when a feasible design (its hull exists) lacks the results it needs.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from model import calibration
from model.load_case import WOHLER_EXPONENT
from model.turbine import DTU10MW

from . import cube
from . import report_ranking as ranking
from . import report_time_domain as td
from .report_response import claims as response_claims

PAPER_OPTIMUM = (24.0, 4.5)
HUB_HEIGHT = DTU10MW().hub_height  # [m]
NEAR_HUB = 0.25  # "near the rotor hub": within +-25 % of the hub height (89-149 m), this report's reading
NEAR_ZERO = 0.25  # "near-zero amplitude" (paper Sec. 6.1): at most 25 % of the still-water-level amplitude, this report's reading
NEAR_COM = 10.0  # [m] "a centre of rotation equal to the CM" under wind (paper Sec. 6.1): within 10 m, this report's reading
WIND_COM_FROM = 0.02  # [Hz] judged from here up: below it surge on the mooring dominates and the centre runs off


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


CASE_RESULTS = ("std", "mean", "del_tower_base", "mean_drift_force", "psd", "natural_frequency", "damping_ratio",
                "heave_plate_kc_max", "heave_plate_clipped_fraction", "added_frequencies")
INDICATOR_RESULTS = ("centre_of_rotation_z", "surge_pitch_phase", "centre_of_rotation_residual", "u_min_wave", "u_min_wind",
                     "u_min_bound_wave", "u_min_bound_wind", "wind_centre_of_rotation_z",
                     "wave_centre_line_amplitude", "wind_centre_line_amplitude")
ONSHORE_RESULTS = ("onshore_std", "onshore_mean", "onshore_del_tower_base", "onshore_psd", "onshore_natural_frequency",
                   "onshore_damping_ratio", "onshore_added_frequencies")


def masked(ds):
    """A copy of the (loaded) store with every result whose status is not done set to NaN
    (a status variable the dataset lacks masks nothing)."""
    out = ds.copy()
    groups = (("case_status", CASE_RESULTS), ("indicator_status", INDICATOR_RESULTS), ("onshore_status", ONSHORE_RESULTS),
              ("aggregate_status", ("lifetime_del", "weighted_std", "normalised_lifetime_del", "normalised_weighted_std")),
              ("onshore_aggregate_status", ("onshore_lifetime_del", "onshore_weighted_std")))
    for status, names in groups:
        if status not in out:
            continue
        done = out[status] == cube.DONE
        for name in names:
            if name in out:
                out[name] = out[name].where(done)
    return td.mask(out)


def _hub_over_still_water(ds, i: int, periods: np.ndarray) -> np.ndarray:
    """|Phi(hub)| / |Phi(0)| of design ``i`` under waves at the selected wave periods (centre-line
    amplitude with the tower's bending, nearest stored elevations)."""
    z = ds["elevation"].values
    amp = ds["wave_centre_line_amplitude"].values[i][periods]
    return amp[:, int(np.argmin(np.abs(z - HUB_HEIGHT)))] / amp[:, int(np.argmin(np.abs(z)))]


def _feasible(ds) -> np.ndarray:
    """Designs that belong to the comparison: all but those the design routines found infeasible
    (no hull within the bounds, InfeasibleDesignError). A pending design, or one whose task
    failed for another reason, is a candidate whose results are missing."""
    n = ds.sizes["design"]
    if "design_status" not in ds:
        return np.ones(n, bool)
    messages = ds["design_message"].values if "design_message" in ds else np.full(n, "")
    infeasible = (ds["design_status"].values == cube.FAILED) & np.array(["InfeasibleDesignError" in str(m) for m in messages])
    return ~infeasible


def _shades(n: int, cmap: str = "Blues"):
    plt = _plt()
    cm = plt.get_cmap(cmap)
    if n == 1:
        return [cm(0.85)]
    return [cm(0.35 + 0.6 * k / (n - 1)) for k in range(n)]


def _by_height(ds, values: np.ndarray):
    """{h_hp: (spacings, values)} sorted by spacing."""
    out = {}
    for h in np.unique(ds["heave_plate_height"].values):
        idx = np.nonzero(ds["heave_plate_height"].values == h)[0]
        order = idx[np.argsort(ds["spacing"].values[idx])]
        out[float(h)] = (ds["spacing"].values[order], np.asarray(values)[order])
    return out


def _design_index(ds, spacing: float, height: float) -> int | None:
    match = np.nonzero(np.isclose(ds["spacing"].values, spacing) & np.isclose(ds["heave_plate_height"].values, height))[0]
    return int(match[0]) if match.size else None


def _reference_designs(ds) -> dict[str, int]:
    """Deep, medium and shallow draft at the middle heave-plate height present (paper: 4.5 m)."""
    h = _figure_height(ds)
    idx = np.nonzero(np.isclose(ds["heave_plate_height"].values, h))[0]
    ok = [i for i in idx if int(ds["design_status"].values[i]) == cube.DONE]
    if not ok:
        return {}
    ok = sorted(ok, key=lambda i: ds["spacing"].values[i])
    if len(ok) == 1:  # one design done: it is not both ends (it was drawn twice; review 2026-12-16)
        return {"deep draft": ok[0]}
    refs = {"deep draft": ok[0], "shallow draft": ok[-1]}
    if len(ok) > 2:
        refs["medium draft"] = ok[len(ok) // 2]
    return dict(sorted(refs.items(), key=lambda kv: ds["spacing"].values[kv[1]]))


def _plot_vs_spacing(ax, ds, values, label: str, cmap: str) -> None:
    """One curve per heave-plate height of ``values`` (per design) over the column spacing."""
    groups = _by_height(ds, values)
    for (h, (d, y)), colour in zip(groups.items(), _shades(len(groups), cmap)):
        ax.plot(d, y, "o-", color=colour, label=f"h_hp = {h:g} m")
    ax.set_xlabel("column spacing d [m]")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)


def _legend(ax, **kwargs) -> None:
    """A legend if anything is labelled (a store with no done case draws nothing: no warning)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kwargs)


def _save(fig, path: Path, dpi: int = 120) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)


HYDRO_DOFS = (("Surge", "kg", "kg/s", "N/m"), ("Heave", "kg", "kg/s", "N/m"), ("Pitch", "kg m^2", "kg m^2/s", "N m/m"))


def figure_hydrodynamics(hydro, path: Path, cancellation: dict | None = None) -> None:
    """A(omega), B(omega) and |X(omega)| (head seas) in surge, heave and pitch of one design's
    hydrodynamic dataset (Capytaine layout, model.hydrodynamics), the reference frequency of the
    constant added mass marked, and ``cancellation`` ({dof: omega or None}) the first local
    minimum of |X| in the wave band (the wave cancellation of paper Secs. 3.4, 6.1 where |X| nearly
    vanishes, as |X3| does; |X5| only dips) where one was found."""
    plt = _plt()
    w = hydro["omega"].values
    w_ref = float(hydro.attrs.get("reference_omega", np.nan))
    x = hydro["excitation_force"].sel(wave_direction=0.0)
    fig, axes = plt.subplots(3, 3, figsize=(12, 8.5), sharex=True)
    for col, (dof, mass_unit, damping_unit, force_unit) in enumerate(HYDRO_DOFS):
        rows = (
            (hydro["added_mass"].sel(influenced_dof=dof, radiating_dof=dof).values, f"A [{mass_unit}]"),
            (hydro["radiation_damping"].sel(influenced_dof=dof, radiating_dof=dof).values, f"B [{damping_unit}]"),
            (np.abs(x.sel(influenced_dof=dof).values), f"|X| [{force_unit}]"),
        )
        for row, (values, label) in enumerate(rows):
            ax = axes[row, col]
            ax.plot(w, values, ".-", color="C0", ms=3)
            if np.isfinite(w_ref):
                ax.axvline(w_ref, color="0.6", lw=0.8, ls="--", label=f"reference {w_ref:.3f} rad/s" if row == 0 else None)
            ax.set_ylabel(f"{dof} {label}")
            ax.grid(True, alpha=0.3)
        w_min = (cancellation or {}).get(dof)
        if w_min is not None:
            axes[2, col].axvline(w_min, color="C3", lw=0.8, label=f"first minimum {w_min:.3f} rad/s")
        _legend(axes[0, col], fontsize=8)
        _legend(axes[2, col], fontsize=8)
        axes[0, col].set_title(dof)
        axes[2, col].set_xlabel("wave frequency omega [rad/s]")
    depth = float(hydro["water_depth"]) if "water_depth" in hydro.coords else np.nan
    depth_txt = "deep water" if not np.isfinite(depth) else f"water depth {depth:g} m"
    fig.suptitle(f"Hydrodynamics of d = {hydro.attrs.get('spacing', np.nan):g} m, h_hp = "
                 f"{hydro.attrs.get('heave_plate_height', np.nan):g} m (Capytaine, {depth_txt}, "
                 f"{hydro.attrs.get('mesh_size', np.nan):g} m panels; |X| in head seas per metre of wave amplitude)")
    _save(fig, path)


def figure_design_space(ds, path: Path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    quantities = [("hull_column_radius", "column radius r [m]", 1.0), ("hull_draft", "draft [m]", 1.0),
                  ("hull_material_cost", "material cost [MEUR]", 1e-6)]
    for ax, (name, label, scale) in zip(axes, quantities):
        _plot_vs_spacing(ax, ds, ds[name].values * scale, label, "Greys")
    _legend(axes[0])
    fig.suptitle("Design space: dependent variables of the hull design routines")
    _save(fig, path)


def figure_hull_shapes(ds, path: Path) -> None:
    """The hull shapes of the store's designs from their ``hull_*`` variables (paper Fig.
    DesignSpace; :func:`pipeline.report_hull.figure_hull_shapes`); a design without a hull is
    marked with the reason: infeasible (which failure), pending or failed."""
    from .report_hull import figure_hull_shapes as draw, infeasible_mark

    params = study_hull_parameters(ds)
    feasible = _feasible(ds)
    messages = ds["design_message"].values if "design_message" in ds else np.full(ds.sizes["design"], "")
    draft = ds["hull_draft"].values if "hull_draft" in ds else np.full(ds.sizes["design"], np.nan)
    top = ds["hull_ballast_top_z"].values if "hull_ballast_top_z" in ds else np.full(ds.sizes["design"], -np.inf)
    designs, marks = [], []
    for i in range(ds.sizes["design"]):
        d, h = float(ds["spacing"].values[i]), float(ds["heave_plate_height"].values[i])
        if not feasible[i]:
            marks.append((d, h, infeasible_mark(messages[i], params)))
        elif np.isfinite(draft[i]):
            designs.append({"spacing": d, "heave_plate_height": h, "draft": float(draft[i]), "ballast_top_z": float(top[i])})
        else:  # its design task has not run, or failed for another reason than infeasibility
            status = int(ds["design_status"].values[i]) if "design_status" in ds else cube.PENDING
            marks.append((d, h, "failed\n(see Gaps)" if status == cube.FAILED else "pending"))
    draw(designs, path, marks, params)


def figure_weighted(ds, path: Path) -> None:
    plt = _plt()
    outputs = list(ds["output"].values)
    panels = [("DEL tower-base moment / onshore [-]", ds["normalised_lifetime_del"].values)]
    for name, label in (("rotor_speed", "STD rotor speed"), ("pitch", "STD platform pitch"), ("blade_pitch", "STD blade pitch")):
        k = outputs.index(name)
        onshore = float(ds["onshore_weighted_std"].values[k])
        if np.isfinite(onshore) and onshore > 0:
            panels.append((f"{label} / onshore [-]", ds["normalised_weighted_std"].values[:, k]))
        else:  # no onshore value (no platform motion, or its aggregate missing): the absolute value
            unit = str(ds["output_unit"].values[k]) if "output_unit" in ds else "rad"
            scale, shown = {"rad": (180 / math.pi, "deg"), "rad/s": (30 / math.pi, "rpm")}.get(unit, (1.0, unit))
            panels.append((f"{label} [{shown}]", scale * ds["weighted_std"].values[:, k]))
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8))
    for ax, (label, values) in zip(axes, panels):
        _plot_vs_spacing(ax, ds, values, label, "Blues")
    _legend(axes[0])
    absolute = [label.split(" [")[0] for label, _ in panels if "/ onshore" not in label]
    fig.suptitle("Lifetime-weighted response (DLC 1.2), normalised by the onshore DTU 10 MW under the same wind"
                 + (f" ({', '.join(absolute)}: absolute, the onshore turbine has none)" if absolute else ""))
    _save(fig, path)


# The paper's Fig. d15vsd24 (surge first: its low-frequency claim), and the blade pitch the
# conclusions' claim is about (the report judges both)
SPECTRA_OUTPUTS = (("surge", "surge [m^2/Hz]"), ("pitch", "platform pitch [rad^2/Hz]"),
                   ("tower_deflection", "tower-top deflection [m^2/Hz]"),
                   ("tower_base_moment", "tower-base moment [(N m)^2/Hz]"), ("rotor_speed", "rotor speed [(rad/s)^2/Hz]"),
                   ("blade_pitch", "blade pitch [rad^2/Hz]"), ("electrical_power", "electrical power [W^2/Hz]"))


def figure_spectra(ds, path: Path, wind_speeds=(17.9, 25.0)) -> list[str]:
    """Spectra of the deep and shallow reference designs at the available wind speeds nearest to
    ``wind_speeds`` (middle sea state); returns notes on what was substituted."""
    plt = _plt()
    refs = _reference_designs(ds)
    notes = []
    winds = ds["wind_speed"].values
    chosen = []
    for v in wind_speeds:
        j = int(np.argmin(np.abs(winds - v)))
        if not math.isclose(winds[j], v):
            notes.append(f"spectra: {v:g} m/s not in the study, {winds[j]:g} m/s shown")
        chosen.append(j)
    chosen = list(dict.fromkeys(chosen))
    s = ds.sizes["sea_state"] // 2
    outputs = list(ds["output"].values)
    f = ds["frequency"].values
    fig, axes = plt.subplots(len(SPECTRA_OUTPUTS), len(chosen), figsize=(6 * len(chosen), 2.4 * len(SPECTRA_OUTPUTS)), squeeze=False)
    pick = {k: refs[k] for k in ("deep draft", "shallow draft") if k in refs}
    colours = {"deep draft": "tab:blue", "shallow draft": "tab:red"}
    for c, j in enumerate(chosen):
        for r, (name, label) in enumerate(SPECTRA_OUTPUTS):
            ax = axes[r, c]
            for key, i in pick.items():
                psd = ds["psd"].values[i, j, s, :, outputs.index(name)]
                d, h = ds["spacing"].values[i], ds["heave_plate_height"].values[i]
                if not np.any(psd > 0):  # e.g. the blade pitch below rated: nothing to draw on a log axis
                    continue
                ax.loglog(f, psd, color=colours[key], label=f"{key}: d = {d:g} m, h_hp = {h:g} m")
            if not ax.lines:
                ax.text(0.5, 0.5, "no motion (e.g. blade pitch below rated)", transform=ax.transAxes, ha="center", fontsize=8)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3, which="both")
            if r == 0:
                tp = float(ds["peak_period"].values[j, s])
                # the model says which: the paper's figure is from FAST time-domain runs (user review)
                ax.set_title(f"v = {winds[j]:g} m/s, Tp = {tp:g} s (middle sea state): linear frequency-domain model",
                             fontsize=9)
            if r == len(SPECTRA_OUTPUTS) - 1:
                ax.set_xlabel("frequency [Hz]")
    for ax in axes.ravel():  # a one-hour record resolves 1/3600 Hz: below 1e-3 Hz the axis only squeezed the bands
        ax.set_xlim(SPECTRA_BAND_HZ)
    _legend(axes[0, 0], fontsize=8)
    _save(fig, path, dpi=110)
    return notes


SPECTRA_BAND_HZ = (1e-3, 1.0)  # [Hz] the spectra figure's frequency axis (user review 2026-12-25: from 5e-5 Hz)


CASE_SPECTRA_OUTPUTS = ("surge", "heave", "pitch", "tower_deflection", "tower_base_moment", "rotor_speed",
                        "blade_pitch", "electrical_power")


def figure_case_spectra(frequency, psd: dict, units: dict, path: Path, title: str, rotor_speed: float | None = None,
                        peak_period: float | None = None) -> dict:
    """One load case's one-sided output spectra [unit^2/Hz] over frequency [Hz] (``psd``: output
    name -> array), log-log, with 1P and 3P of ``rotor_speed`` [rad/s] and the wave peak 1/Tp
    marked; an output whose spectrum is zero (no waves onshore) is drawn as an empty panel.
    Returns the marks drawn, {label: frequency [Hz]}."""
    plt = _plt()
    names = [n for n in CASE_SPECTRA_OUTPUTS if n in psd]
    rows = (len(names) + 1) // 2
    fig, axes = plt.subplots(rows, 2, figsize=(12, 2.5 * rows), squeeze=False, sharex=True)
    marks = []
    if rotor_speed is not None and rotor_speed > 0:
        marks += [(rotor_speed / (2 * math.pi), "1P", ("0.45", ":")), (3 * rotor_speed / (2 * math.pi), "3P", ("0.2", "-."))]
    if peak_period is not None and np.isfinite(peak_period):
        marks.append((1.0 / peak_period, "1/Tp", ("tab:blue", "--")))
    for k, name in enumerate(names):
        ax = axes[k // 2, k % 2]
        values = np.asarray(psd[name], float)
        if np.any(values > 0):
            ax.loglog(frequency, np.where(values > 0, values, np.nan), color="tab:red")
        else:
            ax.set_xscale("log")
            ax.text(0.5, 0.5, "no response", transform=ax.transAxes, ha="center", va="center", color="0.5")
        for f, label, (colour, style) in marks:  # told apart by line style too (user review 2026-12-24)
            ax.axvline(f, color=colour, lw=1.0, ls=style, label=label)
        unit = units.get(name, "-")
        squared = f"({unit})^2" if (" " in unit or "/" in unit) else f"{unit}^2"
        ax.set_ylabel(f"{name.replace('_', ' ')} [{squared}/Hz]", fontsize=8)
        ax.grid(alpha=0.3, which="both")
    for k in range(len(names), rows * 2):
        axes[k // 2, k % 2].set_visible(False)
    drawn = {label: f for f, label, _ in marks}
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    _legend(axes[0, 0], fontsize=8)
    fig.suptitle(title)
    _save(fig, path, dpi=110)
    return drawn


# Wave periods drawn in the centre-line figures: the claims' 7-12 s and the ends of the range
CENTRE_LINE_PERIODS = (5.0, 7.0, 8.0, 9.0, 10.0, 12.0, 15.0, 20.0)


def _centre_line_panel(ax, amplitude, z, labels, fmt: str, unit: str, cog_z: float, cob_z: float, title: str,
                       picks=None, platform_cog_z: float | None = None, legend: bool = True) -> None:
    """Centre-line amplitude |Phi(z)| (paper Fig. HarmonicResponse) for the ``picks`` of the
    ``labels`` (frequencies or periods; default six spread over them), with the system's centre of
    mass, the centre of buoyancy, the hub and, if given, the platform's centre of mass."""
    if picks is None:
        picks = np.unique(np.linspace(0, len(labels) - 1, 6).astype(int))
    for k, colour in zip(picks, _shades(len(picks), "viridis")):
        ax.plot(amplitude[k], z, color=colour, label=fmt.format(labels[k]))
    ax.axhline(cog_z, color="k", lw=1.5, label="centre of mass (system)")
    if platform_cog_z is not None:
        ax.axhline(platform_cog_z, color="k", ls="-.", lw=1, label="centre of mass (platform)")
    ax.axhline(cob_z, color="k", ls="--", lw=1, label="centre of buoyancy")
    ax.axhline(HUB_HEIGHT, color="grey", ls=":", lw=1, label="hub")
    ax.set_xlabel(f"amplitude |Phi| [{unit}]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    if legend:
        _legend(ax, fontsize=7, framealpha=0.5)  # see-through: nine entries cover curves (user review 2026-12-24)


def figure_harmonic(ds, path: Path) -> None:
    plt = _plt()
    refs = _reference_designs(ds)
    z = ds["elevation"].values
    fig, axes = plt.subplots(2, max(len(refs), 1), figsize=(4.5 * max(len(refs), 1) + 2.0, 9), squeeze=False, sharey=True)
    periods = ds["wave_period"].values
    wave_picks = [int(k) for k in np.flatnonzero(np.isin(periods, CENTRE_LINE_PERIODS))]
    platform = ds["hull_platform_cog_z"].values if "hull_platform_cog_z" in ds else None
    for c, (key, i) in enumerate(refs.items()):
        for r, (var, coord, fmt, unit) in enumerate((("wind_centre_line_amplitude", "wind_frequency", "{:.3g} Hz", "m/(m/s)"),
                                                     ("wave_centre_line_amplitude", "wave_period", "{:g} s", "m/m"))):
            d, h = ds["spacing"].values[i], ds["heave_plate_height"].values[i]
            _centre_line_panel(axes[r, c], ds[var].values[i], z, ds[coord].values, fmt, unit,
                               float(ds["hull_system_cog_z"].values[i]), float(ds["hull_buoyancy_centre_z"].values[i]),
                               f"{'wind' if r == 0 else 'waves'}: {key} (d = {d:g} m, h_hp = {h:g} m)",
                               picks=(wave_picks or None) if r == 1 else None,
                               platform_cog_z=None if platform is None else float(platform[i]), legend=False)
            if c == 0:
                axes[r, c].set_ylabel("elevation z [m]")
    for r in range(2):  # one legend per row, beside it: inside, the entries covered curves (report review 2026-12-25)
        if axes[r, -1].get_legend_handles_labels()[0]:
            axes[r, -1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
        right = max(ax.get_xlim()[1] for ax in axes[r])  # one amplitude scale per row: the designs compare
        for ax in axes[r]:
            ax.set_xlim(0.0, right)
    from .study import ANALYSIS_DEFAULTS

    v = _study_section(ds, "analysis", ANALYSIS_DEFAULTS)["wind_speed"]
    fig.suptitle(f"Harmonic centre-line response at {v:g} m/s (the study's analysis wind speed; closed loop)")
    _save(fig, path, dpi=110)


def figure_design_indicators(ind, cog_z: float, cob_z: float, path: Path, title: str) -> None:
    """One design's indicators (model.indicators.DesignIndicators): the harmonic centre-line
    response to wind and to waves (paper Fig. HarmonicResponse) and, beside each, U*min over
    frequency, the exact inversion (paper Eq. 4) and the strongest-input bound."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(11, 9), squeeze=False)
    z = ind.elevations
    _centre_line_panel(axes[0, 0], ind.wind_amplitude, z, ind.wind_frequencies, "{:.3g} Hz", "m/(m/s)", cog_z, cob_z,
                       "harmonic wind")
    _centre_line_panel(axes[1, 0], ind.wave_amplitude, z, ind.wave_periods, "{:g} s", "m/m", cog_z, cob_z, "harmonic waves")
    for ax in axes[:, 0]:
        ax.set_ylabel("elevation z [m]")
    for ax, x, exact, bound, xlabel, log in ((axes[0, 1], ind.wind_frequencies, ind.u_min_wind, ind.u_min_bound_wind,
                                             "wind frequency [Hz]", True),
                                            (axes[1, 1], ind.wave_periods, ind.u_min_wave, ind.u_min_bound_wave,
                                             "wave period [s]", False)):
        ax.plot(x, exact, color="tab:blue", label="||G^-1 g_d|| (Eq. 4)")
        ax.plot(x, bound, color="tab:red", label="||g_d|| / sigma_max(G)")
        if log:
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("U*min [-, scaled]")
        ax.grid(alpha=0.3, which="both")
        _legend(ax, fontsize=8)
    axes[0, 1].set_title("minimum required control action, wind", fontsize=9)
    axes[1, 1].set_title("minimum required control action, waves", fontsize=9)
    fig.suptitle(title)
    _save(fig, path, dpi=110)


def figure_u_min(ds, path: Path) -> None:
    """Fig. Umin_designspace: wind (top) and waves (bottom) for h_hp = 4.5 m, darker = larger d;
    left the exact inversion ||G^-1 g_d|| (paper Eq. 4), right, where the store holds it, the
    strongest-input bound ||g_d|| / sigma_max(G) (the caption's reading, model.indicators)."""
    plt = _plt()
    h = _figure_height(ds)
    idx = [i for i in np.nonzero(np.isclose(ds["heave_plate_height"].values, h))[0]]
    idx = sorted(idx, key=lambda i: ds["spacing"].values[i])
    readings = [("u_min", "||G^-1 g_d|| (Eq. 4)")]
    if "u_min_bound_wind" in ds:
        readings.append(("u_min_bound", "||g_d|| / sigma_max(G)"))
    fig, axes = plt.subplots(2, len(readings), figsize=(7 * len(readings), 7), squeeze=False)
    for c, (key, title) in enumerate(readings):
        top_ax, bottom_ax = axes[0, c], axes[1, c]
        for i, colour in zip(idx, _shades(len(idx), "Greys")):
            d = ds["spacing"].values[i]
            top_ax.semilogx(ds["wind_frequency"].values, ds[f"{key}_wind"].values[i], color=colour, label=f"d = {d:g} m")
            bottom_ax.plot(1.0 / ds["wave_period"].values, ds[f"{key}_wave"].values[i], color=colour, label=f"d = {d:g} m")
        top_ax.set_title(title, fontsize=10)
        top_ax.set_xlabel("wind frequency [Hz]")
        top_ax.set_ylabel("U*min, wind [-]")
        # Absolute scale from zero: the wind indicator varies little (docs/response.md, finding 4) and
        # an offset axis would magnify differences of 1e-5.
        wind = ds[f"{key}_wind"].values[idx] if idx else np.array([np.nan])
        finite = wind[np.isfinite(wind)]
        if finite.size and np.max(finite) > 0:  # all NaN, inf or 0: leave the axis to matplotlib
            top_ax.set_ylim(0.0, 1.2 * float(np.max(finite)))
        top_ax.ticklabel_format(axis="y", useOffset=False, style="plain")
        if finite.size and np.max(finite) > 0 and np.ptp(finite) < 1e-2 * np.max(finite):  # one line on the plot
            top_ax.text(0.02, 0.05, "the designs' curves coincide within 1 %: wind and blade pitch act\nthrough the same derivatives (docs/response.md, finding 4)",
                        transform=top_ax.transAxes, fontsize=8, color="0.3")
        bottom_ax.set_xlabel("wave frequency [Hz]")
        bottom_ax.set_ylabel("U*min, waves [-]")
        bottom_ax.set_yscale("log")
        for ax in (top_ax, bottom_ax):
            ax.grid(alpha=0.3)
        _legend(bottom_ax, fontsize=8, ncol=2)
    fig.suptitle(f"Minimum required control action (scaled; h_hp = {h:g} m; darker = larger d)")
    _save(fig, path)


HARMONIC_MARGIN = 0.05  # [-] a tower mode within 5 % of 3P or 6P is flagged


def _rotor_harmonics(ds, i: int | None = None) -> np.ndarray:
    """(wind_speed, sea_state) 1P [Hz] of the wind's rotational sampling for design i (onshore
    if None): its mean rotor speed, or the rated speed where the study samples at it
    ([response] rotational_sampling = "rated"; NaN where the case is not done, as the mean)."""
    name = "mean" if i is not None else "onshore_mean"
    k = list(ds["output"].values).index("rotor_speed")
    values = ds[name].values[i] if i is not None else ds[name].values
    speed = values[..., k]
    if response_options(ds)["rotational_sampling"] == "rated":
        from model.turbine import DTU10MW

        speed = np.where(np.isfinite(speed), DTU10MW().rated_rotor_speed, np.nan)
    return speed / (2 * math.pi)


def harmonic_crossings(ds) -> list[str]:
    """One line per reference design (and onshore) and wind speed whose middle sea state's
    closed-loop tower mode is within HARMONIC_MARGIN of 3P or 6P."""
    lines = []
    s = ds.sizes["sea_state"] // 2
    modes = list(ds["mode"].values)
    t = modes.index("tower")
    rows = [(f"{key} (d = {ds['spacing'].values[i]:g} m, h_hp = {ds['heave_plate_height'].values[i]:g} m)",
             ds["natural_frequency"].values[i, :, s, t], _rotor_harmonics(ds, i)[:, s]) for key, i in _reference_designs(ds).items()]
    rows.append(("onshore", ds["onshore_natural_frequency"].values[:, s, t], _rotor_harmonics(ds)[:, s]))
    for label, f_tower, f1p in rows:
        for j, v in enumerate(ds["wind_speed"].values):
            for n in (3, 6):
                if np.isfinite(f_tower[j]) and abs(f_tower[j] - n * f1p[j]) <= HARMONIC_MARGIN * n * f1p[j]:
                    lines.append(f"{label}, v = {v:g} m/s: tower {f_tower[j]:.3f} Hz, {n}P = {n * f1p[j]:.3f} Hz "
                                 f"({60 * f1p[j]:.2f} rpm)")
    return lines


def under_resolved_modes(ds) -> list[str]:
    """One line per closed-loop mode that is narrower than the shared response grid in some done
    case: its half-power width 2 zeta f_n below the grid's local step at f_n, where the trapezoid
    sum over that grid alone can miss the resonance's variance by tens of per cent either way; with
    the store's ``added_frequencies`` (since 2026-12-25) the line says how many of those cases were
    solved on a grid refined around it (docs/response.md, "Narrow resonances: per-case grid
    refinement"). ``ds`` masked: cases not done are NaN, not counted."""
    if not {"natural_frequency", "damping_ratio"} <= set(ds.data_vars) or "frequency" not in ds.coords:
        return []
    f = ds["frequency"].values
    mid, step = 0.5 * (f[1:] + f[:-1]), np.diff(f)
    lines = []
    for m, mode in enumerate(ds["mode"].values):
        fn, zeta = ds["natural_frequency"].values[..., m], ds["damping_ratio"].values[..., m]
        ok = np.isfinite(fn) & np.isfinite(zeta) & (fn > f[0]) & (fn < f[-1])
        width = 2.0 * np.where(ok, zeta * fn, np.nan)
        local = np.where(ok, np.interp(np.where(ok, fn, f[0]), mid, step), np.nan)
        ratio = width / local
        narrow = ok & (ratio < 1.0)
        if not narrow.any():
            continue
        i, j, k = np.unravel_index(int(np.nanargmin(np.where(narrow, ratio, np.nan))), ratio.shape)
        line = (f"{mode}: {int(narrow.sum())} of {int(ok.sum())} cases; the narrowest d = {ds['spacing'].values[i]:g} m, "
                f"h_hp = {ds['heave_plate_height'].values[i]:g} m, v = {ds['wind_speed'].values[j]:g} m/s, "
                f"Tp = {ds['peak_period'].values[j, k]:g} s: zeta {100 * zeta[i, j, k]:.2f} % at {fn[i, j, k]:.4f} Hz, "
                f"half-power width {width[i, j, k]:.2g} Hz against a grid step of {local[i, j, k]:.2g} Hz")
        if "added_frequencies" in ds:
            added = ds["added_frequencies"].values[narrow]
            added = added[np.isfinite(added)].astype(int)
            line += (f"; {int(np.sum(added > 0))} of these cases solved on a grid refined around their resonances "
                     f"({added.min() if added.size else 0}-{added.max() if added.size else 0} points added, those on the "
                     f"wind's 3P and 6P peaks included)")
        lines.append(line)
    return lines


def _study_section(ds, section: str, defaults: dict) -> dict:
    """One optional section of the study from the store's ``study_json``, each key at its
    default where the study (or a store older than the option) does not say."""
    try:
        stored = json.loads(ds.attrs.get("study_json", "{}")).get(section, {})
    except (TypeError, ValueError):
        stored = {}
    return {k: stored.get(k, v) for k, v in defaults.items()}


def hull_parameters_line(ds) -> str:
    """What the study's [hull] section changed, against the defaults, in words."""
    from model.parameters import HullParameters

    params, defaults = study_hull_parameters(ds), HullParameters()
    changed = [f"{k} = {getattr(params, k):g} (default {getattr(defaults, k):g})" for k in sorted(vars(defaults))
               if getattr(params, k) != getattr(defaults, k)]
    if not changed:
        return "The defaults of model.parameters.HullParameters (the study has no [hull] section)."
    return "The study's [hull] section sets " + "; ".join(changed) + "; the rest are the defaults of model.parameters.HullParameters."


def rotor_model_line(ds) -> str:
    """Which rotor the study's cases used ([rotor]: momentum relation and below-rated tracking TSR)."""
    rotor = _study_section(ds, "rotor", {"induction_correction": "buhl", "tracking_tsr": None})
    relation = ("HAWC2's high-induction cubic (Madsen et al. 2020; solved by model.rotor.hawc2_surfaces)"
                if rotor["induction_correction"] == "hawc2" else "Buhl's high-induction correction (the committed table)")
    tracking = ("the Cp optimum" if rotor["tracking_tsr"] is None else f"TSR {rotor['tracking_tsr']:g}")
    return (f"Rotor: BEM surfaces of the DTU 10 MW with {relation}; below rated the rotor tracks {tracking} "
            f"(study [rotor]; docs/turbine.md).")


def study_hull_parameters(ds):
    """The HullParameters the store's study made its designs with (its [hull] section applied)."""
    import dataclasses

    from model.parameters import HullParameters

    try:
        hull = json.loads(ds.attrs.get("study_json", "{}")).get("hull", {})
    except (TypeError, ValueError, AttributeError):
        hull = {}
    known = {f.name for f in dataclasses.fields(HullParameters)}
    return dataclasses.replace(HullParameters(), **{k: v for k, v in dict(hull).items() if k in known})


def controller_rules(ds) -> dict[str, str]:
    """The study's controller rules ({"floating": ..., "onshore": ...}); "tuned" where unsaid."""
    from .study import CONTROLLER_DEFAULTS

    return _study_section(ds, "controller", CONTROLLER_DEFAULTS)


def response_options(ds) -> dict:
    """The study's [response] options ({"second_order_aero": ..., "rotational_sampling": ...});
    the defaults where unsaid."""
    from .study import RESPONSE_DEFAULTS

    return _study_section(ds, "response", RESPONSE_DEFAULTS)


def controller_limits(ds) -> list[str]:
    """One line per wind speed: how many designs' above-rated tunings each margin limited
    (``controller_limit``), the grid top included, with the bandwidth range; for the reference
    (DTU) gains, which have no bandwidth, the K_p range."""
    lines = []
    limit, bandwidth, kp = ds["controller_limit"].values, ds["controller_bandwidth"].values, ds["kp"].values
    for j, v in enumerate(ds["wind_speed"].values):
        tuned = limit[:, j] != ""
        if not tuned.any():
            continue
        counts = {name: int(np.sum(limit[:, j] == name)) for name in sorted(set(limit[tuned, j]))}
        w = bandwidth[tuned, j]
        w = w[np.isfinite(w)]
        spread = (f"omega_c {np.min(w):.3g}-{np.max(w):.3g} rad/s" if w.size else
                  f"K_p {np.nanmin(kp[tuned, j]):.3g}-{np.nanmax(kp[tuned, j]):.3g} rad/(rad/s)")
        lines.append(f"v = {v:g} m/s: {spread}; set by " + ", ".join(f"{name} ({n})" for name, n in counts.items()))
    onshore = [f"{v:g} m/s " + (f"{w:.3g} rad/s" if np.isfinite(w) else f"K_p {k:.3g} rad/(rad/s)") + f" ({name})"
               for v, w, k, name in zip(ds["wind_speed"].values, ds["onshore_controller_bandwidth"].values,
                                        ds["onshore_kp"].values, ds["onshore_controller_limit"].values) if name]
    if onshore:
        lines.append("onshore: " + ", ".join(onshore))
    return lines


def figure_modes(ds, path: Path) -> None:
    """Closed-loop natural frequencies (middle sea state) of the reference designs over the wind
    speed: platform modes, their damping, and the tower mode with the 3P/6P bands."""
    plt = _plt()
    refs = _reference_designs(ds)
    s = ds.sizes["sea_state"] // 2
    v = ds["wind_speed"].values
    modes = list(ds["mode"].values)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    colours = dict(zip(refs, ("tab:blue", "tab:green", "tab:red")))
    styles = {"surge": (":", "s"), "heave": ("--", "^"), "pitch": ("-", "o")}  # marker too: short legend lines
    for key, i in refs.items():
        d, h = ds["spacing"].values[i], ds["heave_plate_height"].values[i]
        for dof, (ls, marker) in styles.items():
            m = modes.index(dof)
            axes[0].semilogy(v, ds["natural_frequency"].values[i, :, s, m], ls, color=colours[key], marker=marker, ms=3,
                             label=f"{dof}, d = {d:g} m, h_hp = {h:g} m")
            axes[1].plot(v, ds["damping_ratio"].values[i, :, s, m], ls, color=colours[key], marker=marker, ms=3)
        axes[2].plot(v, ds["natural_frequency"].values[i, :, s, modes.index("tower")], "-o", color=colours[key], ms=3,
                     label=f"tower, d = {d:g} m")
    axes[2].plot(v, ds["onshore_natural_frequency"].values[:, s, modes.index("tower")], "-o", color="k", ms=3, label="tower, onshore")
    # The wind's sampling speed: the schedule's (the same for every design up to the tilted
    # inflow, < 1 %) or the rated one.
    speeds = np.array([_rotor_harmonics(ds, i)[:, s] for i in refs.values()] + [_rotor_harmonics(ds)[:, s]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a wind speed without any done case: NaN
        f1p = np.nanmedian(speeds, axis=0)
    for n, shade in ((3, "tab:orange"), (6, "tab:purple")):
        axes[2].fill_between(v, (1 - HARMONIC_MARGIN) * n * f1p, (1 + HARMONIC_MARGIN) * n * f1p, color=shade, alpha=0.25,
                             label=f"{n}P +-{100 * HARMONIC_MARGIN:.0f} %")
    axes[0].set_ylabel("natural frequency [Hz]")
    # below the panel: inside, it covered the deep draft's pitch curve (user review 2026-12-25)
    _legend(axes[0], fontsize=6, ncol=3, handlelength=3, loc="upper center", bbox_to_anchor=(0.5, -0.17))
    axes[1].set_ylabel("damping ratio [-]")
    axes[2].set_ylabel("tower-mode frequency [Hz]")
    _legend(axes[2], fontsize=7)
    for ax in axes:
        ax.set_xlabel("wind speed [m/s]")
        ax.grid(alpha=0.3, which="both")
    sampled = "the rated rotor speed" if response_options(ds)["rotational_sampling"] == "rated" else "the operating rotor speed"
    fig.suptitle(f"Closed-loop modes with the fixed-point drag (middle sea state); 3P/6P at {sampled} (the wind's sampling)")
    _save(fig, path)


@dataclass(frozen=True)
class Claim:
    claim: str
    paper: str
    store: str
    verdict: str  # "reproduced", "not reproduced", "not available"


# Where the docs discuss each claim (the reasons found when it was not reproduced on the paper
# study, the readings of its words): (the claim's opening words, doc section), first match wins.
# A report review asked for this beside the verdicts; test_every_claim_says_where_it_is_discussed
# keeps it complete.
CLAIM_DOCS = (
    ("Optimum's lifetime DEL relative to onshore", "docs/response.md finding 6"),
    ("Spacing of the minimum lifetime", "docs/response.md finding 6"),
    ("Design with the minimum lifetime", "docs/response.md finding 6"),
    ("Variation of the lifetime DEL", "docs/response.md finding 6"),
    ("Design with the minimum weighted", "docs/pipeline.md \"Design indicators and the report\""),
    ("Blade-pitch activity", "docs/pipeline.md \"Design indicators and the report\""),
    ("Optimum's material cost", "docs/hull.md; docs/pipeline.md \"Design indicators and the report\""),
    ("Shallow against deep draft, blade pitch", "docs/response.md finding 7"),
    ("Shallow against deep draft", "docs/pipeline.md \"Design indicators and the report\""),
    ("Optimum's hull", "docs/hull.md (calibration)"),
    ("Optimum's centre of rotation", "docs/response.md finding 4"),
    ("Optimum's amplitude", "docs/response.md finding 4"),
    ("Optimum's surge and pitch", "docs/response.md finding 4"),
    ("Centre of rotation under harmonic wind", "docs/response.md finding 4"),
    ("Deep drafts' centre of rotation", "docs/response.md finding 4"),
    ("Design with the smallest wave U*min", "docs/response.md finding 4"),
    ("Wave U*min", "docs/response.md finding 4"),
    ("Wind U*min", "docs/response.md finding 4"),
    ("Linear vs nonlinear model", "docs/response.md \"Time domain over the design space\""),
    ("Qualitative optimum of the nonlinear time domain", "docs/response.md \"Time domain over the design space\""),
    ("Shallow draft's absolute tower-top acceleration in DLC 6.1", "not modelled (docs/pipeline.md \"Design indicators and the report\")"),
)


def discussed_in(claim: str) -> str:
    """The doc section of :data:`CLAIM_DOCS` for a claim's text ("" if none)."""
    return next((where for start, where in CLAIM_DOCS if claim.startswith(start)), "")


def claims(ds) -> list[Claim]:
    """The paper's claims and what this store says; every value is read from the (masked) store.
    Comparisons over the grid need every feasible design's aggregates (and indicators): with one
    missing, the minimum could be that design, so the claim is "not available"."""
    ds = masked(ds)
    out = []
    del_n = ds["normalised_lifetime_del"].values
    del_abs = ds["lifetime_del"].values
    ok = np.isfinite(del_abs)
    label = lambda i: f"d = {ds['spacing'].values[i]:g} m, h_hp = {ds['heave_plate_height'].values[i]:g} m"
    opt = _design_index(ds, *PAPER_OPTIMUM)
    missing = int(np.sum(_feasible(ds) & ~ok))
    if missing:
        why = f"{missing} feasible design(s) without lifetime aggregates (see Gaps)"
        for claim, paper in (("Spacing of the minimum lifetime tower-base DEL", "the largest, d = 24 m"),
                             ("Design with the minimum lifetime tower-base DEL", "d = 24 m, h_hp = 4.5 m"),
                             ("Variation of the lifetime DEL across the grid ((max - min) / min)", "more than 30 % (damage variation)")):
            out.append(Claim(claim, paper, why, "not available"))
    elif ok.any():
        i_min = int(np.nanargmin(np.where(ok, del_abs, np.nan)))
        widest = np.isclose(ds["spacing"].values[i_min], np.nanmax(ds["spacing"].values))
        out.append(Claim("Spacing of the minimum lifetime tower-base DEL", "the largest, d = 24 m", label(i_min),
                         "reproduced" if widest else "not reproduced"))
        verdict = "reproduced" if opt is not None and i_min == opt else "not reproduced"
        detail = label(i_min)
        if opt is not None and np.isfinite(del_abs[opt]) and i_min != opt:
            detail += f"; the paper's optimum is {100 * (del_abs[opt] / del_abs[i_min] - 1):.1f} % higher"
        out.append(Claim("Design with the minimum lifetime tower-base DEL", "d = 24 m, h_hp = 4.5 m", detail, verdict))
        spread = (np.nanmax(del_abs[ok]) - np.nanmin(del_abs[ok])) / np.nanmin(del_abs[ok])
        # The paper's wording is "damage"; its figure shows DELs. Damage goes as DEL^m, so the
        # claim is judged on the DEL (the figure) and the damage reading is shown beside it.
        damage_spread = (1 + spread) ** WOHLER_EXPONENT - 1
        out.append(Claim("Variation of the lifetime DEL across the grid ((max - min) / min)", "more than 30 % (damage variation)",
                         f"{100 * spread:.0f} % (in damage, DEL^{WOHLER_EXPONENT:g}: {100 * damage_spread:.0f} %)",
                         "reproduced" if spread > 0.30 else "not reproduced"))
    else:
        out.append(Claim("Design with the minimum lifetime tower-base DEL", "d = 24 m, h_hp = 4.5 m", "no complete design", "not available"))
    if opt is not None and np.isfinite(del_n[opt]):
        ratio = float(del_n[opt])
        out.append(Claim("Optimum's lifetime DEL relative to onshore (about = 1.2-1.8)", "about 1.5 (50 % greater)",
                         f"{ratio:.2f} (in damage, DEL^{WOHLER_EXPONENT:g}: {ratio ** WOHLER_EXPONENT:.1f})",
                         "reproduced" if 1.2 <= ratio <= 1.8 else "not reproduced"))
    else:
        out.append(Claim("Optimum's lifetime DEL relative to onshore", "about 1.5",
                         _why_missing(ds, opt, ("aggregate_status", "onshore_aggregate_status")), "not available"))
    out.extend(Claim(*c) for c in response_claims(ds))
    out.append(_optimum_parameters_claim(ds, opt))
    if opt is not None and int(ds["indicator_status"].values[opt]) == cube.DONE:
        tp = ds["wave_period"].values
        cor_all = ds["centre_of_rotation_z"].values[opt]
        near = lambda z: bool(np.all(np.abs(z - HUB_HEIGHT) <= NEAR_HUB * HUB_HEIGHT))
        lo, hi = (1 - NEAR_HUB) * HUB_HEIGHT, (1 + NEAR_HUB) * HUB_HEIGHT
        centre = (tp >= 8) & (tp <= 10)
        cor = cor_all[centre]
        out.append(Claim(f"Optimum's centre of rotation under waves, Tp 8-10 s (near = {lo:.0f}-{hi:.0f} m)",
                         f"near the rotor hub ({HUB_HEIGHT:.0f} m)", _span(cor, "{:.0f}", " to ", " m"),
                         _verdict(cor, near(cor))))
        left = ds["centre_of_rotation_residual"].values[opt][centre]
        hub = _hub_over_still_water(ds, opt, centre)
        out.append(Claim(f"Optimum's amplitude at its centre of rotation, Tp 8-10 s (near-zero = at most {NEAR_ZERO:.0%} "
                         "of the still-water-level amplitude)", "near-zero amplitude",
                         _span(left, "{:.0%}", " to ") + (f" (the hub moves {_span(hub, '{:.0%}', ' to ')} of it)"
                                                           if np.isfinite(hub).any() else ""),
                         _verdict(left, np.all(left <= NEAR_ZERO))))
        band = (tp >= 7) & (tp <= 12)
        cor = cor_all[band]
        out.append(Claim(f"Optimum's centre of rotation over Tp 7-12 s (stays within {lo:.0f}-{hi:.0f} m)",
                         "does not move significantly with the wave period", _span(cor, "{:.0f}", " to ", " m"),
                         _verdict(cor, near(cor))))
        phase = ds["surge_pitch_phase"].values[opt][band]
        out.append(Claim("Optimum's surge and pitch under waves (Tp 7-12 s)", "counter-phase", ("phase " if np.isfinite(phase).any() else "") + _span(_phase_across_180(phase), "{:.0f}", " to ", " deg (angle of surge / pitch)"),
                         _verdict(phase, np.all(np.abs(phase) > 90))))
    else:
        out.append(Claim("Optimum's centre of rotation under waves", "near the rotor hub",
                         _why_missing(ds, opt, ("indicator_status",)), "not available"))
    status = ds["indicator_status"].values == cube.DONE
    out.append(_wind_centre_claim(ds, status))
    out.append(_deep_draft_centre_claim(ds, status))
    if np.any(_feasible(ds) & ~status):
        why = f"{int(np.sum(_feasible(ds) & ~status))} feasible design(s) without indicators (see Gaps)"
        for name, key in _CONTROL_ACTION_READINGS:
            if f"{key}_wave" in ds:
                out.append(Claim(_WAVE_CLAIM.format(name), "d = 24 m (largest spacing)", why, "not available"))
                out.append(Claim(_PREDICTS_CLAIM.format(name), _PREDICTS_PAPER, why, "not available"))
            if f"{key}_wind" in ds:
                out.append(Claim(_WIND_CLAIM.format(name), _WIND_PAPER, why, "not available"))
    elif status.any():
        out.extend(_control_action_claims(ds, status, label))
    if td.has_time_domain(ds):
        out.extend(Claim(*c) for c in td.claims(ds))
    out.append(Claim("Shallow draft's absolute tower-top acceleration in DLC 6.1 (50-year: 44 m/s, Hs 10.9 m, Tp 15 s)",
                     "below 0.3 g (Sec. 5.3, FAST)", "not modelled here: a parked rotor in a 50-year storm is outside "
                     "this model's operating range (4-25 m/s), as it was outside the paper's low-order model", "not available"))
    return out


# Paper Sec. 6, "Parameters of optimum design" (and r_hp, Sec. 5.1): (store variable, paper value,
# tolerance of issue 2's acceptance, unit scale, unit, a calibration target of model.calibration)
OPTIMUM_PARAMETERS = (("hull_column_radius", 10.81, 0.01, 1.0, "m", False),
                      ("hull_heave_plate_radius", 17.4, 0.1, 1.0, "m", False),
                      ("hull_draft", calibration.OPTIMUM_DRAFT, 0.5, 1.0, "m", True),
                      ("hull_platform_mass", calibration.OPTIMUM_PLATFORM_MASS, 0.03 * calibration.OPTIMUM_PLATFORM_MASS,
                       1e-3, "t", True),
                      ("hull_platform_cog_z", calibration.OPTIMUM_PLATFORM_COG_Z, 0.7, 1.0, "m", False))


def _optimum_parameters_claim(ds, opt) -> Claim:
    """The optimum's hull against the paper's parameters, within issue 2's tolerances; the draft and
    the platform mass are the hull calibration's targets (model.calibration), so they hold by
    construction: the text says which values are checks."""
    claim = ("Optimum's hull: column radius, heave-plate radius, draft, platform mass, platform CoG "
             "(within 0.01 m, 0.1 m, 0.5 m, 3 %, 0.7 m)")
    paper = ", ".join((f"{value * scale:,.0f}" if unit == "t" else f"{value * scale:g}") + f" {unit}"
                      for _, value, _, scale, unit, _ in OPTIMUM_PARAMETERS)
    if opt is None or any(name not in ds for name, *_ in OPTIMUM_PARAMETERS):
        return Claim(claim, paper, "the paper's optimum or its hull is not in this store", "not available")
    values = [float(ds[name].values[opt]) for name, *_ in OPTIMUM_PARAMETERS]
    if not np.all(np.isfinite(values)):
        return Claim(claim, paper, "the optimum's hull failed (see Gaps)", "not available")
    parts, passed = [], True
    for (name, value, tolerance, scale, unit, target), v in zip(OPTIMUM_PARAMETERS, values):
        parts.append((f"{v * scale:,.0f}" if unit == "t" else f"{v * scale:.2f}") + f" {unit}"
                     + (" (calibrated to it)" if target else ""))
        passed &= abs(v - value) <= tolerance
    return Claim(claim, paper, ", ".join(parts), "reproduced" if passed else "not reproduced")


def _figure_height(ds) -> float:
    """The heave-plate height of the paper's Figs. HarmonicResponse / Umin_designspace (4.5 m), or
    the grid's middle height if it lacks 4.5 m."""
    heights = np.unique(ds["heave_plate_height"].values)
    return 4.5 if np.any(np.isclose(heights, 4.5)) else float(heights[len(heights) // 2])


def _wind_centre_claim(ds, status) -> Claim:
    """Paper Sec. 6.1: under harmonic wind the centre of rotation is the overall CoM, "generally
    observable for all platforms". Judged, as the paper's figure shows it, for the designs at its
    h_hp (4.5 m) over the wind frequencies from WIND_COM_FROM up; every height and the offsets
    below that band are shown beside (the verdict depends on that lower end: just below it the
    optimum's centre is 14 m off, docs/response.md finding 4)."""
    h = _figure_height(ds)
    paper = "the overall centre of mass, for all platforms"
    f = ds["wind_frequency"].values if "wind_frequency" in ds.coords else np.array([])
    top = f"-{np.max(f):.2g} Hz" if f.size else " Hz up"
    claim = (f"Centre of rotation under harmonic wind, {WIND_COM_FROM:g}{top}, h_hp = {h:g} m "
             f"(equal = within {NEAR_COM:g} m of the overall CoM)")
    if np.any(_feasible(ds) & ~status):
        return Claim(claim, paper, f"{int(np.sum(_feasible(ds) & ~status))} feasible design(s) without indicators (see Gaps)", "not available")
    if "wind_centre_of_rotation_z" not in ds or "hull_system_cog_z" not in ds or not f.size:
        return Claim(claim, paper, "not in this store", "not available")
    at_h = status & np.isclose(ds["heave_plate_height"].values, h)
    if not at_h.any():
        return Claim(claim, paper, "no design with indicators", "not available")
    offset = ds["wind_centre_of_rotation_z"].values - ds["hull_system_cog_z"].values[:, None]
    band = f >= WIND_COM_FROM
    inside = offset[at_h][:, band]
    text = _span(inside, "{:+.1f}", " to ", " m from it")
    if np.any(status & ~at_h):
        text += "; every height: " + _span(offset[status][:, band], "{:+.1f}", " to ", " m")
    below = offset[status][:, ~band]
    if below.size and np.isfinite(below).any():
        text += f"; below {WIND_COM_FROM:g} Hz: " + _span(np.abs(below), "{:.0f}", " to ", " m away")
    return Claim(claim, paper, text, _verdict(inside, np.all(np.abs(inside) <= NEAR_COM)))


DEEP_DRAFT_SPACING = 22.0  # [m] "the platforms of deep draft": d up to 22 m, this report's reading (d = 23 m is shown beside)


def _deep_draft_centre_claim(ds, status) -> Claim:
    """Paper Sec. 6.1: under waves the deep drafts rotate about a point below the platform CoM.
    Judged for every design with d <= DEEP_DRAFT_SPACING at the paper figure's h_hp (4.5 m),
    Tp 7-12 s as the optimum's claims; the designs between that and the largest spacing are shown
    beside, since where "deep" ends is a reading."""
    h = _figure_height(ds)
    claim = f"Deep drafts' centre of rotation under waves, Tp 7-12 s (d <= {DEEP_DRAFT_SPACING:g} m, h_hp = {h:g} m)"
    paper = "below the platform's centre of mass"
    at_h = np.isclose(ds["heave_plate_height"].values, h)
    deep = (ds["spacing"].values <= DEEP_DRAFT_SPACING) & at_h
    if np.any(deep & _feasible(ds) & ~status):
        return Claim(claim, paper, f"{int(np.sum(deep & _feasible(ds) & ~status))} deep design(s) without indicators (see Gaps)", "not available")
    if "hull_platform_cog_z" not in ds:
        return Claim(claim, paper, "not in this store", "not available")
    deep &= status
    if not deep.any():
        return Claim(claim, paper, "no deep-draft design with indicators", "not available")
    tp = ds["wave_period"].values
    band = (tp >= 7) & (tp <= 12)
    above = ds["centre_of_rotation_z"].values[:, band] - ds["hull_platform_cog_z"].values[:, None]
    n = int(np.sum(deep))
    text = _span(above[deep], "{:+.0f}", " to ", " m from it") + f" ({n} design{'s' if n != 1 else ''})"
    between = status & at_h & (ds["spacing"].values > DEEP_DRAFT_SPACING) & (ds["spacing"].values < np.nanmax(ds["spacing"].values))
    for i in np.flatnonzero(between):
        text += f"; d = {ds['spacing'].values[i]:g} m: " + _span(above[i], "{:+.0f}", " to ", " m")
    return Claim(claim, paper, text, _verdict(above[deep], np.all(above[deep] < 0)))


WIND_SPREAD_SMALL = 0.10  # [-] "does not show a large variation": median across-design spread at most 10 %
_CONTROL_ACTION_READINGS = (("U*min", "u_min"), ("U*min bound ||g_d||/sigma_max(G)", "u_min_bound"))
_WAVE_CLAIM = "Design with the smallest wave {} (mean over 5-20 s)"
_WIND_CLAIM = ("Wind {}: spread over the designs, (max - min) / min per frequency "
               f"(small = median at most {WIND_SPREAD_SMALL:.0%}; apart somewhere = largest above it)")
_WIND_PAPER = "small, except near the eigenfrequencies"
PREDICTS = 0.8  # [-] "can well predict the optimality": Spearman rank correlation with the lifetime DEL at least 0.8
_PREDICTS_CLAIM = ("Wave {} as a predictor of the lifetime DEL: Spearman rank correlation of each design's mean "
                   f"(5-20 s) with its lifetime tower-base DEL (well = at least {PREDICTS:g})")
_PREDICTS_PAPER = "can well predict the optimality of the semi-submersibles (Sec. 6.2)"


def _lowest_by_period(ds, status, u, label) -> str:
    """Where the mean's verdict hides a reversal (review: at Tp 17-19 s the optimum needs more
    wave control action than d = 15 m): the periods at which a largest-spacing design has the
    least U*min, and the design that has it at the others. u: (designs with indicators, periods);
    inf counts as the largest, NaN is left out."""
    periods = ds["wave_period"].values
    ranked = np.where(np.isnan(u), np.inf, u)
    has = np.isfinite(ranked).any(axis=0)
    if not has.any():
        return ""
    lowest = np.flatnonzero(status)[np.argmin(ranked, axis=0)]
    largest = np.isclose(ds["spacing"].values[lowest], np.nanmax(ds["spacing"].values)) & has
    text = f"; a d = {np.nanmax(ds['spacing'].values):g} m design is lowest at {int(largest.sum())} of {int(has.sum())} periods"
    if largest.any():
        text += f" (Tp {_ranges(periods, largest)} s)"
    others = has & ~largest
    for i in dict.fromkeys(lowest[others]):  # each other design once, in period order
        text += f"; {label(int(i))} at Tp {_ranges(periods, others & (lowest == i))} s"
    return text


def _ranges(grid, mask) -> str:
    """'5-16, 19' for the grid values where mask holds: runs of neighbouring grid points joined."""
    grid = np.asarray(grid, float)
    idx = np.flatnonzero(mask)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    return ", ".join(f"{grid[r[0]]:g}" if r.size == 1 else f"{grid[r[0]]:g}-{grid[r[-1]]:g}" for r in runs if r.size)


def _control_action_claims(ds, status, label) -> list[Claim]:
    """The paper's two U*min statements, for each reading the store holds: Eq. 4's exact inversion
    (u_min_*) and the caption's strongest-input bound (u_min_bound_*, model.indicators). An
    infinite U*min (singular G) counts as the largest; NaN values are left out of a design's mean.
    The wind claim needs both halves of the paper's sentence: a small median spread, and a spread
    above that somewhere (shown with its frequency; whether it is an eigenfrequency is read from
    the figure, not judged)."""
    out = []
    for name, key in _CONTROL_ACTION_READINGS:
        if f"{key}_wave" not in ds:  # a store written before the bound was kept
            continue
        u = ds[f"{key}_wave"].values[status]
        counted = ~np.isnan(u)
        with np.errstate(invalid="ignore"):
            mean_u = np.where(counted.any(axis=1), np.sum(np.where(counted, u, 0.0), axis=1) / np.maximum(counted.sum(axis=1), 1), np.nan)
        claim = _WAVE_CLAIM.format(name)
        if not np.isfinite(mean_u).any():
            out.append(Claim(claim, "d = 24 m (largest spacing)", "no design with a finite value", "not available"))
        else:
            i_u = int(np.flatnonzero(status)[np.nanargmin(np.where(np.isfinite(mean_u), mean_u, np.nan))])
            out.append(Claim(claim, "d = 24 m (largest spacing)", label(i_u) + _lowest_by_period(ds, status, u, label),
                             "reproduced" if np.isclose(ds["spacing"].values[i_u], np.nanmax(ds["spacing"].values)) else "not reproduced"))
            out.append(_predictor_claim(ds, status, mean_u, name))
        if f"{key}_wind" not in ds:
            continue
        w = ds[f"{key}_wind"].values[status]
        claim = _WIND_CLAIM.format(name)
        if w.shape[0] < 2:
            out.append(Claim(claim, _WIND_PAPER, "fewer than two designs with indicators", "not available"))
            continue
        ok = np.all(np.isfinite(w), axis=0) & (np.min(w, axis=0) > 0)
        if not ok.any():
            out.append(Claim(claim, _WIND_PAPER, "no frequency with a finite, positive value for every design", "not available"))
            continue
        spread = (np.max(w[:, ok], axis=0) - np.min(w[:, ok], axis=0)) / np.min(w[:, ok], axis=0)
        f = ds["wind_frequency"].values[ok]
        k = int(np.argmax(spread))
        median = float(np.median(spread))
        if spread[k] > WIND_SPREAD_SMALL:
            text = f"median {median:.1%}, largest {spread[k]:.0%} at {f[k]:.3g} Hz"
        else:  # nothing stands out: no frequency to name
            text = f"median {median:.1%}, largest {100 * spread[k]:.2g}%: the same for every design at every frequency"
        if not ok.all():
            text += f" ({int(np.sum(~ok))} of {ok.size} frequencies left out: not finite for every design)"
        # both halves: small in general, and apart somewhere (the eigenfrequencies, which differ by design)
        both = median <= WIND_SPREAD_SMALL and spread[k] > WIND_SPREAD_SMALL
        out.append(Claim(claim, _WIND_PAPER, text, "reproduced" if both else "not reproduced"))
    return out


def _predictor_claim(ds, status, mean_u, name) -> Claim:
    """Sec. 6.2's "the assessment of the minimum required control input can well predict the
    optimality ..., seen in Figure BruteForceWeighted": the rank correlation over the designs with
    both a finite mean wave U*min and a lifetime DEL (an infinite U*min ranks last)."""
    from scipy.stats import spearmanr

    dels = ds["lifetime_del"].values[status]
    both = ~np.isnan(mean_u) & np.isfinite(dels)
    claim = _PREDICTS_CLAIM.format(name)
    if both.sum() < 3:
        return Claim(claim, _PREDICTS_PAPER, "fewer than three designs with both", "not available")
    rho = float(spearmanr(mean_u[both], dels[both]).statistic)
    return Claim(claim, _PREDICTS_PAPER, f"{rho:.2f} over {int(both.sum())} designs",
                 "reproduced" if rho >= PREDICTS else "not reproduced")


def _phase_across_180(phase_deg) -> np.ndarray:
    """Phases [deg] in (-180, 180], moved to (0, 360) when they straddle +-180 (counter-phase
    values on both sides read -178 to 179 otherwise, as if they spread over the circle)."""
    p = np.asarray(phase_deg, float)
    if np.any(p > 90) and np.any(p < -90):
        return np.mod(p, 360.0)
    return p


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'s' if n != 1 else ''}"


def _span(values, fmt: str, sep: str, unit: str = "") -> str:
    """'min<sep>max<unit>' of the finite values, or why there is none (an empty band, NaN or inf
    from a singular transfer function), so a claim never reads 'nan to nan'."""
    v = np.asarray(values, float)
    finite = v[np.isfinite(v)]
    if not finite.size:
        return "no finite value" if v.size else "no value in the band"
    text = fmt.format(np.min(finite)) + sep + fmt.format(np.max(finite)) + unit
    return text if finite.size == v.size else f"{text} ({v.size - finite.size} of {v.size} not finite)"


def _verdict(values, passed) -> str:
    """A band claim's verdict: not available without a finite value, else reproduced only when
    every value is finite and the test passed."""
    v = np.asarray(values, float)
    if not np.isfinite(v).any():
        return "not available"
    return "reproduced" if bool(passed) and np.isfinite(v).all() else "not reproduced"


RESUME_HINT = "pending (run submit again to resume)"


def _why_missing(ds, opt, status_names) -> str:
    """Why a claim about the paper's optimum has no value: not in the grid, pending or failed."""
    if opt is None:
        return "the paper's optimum (d = 24 m, h_hp = 4.5 m) is not in this study's grid"
    codes = [int(ds[name].values if ds[name].ndim == 0 else ds[name].values[opt]) for name in ("design_status", *status_names)]
    if cube.FAILED in codes:
        return "failed (see Gaps)"
    if cube.PENDING in codes:
        return RESUME_HINT
    return "not in the store"


def _state(code: int, message) -> str:
    return f"failed - {message}" if code == cube.FAILED else RESUME_HINT


def gaps(ds) -> list[str]:
    """Failed or missing designs and cases, one line each."""
    lines = []
    for i in range(ds.sizes["design"]):
        d, h = ds["spacing"].values[i], ds["heave_plate_height"].values[i]
        if int(ds["design_status"].values[i]) != cube.DONE:
            lines.append(f"design d = {d:g} m, h_hp = {h:g} m: {_state(int(ds['design_status'].values[i]), ds['design_message'].values[i])}")
            continue
        if int(ds["indicator_status"].values[i]) != cube.DONE:
            lines.append(f"indicators d = {d:g} m, h_hp = {h:g} m: "
                         f"{_state(int(ds['indicator_status'].values[i]), ds['indicator_message'].values[i])}")
        status = ds["case_status"].values[i]
        bad = np.argwhere(status != cube.DONE)
        for j, s in bad:
            lines.append(f"case d = {d:g} m, h_hp = {h:g} m, v = {ds['wind_speed'].values[j]:g} m/s, Tp = "
                         f"{ds['peak_period'].values[j, s]:g} s: {_state(status[j, s], ds['case_message'].values[i, j, s])}")
    bad_on = np.argwhere(ds["onshore_status"].values != cube.DONE)
    for j, s in bad_on:
        lines.append(f"onshore v = {ds['wind_speed'].values[j]:g} m/s, sea state {s + 1}: "
                     f"{_state(ds['onshore_status'].values[j, s], ds['onshore_message'].values[j, s])}")
    if td.has_time_domain(ds):
        lines += td.gaps(ds)
    return lines


def _bullets(title: str, intro: str, items: list[str], empty: str = "None.") -> list[str]:
    """A page section: its title, an introduction, then one bullet per item (or ``empty``)."""
    return [f"## {title}", "", intro, ""] + ([f"- {m}" for m in items] if items else [empty]) + [""]


def _provenance(ds) -> str:
    """Which model code computed the store, and whether it is this checkout's (a report of a
    store made by other code did not say so; user review 2026-12-25)."""
    from .store import model_digest

    stored, here = str(ds.attrs.get("model_digest", "")), model_digest()
    if not stored:
        return "The store does not record the model code that computed it."
    if stored == here:
        return f"Computed by this checkout's model code (digest {stored[:12]})."
    return (f"Computed by other model code than this checkout's (store digest {stored[:12]}, this checkout "
            f"{here[:12]}): the figures are the store's results, the text and the claims' criteria this checkout's.")


def write_report(ds, out_dir: str | os.PathLike) -> Path:
    """Write the figures and ``report.md`` into ``out_dir``; returns the page's path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    raw, ds = ds, masked(ds)
    figures = [("Design space", "design_space.png", figure_design_space),
               ("Hull shapes", "hull_shapes.png", figure_hull_shapes),
               ("Lifetime-weighted response", "weighted_response.png", figure_weighted),
               ("Response spectra, deep vs shallow draft", "spectra.png", figure_spectra),
               ("Harmonic centre-line response", "harmonic_response.png", figure_harmonic),
               ("Minimum required control action", "u_min.png", figure_u_min),
               ("Closed-loop modes and rotor harmonics", "modes.png", figure_modes)]
    notes = []
    for _, name, fn in figures:
        result = fn(ds, out / name)
        if isinstance(result, list):
            notes += result
    lines = [f"# Study report: {ds.attrs.get('study_name', '')}", "", ds.attrs.get("study_description", ""), "",
             f"{_count(ds.sizes['design'], 'design')} x {_count(ds.sizes['wind_speed'], 'wind speed')} x "
             f"{_count(ds.sizes['sea_state'], 'sea state')}. " + _provenance(raw), ""]
    ranked, left_out = ranking.ranking(ds)
    lines += ["## Which hull", ""] + [f"- {line}" for line in ranking.conclusion(
        ranked, ds["spacing"].values, ds["heave_plate_height"].values, controller_rules(raw)["floating"])] + [""]
    lines += ["## The paper's claims", "",
             f"\"Optimum\" below is the paper's optimum, d = {PAPER_OPTIMUM[0]:g} m, h_hp = {PAPER_OPTIMUM[1]:g} m, "
             "not necessarily the design with this store's lowest DEL (the ranking further down).", "",
             "| claim | paper | this store | verdict | discussed in |", "|---|---|---|---|---|"]
    cell = lambda text: str(text).replace("|", "\\|")  # a norm's bars must not split the table's cells
    lines += [f"| {cell(c.claim)} | {cell(c.paper)} | {cell(c.store)} | {cell(c.verdict)} | {cell(discussed_in(c.claim))} |"
              for c in claims(raw)]
    lines += ["", "The last column names where the docs discuss a claim: its reading, and the reasons found where "
                  "the paper study does not reproduce it.", ""]
    ranking.write_csv(ranked, out / "ranking.csv", left_out)
    lines += ["## Designs ranked by lifetime tower-base DEL", ""] + ranking.section(ranked, left_out) + [""]
    if ranked:
        ranking.figure_tradeoff(ranked, out / "tradeoff.png", study_hull_parameters(raw))
        lines += ["![Fatigue against cost](tradeoff.png)", ""]
    for title, name, _ in figures:
        lines += [f"## {title}", "", f"![{title}]({name})", ""]
    lines += _bullets("Rotor harmonics near the tower mode",
                      f"Cases whose closed-loop tower mode lies within {100 * HARMONIC_MARGIN:.0f} % of 3P or 6P at the "
                      "rotor speed the turbulence is sampled at (" + (
                          "rated" if response_options(ds)["rotational_sampling"] == "rated" else "the operating point's")
                      + "; the rotationally sampled turbulence drives it there):", harmonic_crossings(ds))
    refined = "added_frequencies" in ds
    lines += _bullets("Lightly damped modes and the response grid",
                      "Closed-loop modes whose half-power width 2 zeta f_n is below the shared response grid's step at "
                      "f_n in some case. " + (
                          "Each such case adds graded points around its resonances and is solved again on that grid, "
                          "which its STDs, DEL and drag linearisation integrate over (model.frequency_domain."
                          "resonance_frequencies; the spectra stored and drawn are on the shared grid and under-resolve "
                          "these peaks; docs/response.md, \"Narrow resonances: per-case grid refinement\"):" if refined else
                          "This store's code predates the per-case refinement: the STD of the outputs that mode dominates "
                          "(heave for the heave mode) can be off by -12 to +31 % there (docs/response.md, \"Narrow "
                          "resonances: per-case grid refinement\"):"), under_resolved_modes(ds))
    rules = controller_rules(raw)
    lines += _bullets("Controller tunings",
                      f"Controller rule of the floating designs: {rules['floating']}; of the onshore turbine: {rules['onshore']} (\"tuned\": "
                      "above rated, the PI bandwidth omega_c rises until the first robustness margin fails on one of the "
                      "wind speed's sea states, model.control.tune_controller; \"reference\": the DTU 10 MW controller's "
                      "gain-scheduled gains, model.control.reference_gains). Per wind speed, the designs' bandwidths and "
                      "the margin that limited them (\"grid top\": every bandwidth up to the grid's fastest met them; "
                      "\"reference\": the DTU gains, whose K_p range is given instead):", controller_limits(raw),
                      empty="None above rated.")
    lines += ["## Hull parameters", "", hull_parameters_line(raw), ""]
    response = response_options(raw)
    second_order = response["second_order_aero"]
    sampling = ("each operating point's rotor speed (6 rpm at the lowest winds; study [response] rotational_sampling = "
                "\"operating\")" if response["rotational_sampling"] == "operating" else
                "the rated rotor speed, 9.6 rpm, at every wind speed (the paper's \"nominal rotor speed\", Sec. 5.2; "
                "study [response] rotational_sampling = \"rated\")")
    lines += ["## Response model", "",
              "Frequency domain of the linear model (paper Section 5)" + (
                  ", with the second-order response to the rotor's quadratic loads added (model.frequency_domain."
                  "second_order_aero_psd; beyond the paper)." if second_order else
                  "; the second-order aerodynamic response is not included (study [response] second_order_aero = false).")
              + f" The turbulence is rotationally sampled at {sampling}.", "",
              rotor_model_line(raw), ""]
    if td.has_time_domain(ds):
        td.figure(ds, out / "time_domain.png")
        lines += ["## Linear vs nonlinear model (time domain)", "", "![Linear vs nonlinear model](time_domain.png)", ""]
        lines += td.section(ds) + [""]
    missing = gaps(raw)
    lines += ["## Gaps (failed or missing results; NaN in the figures)", ""]
    lines += [f"- {m}" for m in missing] if missing else ["None: every design and case is done."]
    if notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in notes]
    page = out / "report.md"
    page.write_text("\n".join(lines) + "\n")
    return page
