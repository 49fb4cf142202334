"""``python -m pipeline case``: one load case of one design (frequency domain, optional time domain)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr

from model.coupled import OUTPUT_UNITS
from model.environment import LoadCase, paper_load_cases
from model.frequency_domain import RECORD_DURATION, record_std, trapezoid_weights
from model.load_case import ROTATIONAL_SAMPLING_RULES, sampling_rotor_speed, solve_wind_speed
from model.validation import InputError

from ..output import print_json
from .linearize import CACHE_DIR_HELP, add_controller_argument, add_design_arguments, model_for, rotor_choice

TRANSIENT = 300.0  # [s] simulated before the statistics start (the time domain's start-up)


def register(sub) -> None:
    p = sub.add_parser("case", help="one load case: spectra, STDs, means, tower-base DEL")
    add_design_arguments(p)
    p.add_argument("--wind-speed", type=float, required=True, help="hub-height mean wind speed [m/s], 4..25 (cut-in to cut-out)")
    p.add_argument("--tp", type=float, help="peak period [s] (default: Tp2 of the paper's Table 6 row)")
    p.add_argument("--hs", type=float, help="significant wave height [m] (default: the paper's Table 6 row)")
    p.add_argument("--onshore", action="store_true", help="the fixed-base DTU 10 MW under the same wind")
    add_controller_argument(p)
    p.add_argument("--second-order-aero", action="store_true",
                   help="add the second-order response to the rotor's quadratic loads (beyond the paper's linear model)")
    add_rotational_sampling_argument(p)
    p.add_argument("--time-domain", action="store_true", help="also run the nonlinear time-domain model")
    p.add_argument("--duration", type=float, default=None, help="time-domain duration after the transient [s] (default 3600, at most 86400)")
    p.add_argument("--seed", type=int, default=None, help="random seed of the time-domain wind and waves (default 1)")
    p.add_argument("--spectra", metavar="FILE", help="write the output spectra as netCDF")
    p.add_argument("--plot", metavar="FILE", help="draw the main output spectra with 1P, 3P and 1/Tp marked "
                                                  "(format from the suffix: .png, .pdf, .svg)")
    p.add_argument("--cache-dir", default=None, help=CACHE_DIR_HELP)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def add_rotational_sampling_argument(p) -> None:
    """--rotational-sampling: the rotor speed of the wind's rotational sampling
    (model.load_case.ROTATIONAL_SAMPLING_RULES)."""
    p.add_argument("--rotational-sampling", choices=ROTATIONAL_SAMPLING_RULES, default="operating",
                   help="rotor speed of the wind's rotational sampling (1P/3P/6P): the operating point's "
                        "(default) or rated 9.6 rpm at every wind speed (the paper's 'nominal rotor speed')")


def load_case_for(args) -> LoadCase:
    from model.system import check_operating_wind_speed

    check_operating_wind_speed(args.wind_speed, "--wind-speed")  # first: outside the range whatever --hs and --tp say
    given = [flag for flag, value in (("--hs", args.hs), ("--tp", args.tp)) if value is not None]
    if given and getattr(args, "onshore", False):  # silently ignored until the user review of 2026-12-24
        print(f"note: {' and '.join(given)} ignored with --onshore (no waves on the fixed-base turbine)", file=sys.stderr)
    table = [c for c in paper_load_cases() if abs(c.wind_speed - args.wind_speed) < 1e-9]
    hs = args.hs if args.hs is not None else (table[0].significant_wave_height if table else None)
    tp = args.tp if args.tp is not None else (table[1].peak_period if table else None)
    if getattr(args, "onshore", False) and (hs is None or tp is None):
        # no waves on the fixed-base turbine: a placeholder sea state the solve does not use (until
        # 2026-12-24 a wind speed off Table 6 asked for --hs and --tp, then said they were ignored)
        nearest = min(paper_load_cases(), key=lambda c: abs(c.wind_speed - args.wind_speed))
        hs, tp = nearest.significant_wave_height, nearest.peak_period
    if hs is None or tp is None:
        from ..cli import UserError

        speeds = ", ".join(f"{c.wind_speed:g}" for c in paper_load_cases()[::3])
        missing = " and ".join(flag for flag, value in (("--hs", hs), ("--tp", tp)) if value is None)
        raise UserError(f"--wind-speed {args.wind_speed:g} m/s is not a row of Table 6 ({speeds}); give {missing}")
    defaults = [f"{flag} {value:g} {unit}" for flag, given, value, unit in (
        ("--hs", args.hs, hs, "m"), ("--tp", args.tp, tp, "s")) if given is None]
    try:
        case = LoadCase(args.wind_speed, hs, tp, 1.0)
        if not getattr(args, "onshore", False):  # before any solve: the waves must lie on the panel-code grid
            from model.hydrodynamics import default_frequency_grid
            from model.load_case import check_waves_within_hydrodynamics

            check_waves_within_hydrodynamics(tp, float(default_frequency_grid()[-1]))
    except InputError as err:
        if defaults:  # values the user did not give take part: say where they came from
            raise InputError(err.field, err.value, f"{err.allowed} (from Table 6 by default: {' and '.join(defaults)})") from None
        raise
    return case


def run(args) -> int:
    from ..cli import UserError, check_figure_path, check_output_path

    given = [flag for flag, value in (("--duration", args.duration), ("--seed", args.seed)) if value is not None]
    if given and not args.time_domain:  # silently ignored until 2026-12-16
        raise UserError(f"{' and '.join(given)} appl{'ies' if len(given) == 1 else 'y'} only with --time-domain")
    args.duration = 3600.0 if args.duration is None else args.duration
    args.seed = 1 if args.seed is None else args.seed
    if args.time_domain:  # before the frequency-domain solve
        from model.time_domain import CASE_TIME_STEP, MAX_DURATION, MIN_OUTPUT_SAMPLES
        from model.validation import check_range, check_seed

        check_range("duration", args.duration, MIN_OUTPUT_SAMPLES * CASE_TIME_STEP, MAX_DURATION,
                    unit=f"s (at least {MIN_OUTPUT_SAMPLES} time steps of {CASE_TIME_STEP:g} s)")
        from ..study import SEED_MAX

        if check_seed(args.seed, "--seed") > SEED_MAX:
            raise InputError("--seed", args.seed, f"a whole number in [0, {SEED_MAX}]")
    case = load_case_for(args)
    if args.spectra is not None:
        check_output_path("--spectra", args.spectra)  # before the solve
    if args.plot is not None:
        check_figure_path("--plot", args.plot)
    if args.spectra is not None and args.plot is not None and Path(args.spectra).resolve() == Path(args.plot).resolve():
        # the figure overwrote the spectra's netCDF (CLI review 2026-12-25)
        raise UserError(f"--spectra and --plot are the same file ({args.plot}); give each its own")
    if args.spectra is not None and Path(args.spectra).suffix.lower() not in (".nc", ".nc4", ".cdf", ".netcdf"):
        # new-user review 2026-12-25: a spectra.csv held netCDF
        print(f"note: --spectra {args.spectra}: written as netCDF whatever its suffix (read it with "
              "xarray.open_dataset); name it .nc", file=sys.stderr)
    dm = model_for(args)  # checks the design and --cache-dir before any solve
    result = solve_wind_speed(dm, [case], controller=args.controller, second_order_aero=args.second_order_aero,
                              rotational_sampling=args.rotational_sampling)
    res = result.cases[0]
    names = res.output_names
    out = {
        "spacing": None if args.onshore else args.spacing,
        "heave_plate_height": None if args.onshore else args.heave_plate_height,
        "wind_speed": case.wind_speed,
        "significant_wave_height": None if args.onshore else case.significant_wave_height,  # no waves onshore
        "peak_period": None if args.onshore else case.peak_period,
        "std": dict(zip(names, res.std.tolist())),
        "mean": dict(zip(names, res.mean.tolist())),
        # the outputs' units (for std.NAME and mean.NAME), then the case's other numbers
        "units": {**OUTPUT_UNITS, "del_tower_base": "N m (1 Hz equivalent, Woehler m = 4, Dirlik)",
                  "mean_drift_force": "N (surge)", "drag_residual": "- (largest relative change of a node's Borgman damping coefficient)",
                  "wind_speed": "m/s", "significant_wave_height": "m", "peak_period": "s", "iterations": "- (counts)",
                  "added_frequencies": "- (count of grid points)", "controller.kp": "rad/(rad/s)", "controller.ki": "rad/rad",
                  "controller.bandwidth": "rad/s (the tuned omega_c; above rated)"},
        "del_tower_base": res.del_tower_base,
        "mean_drift_force": res.mean_drift_force,
        "iterations": {"drag": res.drag_iterations, "drag_controller": result.outer_iterations},
        "drag_residual": res.drag_residual,
        "added_frequencies": res.added_frequencies,
        "converged": res.converged,
        "message": res.message,
        "controller": {"rule": args.controller, "region": res.gains.region, "kp": res.gains.kp, "ki": res.gains.ki}
        | ({"bandwidth": res.gains.bandwidth, "limited_by": res.gains.limited_by} if args.controller == "tuned" and res.gains.region == "above" else {}),
        "second_order_aero": args.second_order_aero,
        "rotational_sampling": args.rotational_sampling,
        "rotor": rotor_choice(dm),
    }
    if res.second_order is not None:
        so = res.second_order
        out["second_order"] = {
            "std": dict(zip(names, np.sqrt(trapezoid_weights(res.frequency) @ so.psd).tolist())),
            "mean_shift": dict(zip(names, so.mean.tolist())),
            "mean_thrust_shift": float(so.mean_loads[0]), "mean_torque_shift": float(so.mean_loads[1]),
        }
    if args.time_domain:
        from model import time_domain

        run = time_domain.simulate_case(dm, res, controller=args.controller, duration=args.duration,
                                        transient=TRANSIENT, seed=args.seed, rotational_sampling=args.rotational_sampling,
                                        progress=_time_domain_progress(TRANSIENT + args.duration))
        ts, pitch_gains = run.series, run.pitch_gains
        out["time_domain"] = {
            "duration": args.duration, "transient": TRANSIENT, "seed": args.seed,
            "std": dict(zip(names, ts.std().tolist())), "mean": dict(zip(names, ts.mean().tolist())),
            "max": dict(zip(names, ts.max().tolist())), "min": dict(zip(names, ts.min().tolist())),
            "del_tower_base_rainflow": time_domain.rainflow_del(ts),
        }
        if (warning := time_domain.pitch_beyond_table_warning(ts, float(dm.rotor.surfaces.pitch[-1]))):
            out["time_domain"]["warning"] = warning
        fd_std = res.std
        if args.duration != RECORD_DURATION:
            # The FD statistics are a one-hour record's; the same spectra seen through this
            # record's window (docs/response.md, "The one-hour record window") compare with it.
            fd_std = record_std(res.frequency, res.psd, args.duration)
            out["time_domain"]["fd_std_of_this_record"] = dict(zip(names, fd_std.tolist()))
        out["time_domain"]["std_ratio_to_fd"] = {
            n: (float(out["time_domain"]["std"][n] / fd_std[i]) if fd_std[i] > 0 else None) for i, n in enumerate(names)}
        if pitch_gains is not None:
            out["time_domain"]["pitch_gains_above_rated"] = {
                "kp": pitch_gains.kp, "ki": pitch_gains.ki, "bandwidth": pitch_gains.bandwidth,
                "limited_by": pitch_gains.limited_by, "sensitivity_peak": pitch_gains.sensitivity_peak}
    if args.spectra is not None:
        from ..store import model_digest

        ds = xr.Dataset(
            {n: ("frequency", res.psd[:, i], {"units": f"({OUTPUT_UNITS[n]})^2/Hz", "long_name": f"one-sided PSD of {n}, one-hour record window applied"}) for i, n in enumerate(names)},
            coords={"frequency": ("frequency", res.frequency, {"units": "Hz"})},
            # onshore: no sea state (the load case's is a placeholder the solve does not use)
            attrs={"wind_speed": case.wind_speed, **({} if args.onshore else {
                   "spacing": args.spacing, "heave_plate_height": args.heave_plate_height,
                   "hull_parameters": " ".join(getattr(args, "hull", None) or ()) or "defaults",
                   "significant_wave_height": case.significant_wave_height, "peak_period": case.peak_period}),
                   "onshore": int(args.onshore),
                   # what else set these spectra: the controller and its gains, the rotor, the code
                   "controller": args.controller, "kp": res.gains.kp, "ki": res.gains.ki,
                   "induction_correction": dm.rotor.induction_correction,
                   "tracking_tsr": "the Cp optimum" if dm.rotor.tracking_tsr is None else dm.rotor.tracking_tsr,
                   "model_digest": model_digest(),
                   "second_order_aero": int(args.second_order_aero),
                   "rotational_sampling": args.rotational_sampling,
                   "added_frequencies": res.added_frequencies,
                   "frequency_grid": "the study's response grid (model.frequency_domain.response_frequency_grid) and the "
                                     "added_frequencies graded around resonances narrower than it "
                                     "(model.frequency_domain.resonance_frequencies): integrate over it for the STDs",
                   "record_window": "1 - sinc^2(pi f T), T = 3600 s: a one-hour record's fluctuation about its mean "
                                    "(model.frequency_domain.record_window)"},
        )
        ds.to_netcdf(args.spectra)
        print(f"written: {args.spectra} (output spectra)", file=sys.stderr)  # stderr: --json keeps stdout one object
    if args.plot is not None:
        from ..report import figure_case_spectra

        where = "onshore" if args.onshore else f"d = {args.spacing:g} m, h_hp = {args.heave_plate_height:g} m"
        sea = "no waves" if args.onshore else f"Hs {case.significant_wave_height:g} m, Tp {case.peak_period:g} s"
        figure_case_spectra(res.frequency, {n: res.psd[:, i] for i, n in enumerate(names)}, OUTPUT_UNITS, Path(args.plot),
                            f"{where}, v = {case.wind_speed:g} m/s, {sea}: one-hour spectra ({args.controller} controller"
                            + (", with the second-order aerodynamic response" if args.second_order_aero else "") + ")"
                            + ("" if res.converged else "; NOT CONVERGED, not meaningful"),
                            # 1P and 3P of the wind's sampling (the rotor's own speed by default)
                            rotor_speed=sampling_rotor_speed(args.rotational_sampling, float(res.mean[names.index("rotor_speed")]),
                                                             dm.rotor.turbine.rated_rotor_speed),
                            peak_period=None if args.onshore else case.peak_period)
        print(f"written: {args.plot} (spectra figure)", file=sys.stderr)
    if args.json:
        print_json(out)
    else:
        sea = "no waves (onshore)" if args.onshore else f"Hs {case.significant_wave_height:g} m, Tp {case.peak_period:g} s"
        plural = "s" if res.drag_iterations != 1 else ""
        print(f"wind {case.wind_speed:g} m/s, {sea}; converged={res.converged} ({res.drag_iterations} drag iteration{plural} "
              f"over {result.outer_iterations} drag-controller pass{'es' if result.outer_iterations != 1 else ''})")
        if res.second_order is not None:
            print("  with the second-order aerodynamic response (statistics below include it; its own STDs under --json)")
        if not res.converged:
            print(f"  NOT CONVERGED: {res.message or 'no reason recorded'}; the statistics below are not meaningful")
        elif res.message:  # a warning on a converged case (a margin missed, the linearisation's range left)
            print(f"  warning: {res.message}")
        for n in names:
            i = names.index(n)
            # an acceleration's mean is zero up to the static solve's round-off (~1e-13); the table
            # shows 0, --json the computed value
            mean = 0.0 if abs(res.mean[i]) < 1e-9 * res.std[i] else res.mean[i]
            print(f"  {n:24s} mean {mean: .4g}  std {res.std[i]: .4g}  [{OUTPUT_UNITS[n]}]")
        print(f"  tower-base DEL (m=4, 1 Hz eq.) {res.del_tower_base:.4g} N m")
        if args.time_domain:
            td = out["time_domain"]
            same = "fd_std_of_this_record" not in td
            print(f"time domain ({td['duration']:g} s after a {td['transient']:g} s transient, seed {td['seed']}); TD/FD "
                  + ("against the one-hour FD statistics:" if same else
                     f"against the FD spectra seen through a {td['duration']:g} s record's window (the FD table above "
                     "is a one-hour record's):"))
            for n in names:
                ratio = td["std_ratio_to_fd"][n]
                shown = "n/a (FD std 0)" if ratio is None else f"{ratio:.3f}"
                print(f"  {n:24s} mean {td['mean'][n]: .4g}  std {td['std'][n]: .4g}  [{OUTPUT_UNITS[n]}]  TD/FD {shown}")
            rated = dm.rotor.turbine  # the model's turbine: rated speed and power
            print(f"  largest rotor speed {td['max']['rotor_speed'] * 60 / (2 * np.pi):.4g} rpm "
                  f"({td['max']['rotor_speed'] / rated.rated_rotor_speed:.3f} x rated), largest electrical power "
                  f"{td['max']['electrical_power'] / 1e6:.4g} MW ({td['max']['electrical_power'] / rated.rated_power:.3f} x rated)")
            if "warning" in td:
                print(f"  warning: {td['warning']}")
            print(f"  tower-base DEL (rainflow, m=4, 1 Hz eq.) {td['del_tower_base_rainflow']:.4g} N m "
                  f"(TD/FD {td['del_tower_base_rainflow'] / res.del_tower_base:.3f}"
                  + (")" if same else "; the FD DEL is a one-hour record's)"))
    return 0 if res.converged else 1


def _time_domain_progress(total_s: float):
    """Progress on stderr for the minutes-long time-domain run (stdout stays the result)."""
    import sys
    import time

    t0 = time.perf_counter()

    def report(fraction: float) -> None:
        elapsed = time.perf_counter() - t0
        left = f", about {elapsed * (1 - fraction) / fraction:.0f} s left" if fraction > 0.04 else ""
        print(f"time domain: {100 * fraction:3.0f} % of {total_s:g} s simulated ({elapsed:.0f} s{left})",
              file=sys.stderr, flush=True)

    return report
