"""Dask scheduling of a study: tasks that write their own store regions and return small dicts.

Task graph (dependencies through futures; everything submitted at once except the time-domain
runs, which follow once every other task is done):

- ``design-i`` (:func:`design_task`): hull design routines and the hydrodynamic solve through
  :func:`pipeline.hydro_cache.cached_hydrodynamics` (cached per geometry on disk, so a resubmit
  never re-solves); writes the design-level region (design = i). An infeasible design or failed
  solve writes design_status = failed and marks all its cases failed with the reason.
- ``wind-i-j`` (:func:`wind_speed_task`, after ``design-i``): the drag <-> controller fixed point
  and the spectral solves of wind speed j's sea states (model.load_case.solve_wind_speed couples
  them through the gains, so one task holds all of a wind speed's cases); writes the region
  (design = i, wind_speed = j): flags reset to pending, the payload, then the per-case completion flags.
- ``onshore-j``: the onshore reference at wind speed j (region wind_speed = j).
- ``indicators-i`` (after ``design-i``): the design indicators of model.indicators at the
  study's analysis case (harmonic centre-line response, centre of rotation, minimum control
  action), region design = i.
- ``td-i-j-k-r`` (:func:`time_domain_task`, after ``design-i``; only a study with a
  [time_domain] section, its designs): the nonlinear time-domain run of case (wind speed j,
  sea state k) with seed r, after the case's own frequency-domain fixed point (solved again in
  the task, about a second against minutes of simulation, and kept per worker process for the
  wind speed's other runs); region (i, j, k, r). Submitted, in one graph update, once every
  other task of the submit (design, wind-speed, onshore, indicators) is done: the scheduler
  queues tasks of a large group without dependencies, and in a small study their dependents
  too, while ready runs would go to the workers at once and keep them full for hours; so the
  runs are the tail, and the cost is at most the last frequency-domain tasks' idle slots.
- ``aggregate-onshore`` then ``aggregate-i`` (:mod:`pipeline.aggregate`): lifetime aggregates.

The design model is rebuilt in each wind-speed task from the cached hydrodynamics (a ~10 ms
read; memoised per worker process), so futures never carry arrays.
"""

from __future__ import annotations

import functools
import math
import os
import sys
import threading
import time
import uuid
from concurrent.futures import CancelledError
from dataclasses import dataclass, field

import numpy as np

from . import cube
from .store import (
    DIGESTED_PIPELINE_MODULES, StoreRef, StoreReplacedError, model_digest, read_arrays, require_store_code, store_ref,
    write_region,
)
from .study import Study


def _load_digested_code() -> None:
    """Import every module the model digest covers (the model package, the digested pipeline
    modules) now: a module first imported inside a task (model.time_domain, pipeline.aggregate)
    would otherwise be read from disk minutes or hours later, and an edit meanwhile would run
    under the digest of the code before it (review of 2026-12-24). Data files read lazily are
    not covered: edit model/data only with no study running."""
    import importlib
    import pkgutil

    import model

    for info in pkgutil.walk_packages(model.__path__, "model."):
        importlib.import_module(info.name)
    for name in DIGESTED_PIPELINE_MODULES:
        importlib.import_module(f"pipeline.{name.removesuffix('.py')}")


_load_digested_code()
model_digest()  # the code this process loaded now (store.model_digest: a later checkout change is not its code)

BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
MESSAGE_LIMIT = 500  # characters kept of a failure message
_MODELS: dict = {}  # per worker process: (study digest, design index, cache dir) -> DesignModel
_WIND_RESULTS: dict = {}  # per worker process: (study, design, wind speed, cache dir) -> WindSpeedResult of the time domain's runs
# per worker thread: panel solves a dependent task ran because its design's cache entry was not
# there (a cache the workers do not share, or one that cannot be written); per thread, so tasks
# running side by side (--nthreads > 1, an in-process cluster) do not count each other's
_DEPENDENT_SOLVES = threading.local()


def _dependent_solve_count() -> int:
    """This thread's count of :data:`_DEPENDENT_SOLVES` (a function, so that a task wrapper that
    Dask pickles by value refers to it by name: a threading.local cannot be pickled)."""
    return getattr(_DEPENDENT_SOLVES, "count", 0)


def _memoised(cache: dict, key, make, size: int = 4):
    """``cache[key]``, built by ``make()`` on a miss; the oldest entry goes beyond ``size``."""
    if key not in cache:
        if len(cache) >= size:
            cache.pop(next(iter(cache)))
        cache[key] = make()
    return cache[key]


def _message(err: BaseException) -> str:
    return f"{type(err).__name__}: {err}"[:MESSAGE_LIMIT]


def _write_flagged(store: str, flag: str, region: tuple, values: dict, status) -> None:
    """Write a recomputed region: its completion flag ``flag`` is reset to pending, then the
    payload ``values`` (messages included) is written, then the flag. A kill between any two
    writes leaves the region pending (recomputed on resume, listed without a reason), never an
    old done/failed flag beside the new payload or messages."""
    write_region(store, {flag: (region, cube.PENDING)})
    write_region(store, values)
    write_region(store, {flag: (region, status)})


def _hydro(study: Study, design, cache_dir):
    from .hydro_cache import cached_hydrodynamics

    return cached_hydrodynamics(design, omegas=study.omegas(), water_depth=study.water_depth,
                                mesh_size=study.mesh_size, cache_dir=cache_dir)


