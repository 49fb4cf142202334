"""Speed of the environment and fatigue routines: prints ONE JSON line of medians over repeats.

- ``rotor_wind_4001_s``: rotor-effective wind spectrum with 3P/6P rotational sampling, 4001 f;
- ``jonswap_21_cases_s``: the 21 wave spectra of paper Table 6 on 4001 omega;
- ``newman_246x400_s``: Newman slow-drift spectrum, 246 wave x 400 difference frequencies;
- ``dirlik_21x8_s``: Dirlik DEL of 21 x 8 PSDs on 4001 f in one vectorised call; its baseline
  ``dirlik_loop_21x8_s``, the same PSDs one call each (same run), and ``dirlik_loop_ratio`` =
  loop / vectorised; ``dirlik_flife_21x8_s``, FLife's Dirlik (the independent implementation the
  tests compare against; a test dependency, left out if it is not installed) on the same PSDs,
  and ``flife_ratio`` = FLife / ours;
- ``synthesis_1h_s`` / ``rainflow_1h_s``: a one-hour Gaussian series at 0.05 s and its
  rainflow DEL (the ``rainflow`` package);
- ``machine``: the load the figures were measured under.

Usage: ``.venv/bin/python benchmarks/fatigue.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import machine  # noqa: E402
from _timing import median_time as _median_time  # noqa: E402

import numpy as np  # noqa: E402

from model import environment, fatigue  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=5)
    n = p.parse_args().repeat
    f = np.linspace(0.0, 1.0, 4001)
    omega = 2 * math.pi * f
    cases = environment.paper_load_cases()
    wave_grid = np.linspace(0.05, 2.5, 246)
    mu = np.linspace(0.0, 1.0, 400)
    drift = 1e5 * (1 + wave_grid**2)
    s_wave = environment.jonswap_spectrum(wave_grid, 4.3, 10.0)
    psd = environment.rotor_effective_wind_spectrum(f, 11.4)[:, None] * np.linspace(1, 2, 21 * 8)[None, :]
    t_series, series = fatigue.synthesize_gaussian(f, psd[:, 0], 3600.0, 0.05, seed=1)
    result = {
        "rotor_wind_4001_s": _median_time(lambda: environment.rotor_effective_wind_spectrum(f, 11.4), n),
        "jonswap_21_cases_s": _median_time(
            lambda: [environment.jonswap_spectrum(omega, c.significant_wave_height, c.peak_period) for c in cases], n
        ),
        "newman_246x400_s": _median_time(
            lambda: environment.slow_drift_force_spectrum(mu, wave_grid, s_wave, drift), n
        ),
        "dirlik_21x8_s": _median_time(lambda: fatigue.dirlik_del(f, psd), n),
        "dirlik_loop_21x8_s": _median_time(lambda: [fatigue.dirlik_del(f, psd[:, j]) for j in range(psd.shape[1])], n),
        "synthesis_1h_s": _median_time(lambda: fatigue.synthesize_gaussian(f, psd[:, 0], 3600.0, 0.05, seed=1), n),
        "rainflow_1h_s": _median_time(lambda: fatigue.rainflow_del(series, 0.05), n),
    }
    try:
        import FLife
    except ImportError:
        FLife = None
    if FLife is not None:
        flife = lambda: [FLife.Dirlik(FLife.SpectralData(input={"PSD": psd[:, j], "f": f})).get_life(C=1.0, k=4.0)
                         for j in range(psd.shape[1])]
        result["dirlik_flife_21x8_s"] = _median_time(flife, n)
    figures = {k: round(v, 5) for k, v in result.items()}
    figures["dirlik_loop_ratio"] = round(result["dirlik_loop_21x8_s"] / result["dirlik_21x8_s"], 2)
    if FLife is not None:
        figures["flife_ratio"] = round(result["dirlik_flife_21x8_s"] / result["dirlik_21x8_s"], 2)
    figures["machine"] = machine()
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
