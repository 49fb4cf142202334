"""``python -m pipeline submit STUDY.toml --store PATH [--workers N | --scheduler ADDR]``.

Runs (or resumes) a study into a Zarr store on a Dask cluster: a LocalCluster of N single-
threaded worker processes by default, or an existing scheduler (``tcp://host:port`` or a
scheduler file written by ``dask scheduler --scheduler-file``). On an existing store it checks
the study digest and recomputes only cases that are not done.

Before a store is allocated or a worker started, the study, ``--store`` (an existing store must be
this study's; otherwise its parent directory must be creatable), ``--workers`` (1 to 4 per CPU), the
hydrodynamics cache directory (creatable and writable) and the scheduler (its file exists or its
address accepts a connection) are checked; a bad one exits with status 2 and one line. A task
that raises an unexpected error is stored as failed (its region, with the message) and the study
carries on; submit then exits with status 1.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time
from pathlib import Path

import numpy as np

from ..cli import UserError


def register(sub) -> None:
    p = sub.add_parser("submit", help="run or resume a study (TOML) into a Zarr store on Dask")
    p.add_argument("study", help="study definition, e.g. workflows/ci.toml")
    p.add_argument("--store", required=True, help="Zarr store directory (created, or resumed if it exists)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=None, help=f"local worker processes (default: CPU count; at most {LOCAL_WORKERS_PER_CPU} per CPU)")
    g.add_argument("--scheduler", help="existing Dask scheduler: tcp://HOST:PORT or a scheduler JSON file")
    p.add_argument("--hydro-cache", default=None,
                   help="hydrodynamics cache directory (default $FOWT_HYDRO_CACHE or ~/.cache/fowt-hullshape/hydro)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def log(message: str) -> None:
    print(f"[submit] {message}", file=sys.stderr, flush=True)


def check_scheduler(scheduler: str) -> None:
    """Fail fast (before any store is allocated) on a scheduler that is not there: a missing
    scheduler file or one that is not a Dask scheduler file, or a tcp:// address (given or in the
    file) nobody listens on."""
    import json
    import socket
    from urllib.parse import urlparse

    address = scheduler
    if Path(scheduler).is_file():
        try:
            address = json.loads(Path(scheduler).read_text(encoding="utf-8"))["address"]
            if not isinstance(address, str):
                raise TypeError(f"address {address!r} is not a string")
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as err:
            raise UserError(f"--scheduler {scheduler}: not a Dask scheduler file (JSON with an \"address\"): "
                            f"{type(err).__name__}: {err}") from None
    elif scheduler.endswith(".json") or ("://" not in scheduler and ":" not in scheduler):
        raise UserError(f"--scheduler {scheduler}: no such scheduler file")
    url = urlparse(address if "://" in address else f"tcp://{address}")
    if url.scheme not in ("tcp", "tls"):
        return  # other comms (ucx, inproc, ws): left to distributed
    try:
        host, port = url.hostname, url.port
    except ValueError as err:
        raise UserError(f"--scheduler {scheduler}: {err}") from None
    if not host or not port:
        raise UserError(f"--scheduler {scheduler}: expected tcp://HOST:PORT or a scheduler JSON file")
    try:
        with socket.create_connection((host, port), timeout=10):
            pass
    except OSError as err:
        where = f" (address {address} in the file)" if address != scheduler else ""
        raise UserError(f"--scheduler {scheduler}: cannot connect{where} ({err.strerror or err})") from None


# Local workers past a few per CPU only share the cores and each holds ~0.2-0.4 GB: a typo such
# as --workers 100000 started processes without end (review 2026-12-25).
LOCAL_WORKERS_PER_CPU = 4


def max_local_workers() -> int:
    """The most local worker processes ``submit --workers`` starts: LOCAL_WORKERS_PER_CPU per CPU."""
    return LOCAL_WORKERS_PER_CPU * (os.cpu_count() or 1)


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A distributed Client on a new LocalCluster (single-threaded workers, BLAS threads = 1) or
    on an existing scheduler."""
    from distributed import Client, LocalCluster

    from ..schedule import BLAS_ENV

    logging.getLogger("tornado.application").addFilter(SYNC_CANCEL_RACE)  # either client runs sync()
    if scheduler:
        try:
            if Path(scheduler).is_file() or scheduler.endswith(".json"):
                client = Client(scheduler_file=scheduler, timeout=30)
            else:
                client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError, ValueError, AssertionError) as err:  # distributed asserts on odd files
            raise UserError(f"--scheduler {scheduler}: cannot connect to the Dask scheduler: {err}") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise UserError(f"--workers {n}: need at least 1")
    os.environ.update(BLAS_ENV)  # inherited by the worker processes
    # Ctrl-C reaches the whole process group: the workers ignore SIGINT (pipeline.worker_setup),
    # so only this client handles it and closes them.
    cluster = client = None
    try:
        # Inside the try: a Ctrl-C while the cluster starts closes the part that started (left to
        # distributed's atexit hook, it printed a traceback; review 2026-12-16).
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",  # any free port
                               silence_logs=logging.ERROR, env=dict(BLAS_ENV), preload=["pipeline.worker_setup"])
        client = Client(cluster)
        yield client
    except KeyboardInterrupt:
        # Closing mid-run breaks the workers' transfers, which they log as errors: quiet them first.
        if client is not None:
            with contextlib.suppress(Exception):
                client.run(_quiet_logs, on_error="ignore")
        _quiet_logs()
        raise
    finally:
        for closable in (client, cluster):
            if closable is not None:
                with contextlib.suppress(Exception):
                    closable.close()