def _fail_not_done(store: str, status: str, messages: str, region: tuple, message: str) -> int:
    """Mark the entries of ``region`` whose flag ``status`` is not done as failed with ``message``;
    done ones (e.g. from an earlier submit, with a valid payload) keep their flag and message.
    Returns the number done."""
    a = read_arrays(store, [status, messages], region)
    keep = a[status] == cube.DONE
    write_region(store, {messages: (region, np.where(keep, a[messages].astype(object), message).astype(object))})
    write_region(store, {status: (region, np.where(keep, cube.DONE, cube.FAILED).astype("i1"))})
    return int(np.sum(keep))


def _fail_design_cases(store: str, study: Study, i: int, message: str) -> None:
    """Mark the cases of design ``i`` that are not done as failed with ``message``."""
    _fail_not_done(store, "case_status", "case_message", (i, slice(None), slice(None)), message)


def _fail_design(store: str, study: Study, i: int, message: str) -> None:
    """Design ``i`` failed: its message, hull_* cleared to NaN (no stale values of an earlier run
    next to a failed flag), design_status failed, its cases not done failed."""
    values = {f"hull_{name}": ((i,), np.nan) for name in cube.HULL_FIELDS}
    values["design_message"] = ((i,), message)
    _write_flagged(store, "design_status", (i,), values, cube.FAILED)
    _fail_design_cases(store, study, i, f"design failed: {message}")


def design_task(study: Study, store: str, i: int, cache_dir: str | None) -> dict:
    """Design routines + hydrodynamics of design ``i``; writes region design = i."""
    require_store_code(store)
    from model.hull import design_platform
    from model.validation import InfeasibleDesignError, InputError

    t0 = time.perf_counter()
    d, h = study.designs[i]
    try:
        design = design_platform(d, h, study.hull_parameters())
        ds = _hydro(study, design, cache_dir)
    except (InfeasibleDesignError, InputError, RuntimeError, ValueError, np.linalg.LinAlgError) as err:
        message = _message(err)
        _fail_design(store, study, i, message)
        return {"task": "design", "design": i, "ok": False, "message": message, "seconds": time.perf_counter() - t0,
                "hydro_solved": False}
    values = {f"hull_{name}": ((i,), float(getattr(design, name))) for name in cube.HULL_FIELDS}
    values["design_message"] = ((i,), "")
    _write_flagged(store, "design_status", (i,), values, cube.DONE)
    return {"task": "design", "design": i, "ok": True, "message": "", "seconds": time.perf_counter() - t0,
            "hydro_solved": not bool(ds.attrs.get("cache_hit", 0))}


def _design_model(study: Study, i: int, cache_dir):
    from model.hull import design_platform
    from model.system import HydroCoefficients, design_model

    def make():
        params = study.hull_parameters()
        design = design_platform(*study.designs[i], params)
        ds = _hydro(study, design, cache_dir)  # a cache hit: design_task solved it
        if not ds.attrs.get("cache_hit", 0):  # it was not there for this worker: counted, said at the end
            _DEPENDENT_SOLVES.count = _dependent_solve_count() + 1
        return design_model(design, HydroCoefficients.from_dataset(ds), params=params, rotor=study.rotor_aerodynamics())

    return _memoised(_MODELS, (study.digest(), i, cache_dir), make)


def _model_errors() -> tuple[type[BaseException], ...]:
    """Exceptions by which the model reports a design or case it cannot solve (stored as failed)."""
    from model.control import TuningError
    from model.validation import InputError

    return (TuningError, RuntimeError, InputError, ValueError, ArithmeticError, np.linalg.LinAlgError)


def _solve_cases(make_model, study: Study, j: int, onshore: bool = False):
    """Solve wind speed ``j`` with the model ``make_model()`` builds (the onshore reference's
    controller rule if ``onshore``); returns (result or None, payload arrays, case status flags,
    case messages), a model error becoming failed cases."""
    from model.load_case import solve_wind_speed

    n_s, n_o = study.n_sea_states, len(cube.coordinates(study)[cube.O][1])
    result, error = None, ""
    try:
        result = solve_wind_speed(make_model(), study.load_cases(j), **study.solver_options(onshore))
        _check_outputs(result)
    except _model_errors() as err:
        result, error = None, _message(err)
    payload, status, messages = _case_payload(result, n_s, study.frequency(), n_o)
    if error:
        messages = [error] * n_s
    return result, payload, status, messages


