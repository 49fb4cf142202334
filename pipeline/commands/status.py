"""``python -m pipeline status PATH``: progress of a study store and every failed case."""

from __future__ import annotations

import json

import numpy as np

from ..output import print_json


def register(sub) -> None:
    p = sub.add_parser("status", help="cases done/failed/pending of a study store, failures with reasons")
    p.add_argument("store", help="Zarr store written by `submit`")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--check", action="store_true",
                   help="exit status for scripts: 0 complete with no failure but infeasible designs (which the design "
                        "routines reject by the paper's bounds), 1 incomplete (submit again), 3 complete with failures")
    p.set_defaults(func=run)


INCOMPLETE, FAILED = 1, 3  # --check's exit statuses (2 is a user error)


def check_status(info: dict) -> int:
    """--check's exit status of :func:`collect`'s ``info``: a failed design only counts (with the
    cases, indicators and runs it failed) when it is not an infeasible design."""
    if not info["complete"]:
        return INCOMPLETE
    infeasible = {f["design"] for f in info["failed_designs"] if "InfeasibleDesignError" in f["message"]}
    followed = lambda f: f["design"] in infeasible and f["message"].startswith("design failed")  # noqa: E731
    others = [f for key in ("failed_cases", "failed_indicators", "failed_time_domain_runs") for f in info[key] if not followed(f)]
    real = [f for f in info["failed_designs"] if f["design"] not in infeasible]
    return FAILED if others or real or info["failed_onshore_cases"] else 0


def collect(path: str) -> dict:
    """Counts and failure list of a store (reads only the small status/message arrays)."""
    from .. import cube
    from ..store import damaged_store_errors, model_digest, open_dataset, open_store

    study = open_store(path)
    names = ["case_status", "case_message", "design_status", "design_message", "onshore_status", "onshore_message",
             "aggregate_status", "onshore_aggregate_status", "indicator_status", "indicator_message"]
    if study.has_time_domain:
        names += ["td_status", "td_message", "td_aggregate_status"]
    with damaged_store_errors(path):
        # through xarray: zarr's own concurrent reads printed pages of event-loop noise after a bad chunk
        full = open_dataset(path)
        ds = full[names].load()
    stored_model = full.attrs.get("model_digest")
    a = {n: ds[n].values for n in names}
    cs, os_ = a["case_status"], a["onshore_status"]
    designs = study.designs
    failed_designs = [{"design": int(i), "spacing": designs[i][0], "heave_plate_height": designs[i][1],
                       "message": str(a["design_message"][i])} for i in np.nonzero(a["design_status"] == cube.FAILED)[0]]
    failed_cases = []
    for i, j, k in zip(*np.nonzero(cs == cube.FAILED)):
        failed_cases.append({"design": int(i), "spacing": designs[i][0], "heave_plate_height": designs[i][1],
                             "wind_speed": study.wind_speed[j], "sea_state": int(k) + 1,
                             "peak_period": study.peak_period[j][k], "message": str(a["case_message"][i, j, k])})
    failed_onshore = [{"wind_speed": study.wind_speed[j], "sea_state": int(k) + 1, "peak_period": study.peak_period[j][k],
                       "message": str(a["onshore_message"][j, k])} for j, k in zip(*np.nonzero(os_ == cube.FAILED))]
    failed_indicators = [{"design": int(i), "spacing": designs[i][0], "heave_plate_height": designs[i][1],
                          "message": str(a["indicator_message"][i])}
                         for i in np.nonzero(a["indicator_status"] == cube.FAILED)[0]]
    count = lambda arr, flag: int(np.sum(arr == flag))  # noqa: E731
    pending = {name: count(a[key], cube.PENDING) for name, key in (
        ("cases", "case_status"), ("onshore_cases", "onshore_status"), ("indicators", "indicator_status"),
        ("aggregates", "aggregate_status"), ("onshore_aggregates", "onshore_aggregate_status"))}
    time_domain, failed_runs = None, []
    if study.has_time_domain:
        t = a
        chosen = study.time_domain_designs
        runs = t["td_status"][chosen]
        time_domain = {"designs": [{"design": i, "spacing": designs[i][0], "heave_plate_height": designs[i][1]} for i in chosen],
                       "seeds": list(study.time_domain_seeds), "duration": study.time_domain_duration,
                       "total": int(runs.size), "done": count(runs, cube.DONE), "failed": count(runs, cube.FAILED),
                       "pending": count(runs, cube.PENDING),
                       "aggregated": count(t["td_aggregate_status"][chosen], cube.DONE)}
        pending["time_domain_runs"] = time_domain["pending"]
        pending["time_domain_aggregates"] = count(t["td_aggregate_status"][chosen], cube.PENDING)
        for n, j, k, r in zip(*np.nonzero(runs == cube.FAILED)):
            i = chosen[n]
            failed_runs.append({"design": i, "spacing": designs[i][0], "heave_plate_height": designs[i][1],
                                "wind_speed": study.wind_speed[j], "sea_state": int(k) + 1,
                                "peak_period": study.peak_period[j][k], "seed": study.time_domain_seeds[r],
                                "message": str(t["td_message"][i, j, k, r])})
    return {
        "store": str(path), "study": study.name, "study_digest": study.digest(),
        # the code that computed the store, and whether this checkout is that code (submit resumes only then)
        "model_digest": stored_model, "model_digest_matches_this_code": stored_model == model_digest(),
        "code_versions": _versions(full.attrs.get("code_versions")),
        "cases": {"total": int(cs.size), "done": count(cs, cube.DONE), "failed": count(cs, cube.FAILED),
                  "pending": count(cs, cube.PENDING)},
        "onshore_cases": {"total": int(os_.size), "done": count(os_, cube.DONE), "failed": count(os_, cube.FAILED),
                          "pending": count(os_, cube.PENDING)},
        "designs": {"total": len(designs), "failed": len(failed_designs),
                    "aggregated": count(a["aggregate_status"], cube.DONE),
                    "indicators_done": count(a["indicator_status"], cube.DONE),
                    "indicators_failed": len(failed_indicators)},
        "onshore_aggregated": bool(a["onshore_aggregate_status"] == cube.DONE),
        # Complete: every task ran (cases, onshore, indicators and the aggregation), whatever its outcome.
        "complete": not any(pending.values()), "pending": pending,
        "failed_designs": failed_designs, "failed_cases": failed_cases, "failed_onshore_cases": failed_onshore,
        "failed_indicators": failed_indicators,
        "time_domain": time_domain, "failed_time_domain_runs": failed_runs,
    }


