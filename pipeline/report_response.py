"""The paper's Section 5.1 claims beside the DEL ones: where the weighted STDs of rotor speed and
platform pitch are least, how constant the blade-pitch activity is, what the optimum's material
costs against the deep draft's, and what the deep- and shallow-draft spectra show (paper Figs.
BruteForceWeighted, DesignSpace and d15vsd24). Every value is read from the (masked) store; each
claim's text states the reading it applies, so a reader can disagree with it.

The spectra claims compare the paper's two designs of Fig. d15vsd24 (d = 15 and 24 m at
h_hp = 4.5 m) at its two wind speeds (17.9 and 25 m/s) on the middle sea state (Tp2 of Table 6,
whose 1/Tp are the paper's "0.1 Hz" and "0.08 Hz"); the paper's figure is FAST's, this store's
spectra are the linear model's.
"""

from __future__ import annotations

import numpy as np

from . import cube
from .report_time_domain import design_label

# (output, words, the paper's design of the minimum) of Sec. 5.1: "[the weighted DEL] has a minimum
# at the shallow-draft shape (d = 24 m, h_hp = 4.5 m). The same holds for the weighted STD of the
# rotor speed ... and the platform pitch angle (here the minimum is at the thinnest heave plate
# h_hp = 1.0 m)". Judged on the design, as the DEL's minimum is; the text says whether the
# spacing is the paper's when the design is not.
WEIGHTED_MINIMA = (("rotor_speed", "rotor speed", (24.0, 4.5)), ("pitch", "platform pitch", (24.0, 1.0)))
NEARLY_CONSTANT = 0.10  # "rather constant" blade-pitch activity: (max - min) / min at most 10 %, this report's reading
NOT_SIGNIFICANT = 0.10  # "not significantly higher" cost: at most 10 % above the deep draft's, this report's reading
DEEP, SHALLOW = (15.0, 4.5), (24.0, 4.5)  # paper Fig. d15vsd24
SPECTRA_WINDS = (17.9, 25.0)
WAVE_BAND = (0.8, 1.25)  # the first-order wave band: 0.8-1.25 x 1/Tp
PITCH_BAND = (0.8, 1.25)  # around each design's own closed-loop pitch frequency, where the spectra's peaks are compared
LOW_END = 0.02  # [Hz] "the lower end of the frequency axis": below the pitch mode, surge slow drift and wind
WAVE_OUTPUTS = (("pitch", "pitch"), ("tower_deflection", "tower deflection"), ("tower_base_moment", "tower-base moment"),
                ("rotor_speed", "rotor speed"), ("electrical_power", "power"))


def claims(ds) -> list[tuple[str, str, str, str]]:
    """(claim, paper, this store, verdict) rows; ``ds`` masked (pipeline.report.masked). A store
    without the variables a claim reads (e.g. a reduced one) makes it "not available"."""
    return _weighted_claims(ds) + [_cost_claim(ds)] + _spectra_claims(ds)


def _absent(ds, names, coords=()) -> bool:
    return any(n not in ds for n in names) or any(c not in ds.coords for c in coords)


def _weighted_claims(ds) -> list[tuple[str, str, str, str]]:
    from .report import _design_index, _feasible

    rows = [(f"Design with the minimum weighted {words} STD", f"d = {d:g} m, h_hp = {h:g} m") for _, words, (d, h) in WEIGHTED_MINIMA]
    rows.append((f"Blade-pitch activity over the design space (rather constant = weighted STD within {NEARLY_CONSTANT:.0%})",
                 "rather constant"))
    if _absent(ds, ("weighted_std", "lifetime_del"), ("output",)):
        return [(claim, paper, "not in this store", "not available") for claim, paper in rows]
    outputs = list(ds["output"].values)
    std = ds["weighted_std"].values
    ok = np.isfinite(ds["lifetime_del"].values)  # the design's aggregates exist
    missing = int(np.sum(_feasible(ds) & ~ok))
    why = f"{missing} feasible design(s) without lifetime aggregates (see Gaps)"
    out = []
    for (key, _, (d, h)), (claim, paper) in zip(WEIGHTED_MINIMA, rows):
        values = np.where(ok, std[:, outputs.index(key)], np.nan) if key in outputs else np.full(ok.shape, np.nan)
        if missing or not np.isfinite(values).any():
            out.append((claim, paper, why if missing else "no complete design", "not available"))
            continue
        i = int(np.nanargmin(values))
        target = _design_index(ds, d, h)
        text = design_label(ds, i)
        if target is None:
            out.append((claim, paper, text + "; the paper's design is not in this study's grid", "not available"))
            continue
        if i != target and np.isfinite(values[target]):
            same_spacing = np.isclose(ds["spacing"].values[i], d)
            text += (f"; the paper's is {100 * (values[target] / values[i] - 1):.1f} % higher"
                     + (" (the paper's spacing)" if same_spacing else ""))
        out.append((claim, paper, text, "reproduced" if i == target else "not reproduced"))
    claim, paper = rows[-1]
    values = std[ok, outputs.index("blade_pitch")] if "blade_pitch" in outputs else np.array([])
    values = values[np.isfinite(values)]
    if missing or values.size < 2 or values.min() <= 0:
        out.append((claim, paper, why if missing else "fewer than two designs with blade-pitch activity", "not available"))
    else:
        spread = (values.max() - values.min()) / values.min()
        out.append((claim, paper, f"{np.degrees(values.min()):.3f} to {np.degrees(values.max()):.3f} deg, spread "
                    f"(max - min) / min {100 * spread:.1f} %", "reproduced" if spread <= NEARLY_CONSTANT else "not reproduced"))
    return out