def _case_payload(result, n_s: int, frequency: np.ndarray, n_o: int) -> dict[str, np.ndarray]:
    """Arrays of one wind speed's cases from a WindSpeedResult (or None: all NaN); the spectra on
    the study's ``frequency`` grid (each case's own grid adds points around narrow resonances)."""
    n_f = frequency.size
    p = {
        "std": np.full((n_s, n_o), np.nan), "mean": np.full((n_s, n_o), np.nan), "del_tower_base": np.full(n_s, np.nan),
        "mean_drift_force": np.full(n_s, np.nan),
        "drag_iterations": np.zeros(n_s, "i4"), "drag_residual": np.full(n_s, np.nan),
        "case_converged": np.zeros(n_s, "i1"), "psd": np.full((n_s, n_f, n_o), np.nan),
        "heave_plate_kc_max": np.full(n_s, np.nan), "heave_plate_clipped_fraction": np.full(n_s, np.nan),
        "natural_frequency": np.full((n_s, len(cube.MODE_NAMES)), np.nan),
        "damping_ratio": np.full((n_s, len(cube.MODE_NAMES)), np.nan),
        "added_frequencies": np.zeros(n_s, "i4"),
    }
    status, messages = np.full(n_s, cube.FAILED, "i1"), [""] * n_s
    if result is not None:
        for k, c in enumerate(result.cases):
            p["std"][k] = c.std
            p["mean"][k] = c.mean
            p["del_tower_base"][k] = c.del_tower_base
            p["mean_drift_force"][k] = c.mean_drift_force
            p["drag_iterations"][k] = c.drag_iterations
            p["drag_residual"][k] = c.drag_residual
            p["case_converged"][k] = int(bool(c.converged))
            psd = c.psd_on(frequency)
            if psd.shape != (n_f, n_o):
                raise ValueError(f"psd shape {psd.shape} differs from the store's ({n_f}, {n_o})")
            p["psd"][k] = psd
            p["added_frequencies"][k] = c.added_frequencies
            if c.heave_plate_kc is not None and c.heave_plate_kc.size:
                p["heave_plate_kc_max"][k] = float(np.max(c.heave_plate_kc))
                p["heave_plate_clipped_fraction"][k] = c.heave_plate_clipped_fraction
            for m, dof in enumerate(cube.MODE_NAMES):
                mode = (c.modes or {}).get(dof)
                if mode is not None:
                    p["natural_frequency"][k, m] = mode.frequency_hz
                    p["damping_ratio"][k, m] = mode.damping_ratio
            finite = all(np.all(np.isfinite(x)) for x in (c.std, c.mean, c.psd)) and math.isfinite(c.del_tower_base)
            messages[k] = (c.message or "")[:MESSAGE_LIMIT]
            if c.converged and finite:
                status[k] = cube.DONE
            elif c.converged:
                messages[k] = (messages[k] + "; " if messages[k] else "") + "non-finite result"
            elif not messages[k]:
                messages[k] = "model reported not converged"
    return p, status, messages


def _check_outputs(result) -> None:
    from model.coupled import OUTPUT_NAMES

    for c in result.cases:
        if tuple(c.output_names) != tuple(OUTPUT_NAMES):
            raise ValueError(f"case outputs {c.output_names} differ from model.coupled.OUTPUT_NAMES")


def _counting_dependent_solves(task):
    """``task``'s result dict with ``hydro_resolved``: the panel solves it ran itself (0 when the
    design task's cache entry served it, as it should)."""
    @functools.wraps(task)
    def run(*args, **kwargs):
        before = _dependent_solve_count()
        result = task(*args, **kwargs)
        result["hydro_resolved"] = _dependent_solve_count() - before
        return result

    return run


@_counting_dependent_solves
def wind_speed_task(design_result: dict, study: Study, store: str, i: int, j: int, cache_dir: str | None) -> dict:
    """All sea states of wind speed ``j`` for design ``i``; writes region (design=i, wind_speed=j)."""
    require_store_code(store)
    t0 = time.perf_counter()
    n_s = study.n_sea_states
    if not design_result["ok"]:  # design_task already marked these cases failed
        return {"task": "wind", "design": i, "wind": j, "done": 0, "failed": n_s, "seconds": 0.0, "skipped": True}
    result, payload, status, messages = _solve_cases(lambda: _design_model(study, i, cache_dir), study, j)
    region = (i, j)
    values = {name: (region, arr) for name, arr in payload.items()}
    values["case_message"] = (region, np.array(messages, dtype=object))
    if result is not None:
        g = result.gains
        values.update({
            "controller_region": (region, cube.REGION_CODES.get(g.region, 0)), "kp": (region, float(g.kp)),
            "ki": (region, float(g.ki)), "torque_gain": (region, float(g.torque_gain)),
            "controller_bandwidth": (region, float(g.bandwidth)), "sensitivity_peak": (region, float(g.sensitivity_peak)),
            "controller_limit": (region, g.limited_by), "outer_iterations": (region, int(result.outer_iterations)),
            "wind_speed_converged": (region, int(bool(result.converged))),
        })
    else:
        values.update({"controller_region": (region, 0), "kp": (region, np.nan), "ki": (region, np.nan),
                       "torque_gain": (region, np.nan), "controller_bandwidth": (region, np.nan),
                       "sensitivity_peak": (region, np.nan), "controller_limit": (region, ""), "outer_iterations": (region, 0),
                       "wind_speed_converged": (region, 0)})
    _write_flagged(store, "case_status", region, values, status)
    done = int(np.sum(status == cube.DONE))
    return {"task": "wind", "design": i, "wind": j, "done": done, "failed": n_s - done,
            "seconds": time.perf_counter() - t0, "skipped": False}


def onshore_task(study: Study, store: str, j: int) -> dict:
    """The onshore reference turbine at wind speed ``j`` (waves ignored); region wind_speed = j."""
    require_store_code(store)
    from model.system import onshore_design_model

    t0 = time.perf_counter()
    n_s = study.n_sea_states
    result, payload, status, messages = _solve_cases(lambda: onshore_design_model(rotor=study.rotor_aerodynamics()), study, j,
                                                     onshore=True)
    values = {
        "onshore_std": ((j,), payload["std"]), "onshore_mean": ((j,), payload["mean"]),
        "onshore_del_tower_base": ((j,), payload["del_tower_base"]), "onshore_psd": ((j,), payload["psd"]),
        "onshore_natural_frequency": ((j,), payload["natural_frequency"]),
        "onshore_damping_ratio": ((j,), payload["damping_ratio"]),
        "onshore_added_frequencies": ((j,), payload["added_frequencies"]),
        "onshore_message": ((j,), np.array(messages, dtype=object)),
    }
    g = result.gains if result is not None else None
    values["onshore_controller_region"] = ((j,), cube.REGION_CODES.get(g.region, 0) if g else 0)
    values["onshore_kp"] = ((j,), float(g.kp) if g else np.nan)
    values["onshore_ki"] = ((j,), float(g.ki) if g else np.nan)
    values["onshore_torque_gain"] = ((j,), float(g.torque_gain) if g else np.nan)
    values["onshore_controller_bandwidth"] = ((j,), float(g.bandwidth) if g else np.nan)
    values["onshore_controller_limit"] = ((j,), g.limited_by if g else "")
    _write_flagged(store, "onshore_status", (j,), values, status)
    done = int(np.sum(status == cube.DONE))
    return {"task": "onshore", "wind": j, "done": done, "failed": n_s - done, "seconds": time.perf_counter() - t0}