class _SyncCancelRace(logging.Filter):
    """Drops the one traceback distributed's ``utils.sync`` logs (through tornado) when Ctrl-C lands
    before its coroutine has started: its cancel callback then reads the unassigned ``future``
    and raises NameError (upstream race; seen once in CI, 2026-12-23). Every other record passes."""

    def filter(self, record: logging.LogRecord) -> bool:
        error = record.exc_info[1] if record.exc_info else None
        if not isinstance(error, NameError) or "'future'" not in str(error):
            return True
        tb = error.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        return not (tb is not None and tb.tb_frame.f_code.co_filename.endswith(os.path.join("distributed", "utils.py")))


SYNC_CANCEL_RACE = _SyncCancelRace()


def _quiet_logs() -> None:
    """Only critical messages from distributed (teardown after Ctrl-C or a lost scheduler); its
    own loggers too, which distributed's logging config gives levels of their own (the client's
    reconnect traceback came through the parent's CRITICAL)."""
    for name in ["distributed", *(n for n in logging.root.manager.loggerDict if n.startswith("distributed."))]:
        logging.getLogger(name).setLevel(logging.CRITICAL)


def check_store(study_path: str, store: str):
    """Validate the study and, if the store exists, that it is this study's (nothing is written)."""
    from ..cli import existing_ancestor
    from ..store import is_store, open_store
    from ..study import load_study

    study = load_study(study_path)
    path = Path(store)
    if path.exists():
        if not is_store(path):
            raise UserError(f"--store {store} exists and is not a study store")
        open_store(path, study)
    else:  # allocate_store creates the parents
        ancestor = existing_ancestor(path.absolute().parent)
        if not ancestor.is_dir():
            raise UserError(f"--store {store}: cannot create it ({ancestor} is not a directory)")
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise UserError(f"--store {store}: directory {ancestor} is not writable")
    return study


def allocate_store(study, store: str):
    """Allocate the store unless it exists (then it is resumed); returns its
    :class:`~pipeline.store.StoreRef`. The identity check of :func:`check_store` is repeated
    here: another submit may have created the store since."""
    from ..store import create_store, is_store

    path = Path(store)
    if path.exists():
        if not is_store(path):
            raise UserError(f"--store {store} exists and is not a study store")
        ref = _checked_ref(path, study)
        log(f"resuming store {store}")
        return ref
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        created = create_store(path, study)
    except OSError as err:  # e.g. a full disk or a file-size limit: say which store (it said only the errno)
        raise UserError(f"--store {store}: cannot allocate it ({err.strerror or err})") from None
    if not created:
        log(f"resuming store {store} (allocated by another submit meanwhile)")
        return _checked_ref(path, study)
    log(f"allocated store {store} for study {study.name!r} ({len(study.designs)} design{'s' if len(study.designs) != 1 else ''} x "
        f"{len(study.wind_speed)} wind speed{'s' if len(study.wind_speed) != 1 else ''} x {study.n_sea_states} sea "
        f"state{'s' if study.n_sea_states != 1 else ''})")
    return _checked_ref(path, study)