def _cost_claim(ds) -> tuple[str, str, str, str]:
    from .report import _design_index

    claim = (f"Optimum's material cost against the deep draft d = {DEEP[0]:g} m, h_hp = {DEEP[1]:g} m "
             f"(not significantly = at most {NOT_SIGNIFICANT:.0%} more)")
    paper = "not significantly higher"
    if _absent(ds, ("hull_material_cost",)):
        return claim, paper, "not in this store", "not available"
    opt, deep = _design_index(ds, *SHALLOW), _design_index(ds, *DEEP)
    if opt is None or deep is None:
        return claim, paper, "the optimum or the deep draft is not in this study's grid", "not available"
    cost = ds["hull_material_cost"].values
    if not (np.isfinite(cost[opt]) and np.isfinite(cost[deep])):
        return claim, paper, "a hull of the two is missing (see Gaps)", "not available"
    more = cost[opt] / cost[deep] - 1
    return (claim, paper, f"{cost[opt] / 1e6:.2f} against {cost[deep] / 1e6:.2f} MEUR ({100 * more:+.1f} %)",
            "reproduced" if more <= NOT_SIGNIFICANT else "not reproduced")


def _band_variance(f: np.ndarray, psd: np.ndarray, low: float, high: float) -> float:
    inside = (f >= low) & (f <= high)
    return float(np.trapezoid(psd[inside], f[inside])) if inside.sum() >= 2 else np.nan


def _band_peak(f: np.ndarray, psd: np.ndarray, low: float, high: float) -> float:
    inside = (f >= low) & (f <= high)
    return float(np.max(psd[inside])) if inside.any() else np.nan