@_counting_dependent_solves
def indicators_task(design_result: dict, study: Study, store: str, i: int, cache_dir: str | None) -> dict:
    """Design indicators of design ``i`` at the study's analysis case; writes region design = i."""
    require_store_code(store)
    from model.control import closed_loop
    from model.frequency_domain import with_linear_damping
    from model.indicators import design_indicators
    from model.load_case import solve_wind_speed
    from model.system import linear_model

    t0 = time.perf_counter()
    if not design_result["ok"]:
        _write_flagged(store, "indicator_status", (i,), {"indicator_message": ((i,), "design failed")}, cube.FAILED)
        return {"task": "indicators", "design": i, "ok": False, "seconds": 0.0}
    case = study.analysis_case()
    try:
        dm = _design_model(study, i, cache_dir)
        opts = study.solver_options()
        res = solve_wind_speed(dm, [case], **opts).cases[0]
        lin, _ = linear_model(dm, case.wind_speed)
        lin = with_linear_damping(lin, res.platform_damping)
        ind = design_indicators(dm, lin, closed_loop(lin, res.gains), node_damping=res.node_damping)
    except _model_errors() as err:
        _write_flagged(store, "indicator_status", (i,), {"indicator_message": ((i,), _message(err))}, cube.FAILED)
        return {"task": "indicators", "design": i, "ok": False, "seconds": time.perf_counter() - t0}
    region = (i,)
    # done = converged (pipeline.cube): a not-converged analysis case keeps its payload but is failed
    _write_flagged(store, "indicator_status", region, {
        "centre_of_rotation_z": (region, ind.centre_of_rotation_z), "surge_pitch_phase": (region, ind.surge_pitch_phase_deg),
        "centre_of_rotation_residual": (region, ind.centre_of_rotation_residual),
        "u_min_wave": (region, ind.u_min_wave), "u_min_wind": (region, ind.u_min_wind),
        "u_min_bound_wave": (region, ind.u_min_bound_wave), "u_min_bound_wind": (region, ind.u_min_bound_wind),
        "wind_centre_of_rotation_z": (region, ind.wind_centre_of_rotation_z),
        "wave_centre_line_amplitude": (region, ind.wave_amplitude), "wind_centre_line_amplitude": (region, ind.wind_amplitude),
        "indicator_message": (region, "" if res.converged else (res.message or "model reported not converged")[:MESSAGE_LIMIT]),
    }, cube.DONE if res.converged else cube.FAILED)
    return {"task": "indicators", "design": i, "ok": bool(res.converged), "seconds": time.perf_counter() - t0}


@_counting_dependent_solves
def time_domain_task(design_result: dict, study: Study, store: str, i: int, j: int, k: int, r: int,
                     cache_dir: str | None) -> dict:
    """Time-domain run of design ``i``, wind speed ``j``, sea state ``k`` with seed index ``r``
    (model.time_domain.simulate_case on the case's frequency-domain fixed point); writes region
    (i, j, k, r). A model error, a case whose frequency domain did not converge and a non-finite
    result are stored as failed with the reason."""
    require_store_code(store)
    from model.load_case import solve_wind_speed
    from model.time_domain import rainflow_del, simulate_case

    t0 = time.perf_counter()
    region = (i, j, k, r)
    n_o = len(cube.coordinates(study)[cube.O][1])
    values = {name: (region, np.full(n_o, np.nan)) for name in ("td_std", "td_mean", "td_max", "td_min")}
    values["td_del_tower_base"] = (region, np.nan)
    status, message = cube.FAILED, f"design failed: {design_result.get('message', '')}"
    if design_result["ok"]:
        try:
            dm = _design_model(study, i, cache_dir)
            # the runs of a wind speed's sea states and seeds share its solve
            res = _memoised(_WIND_RESULTS, (study.digest(), i, j, cache_dir),
                            lambda: solve_wind_speed(dm, study.load_cases(j), **study.solver_options())).cases[k]
            if not res.converged:
                raise RuntimeError(f"the case's frequency domain did not converge ({res.message or 'not converged'})")
            series = simulate_case(dm, res, seed=study.time_domain_seeds[r], **study.time_domain_options()).series
            std, mean, dl = series.std(), series.mean(), rainflow_del(series)
            values.update({"td_std": (region, std), "td_mean": (region, mean), "td_max": (region, series.max()),
                           "td_min": (region, series.min()), "td_del_tower_base": (region, dl)})
            finite = bool(np.all(np.isfinite(std)) and np.all(np.isfinite(mean)) and math.isfinite(dl))
            status, message = (cube.DONE, "") if finite else (cube.FAILED, "non-finite result")
        except _model_errors() as err:
            message = _message(err)
    seconds = time.perf_counter() - t0
    values.update({"td_message": (region, message), "td_seconds": (region, seconds)})
    _write_flagged(store, "td_status", region, values, status)
    return {"task": "td", "design": i, "wind": j, "sea_state": k, "seed": r, "done": int(status == cube.DONE),
            "failed": int(status != cube.DONE), "seconds": seconds}


# ---- client side -----------------------------------------------------------------------------

