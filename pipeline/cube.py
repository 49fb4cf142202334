"""The case cube: the layout of a study's results as an xarray Dataset (no values, no I/O).

Dimensions
    design (index 0..n-1; coordinates spacing(design), heave_plate_height(design)),
    wind_speed [m/s], sea_state (1..n; 2-D coordinate peak_period(wind_speed, sea_state),
    significant_wave_height(wind_speed), probabilities), output (model.coupled.OUTPUT_NAMES,
    coordinate output_unit), frequency [Hz] (the study's response grid), mode (structural DoFs).

Variables (the ``chunks`` column of :data:`VARIABLES` is per dimension; ``None`` = whole axis)
    design level (written by the design task): design_status/message, hull_* (every field of
    model.hull.PlatformDesign); wind-speed level (the (design, wind speed) task): controller
    gains and region, outer iterations, convergence; case level (same task, whole sea_state
    axis in one chunk): case_status/message, std, mean, del_tower_base, drag iterations and
    residual, case_converged, psd, closed-loop natural_frequency and damping_ratio per mode
    (surge, heave, pitch, tower); onshore reference over (wind_speed, sea_state); aggregates
    (the aggregation tasks): lifetime_del, weighted_std and their onshore-normalised ratios.
    Only a study with a [time_domain] section: dimension seed, coordinate time_domain(design)
    (1 for the designs it runs), per run (design, wind speed, sea state, seed; chunked one run
    per chunk, each its own task's region) td_status/message, td_std, td_mean,
    td_del_tower_base (rainflow), td_seconds; per design td_lifetime_del, td_weighted_std,
    td_aggregate_status. The other designs' runs stay pending and are never planned.

Status flags (int8): 0 pending, 1 done, 2 failed. A case is done when the model returned a
converged, finite result; failed cases keep whatever payload the model returned (NaN when it
raised) and the reason in ``case_message``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from model.coupled import OUTPUT_NAMES, OUTPUT_UNITS, POSITION_DOFS
from model.hull import PlatformDesign
from model.indicators import ELEVATIONS, WAVE_PERIODS, WIND_FREQUENCIES

PENDING, DONE, FAILED = 0, 1, 2
STATUS_ATTRS = {"flag_values": [PENDING, DONE, FAILED], "flag_meanings": "pending done failed"}
REGION_CODES = {"below": 1, "above": 2}
REGION_ATTRS = {"flag_values": [0, 1, 2], "flag_meanings": "unknown below_rated above_rated",
                "long_name": "controller region: 1 = below rated (torque law), 2 = above rated (PI pitch), 0 = unknown"}
CUBE_FORMAT = 6  # bump when the layout changes (2: design indicators, 3: closed-loop modes, 4: controller limits, centre-of-rotation residual, 5: added_frequencies, 6: td_max, td_min)

#: Units of model.hull.PlatformDesign's fields (its docstring: masses kg, lengths m, C55 N m/rad,
#: cost EUR). tests/test_pipeline_study.py checks that every field has one.
HULL_UNITS = {
    "spacing": "m", "heave_plate_height": "m", "column_radius": "m", "heave_plate_radius": "m", "draft": "m",
    "freeboard": "m", "displaced_volume": "m^3", "buoyancy_centre_z": "m", "waterplane_area": "m^2",
    "waterplane_inertia": "m^4", "c33": "N/m", "c55": "N m/rad", "concrete_mass": "kg", "concrete_cog_z": "m",
    "tripod_mass": "kg", "tripod_strut_width": "m", "tripod_wall_thickness": "m", "ballast_mass": "kg",
    "ballast_top_z": "m", "platform_mass": "kg", "platform_cog_z": "m",
    "platform_pitch_inertia": "kg m^2", "system_mass": "kg", "system_cog_z": "m",
    "system_pitch_inertia": "kg m^2", "mooring_vertical_load": "N", "material_cost": "EUR",
}
#: What a hull field's value is about, where its unit alone does not say (in its long_name, not
#: in its units: a units attribute holds a unit only; review 2026-12-25).
HULL_ABOUT = {"platform_pitch_inertia": "about the platform CoG", "system_pitch_inertia": "about the system CoG"}
DESIGN_COORDS = ("spacing", "heave_plate_height")
HULL_FIELDS = tuple(f.name for f in dataclasses.fields(PlatformDesign) if f.name not in DESIGN_COORDS)

D, W, S, O, F = "design", "wind_speed", "sea_state", "output", "frequency"
TP, WF, Z = "wave_period", "wind_frequency", "elevation"  # design indicators (model.indicators)
MODE = "mode"  # closed-loop structural modes (model.control.structural_modes)
SEED = "seed"  # time-domain runs (study [time_domain])
TD_RUN = (D, W, S, SEED)
MODE_NAMES = POSITION_DOFS
CASE = (D, W, S)


def _v(dims, dtype, units="", long_name="", chunk_one=(D, W), **attrs):
    """A variable's spec; ``chunk_one``: the dims chunked one per chunk (a task's region)."""
    return {"dims": dims, "dtype": dtype, "attrs": {"units": units, "long_name": long_name, **attrs},
            "chunk_one": chunk_one}


def variables(study=None) -> dict[str, dict]:
    """name -> {dims, dtype, attrs, chunk_one} of every data variable of the cube of ``study``
    (a pipeline.study.Study; the time-domain variables only if it has time-domain runs)."""
    v: dict[str, dict] = {}
    v["design_status"] = _v((D,), "i1", "", "design task status", **STATUS_ATTRS)
    v["design_message"] = _v((D,), "str", "", "why the design failed (empty when done)")
    for name in HULL_FIELDS:
        about = f" ({HULL_ABOUT[name]})" if name in HULL_ABOUT else ""
        v[f"hull_{name}"] = _v((D,), "f8", HULL_UNITS[name], f"model.hull.PlatformDesign.{name}{about}")
    v["controller_region"] = _v((D, W), "i1", "", **REGION_ATTRS)
    v["kp"] = _v((D, W), "f8", "rad/(rad/s)", "PI pitch proportional gain")
    v["ki"] = _v((D, W), "f8", "rad/rad", "PI pitch integral gain")
    v["torque_gain"] = _v((D, W), "f8", "N m s/rad", "below-rated torque law gain dM_g/dOmega")
    v["controller_bandwidth"] = _v((D, W), "f8", "rad/s", "rigid-rotor design bandwidth omega_c")
    v["sensitivity_peak"] = _v((D, W), "f8", "-", "peak of the coupled loop's sensitivity")
    v["controller_limit"] = _v((D, W), "str", "", "the margin the next faster bandwidth violates (sensitivity, stability, "
                               "pitch damping) or 'grid top' (model.control.tune_controller); empty below rated "
                               "and when the tuning failed")
    v["outer_iterations"] = _v((D, W), "i4", "-", "drag <-> controller passes")
    v["wind_speed_converged"] = _v((D, W), "i1", "-", "drag <-> controller iteration settled (1) or not (0)")
    v["case_status"] = _v(CASE, "i1", "", "per-case completion flag, written after the payload", **STATUS_ATTRS)
    v["case_message"] = _v(CASE, "str", "", "model message / failure reason")
    v["std"] = _v(CASE + (O,), "f8", "see output_unit", "standard deviation of each output over a one-hour record, sqrt(integral of psd) over the "
                   "case's grid (the shared one and its added_frequencies)")
    v["mean"] = _v(CASE + (O,), "f8", "see output_unit", "mean of each output (with the mean drift force)")
    v["del_tower_base"] = _v(CASE, "f8", "N m", "tower-base damage-equivalent load (1 Hz-equivalent, m = 4, 1 h)")
    v["mean_drift_force"] = _v(CASE, "f8", "N", "mean surge wave drift force (drift with the case's closed-loop RAO)")
    v["drag_iterations"] = _v(CASE, "i4", "-", "drag fixed-point iterations over all drag-controller passes")
    v["drag_residual"] = _v(CASE, "f8", "-", "final relative change of a node's Borgman drag damping coefficient")
    v["case_converged"] = _v(CASE, "i1", "-", "model converged flag (1/0)")
    v["added_frequencies"] = _v(CASE, "i4", "-", "points the case added to the shared frequency grid: graded on the wind's 3P "
                                "and 6P peaks (model.environment.rotational_sampling_frequencies) and, over its "
                                "refinements, around resonances narrower than it (model.frequency_domain."
                                "resonance_frequencies); std, DEL and the drag linearisation integrate over them, psd is "
                                "stored on the shared grid")
    v["psd"] = _v(CASE + (F, O), "f8", "(output unit)^2/Hz", "one-sided response spectrum of a one-hour record about its mean (ensemble spectrum x 1 - sinc^2(pi f T), T = 3600 s; model.frequency_domain.record_window)")
    v["heave_plate_kc_max"] = _v(CASE, "f8", "-", "largest Keulegan-Carpenter number of the heave-plate keel nodes at the drag fixed point")
    v["heave_plate_clipped_fraction"] = _v(CASE, "f8", "-", "share of heave-plate nodes with KC outside the Tao & Dray data "
                                           "(0.2-1.2), whose C_D is held at the end value (docs/response.md finding 5)")
    modes = "closed loop with the case's fixed-point drag; each open-loop structural mode followed as the gains rise (model.control.structural_modes)"
    v["natural_frequency"] = _v(CASE + (MODE,), "f8", "Hz", "undamped natural frequency |lambda| / 2 pi; " + modes)
    v["damping_ratio"] = _v(CASE + (MODE,), "f8", "-", "damping ratio -Re(lambda) / |lambda|; " + modes)
    on = (W, S)
    v["onshore_status"] = _v(on, "i1", "", "onshore reference case status", **STATUS_ATTRS)
    v["onshore_message"] = _v(on, "str", "", "onshore model message / failure reason")
    v["onshore_std"] = _v(on + (O,), "f8", "see output_unit", "onshore turbine: standard deviation")
    v["onshore_mean"] = _v(on + (O,), "f8", "see output_unit", "onshore turbine: mean")
    v["onshore_del_tower_base"] = _v(on, "f8", "N m", "onshore turbine: tower-base DEL")
    v["onshore_psd"] = _v(on + (F, O), "f8", "(output unit)^2/Hz", "onshore turbine: response spectrum")
    v["onshore_added_frequencies"] = _v(on, "i4", "-", "onshore turbine: points added (3P and 6P peaks, narrow resonances)")
    v["onshore_natural_frequency"] = _v(on + (MODE,), "f8", "Hz", "onshore turbine: closed-loop natural frequency (tower only; NaN for the platform DoFs)")
    v["onshore_damping_ratio"] = _v(on + (MODE,), "f8", "-", "onshore turbine: closed-loop damping ratio (tower only)")
    v["onshore_controller_region"] = _v((W,), "i1", "", **REGION_ATTRS)
    v["onshore_kp"] = _v((W,), "f8", "rad/(rad/s)", "onshore turbine: PI pitch proportional gain")
    v["onshore_ki"] = _v((W,), "f8", "rad/rad", "onshore turbine: PI pitch integral gain")
    v["onshore_torque_gain"] = _v((W,), "f8", "N m s/rad", "onshore turbine: torque law gain")
    v["onshore_controller_bandwidth"] = _v((W,), "f8", "rad/s", "onshore turbine: rigid-rotor design bandwidth omega_c")
    v["onshore_controller_limit"] = _v((W,), "str", "", "onshore turbine: the margin that limits the bandwidth (empty below rated)")
    ind = "design indicator at the study's analysis wind speed (model.indicators)"
    v["indicator_status"] = _v((D,), "i1", "", "design indicators computed", **STATUS_ATTRS)
    v["indicator_message"] = _v((D,), "str", "", "why the indicators failed (empty when done)")
    v["centre_of_rotation_z"] = _v((D, TP), "f8", "m", "instantaneous centre of rotation under waves, -Re(G_surge / G_pitch) (rigid body, unbounded); " + ind)
    v["surge_pitch_phase"] = _v((D, TP), "f8", "deg", "angle of G_surge / G_pitch under waves (|.| > 90: counter-phase); " + ind)
    v["centre_of_rotation_residual"] = _v((D, TP), "f8", "-", "rigid-body amplitude left at the centre of rotation under waves over "
                                          "the amplitude at still-water level, |sin(surge_pitch_phase)|; " + ind)
    v["u_min_wave"] = _v((D, TP), "f8", "-", "scaled control action cancelling a 1 m wave, ||G^-1 g_d|| (paper Eq. 4); " + ind)
    v["u_min_wind"] = _v((D, WF), "f8", "-", "scaled control action cancelling 1 m/s of wind, ||G^-1 g_d|| (paper Eq. 4); " + ind)
    v["u_min_bound_wave"] = _v((D, TP), "f8", "-", "least scaled control action that can match a 1 m wave's output, "
                               "||g_d|| / sigma_max(G) (the paper caption's strongest input combination; <= u_min_wave); " + ind)
    v["u_min_bound_wind"] = _v((D, WF), "f8", "-", "least scaled control action that can match 1 m/s of wind's output, "
                               "||g_d|| / sigma_max(G) (<= u_min_wind); " + ind)
    v["wind_centre_of_rotation_z"] = _v((D, WF), "f8", "m", "centre of rotation under harmonic wind, -Re(G_surge / G_pitch); " + ind)
    v["wave_centre_line_amplitude"] = _v((D, TP, Z), "f8", "m/m", "|Phi(z)| per unit wave amplitude (NaN below the keel); " + ind)
    v["wind_centre_line_amplitude"] = _v((D, WF, Z), "f8", "m/(m/s)", "|Phi(z)| per unit wind speed; " + ind)
    agg = "lifetime over all cases with probability(wind_speed, sea_state)"
    v["lifetime_del"] = _v((D,), "f8", "N m", "lifetime tower-base DEL (sum p DEL^m)^(1/m), m = 4, of the cases' 1 Hz-equivalent one-hour DELs (a rate, not a 20-year DEL); " + agg)
    v["weighted_std"] = _v((D, O), "f8", "see output_unit", "probability-weighted STD sqrt(sum p std^2); " + agg)
    v["normalised_lifetime_del"] = _v((D,), "f8", "-", "lifetime_del / onshore_lifetime_del")
    v["normalised_weighted_std"] = _v((D, O), "f8", "-", "weighted_std / onshore_weighted_std (NaN where onshore is 0)")
    v["aggregate_status"] = _v((D,), "i1", "", "aggregates computed from all cases done (1) or not available (2)",
                               **STATUS_ATTRS)
    v["onshore_lifetime_del"] = _v((), "f8", "N m", "onshore turbine: lifetime tower-base DEL")
    v["onshore_weighted_std"] = _v((O,), "f8", "see output_unit", "onshore turbine: probability-weighted STD")
    v["onshore_aggregate_status"] = _v((), "i1", "", "onshore aggregates available (1) or not (2)", **STATUS_ATTRS)
    if study is not None and study.has_time_domain:
        v.update(time_domain_variables())
    return v


def time_domain_variables() -> dict[str, dict]:
    """The variables of the time-domain runs (model.time_domain.simulate_case) and their aggregates."""
    run = "nonlinear time-domain run (model.time_domain.simulate_case) of the case with this seed, after the transient"
    v = {
        "td_status": _v(TD_RUN, "i1", "", "time-domain run completion flag, written after the payload; only designs "
                        "with time_domain = 1 are run", chunk_one=TD_RUN, **STATUS_ATTRS),
        "td_message": _v(TD_RUN, "str", "", "time-domain failure reason (empty when done)", chunk_one=TD_RUN),
        "td_std": _v(TD_RUN + (O,), "f8", "see output_unit", "standard deviation of each output; " + run, chunk_one=TD_RUN),
        "td_mean": _v(TD_RUN + (O,), "f8", "see output_unit", "mean of each output; " + run, chunk_one=TD_RUN),
        "td_max": _v(TD_RUN + (O,), "f8", "see output_unit", "largest value of each output (e.g. the rotor's "
                     "overspeed); " + run, chunk_one=TD_RUN),
        "td_min": _v(TD_RUN + (O,), "f8", "see output_unit", "smallest value of each output; " + run, chunk_one=TD_RUN),
        "td_del_tower_base": _v(TD_RUN, "f8", "N m", "rainflow tower-base DEL (1 Hz-equivalent, m = 4); " + run,
                                chunk_one=TD_RUN),
        "td_seconds": _v(TD_RUN, "f8", "s", "wall time of the run (frequency-domain fixed point included)", chunk_one=TD_RUN),
    }
    agg = "lifetime over all cases with probability(wind_speed, sea_state), the seeds' damage averaged per case"
    v["td_lifetime_del"] = _v((D,), "f8", "N m", "time-domain lifetime tower-base DEL (sum p mean_seeds(DEL^m))^(1/m), m = 4; " + agg)
    v["td_weighted_std"] = _v((D, O), "f8", "see output_unit", "time-domain probability-weighted STD sqrt(sum p mean_seeds(std^2)); " + agg)
    v["td_aggregate_status"] = _v((D,), "i1", "", "time-domain aggregates computed from all runs done (1) or not "
                                  "available (2; pending 0 for the designs without runs)", **STATUS_ATTRS)
    return v


def chunks_of(dims: tuple[str, ...], sizes: dict[str, int], chunk_one=(D, W)) -> tuple[int, ...]:
    """Chunk shape: one per chunk along ``chunk_one`` (one task's region; default design and
    wind speed), every other axis whole."""
    return tuple(1 if d in chunk_one else sizes[d] for d in dims)


def fill_value(dtype: str):
    return {"f8": np.nan, "i1": 0, "i4": 0, "str": ""}[dtype]


def coordinates(study) -> dict:
    """Coordinate arrays (dims, values, attrs) of the cube of ``study`` (a pipeline.study.Study)."""
    designs = study.designs
    n_s = study.n_sea_states
    return {
        D: ((D,), np.arange(len(designs), dtype="i4"), {"long_name": "design index (h_hp outer, d inner)"}),
        "spacing": ((D,), np.array([d for d, _ in designs]), {"units": "m", "long_name": "column spacing d"}),
        "heave_plate_height": ((D,), np.array([h for _, h in designs]), {"units": "m", "long_name": "heave-plate height h_hp"}),
        W: ((W,), np.array(study.wind_speed), {"units": "m/s", "long_name": "mean hub-height wind speed"}),
        S: ((S,), np.arange(1, n_s + 1, dtype="i4"), {"long_name": "sea state (peak period) index within a wind speed"}),
        "peak_period": ((W, S), np.array(study.peak_period), {"units": "s", "long_name": "JONSWAP peak period Tp"}),
        "significant_wave_height": ((W,), np.array(study.significant_wave_height), {"units": "m", "long_name": "Hs"}),
        "wind_probability": ((W,), np.array(study.wind_probability), {"units": "-", "long_name": "probability of the wind-speed bin (paper Table 6)"}),
        "sea_state_probability": ((W, S), np.array(study.sea_state_probability), {"units": "-", "long_name": "probability of the sea state given the wind speed"}),
        "probability": ((W, S), study.case_probability(), {"units": "-", "long_name": "case probability (sums to 1)"}),
        O: ((O,), np.array(OUTPUT_NAMES, dtype=object), {"long_name": "model.coupled.OUTPUT_NAMES"}),
        "output_unit": ((O,), np.array([OUTPUT_UNITS[n] for n in OUTPUT_NAMES], dtype=object), {"long_name": "SI unit of each output (of std, mean; psd in its square per Hz)"}),
        F: ((F,), study.frequency(), {"units": "Hz", "long_name": "response frequency grid"}),
        TP: ((TP,), WAVE_PERIODS, {"units": "s", "long_name": "regular wave period of the indicators"}),
        WF: ((WF,), WIND_FREQUENCIES, {"units": "Hz", "long_name": "harmonic wind frequency of the indicators"}),
        Z: ((Z,), ELEVATIONS, {"units": "m", "long_name": "elevation on the centre line above still water"}),
        MODE: ((MODE,), np.array(MODE_NAMES, dtype=object), {"long_name": "structural DoF whose open-loop mode this is (model.control.structural_modes)"}),
    } | (_time_domain_coordinates(study) if study.has_time_domain else {})


def _time_domain_coordinates(study) -> dict:
    chosen = np.zeros(len(study.designs), "i1")
    chosen[study.time_domain_designs] = 1
    return {
        SEED: ((SEED,), np.array(study.time_domain_seeds, dtype="i8"), {"long_name": "random seed of the time-domain wind and waves"}),
        "time_domain": ((D,), chosen, {"long_name": "1: the study runs this design in the time domain ([time_domain])"}),
    }
