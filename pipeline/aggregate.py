"""Lifetime aggregates per design (the paper's Figure "BruteForceWeighted"), written to the store.

For each design, over all cases c = (wind speed, sea state) with probability p_c (summing to 1):

- ``lifetime_del`` = model.fatigue.lifetime_del(DEL_c, p_c, m = 4) = (sum p_c DEL_c^m)^(1/m);
- ``weighted_std`` = sqrt(sum p_c std_c^2) per output: the lifetime RMS of each output's
  fluctuation about its case mean (variances add with the probabilities; the spread of the case
  means is not included);
- ``normalised_*`` = the same divided by the onshore turbine's aggregate under the same winds
  (model.system.onshore_design_model, no waves; ``onshore_lifetime_del``, ``onshore_weighted_std``).
  Where the onshore value is 0 (locked platform outputs) the ratio is NaN.

Aggregates exist only when every case of the design (and, for the ratios, of the onshore
reference) is done; otherwise they are NaN and ``aggregate_status`` is failed (2).

Time domain (a study's [time_domain] designs): ``td_lifetime_del`` = (sum_c p_c mean_r DEL_cr^m)^(1/m)
over the seeds r of each case (the damage of the seeds averaged, as a longer record would), and
``td_weighted_std`` = sqrt(sum_c p_c mean_r std_cr^2), when every run of the design is done;
``td_aggregate_status`` as ``aggregate_status``.
"""

from __future__ import annotations

import time

import numpy as np

from . import cube
from .store import StoreReplacedError, read_arrays, require_store_code, write_region
from .study import Study


def weighted_std(std: np.ndarray, probability: np.ndarray) -> np.ndarray:
    """sqrt(sum_c p_c std_c^2) over the leading case axes of ``std`` (shape (..cases.., n_out))."""
    p = np.asarray(probability, float).reshape(-1)
    s = np.asarray(std, float).reshape(p.size, -1)
    return np.sqrt(np.einsum("c,co->o", p, s**2))


def _lifetime(dels: np.ndarray, probability: np.ndarray) -> float:
    from model.fatigue import lifetime_del
    from model.load_case import WOHLER_EXPONENT

    return float(lifetime_del(np.asarray(dels, float).reshape(-1), np.asarray(probability, float).reshape(-1),
                              wohler_exponent=WOHLER_EXPONENT))


def aggregate_onshore_task(study: Study, store: str) -> dict:
    require_store_code(store)
    t0 = time.perf_counter()
    a = read_arrays(store, ["onshore_status", "onshore_std", "onshore_del_tower_base"])
    p = study.case_probability()
    n_o = a["onshore_std"].shape[-1]
    ok = bool(np.all(a["onshore_status"] == cube.DONE))
    if ok:
        life, wstd = _lifetime(a["onshore_del_tower_base"], p), weighted_std(a["onshore_std"], p)
    else:
        life, wstd = np.nan, np.full(n_o, np.nan)
    write_region(store, {"onshore_lifetime_del": ((), life), "onshore_weighted_std": ((slice(None),), wstd),
                         "onshore_aggregate_status": ((), cube.DONE if ok else cube.FAILED)})
    return {"task": "aggregate-onshore", "ok": ok, "lifetime_del": life, "weighted_std": wstd.tolist(),
            "seconds": time.perf_counter() - t0}


def aggregate_design_task(onshore: dict, study: Study, store: str, i: int) -> dict:
    require_store_code(store)
    t0 = time.perf_counter()
    a = read_arrays(store, ["case_status", "std", "del_tower_base"], (i,))
    p = study.case_probability()
    n_o = a["std"].shape[-1]
    ok = bool(np.all(a["case_status"] == cube.DONE))
    life, wstd = (np.nan, np.full(n_o, np.nan))
    if ok:
        life, wstd = _lifetime(a["del_tower_base"], p), weighted_std(a["std"], p)
    on_life = onshore["lifetime_del"]
    on_std = np.asarray(onshore["weighted_std"], float)
    with np.errstate(divide="ignore", invalid="ignore"):
        n_life = life / on_life if onshore["ok"] and on_life > 0 else np.nan
        n_std = np.where(onshore["ok"] & (on_std > 0), wstd / np.where(on_std > 0, on_std, 1.0), np.nan)
    values = {"lifetime_del": ((i,), life), "weighted_std": ((i, slice(None)), wstd),
              "normalised_lifetime_del": ((i,), n_life), "normalised_weighted_std": ((i, slice(None)), n_std),
              "aggregate_status": ((i,), cube.DONE if ok else cube.FAILED)}
    write_region(store, values)
    td_error = ""
    if study.has_time_domain and i in study.time_domain_designs:
        # on their own: an error here must not fail the frequency-domain aggregates just written
        try:
            write_region(store, _time_domain_aggregates(study, store, i, n_o))
        except StoreReplacedError:
            raise  # not ours any more: stop, write nothing
        except Exception as err:  # noqa: BLE001 - stored as failed, reported by run_study
            td_error = f"{type(err).__name__}: {err}"
            write_region(store, time_domain_aggregates_failed(i))
    return {"task": "aggregate", "design": i, "ok": ok, "seconds": time.perf_counter() - t0, "td_error": td_error}


def time_domain_aggregates_failed(i: int) -> dict:
    """The region values of design ``i``'s time-domain aggregates when their task failed."""
    return {"td_lifetime_del": ((i,), np.nan), "td_weighted_std": ((i, slice(None)), np.nan),
            "td_aggregate_status": ((i,), cube.FAILED)}


def seed_mean_del(dels: np.ndarray, wohler_exponent: float) -> np.ndarray:
    """Per case, the DEL of the seeds' mean damage (mean_r DEL_r^m)^(1/m) over the last axis."""
    return np.mean(np.asarray(dels, float) ** wohler_exponent, axis=-1) ** (1.0 / wohler_exponent)


def _time_domain_aggregates(study: Study, store: str, i: int, n_o: int) -> dict:
    from model.load_case import WOHLER_EXPONENT

    a = read_arrays(store, ["td_status", "td_std", "td_del_tower_base"], (i,))
    ok = bool(np.all(a["td_status"] == cube.DONE))
    life, wstd = np.nan, np.full(n_o, np.nan)
    if ok:
        p = study.case_probability()
        life = _lifetime(seed_mean_del(a["td_del_tower_base"], WOHLER_EXPONENT), p)
        wstd = np.sqrt(np.einsum("ws,wso->o", p, np.mean(a["td_std"] ** 2, axis=2)))
    return {"td_lifetime_del": ((i,), life), "td_weighted_std": ((i, slice(None)), wstd),
            "td_aggregate_status": ((i,), cube.DONE if ok else cube.FAILED)}