@dataclass
class Plan:
    """What a submit has to compute, from the store's completion flags."""

    wind_tasks: list[tuple[int, int]]  # (design, wind speed) with any case not done
    onshore_tasks: list[int]
    indicator_tasks: list[int]
    cases_total: int
    cases_done_before: int
    onshore_done_before: int
    time_domain_tasks: list[tuple[int, int, int, int]] = field(default_factory=list)  # (design, wind, sea state, seed)
    time_domain_total: int = 0
    time_domain_done_before: int = 0

    @property
    def designs(self) -> list[int]:
        return sorted({i for i, _ in self.wind_tasks} | set(self.indicator_tasks) | {t[0] for t in self.time_domain_tasks})


def plan(study: Study, store: str) -> Plan:
    """Everything not done (pending or failed) is recomputed; the unit is one wind speed (one
    run for the time domain, of the study's time-domain designs only)."""
    a = read_arrays(store, ["case_status", "onshore_status", "indicator_status"])
    case, onshore = a["case_status"], a["onshore_status"]
    todo = [(int(i), int(j)) for i, j in zip(*np.nonzero(np.any(case != cube.DONE, axis=2)))]
    on = [int(j) for j in np.nonzero(np.any(onshore != cube.DONE, axis=1))[0]]
    ind = [int(i) for i in np.nonzero(a["indicator_status"] != cube.DONE)[0]]
    p = Plan(todo, on, ind, int(case.size), int(np.sum(case == cube.DONE)), int(np.sum(onshore == cube.DONE)))
    if study.has_time_domain:
        td = read_arrays(store, ["td_status"])["td_status"][study.time_domain_designs]
        p.time_domain_total, p.time_domain_done_before = int(td.size), int(np.sum(td == cube.DONE))
        p.time_domain_tasks = [(study.time_domain_designs[int(n)], int(j), int(k), int(r))
                               for n, j, k, r in zip(*np.nonzero(td != cube.DONE))]
    return p


def _reset_aggregates(study: Study, store, p: Plan) -> None:
    """Flag pending, before any task runs, the aggregates whose inputs this run recomputes (the
    designs with cases to compute, all of them if onshore cases are, whose DELs normalise
    theirs; the time-domain designs with runs to compute): a run interrupted before its
    aggregation then leaves them pending, not done or failed from the run before (a failed
    aggregate of a recomputed design made `status` say "complete"; review of 2026-12-24). The
    aggregation at the end rewrites every flag."""
    from .store import damaged_store_errors

    with damaged_store_errors(str(store)):  # a damaged flag chunk: one line, as submit's first read
        flags = read_arrays(store, ["aggregate_status", "onshore_aggregate_status"]
                            + (["td_aggregate_status"] if study.has_time_domain else []))
    designs = np.zeros(len(study.designs), bool)
    designs[[i for i, _ in p.wind_tasks]] = True
    if p.onshore_tasks:
        designs[:] = True
    values = {}
    if np.any(flags["aggregate_status"][designs] != cube.PENDING):
        values["aggregate_status"] = ((slice(None),), np.where(designs, cube.PENDING, flags["aggregate_status"]))
    if p.onshore_tasks and int(flags["onshore_aggregate_status"]) != cube.PENDING:
        values["onshore_aggregate_status"] = ((), cube.PENDING)
    if study.has_time_domain:
        runs = np.zeros(len(study.designs), bool)
        runs[[t[0] for t in p.time_domain_tasks]] = True
        if np.any(flags["td_aggregate_status"][runs] != cube.PENDING):
            values["td_aggregate_status"] = ((slice(None),), np.where(runs, cube.PENDING, flags["td_aggregate_status"]))
    if values:
        write_region(store, values)


@dataclass
class RunSummary:
    wall_s: float = 0.0
    task_compute_s: float = 0.0
    cases_computed: int = 0
    cases_done: int = 0
    cases_failed: int = 0
    hydro_solved: int = 0
    hydro_resolved: int = 0  # panel solves dependent tasks ran again (the design task's entry not seen)
    designs_failed: int = 0
    onshore_failed: int = 0
    indicators_failed: int = 0
    time_domain_computed: int = 0
    time_domain_done: int = 0
    time_domain_failed: int = 0
    task_errors: list = field(default_factory=list)  # "task: message" of tasks that raised
    results: list = field(default_factory=list)