def _spectra_claims(ds) -> list[tuple[str, str, str, str]]:
    from .report import _design_index, _verdict

    claims_ = [("Shallow against deep draft at the first-order wave frequency (variance in 0.8-1.25/Tp2; "
                "smaller = ratio below 1 for every output and wind speed, even more = the other outputs' ratios below pitch's)",
                "visibly smaller for pitch, even more for tower bending, tower-base moment, rotor speed and power"),
               ("Shallow against deep draft at the pitch eigenfrequency (peak of the pitch spectrum in 0.8-1.25 f_pitch of "
                "each design's closed loop; smaller = ratio below 1)", "visibly smaller"),
               (f"Shallow against deep draft in surge below {LOW_END:g} Hz (larger = ratio above 1)",
                "larger difference-frequency and wind-induced surge response"),
               # Conclusions: "the hub is almost stationary and the fluctuations of the power, the rotor
               # speed, generator torque and blade pitch angle can be significantly reduced"; power and
               # rotor speed are in the first row, the torque is constant above rated (no spectrum)
               ("Shallow against deep draft, blade pitch at the first-order wave frequency (variance in 0.8-1.25/Tp2; "
                "reduced = ratio below 1 at every wind speed)", "reduced (conclusions: the blade pitch's fluctuations, "
                "with the power's, rotor speed's and generator torque's)")]
    if _absent(ds, ("psd", "peak_period"), ("output", "frequency", "wind_speed")):
        return [(c, p, "not in this store", "not available") for c, p in claims_]
    deep, shallow = _design_index(ds, *DEEP), _design_index(ds, *SHALLOW)
    winds = ds["wind_speed"].values
    columns = [int(np.nonzero(np.isclose(winds, v))[0][0]) for v in SPECTRA_WINDS if np.isclose(winds, v).any()]
    if deep is None or shallow is None or len(columns) < len(SPECTRA_WINDS):
        why = "the paper's two designs (d = 15 and 24 m, h_hp = 4.5 m) or wind speeds (17.9, 25 m/s) are not all in this study"
        return [(c, p, why, "not available") for c, p in claims_]
    s = ds.sizes["sea_state"] // 2
    if "case_status" in ds:
        not_done = [f"{design_label(ds, i)} at {winds[j]:g} m/s" for i in (deep, shallow) for j in columns
                    if int(ds["case_status"].values[i, j, s]) != cube.DONE]
        if not_done:
            why = "case(s) pending or failed (see Gaps): " + "; ".join(not_done)
            return [(c, p, why, "not available") for c, p in claims_]
    f = ds["frequency"].values
    outputs = list(ds["output"].values)
    modes = list(ds["mode"].values) if "mode" in ds.coords else []
    psd = lambda i, j, name: ds["psd"].values[i, j, s, :, outputs.index(name)]
    wave, pitch, surge, blade = [], [], [], []
    for j in columns:
        tp = float(ds["peak_period"].values[j, s])
        ratios = {}
        lo, hi = WAVE_BAND[0] / tp, WAVE_BAND[1] / tp
        for name, _ in WAVE_OUTPUTS:
            ratios[name] = _band_variance(f, psd(shallow, j, name), lo, hi) / _band_variance(f, psd(deep, j, name), lo, hi)
        wave.append((winds[j], tp, ratios))
        if "blade_pitch" in outputs:
            with np.errstate(divide="ignore", invalid="ignore"):  # a blade pitch at rest (below rated) has no variance
                blade.append((winds[j], tp, _band_variance(f, psd(shallow, j, "blade_pitch"), lo, hi)
                              / _band_variance(f, psd(deep, j, "blade_pitch"), lo, hi)))
        if "pitch" in modes and "natural_frequency" in ds:
            fn = [float(ds["natural_frequency"].values[i, j, s, modes.index("pitch")]) for i in (shallow, deep)]
            peak = [_band_peak(f, psd(i, j, "pitch"), PITCH_BAND[0] * fn_i, PITCH_BAND[1] * fn_i) for i, fn_i in zip((shallow, deep), fn)]
            pitch.append((winds[j], fn, peak[0] / peak[1]))
        surge.append((winds[j], _band_variance(f, psd(shallow, j, "surge"), 0.0, LOW_END)
                      / _band_variance(f, psd(deep, j, "surge"), 0.0, LOW_END)))
    out = []
    values = [r for _, _, ratios in wave for r in ratios.values()]
    text = "; ".join(f"{v:g} m/s (Tp {tp:g} s): " + ", ".join(f"{words} {ratios[name]:.2f}" for name, words in WAVE_OUTPUTS)
                     for v, tp, ratios in wave)
    even_more = all(ratios[name] < ratios["pitch"] for _, _, ratios in wave for name, _ in WAVE_OUTPUTS[1:])
    out.append((*claims_[0], text, _verdict(values, np.all(np.asarray(values) < 1) and even_more)))
    if pitch:
        values = [r for *_, r in pitch]
        text = "; ".join(f"{v:g} m/s: {r:.2f} (f_pitch {fn[0]:.3f} Hz shallow, {fn[1]:.3f} Hz deep)" for v, fn, r in pitch)
        out.append((*claims_[1], text, _verdict(values, np.all(np.asarray(values) < 1))))
    else:
        out.append((*claims_[1], "the store has no closed-loop modes", "not available"))
    values = [r for _, r in surge]
    out.append((*claims_[2], "; ".join(f"{v:g} m/s: {r:.2f}" for v, r in surge), _verdict(values, np.all(np.asarray(values) > 1))))
    if blade:
        values = [r for *_, r in blade]
        out.append((*claims_[3], "; ".join(f"{v:g} m/s (Tp {tp:g} s): {r:.2f}" for v, tp, r in blade),
                    _verdict(values, np.all(np.asarray(values) < 1))))
    else:
        out.append((*claims_[3], "the store has no blade-pitch output", "not available"))
    return out
