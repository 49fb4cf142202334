"""``python -m pipeline submit STUDY.toml --store PATH [--workers N | --scheduler ADDR]``.

Runs (or resumes) a study into a Zarr store on a Dask cluster: a LocalCluster of N single-
threaded worker processes by default, or an existing scheduler (``tcp://host:port`` or a
scheduler file written by ``dask scheduler --scheduler-file``). On an existing store it checks
the study digest and recomputes only cases that are not done.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time
from pathlib import Path

from ..cli import UserError


def register(sub) -> None:
    p = sub.add_parser("submit", help="run or resume a study (TOML) into a Zarr store on Dask")
    p.add_argument("study", help="study definition, e.g. workflows/ci.toml")
    p.add_argument("--store", required=True, help="Zarr store directory (created, or resumed if it exists)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=None, help="local worker processes (default: CPU count)")
    g.add_argument("--scheduler", help="existing Dask scheduler: tcp://HOST:PORT or a scheduler JSON file")
    p.add_argument("--hydro-cache", default=None,
                   help="hydrodynamics cache directory (default $FOWT_HYDRO_CACHE or ~/.cache/fowt-hullshape/hydro)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def log(message: str) -> None:
    print(f"[submit] {message}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A distributed Client on a new LocalCluster (single-threaded workers, BLAS threads = 1) or
    on an existing scheduler."""
    from distributed import Client, LocalCluster

    from ..schedule import BLAS_ENV

    if scheduler:
        try:
            if Path(scheduler).is_file() or scheduler.endswith(".json"):
                client = Client(scheduler_file=scheduler, timeout=30)
            else:
                client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError, ValueError) as err:
            raise UserError(f"cannot connect to the Dask scheduler {scheduler!r}: {err}") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise UserError(f"--workers {n}: need at least 1")
    os.environ.update(BLAS_ENV)  # inherited by the worker processes
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR, env=dict(BLAS_ENV))
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def prepare_store(study_path: str, store: str):
    """Validate the study and allocate or check the store (no store is touched on a bad study)."""
    from ..store import create_store, is_store, open_store
    from ..study import load_study

    study = load_study(study_path)
    path = Path(store)
    if path.exists():
        if not is_store(path):
            raise UserError(f"--store {store} exists and is not a study store")
        open_store(path, study)
        log(f"resuming store {store}")
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
        create_store(path, study)
        log(f"allocated store {store} for study {study.name!r} ({len(study.designs)} designs x "
            f"{len(study.wind_speed)} wind speeds x {study.n_sea_states} sea states)")
    return study


def run(args) -> int:
    from ..schedule import run_study

    study = prepare_store(args.study, args.store)
    t0 = time.perf_counter()
    with dask_client(args.workers, args.scheduler) as client:
        n = len(client.scheduler_info().get("workers", {}))
        log(f"dask: {client.scheduler.address} with {n} workers")
        summary = run_study(client, study, args.store, cache_dir=args.hydro_cache, progress=not args.no_progress, log=log)
    log(f"finished in {time.perf_counter() - t0:.1f} s: computed {summary.cases_computed} cases "
        f"({summary.cases_done} done, {summary.cases_failed} failed), {summary.hydro_solved} hydrodynamic solves, "
        f"{summary.designs_failed} designs failed, {summary.onshore_failed} onshore cases failed; "
        f"task compute {summary.task_compute_s:.1f} s")
    return 0