class Progress:
    """One-line progress on stderr: cases done/failed of those to compute, elapsed, estimate;
    with ``runs`` (time-domain runs to compute, minutes each against a second per case) their
    count and an estimate of their own, from the time since the first of them finished; with
    ``designs`` (design tasks to run), until every one is done, how many are (a failed design
    included) and how many of them needed a panel solve (a cold study spends its first minutes there, before any case)."""

    def __init__(self, total: int, enabled: bool = True, stream=None, runs: int = 0, designs: int = 0,
                 interval: float = 5.0, clock=time.perf_counter, timer=threading.Timer):
        stream = sys.stderr if stream is None else stream  # the current stderr, not the one at import
        self.total, self.done, self.failed, self.enabled, self.stream = total, 0, 0, enabled, stream
        self.runs, self.runs_done, self.runs_failed, self._first_run = runs, 0, 0, None
        self.designs, self.designs_done, self.designs_solved = designs, 0, 0
        self._clock = clock
        self.t0 = clock()
        self.tty = enabled and hasattr(stream, "isatty") and stream.isatty()
        self._last = 0.0
        # Not a terminal (a log file): a line at most every ``interval`` s; an update inside it
        # is written when the interval ends (a timer), not only at the next event, which can be
        # a panel solve or a time-domain run later (review of 2026-12-24). ``clock`` and
        # ``timer`` (threading.Timer's signature) are there for tests.
        self.interval = interval
        self._lock = threading.Lock()
        self._make_timer = timer
        self._timer = None
        self._closed = False

    def design_done(self, solved: bool) -> None:
        """A design task finished (``solved``: it ran a panel solve rather than read the cache)."""
        self.designs_done += 1
        self.designs_solved += int(solved)
        self.update(0, 0, force=self.designs_done == self.designs)

    def update(self, done: int, failed: int, force: bool = False, run: bool = False) -> None:
        if run:
            self.runs_done += done
            self.runs_failed += failed
        else:
            self.done += done
            self.failed += failed
        now = self._clock()
        if run and self._first_run is None and done + failed:
            self._first_run = (now, self.runs_done + self.runs_failed)
        if not self.enabled:
            return
        with self._lock:
            if self._closed:
                return
            if not force and not self.tty and now - self._last < self.interval:
                if self._timer is None:
                    timer = self._make_timer(self.interval - (now - self._last), self._flush)
                    timer.args = (timer,)  # _flush(timer): a timer that lost the race writes nothing
                    timer.daemon = True
                    self._timer = timer
                    timer.start()
                return
            self._write(now)

    def _flush(self, timer) -> None:
        with self._lock:
            if self._closed or timer is not self._timer:  # cancelled: a line carried its update
                return
            self._timer = None
            self._write(self._clock())

    def _write(self, now: float) -> None:
        if self._timer is not None:
            self._timer.cancel()  # this line carries the deferred update
            self._timer = None
        self._last = now
        n = self.done + self.failed
        elapsed = now - self.t0
        eta = f"remaining ~{elapsed / n * (self.total - n):6.1f} s" if n else "remaining: after the first cases"
        width = 30
        bar = "#" * int(width * n / self.total) if self.total else ""
        line = (f"[{bar:<{width}}] cases {n}/{self.total} (floating and onshore; done {self.done}, "
                f"failed {self.failed}) elapsed {elapsed:6.1f} s, {eta}")
        if self.designs_done < self.designs:
            line += f"; designs {self.designs_done}/{self.designs} done ({self.designs_solved} by a panel solve)"
        if self.runs:
            m = self.runs_done + self.runs_failed
            if self._first_run is None:
                run_eta = "remaining: after the first runs"
            elif m > self._first_run[1]:  # the rate since the first finished, when the workers were all on runs
                rate = (now - self._first_run[0]) / (m - self._first_run[1])
                run_eta = f"remaining ~{rate * (self.runs - m) / 60:6.1f} min"
            else:
                run_eta = f"remaining ~{(now - self.t0) * (self.runs - m) / m / 60:6.1f} min"
            line += (f"; time-domain runs {m}/{self.runs} (done {self.runs_done}, failed {self.runs_failed}), "
                     f"{run_eta}")
        # on a terminal "\x1b[K" clears what a longer line before left to the right of this one
        self.stream.write(("\r" + line + "\x1b[K") if self.tty else (line + "\n"))
        self.stream.flush()

    def note(self, message: str, log) -> None:
        """``log(message)`` between progress lines: on a terminal the bar's line is cleared first
        and drawn again after it."""
        with self._lock:
            redraw = self.enabled and self.tty and not self._closed
            if redraw:
                self.stream.write("\r\x1b[K")
                self.stream.flush()
            log(message)
            if redraw:
                self._write(self._clock())

    def close(self) -> None:
        with self._lock:
            self._closed = True
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
        if self.enabled and self.tty:
            self.stream.write("\n")


WORKER_WATCH_S = 60.0  # [s] how often a run checks that the cluster still has workers


def worker_count(client) -> int:
    """How many workers the client's scheduler has now."""
    return len(client.scheduler_info().get("workers", {}))


class WorkerWatch:
    """Says when the cluster has no worker left in the middle of a run (worker jobs ended, a
    walltime) and when workers are back: the run waits for them, and the progress line only
    stopped moving (pipeline review 2026-12-25). ``count_workers()`` is asked every ``interval``
    seconds in a daemon thread; an error there (the scheduler itself gone) is left to the run's
    futures, which say so."""

    def __init__(self, count_workers, say, interval: float = WORKER_WATCH_S):
        self._count, self._say, self.interval = count_workers, say, interval
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True, name="worker-watch")

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)

    def _watch(self) -> None:
        without = False
        while not self._stop.wait(self.interval):
            try:
                n = self._count()
            except Exception:  # noqa: BLE001 - the run's futures report a lost scheduler
                continue
            if n == 0 and not without:
                self._say("no Dask worker is connected any more: the run waits for workers to join the scheduler "
                          "(start some; Ctrl-C stops and keeps what is done)")
            elif n and without:
                self._say(f"{n} Dask worker{'s' if n != 1 else ''} connected again: the run goes on")
            without = n == 0


