"""The figure of ``python -m pipeline linearize --plot``: the coupled linear model's transfer
functions at one operating point (model.frequency_domain.transfer_functions) from the
rotor-effective wind and from the wave amplitude to platform pitch, rotor speed, tower-base
moment and blade pitch, with the tuned controller and with the blade-pitch loop open (the
generator-torque law kept), the closed-loop modes marked, and the pitch loop's sensitivity |S|
against the tuning's bound.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

# output -> (label, factor from SI, unit) of the figure's rows
TRANSFER_OUTPUTS = (
    ("pitch", "platform pitch", 180 / math.pi, "deg"),
    ("rotor_speed", "rotor speed", 30 / math.pi, "rpm"),
    ("tower_base_moment", "tower-base moment", 1e-6, "MN m"),
    ("blade_pitch", "blade pitch", 180 / math.pi, "deg"),
)
MARKED_MODES = ("surge", "heave", "pitch", "tower")


def transfer_frequency_grid(mode_frequencies_hz, low: float = 1e-3, high: float = 1.0, n: int = 900) -> np.ndarray:
    """Log-spaced frequencies [Hz] from ``low`` to ``high`` with every mode's natural frequency
    and its +-1 % neighbours added, so a lightly damped peak is drawn at its height."""
    extra = [f * k for f in mode_frequencies_hz if low < f < high for k in (0.99, 1.0, 1.01)]
    return np.union1d(np.geomspace(low, high, n), extra)


def figure_transfer_functions(curves, path: Path, title: str, modes: dict[str, float],
                              wave_band_hz: tuple[float, float] | None, sensitivity=None,
                              sensitivity_bound: float | None = None, sensitivity_label: str = "|S| of the pitch loop") -> dict:
    """Draw |H(f)| of each of ``curves`` [(model.frequency_domain.TransferFunctions, label), the
    first solid, the others dashed, all on one grid] per m/s of wind (left) and per m of wave
    amplitude (right, inside ``wave_band_hz``, the panel-code grid; None: no waves, onshore), the
    ``modes`` {name: Hz} marked; ``sensitivity`` (f [Hz], |S|) in the last row with
    ``sensitivity_bound``. Returns {mode name: Hz} of the marks drawn."""
    from .report import _legend, _plt, _save

    plt = _plt()
    f = curves[0][0].frequency
    rows = len(TRANSFER_OUTPUTS) + (sensitivity is not None)
    fig, axes = plt.subplots(rows, 2, figsize=(12, 2.4 * rows), squeeze=False, sharex=True)
    in_band = np.zeros(f.size, bool) if wave_band_hz is None else (f >= wave_band_hz[0]) & (f <= wave_band_hz[1])
    marks = {name: hz for name, hz in modes.items() if name in MARKED_MODES and f[0] < hz < f[-1]}
    colours = dict(zip(MARKED_MODES, ("tab:brown", "tab:purple", "tab:green", "tab:orange")))
    legend_axis = None
    for r, (name, label, factor, unit) in enumerate(TRANSFER_OUTPUTS):
        for c, (attr, per, where) in enumerate((("wind", "m/s", slice(None)), ("wave", "m", in_band))):
            ax = axes[r, c]
            if not np.any(where if isinstance(where, np.ndarray) else True):
                _empty(ax, "no waves")
                continue
            drawn = False
            for k, (tf, legend) in enumerate(curves):
                h = np.abs(getattr(tf, attr)[:, tf.output_names.index(name)])[where] * factor
                if np.any(h > 1e-12 * factor):  # a held blade pitch is zero to round-off
                    ax.loglog(f[where], np.where(h > 0, h, np.nan), "-" if k == 0 else "--",
                              color="tab:red" if k == 0 else "0.4", lw=1.2, label=legend)
                    drawn = True
            if not drawn:
                _empty(ax, "no response (held)" if name == "blade_pitch" else "no response")
            elif c == 0 and legend_axis is None:
                legend_axis = ax
            for mode, hz in marks.items():
                ax.axvline(hz, color=colours[mode], lw=0.8, ls=":", label=f"{mode} {hz:.3f} Hz")
            ax.set_ylabel(f"{label}\n[{unit} per {per}]", fontsize=8)
            ax.grid(alpha=0.3, which="both")
    axes[0, 0].set_title("per m/s of rotor-effective wind", fontsize=9)
    axes[0, 1].set_title("per m of wave amplitude" + ("" if wave_band_hz is None else
                         f" (head seas, {wave_band_hz[0]:.3f}-{wave_band_hz[1]:.2f} Hz)"), fontsize=9)
    if sensitivity is not None:
        ax = axes[-1, 0]
        fs, s = sensitivity
        ax.semilogx(fs, s, color="tab:blue", label=sensitivity_label)
        if sensitivity_bound is not None:
            ax.axhline(sensitivity_bound, color="k", ls="--", lw=0.8, label=f"tuning bound {sensitivity_bound:g}")
        ax.set_ylabel("sensitivity |S| [-]", fontsize=8)
        ax.grid(alpha=0.3, which="both")
        _legend(ax, fontsize=7)
        axes[-1, 1].set_visible(False)
        axes[-2, 1].xaxis.set_tick_params(labelbottom=True)
        axes[-2, 1].set_xlabel("frequency [Hz]")
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    _legend(axes[0, 0] if legend_axis is None else legend_axis, fontsize=7)
    fig.suptitle(title)
    _save(fig, path, dpi=110)
    return marks


def _empty(ax, text: str) -> None:
    ax.set_xscale("log")
    ax.set_yticks([])
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.5")