def _checked_ref(path: Path, study):
    """The reference to the allocation at ``path``, checked to be ``study``'s store of this code:
    the reference is read first and confirmed after the check (StoreReplacedError), so the store
    checked is the store written (found in review: read after the check, a store of another study
    allocated in between would have been written)."""
    from ..store import open_store, store_ref

    ref = store_ref(path)
    open_store(path, study)
    ref.check()
    return ref


def check_store_location(store: str) -> None:
    """Check that a new store can be made at ``store``: create and remove a probe directory in
    its nearest existing parent (permission bits alone miss read-only or virtual file systems,
    e.g. /proc, and root's rights)."""
    import tempfile

    from ..cli import check_directory, existing_ancestor

    where = existing_ancestor(Path(store).parent)
    if where.is_dir():
        try:
            os.rmdir(tempfile.mkdtemp(dir=where, prefix=f".{Path(store).name}.probe-"))
        except OSError as err:
            raise UserError(f"--store {store}: cannot create it in {where} ({err.strerror or err})") from None
    check_directory("--store", store)  # the other reasons: an ancestor that is a file


def check_store_writable(store: str) -> None:
    """Check that an existing store can be written (pipeline.cli's probe file) before a cluster
    starts: a read-only or immutable store failed at its first write, after the cluster had
    started (pipeline review 2026-12-25)."""
    from ..cli import _cannot_write_in

    why = _cannot_write_in(Path(store))
    if why:
        raise UserError(f"--store {store}: cannot write into it: the directory {why}; resuming it needs write access")


def check_arguments(args) -> None:
    """Everything that can be checked on the client before a store is allocated or a worker
    started: --workers, the hydrodynamics cache directory, the scheduler's reachability."""
    from ..cli import check_directory

    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers {args.workers}: need at least 1")
    if args.workers is not None and args.workers > max_local_workers():
        raise UserError(f"--workers {args.workers}: at most {max_local_workers()} local worker processes on this machine "
                        f"({LOCAL_WORKERS_PER_CPU} per CPU; each holds a few hundred MB); use --scheduler for a cluster")
    if not Path(args.store).exists():
        check_store_location(args.store)
    if args.hydro_cache is not None:
        check_directory("--hydro-cache", args.hydro_cache)
    elif not args.scheduler:  # local workers inherit this process's default; remote ones have their own
        from ..hydro_cache import DEFAULT_CACHE_DIR

        check_directory("--hydro-cache (default)", DEFAULT_CACHE_DIR)
    if args.scheduler:
        check_scheduler(args.scheduler)


def _finished(study, store: str) -> bool:
    """Whether an existing store of ``study`` has nothing left: no pending or failed case,
    onshore case, indicator or time-domain run, and every aggregate done (aggregates are recomputed otherwise)."""
    from .. import cube
    from ..schedule import plan
    from ..store import read_arrays

    if not Path(store).exists():
        return False
    p = plan(study, store)
    if p.wind_tasks or p.onshore_tasks or p.indicator_tasks or p.time_domain_tasks:
        return False
    a = read_arrays(store, ["aggregate_status", "onshore_aggregate_status"])
    if study.has_time_domain:
        td = read_arrays(store, ["td_aggregate_status"])["td_aggregate_status"][study.time_domain_designs]
        if not np.all(td == cube.DONE):
            return False
    return bool(np.all(a["aggregate_status"] == cube.DONE) and np.all(a["onshore_aggregate_status"] == cube.DONE))