def run_study(client, study: Study, store: str | StoreRef, *, cache_dir: str | None = None, progress: bool = True,
              log=print) -> RunSummary:
    """Submit every unfinished task of ``study`` to ``client`` and wait; returns the summary.

    ``store``: a path (its allocation now is the one used) or a :class:`~pipeline.store.StoreRef`.
    Tasks get the reference, so if the store is replaced meanwhile (deleted and allocated again)
    their writes and this client's raise :class:`~pipeline.store.StoreReplacedError`, which stops
    the run."""
    from distributed import as_completed

    from .aggregate import aggregate_design_task, aggregate_onshore_task

    t0 = time.perf_counter()
    store = store_ref(store)  # every write checks that the store is still this allocation
    cache_dir = None if cache_dir is None else os.fspath(cache_dir)
    p = plan(study, store)
    n_s = study.n_sea_states
    to_compute = len(p.wind_tasks) * n_s
    log(f"study {study.name!r}: {p.cases_total} cases, {p.cases_done_before} already done; computing "
        f"{to_compute} cases in {len(p.wind_tasks)} wind-speed tasks over {len({i for i, _ in p.wind_tasks})} designs; "
        f"onshore: {len(p.onshore_tasks)} of {len(study.wind_speed)} wind speed{'s' if len(study.wind_speed) != 1 else ''} "
        f"({len(p.onshore_tasks) * n_s} cases)")
    if study.has_time_domain:
        log(f"time domain: {p.time_domain_total} runs of {study.time_domain_duration:g} s over "
            f"{len(study.time_domain_designs)} designs, {p.time_domain_done_before} already done; computing "
            f"{len(p.time_domain_tasks)} (about 2 min per simulated hour on one core at 0.1 s steps)")
    _reset_aggregates(study, store, p)
    run = uuid.uuid4().hex[:8]
    summary = RunSummary(cases_computed=to_compute, time_domain_computed=len(p.time_domain_tasks))
    design_futures = {i: client.submit(design_task, study, store, i, cache_dir, key=f"design-{i}-{run}", priority=10)
                      for i in p.designs}
    tasks = {design_futures[i].key: ("design", i, None) for i in p.designs}  # future key -> (kind, design, wind)
    futures = []
    for i, j in p.wind_tasks:
        futures.append(client.submit(wind_speed_task, design_futures[i], study, store, i, j, cache_dir,
                                     key=f"wind-{i}-{j}-{run}"))
        tasks[futures[-1].key] = ("wind", i, j)
    for j in p.onshore_tasks:
        futures.append(client.submit(onshore_task, study, store, j, key=f"onshore-{j}-{run}", priority=5))
        tasks[futures[-1].key] = ("onshore", None, j)
    for i in p.indicator_tasks:
        futures.append(client.submit(indicators_task, design_futures[i], study, store, i, cache_dir,
                                     key=f"indicators-{i}-{run}"))
        tasks[futures[-1].key] = ("indicators", i, None)
    # The time-domain runs go in once every other task is done. Dask's scheduler queues the tasks
    # of a large group without dependencies (design, onshore) until a worker has a free slot, and
    # in a small study (a task group on few dependencies) the wind-speed tasks too, while ready
    # runs go to the workers at once: submitted with the rest (and, in a small resumed study, even
    # after the root tasks) they filled the workers for hours and held the frequency-domain cases back.
    before_runs = len(design_futures) + len(futures)
    n_td = len(p.time_domain_tasks)

    def submit_runs() -> list:
        # one graph update (client.map), not hundreds of submits
        runs = p.time_domain_tasks
        if not runs:
            return []
        n = len(runs)
        futs = client.map(time_domain_task, [design_futures[t[0]] for t in runs], [study] * n, [store] * n,
                          *zip(*runs), [cache_dir] * n, key=[f"td-{i}-{j}-{k}-{r}-{run}" for i, j, k, r in runs])
        for fut, (i, j, k, r) in zip(futs, runs):
            tasks[fut.key] = ("td", i, (j, k, r))
        return futs

    bar = Progress(to_compute + len(p.onshore_tasks) * n_s, progress and (to_compute + len(p.onshore_tasks) + n_td) > 0,
                   runs=n_td, designs=len(design_futures))
    bar.update(0, 0, force=True)
    completed = as_completed(futures + list(design_futures.values()) + ([] if before_runs else submit_runs()))
    watch = WorkerWatch(lambda: worker_count(client), lambda m: bar.note(m, log))
    watch.start()
    try:
        for fut in completed:
            kind, i, j = tasks[fut.key]
            if kind != "td":
                before_runs -= 1
                if before_runs == 0:
                    completed.update(submit_runs())
            try:
                r = fut.result()
            except StoreReplacedError:
                raise  # the store is not ours any more: stop, write nothing
            except CancelledError as err:  # the cluster's doing, not the task's (e.g. the scheduler lost)
                raise RunInterrupted(_cancelled(err)) from None
            except Exception as err:  # noqa: BLE001 - any task error: store its region as failed, carry on
                r = _record_task_error(store, study, kind, i, j, design_futures, err)
                if not r.pop("design_raised"):  # a dependent of a design task that raised: the design's error
                    summary.task_errors.append(f"{fut.key.rsplit('-', 1)[0]}: {_message(err)}")
                    log(f"task {fut.key.rsplit('-', 1)[0]} raised {_message(err)}; stored as failed")
            summary.results.append(r)
            summary.task_compute_s += r["seconds"]
            summary.hydro_resolved += int(r.get("hydro_resolved", 0))
            if r["task"] == "design":
                summary.hydro_solved += int(r["hydro_solved"])
                summary.designs_failed += int(not r["ok"])
                bar.design_done(bool(r["hydro_solved"]))
                continue
            if r["task"] == "indicators":
                summary.indicators_failed += int(not r["ok"])
                continue
            if r["task"] == "td":
                summary.time_domain_done += r["done"]
                summary.time_domain_failed += r["failed"]
            elif r["task"] == "wind":
                summary.cases_done += r["done"]
                summary.cases_failed += r["failed"]
            else:
                summary.onshore_failed += r["failed"]
            bar.update(r["done"], r["failed"], run=r["task"] == "td")
            fut.release()
    finally:  # a last line with what is done, also when Ctrl-C stops the run (it showed the state of up to 5 s before)
        watch.stop()
        bar.update(0, 0, force=True)
        bar.close()
    # Aggregates are cheap and always recomputed from the store's current contents.
    onshore = client.submit(aggregate_onshore_task, study, store, key=f"aggregate-onshore-{run}")
    aggs = {client.submit(aggregate_design_task, onshore, study, store, i, key=f"aggregate-{i}-{run}"): i
            for i in range(len(study.designs))}
    for fut in as_completed(list(aggs) + [onshore]):
        try:
            r = fut.result()
        except StoreReplacedError:
            raise
        except CancelledError as err:
            raise RunInterrupted(_cancelled(err)) from None
        except Exception as err:  # noqa: BLE001
            i = aggs.get(fut)
            r = _record_aggregate_error(store, study, i, err)
            if i is None or onshore.status != "error":  # not just the onshore aggregate's error passed on
                summary.task_errors.append(f"{fut.key.rsplit('-', 1)[0]}: {_message(err)}")
                log(f"task {fut.key.rsplit('-', 1)[0]} raised {_message(err)}; stored as failed")
        if r.get("td_error"):
            summary.task_errors.append(f"{fut.key.rsplit('-', 1)[0]} (time-domain aggregates): {r['td_error']}")
            log(f"task {fut.key.rsplit('-', 1)[0]}: time-domain aggregates raised {r['td_error']}; stored as failed")
        summary.results.append(r)
        summary.task_compute_s += r["seconds"]
    summary.wall_s = time.perf_counter() - t0
    if summary.hydro_resolved:  # silent until the cache review of 2026-12-25
        log(f"warning: {summary.hydro_resolved} dependent task(s) found no cache entry of their design and ran the panel "
            "solve again (minutes each): do all workers see the same writable hydrodynamics cache (--hydro-cache on a "
            "shared filesystem, environments/cluster/README.md)?")
    return summary