def _versions(text) -> dict:
    """The store's ``code_versions`` attribute ({} for a store written before it existed, or unreadable)."""
    try:
        return dict(json.loads(text)) if text else {}
    except (TypeError, ValueError):
        return {}


def run(args) -> int:
    info = collect(args.store)
    if args.json:
        print_json(info)
        return check_status(info) if args.check else 0
    c, o, d = info["cases"], info["onshore_cases"], info["designs"]
    print(f"store {info['store']}: study {info['study']!r} (digest {info['study_digest'][:12]})")
    same = ("this code's" if info["model_digest_matches_this_code"] else
            "not this code's: submit will not resume it, `python -m pipeline --version` prints this code's")
    print(f"model:   digest {str(info['model_digest'])[:12]} ({same})")
    if info["code_versions"]:
        print("written by " + ", ".join(f"{k} {v}" for k, v in info["code_versions"].items()))
    print(f"cases:   {c['done']} done, {c['failed']} failed, {c['pending']} pending of {c['total']}")
    print(f"onshore: {o['done']} done, {o['failed']} failed, {o['pending']} pending of {o['total']}")
    print(f"designs: {d['total']}, {d['failed']} failed, {d['aggregated']} with lifetime aggregates, "
          f"{d['indicators_done']} with indicators ({d['indicators_failed']} failed); "
          f"onshore aggregates {'available' if info['onshore_aggregated'] else 'not available'}")
    t = info["time_domain"]
    if t is not None:
        print(f"time domain: {t['done']} done, {t['failed']} failed, {t['pending']} pending of {t['total']} runs "
              f"({len(t['designs'])} design{'s' if len(t['designs']) != 1 else ''} x cases x {len(t['seeds'])} "
              f"seed{'s' if len(t['seeds']) != 1 else ''}, {t['duration']:g} s each); "
              f"{t['aggregated']} designs with time-domain aggregates")
    failures = [(len(info[key]), noun) for key, noun in (
        ("failed_designs", "design"), ("failed_cases", "case"), ("failed_onshore_cases", "onshore case"),
        ("failed_indicators", "indicator task"), ("failed_time_domain_runs", "time-domain run")) if info[key]]
    failed_text = ", ".join(f"{n} {noun}{'s' if n != 1 else ''}" for n, noun in failures)
    if info["complete"]:
        print(f"complete: every task has run; failed: {failed_text} (reasons below)" if failures
              else "complete: every task done")
    else:
        todo = ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in info["pending"].items() if n)
        print(f"incomplete (pending: {todo}): run `submit` again to resume" + (f"; failed so far: {failed_text}" if failures else ""))
    # a failed design fails its cases, indicators and runs with the same reason: one line for them
    with_design = {f["design"] for f in info["failed_designs"]}
    followed = lambda f: f["design"] in with_design and f["message"].startswith("design failed")  # noqa: E731
    for f in info["failed_designs"]:
        i = f["design"]
        n_cases = sum(1 for c in info["failed_cases"] if c["design"] == i and followed(c))
        n_runs = sum(1 for c in info["failed_time_domain_runs"] if c["design"] == i and followed(c))
        n_ind = sum(1 for c in info["failed_indicators"] if c["design"] == i and followed(c))
        also = ", ".join(x for x in (f"{n_cases} case{'s' if n_cases != 1 else ''}" if n_cases else "",
                                     "its indicators" if n_ind else "",
                                     f"{n_runs} time-domain run{'s' if n_runs != 1 else ''}" if n_runs else "") if x)
        print(f"failed design {i} (d={f['spacing']:g} m, h_hp={f['heave_plate_height']:g} m): {f['message']}"
              + (f" [with it: {also}]" if also else ""))
    for f in info["failed_cases"]:
        if not followed(f):
            print(f"failed case design {f['design']} (d={f['spacing']:g}, h_hp={f['heave_plate_height']:g}) "
                  f"v={f['wind_speed']:g} m/s Tp={f['peak_period']:g} s: {f['message']}")
    for f in info["failed_indicators"]:
        if not followed(f):
            print(f"failed indicators design {f['design']} (d={f['spacing']:g}, h_hp={f['heave_plate_height']:g}): {f['message']}")
    for f in info["failed_time_domain_runs"]:
        if not followed(f):
            print(f"failed time-domain run design {f['design']} (d={f['spacing']:g}, h_hp={f['heave_plate_height']:g}) "
                  f"v={f['wind_speed']:g} m/s Tp={f['peak_period']:g} s seed {f['seed']}: {f['message']}")
    for f in info["failed_onshore_cases"]:
        print(f"failed onshore case v={f['wind_speed']:g} m/s Tp={f['peak_period']:g} s: {f['message']}")
    return check_status(info) if args.check else 0