WORKER_WAIT_NOTE_S = 60.0  # [s] how often a submit on a cluster without workers says it is waiting


def wait_for_workers(client, interval: float = WORKER_WAIT_NOTE_S) -> int:
    """Block until the scheduler has a worker, saying so every ``interval`` seconds (a cluster
    whose worker jobs are still queued left submit silent; pipeline review 2026-12-25); returns
    the number of workers."""
    from ..schedule import worker_count

    waited = 0.0
    while not (n := worker_count(client)):
        log(f"waiting for Dask workers to join {client.scheduler.address} (none yet"
            + (f", {waited:.0f} s so far" if waited else "") + "; e.g. worker jobs still queued)")
        with contextlib.suppress(TimeoutError):
            client.wait_for_workers(1, timeout=interval)
        waited += interval
    return n


def run(args) -> int:
    from ..schedule import RunInterrupted, run_study
    from ..store import StoreReplacedError, check_worker_code, damaged_store_errors, submit_lock

    from ..cli import check_not_empty

    check_not_empty("--store", args.store)  # before abspath makes '' the working directory
    if args.hydro_cache is not None:
        check_not_empty("--hydro-cache", args.hydro_cache)
    # Workers resolve paths in their own working directory (a remote worker's is not ours).
    args.store = os.path.abspath(os.path.expanduser(args.store))  # absolute and normalised (no "..")
    if args.hydro_cache is not None:
        args.hydro_cache = os.path.abspath(os.path.expanduser(args.hydro_cache))
    study = check_store(args.study, args.store)
    check_arguments(args)
    with damaged_store_errors(args.store):  # the status chunks are read here first (plan reads the same)
        finished = _finished(study, args.store)
    if finished:  # a resubmit of a finished store needs no cluster (10-20 s to start)
        log(f"store {args.store} is finished (every case, indicator and aggregate done): nothing to compute")
        return 0
    existing = Path(args.store).exists()
    with contextlib.ExitStack() as held:  # the submit lock, released once the cluster is closed
        if existing:
            check_store_writable(args.store)
            held.enter_context(submit_lock(args.store))  # before a cluster starts: a second submit is refused at once
        t0 = time.perf_counter()
        with dask_client(args.workers, args.scheduler) as client:
            try:
                n = wait_for_workers(client)
                check_worker_code(client, args.store)  # before the store is allocated: a broken worker writes nothing
                store = allocate_store(study, args.store)
                if not existing:  # a new store: its directory exists now
                    held.enter_context(submit_lock(args.store))
                log(f"dask: {client.scheduler.address} with {n} workers")
                summary = run_study(client, study, store, cache_dir=args.hydro_cache, progress=not args.no_progress,
                                    log=log)
            except StoreReplacedError as err:
                raise UserError(f"stopped: {err}") from None
            except RunInterrupted as err:
                _quiet_logs()  # the client's reconnect attempts as it closes: tracebacks of a scheduler that is gone
                log(f"stopped: {err}; the results already written are kept and the rest stays pending: submit again "
                    "to resume")
                return 1
    log(f"finished in {time.perf_counter() - t0:.1f} s: computed {summary.cases_computed} cases "
        f"({summary.cases_done} done, {summary.cases_failed} failed), {summary.hydro_solved} hydrodynamic solves, "
        f"{summary.designs_failed} design{'s' if summary.designs_failed != 1 else ''} failed, "
        f"{summary.onshore_failed} onshore case{'s' if summary.onshore_failed != 1 else ''} failed"
        + (f", {summary.time_domain_computed} time-domain runs ({summary.time_domain_done} done, "
           f"{summary.time_domain_failed} failed)" if summary.time_domain_computed else "")
        + f"; task compute {summary.task_compute_s:.1f} s")
    if summary.task_errors:
        log(f"{len(summary.task_errors)} tasks raised an unexpected error (their regions are stored as failed, "
            f"`status` lists them; submit again to retry): " + "; ".join(summary.task_errors[:3])
            + (" ..." if len(summary.task_errors) > 3 else ""))
        return 1
    return 0