class RunInterrupted(Exception):
    """Dask cancelled a task of the run (the scheduler connection lost, or a cancel from outside):
    an interruption, not the task's failure, so its region stays pending for a resume (pipeline
    review 2026-12-25: every outstanding task was stored as failed with "FutureCancelledError",
    and a worker that finished later raced the client's failed flag). Not a RuntimeError, which
    the tasks store as failed results."""


def _cancelled(err: BaseException) -> str:
    reason = getattr(err, "reason", None)
    return (f"Dask cancelled the run's tasks ({'reason: ' + reason if reason else type(err).__name__}; "
            "e.g. the scheduler stopped or the connection to it was lost)")


def _record_task_error(store: str, study: Study, kind: str, i: int | None, j: int | None, design_futures: dict,
                       err: BaseException) -> dict:
    """A task raised (an error the model does not report as a failed result: e.g. an unwritable
    cache, a worker lost repeatedly): write its region as failed with the message, on the client,
    and return the dict the task would have returned (with ``design_raised``: a task whose design
    task raised gets the same error from Dask; the design's own record covers its cases)."""
    message = _message(err)
    n_s = study.n_sea_states
    design_raised = i is not None and kind != "design" and design_futures[i].status == "error"
    if kind == "design":
        _fail_design(store, study, i, f"design task raised {message}")
        return {"task": "design", "design": i, "ok": False, "message": message, "seconds": 0.0, "hydro_solved": False,
                "design_raised": False}
    if kind == "wind":
        region = (i, j, slice(None))
        if design_raised:
            done = int(np.sum(read_arrays(store, ["case_status"], region)["case_status"] == cube.DONE))
        else:
            done = _fail_not_done(store, "case_status", "case_message", region, f"wind-speed task raised {message}")
        return {"task": "wind", "design": i, "wind": j, "done": done, "failed": n_s - done, "seconds": 0.0,
                "skipped": design_raised, "design_raised": design_raised}
    if kind == "onshore":
        done = _fail_not_done(store, "onshore_status", "onshore_message", (j, slice(None)), f"onshore task raised {message}")
        return {"task": "onshore", "wind": j, "done": done, "failed": n_s - done, "seconds": 0.0, "design_raised": False}
    if kind == "td":
        j, k, r = j
        text = f"design task raised {message}" if design_raised else f"time-domain task raised {message}"
        region = (i, j, k, r)
        _write_flagged(store, "td_status", region, {"td_message": (region, text)}, cube.FAILED)
        return {"task": "td", "design": i, "wind": j, "sea_state": k, "seed": r, "done": 0, "failed": 1,
                "seconds": 0.0, "design_raised": design_raised}
    # indicators
    text = f"design task raised {message}" if design_raised else f"indicators task raised {message}"
    _write_flagged(store, "indicator_status", (i,), {"indicator_message": ((i,), text)}, cube.FAILED)
    return {"task": "indicators", "design": i, "ok": False, "seconds": 0.0, "design_raised": design_raised}


def _record_aggregate_error(store: str, study: Study, i: int | None, err: BaseException) -> dict:
    """An aggregation task raised: its aggregates NaN and flagged failed (``i`` None: onshore)."""
    if i is None:
        write_region(store, {"onshore_lifetime_del": ((), np.nan), "onshore_weighted_std": ((slice(None),), np.nan),
                             "onshore_aggregate_status": ((), cube.FAILED)})
        return {"task": "aggregate-onshore", "ok": False, "message": _message(err), "seconds": 0.0}
    write_region(store, {"lifetime_del": ((i,), np.nan), "weighted_std": ((i, slice(None)), np.nan),
                         "normalised_lifetime_del": ((i,), np.nan), "normalised_weighted_std": ((i, slice(None)), np.nan),
                         "aggregate_status": ((i,), cube.FAILED)})
    if study.has_time_domain and i in study.time_domain_designs:
        from .aggregate import time_domain_aggregates_failed

        write_region(store, time_domain_aggregates_failed(i))
    return {"task": "aggregate", "design": i, "ok": False, "message": _message(err), "seconds": 0.0}
