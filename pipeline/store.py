"""The study's Zarr store (zarr v3 format): allocation, identity check, region writes, status.

The store is allocated once by :func:`create_store` with every variable's metadata (written into
a temporary directory beside PATH and renamed into place, so a killed allocation leaves no half
store); the data variables are not written then (unwritten chunks read as their fill value: NaN,
0 = pending, ""). Workers write their own chunk-aligned regions with :func:`write_region` through
the zarr API (each chunk file is replaced atomically by zarr's LocalStore), never the metadata;
the store opens with plain ``xarray.open_zarr(PATH)``.

Identity: the store's attributes hold the study's canonical JSON and its SHA-256
(``study_digest``) and the digest of the model code that computed it (``model_digest``);
:func:`open_store` with a study (submit, resume) refuses a store of another study or of other
model code, so one store never mixes results of two model versions. Each allocation also gets a
random ``store_id``: a submit addresses the store as a :class:`StoreRef` (path + id), and every
write through one checks the id first, so a submit left running after its store was deleted and
allocated again (same study, same code) stops instead of writing into the new store.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import shutil
import sys
import tempfile
import time
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path

import dask.array as da
import numpy as np
import xarray as xr
import zarr

from . import cube
from .cli import UserError
from .study import Study, study_from_json


# What computes a store's numbers: the physics package, the pipeline modules that turn model
# results into stored arrays and aggregates, and the numerical libraries underneath.
DIGESTED_PIPELINE_MODULES = ("schedule.py", "aggregate.py", "cube.py", "study.py", "hydro_cache.py")
DIGESTED_LIBRARIES = ("numpy", "scipy", "capytaine", "moorpy", "control", "rainflow")


@functools.lru_cache(maxsize=1)
def model_digest() -> str:
    """SHA-256 over the model package's source and data files (``model/**`` .py/.csv/.txt/.json,
    sorted relative paths, line endings normalised), the pipeline modules that compute and store
    results (:data:`DIGESTED_PIPELINE_MODULES`), the Python minor version and the versions of
    :data:`DIGESTED_LIBRARIES`: a store's results are only comparable with results of the same
    code. Computed once per process (at the import of :mod:`pipeline.schedule`, i.e. when a
    worker first loads the code), so a worker that imported the code before the checkout changed
    reports the code it runs, not the files now on disk."""
    import hashlib
    from importlib import metadata

    import model

    h = hashlib.sha256()
    h.update(f"python {sys.version_info[0]}.{sys.version_info[1]}\0".encode())
    root = Path(model.__file__).resolve().parent
    here = Path(__file__).resolve().parent
    files = [(f"model/{q.relative_to(root).as_posix()}", q) for q in root.rglob("*")
             if q.is_file() and q.suffix in (".py", ".csv", ".txt", ".json") and "__pycache__" not in q.parts]
    files += [(f"pipeline/{name}", here / name) for name in DIGESTED_PIPELINE_MODULES]
    for name, path in sorted(files):
        h.update(name.encode() + b"\0" + path.read_bytes().replace(b"\r\n", b"\n") + b"\0")
    for lib in DIGESTED_LIBRARIES:
        try:
            version = metadata.version(lib)
        except metadata.PackageNotFoundError:
            version = "absent"
        h.update(f"{lib}=={version}\0".encode())
    return h.hexdigest()


def code_versions() -> dict[str, str]:
    """The versions behind :func:`model_digest`, readable: this project's, Python's and those of
    :data:`DIGESTED_LIBRARIES` (a store records them, so a store refused as "other model code"
    says what wrote it; user review 2026-12-25)."""
    from importlib import metadata

    def version(name: str) -> str:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return "absent"

    return {"fowt-hullshape": version("fowt-hullshape"), "python": ".".join(map(str, sys.version_info[:3])),
            **{lib: version(lib) for lib in DIGESTED_LIBRARIES}}


def _version_differences(stored) -> str:
    """'; written with numpy 2.4.5 (here 2.4.6)', or '; the same versions: the model's source
    differs', from a store's ``code_versions`` attribute ("" without one)."""
    try:
        then = dict(json.loads(stored)) if stored else {}
    except (TypeError, ValueError):
        return ""
    if not then:
        return ""
    now = code_versions()
    changed = [f"{k} {then.get(k, 'absent')} (here {v})" for k, v in now.items() if then.get(k) != v]
    return "; written with " + ", ".join(changed) if changed else "; the same versions: the model's source differs"


def template(study: Study) -> xr.Dataset:
    """The empty cube of ``study`` (lazy dask arrays of fill values, chunks aligned with tasks)."""
    coords = {name: xr.Variable(dims, values, attrs) for name, (dims, values, attrs) in cube.coordinates(study).items()}
    sizes = {name: coords[name].size for name in (cube.D, cube.W, cube.S, cube.O, cube.F, cube.TP, cube.WF, cube.Z, cube.MODE,
                                                  cube.SEED) if name in coords}
    data = {}
    for name, spec in cube.variables(study).items():
        dims = spec["dims"]
        shape = tuple(sizes[d] for d in dims)
        chunks = cube.chunks_of(dims, sizes, spec["chunk_one"])
        fill = cube.fill_value(spec["dtype"])
        if spec["dtype"] == "str":  # written eagerly (object dtype cannot be lazy); "" chunks are skipped
            values = np.full(shape, "", dtype=object)
        else:
            values = da.full(shape, fill, dtype=spec["dtype"], chunks=chunks)
        var = xr.Variable(dims, values, spec["attrs"])
        var.encoding = {"chunks": chunks}
        if spec["dtype"] != "str":
            var.encoding["fill_value"] = fill
        data[name] = var
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = {
        "title": f"fowt-hullshape study {study.name!r}",
        "study_name": study.name,
        "study_description": study.description,
        "study_digest": study.digest(),
        "study_json": json.dumps(study.to_dict(), sort_keys=True),
        "cube_format": cube.CUBE_FORMAT,
        "model_digest": model_digest(),
        "code_versions": json.dumps(code_versions()),  # in its order: this project, Python, the libraries
        "status_flags": "0 pending, 1 done, 2 failed (case_status, design_status, onshore_status, indicator_status, td_status)",
        "weighted_std": "sqrt(sum_cases probability * std^2): the lifetime RMS of the fluctuation about each case's mean",
        "lifetime_del": "model.fatigue.lifetime_del(del_tower_base, probability, wohler_exponent=4)",
        "normalisation": "ratios to the onshore DTU 10 MW (model.system.onshore_design_model) under the same winds, no waves",
    }
    return ds


STALE_ALLOCATION_AGE = 600.0  # [s] an allocation takes about a second; older ones were killed


class StoreReplacedError(Exception):
    """The store at a :class:`StoreRef`'s path is not the allocation the reference was made for
    (deleted, or deleted and allocated again). Not a RuntimeError: the tasks store the model's
    RuntimeErrors as failed results, and this one must stop the submit instead."""


@dataclass(frozen=True)
class StoreRef:
    """One allocation of a store: its ``path`` and the ``store_id`` attribute it was created with
    (None for a store made before ids existed: its deletion, or a replacement by a store with an
    id, is still caught, a replacement by another store without one is not). ``str()`` and ``os.fspath()`` give
    the path, so a reference goes wherever a path does; :func:`write_region` and
    :func:`require_store_code` check the id."""

    path: str
    store_id: str | None

    def __str__(self) -> str:
        return self.path

    def __fspath__(self) -> str:
        return self.path

    def check(self) -> None:
        """Raise :class:`StoreReplacedError` if the store at ``path`` is gone or another allocation."""
        try:
            found = zarr.open_group(self.path, mode="r", use_consolidated=False).attrs.get("store_id")
        except FileNotFoundError:
            raise StoreReplacedError(f"the store {self.path} was deleted while this submit ran") from None
        if found != self.store_id:
            raise StoreReplacedError(f"the store {self.path} was replaced while this submit ran (store id {found}, "
                                     f"this submit's {self.store_id}): its results are not written there")


def store_ref(path: str | os.PathLike) -> StoreRef:
    """The reference to the allocation now at ``path`` (read its ``store_id``)."""
    if isinstance(path, StoreRef):
        return path
    key = os.fspath(path)
    return StoreRef(key, zarr.open_group(key, mode="r", use_consolidated=False).attrs.get("store_id"))


def _remove_stale_allocations(path: Path, own: Path) -> None:
    """Remove temporary allocations of ``path`` left by a submit killed mid-allocation (SIGKILL
    skips the clean-up). Ages are taken against the mtime of ``own`` (this call's fresh
    allocation), i.e. on the file server's clock, not this host's; recent ones may be a
    concurrent submit's and are left alone. A stale one is first renamed out of the way, so a
    late owner's rename into ``path`` cannot race the deletion."""
    now = own.stat().st_mtime
    for stale in path.parent.glob(f".{path.name}.allocating-*"):
        try:
            if stale == own or now - stale.stat().st_mtime <= STALE_ALLOCATION_AGE:
                continue
            trash = stale.with_name(f"{stale.name}.removing")
            os.rename(stale, trash)
        except OSError:
            continue  # gone meanwhile, or renamed by its owner
        shutil.rmtree(trash, ignore_errors=True)


def create_store(path: str | os.PathLike, study: Study) -> bool:
    """Allocate the store of ``study`` at ``path``; returns True if this call created it.

    The store is built in a temporary directory beside ``path`` (removed if the allocation fails
    or is interrupted) and renamed into place. If another submit created ``path`` in the meantime
    the rename fails; the temporary directory is removed and the existing store is checked with
    :func:`open_store` (so it must be this study's, of this model code) and False returned."""
    path = Path(path)
    # a unique directory (pids repeat across hosts or containers sharing the file system)
    tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.allocating-"))
    _remove_stale_allocations(path, tmp)
    try:
        ds = template(study)
        ds.attrs["store_id"] = uuid.uuid4().hex  # this allocation (StoreRef); not part of the results
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Consolidated metadata is currently not part")
            ds.to_zarr(tmp, mode="w", compute=False, zarr_format=3, consolidated=True)
        os.rename(tmp, path)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        if not path.exists():
            raise
        open_store(path, study)  # lost the race to another allocation: it must be this study's store
        return False
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return True


SUBMIT_LOCK = ".submit-lock"  # inside the store directory: zarr lists only its arrays and groups


def _node_type(path: Path) -> str:
    """The ``node_type`` of a zarr v3 node's metadata ("group", "array"; "" if unreadable)."""
    try:
        return str(json.loads((path / "zarr.json").read_text()).get("node_type", ""))
    except (OSError, ValueError, AttributeError):
        return ""


def _is_study_group(path: Path) -> bool:
    """Whether ``path`` holds a zarr v3 group with a study's ``study_digest`` attribute."""
    try:
        meta = json.loads((path / "zarr.json").read_text())
        return meta.get("node_type") == "group" and "study_digest" in meta.get("attributes", {})
    except (OSError, ValueError, AttributeError):
        return False


@contextlib.contextmanager
def submit_lock(path: str | os.PathLike):
    """Hold the store's submit lock while a submit computes into it: a second submit of the same
    store is refused, naming the holder (pipeline review 2026-12-25: both ran, and every
    unfinished task was computed twice, panel solves included). An exclusive ``flock`` on
    ``STORE/.submit-lock``, which the kernel releases when the holder exits however it exits
    (kill -9 included), so no lock is ever left stale; the file keeps the last holder's host, pid
    and start time for the message (review of the first version, an O_EXCL file: a lock whose
    write failed stayed forever, and two submits taking over a stale one could both hold it). On
    NFS, Linux maps flock to byte-range locks, so submits on different hosts exclude each other
    too. Without fcntl (Windows) there is no lock."""
    import socket

    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on the Linux machines this runs on
        yield
        return
    lock = Path(path) / SUBMIT_LOCK
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _lock_holder(lock)
            who = (f"host {holder.get('host', '?')}, pid {holder.get('pid', '?')}, since {holder.get('since', '?')}"
                   if holder else "its holder not recorded yet")
            raise UserError(f"--store {path} is being computed by another submit ({who}); wait for it to finish "
                            "or stop it, then submit again") from None
        me = {"host": socket.gethostname(), "pid": os.getpid(), "since": time.strftime("%Y-%m-%d %H:%M:%S %Z")}
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(me).encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the flock


def _lock_holder(lock: Path) -> dict:
    try:
        holder = json.loads(lock.read_text())
    except (OSError, ValueError):
        return {}
    return holder if isinstance(holder, dict) else {}


def is_store(path: str | os.PathLike) -> bool:
    return (Path(path) / "zarr.json").is_file()


def store_study(path: str | os.PathLike) -> Study:
    """The study a store was made from."""
    g = zarr.open_group(str(path), mode="r")
    return study_from_json(g.attrs["study_json"], f"{path} (study_json)")


def _differences(path, study: Study, shown: int = 4) -> str:
    """', differing: FIELD (store X, this study Y), ...' between the store's study and ``study``,
    by the TOML fields that enter the digest; empty if the stored study cannot be read."""
    try:
        stored = json.loads(store_study(path).canonical_json())
    except Exception:  # noqa: BLE001 - only an aid to the message; the refusal stands without it
        return ""
    given = json.loads(study.canonical_json())

    def leaves(d, prefix=""):
        for key, value in d.items():
            if isinstance(value, dict):
                yield from leaves(value, f"{prefix}{key}.")
            else:
                yield f"{prefix}{key}", value

    a, b = dict(leaves(stored)), dict(leaves(given))
    fields = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    if not fields:
        return ""
    text = ", ".join(f"{k} (store {a.get(k, 'default')!r}, this study {b.get(k, 'default')!r})" for k in fields[:shown])
    return f"; differing: {text}" + (f" and {len(fields) - shown} more" if len(fields) > shown else "")


def open_store(path: str | os.PathLike, study: Study | None = None) -> Study:
    """Check that ``path`` is a study store (of ``study`` if given); returns the stored study."""
    if not str(path).strip():  # Path("") is the working directory
        raise UserError("the store path is empty; give a study store's directory")
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path} does not exist")
    if not is_store(path):
        raise UserError(f"{path} is not a study store (no zarr.json)")
    try:
        g = zarr.open_group(str(path), mode="r")
        digest = g.attrs["study_digest"]
        fmt = g.attrs["cube_format"]
    except KeyError as err:
        raise UserError(f"{path} is not a study store made by `python -m pipeline submit` (no {err} attribute)") from None
    except (ValueError, OSError) as err:
        if _node_type(path) == "array":
            # e.g. STORE/std: zarr's own message ("An array already exists ... at path .") says nothing to a user
            if _is_study_group(path.parent):
                raise UserError(f"{path} is one array of a store, not a study store: give the store's directory "
                                f"({path.parent})") from None
            # a zarr array on its own: its directory is no store either (CLI review 2026-12-25)
            raise UserError(f"{path} is a zarr array, not a study store made by `python -m pipeline submit`") from None
        raise UserError(f"{path} is not a study store made by `python -m pipeline submit` ({err})") from None
    if fmt != cube.CUBE_FORMAT:
        age = "an older" if isinstance(fmt, int) and fmt < cube.CUBE_FORMAT else "another"
        raise UserError(f"{path} was written by {age} version of the pipeline (cube format {fmt}; this one reads and "
                        f"writes {cube.CUBE_FORMAT}): submit its study into a new --store to compute it with this code")
    if study is not None and digest != study.digest():
        raise UserError(f"{path} was made from a different study definition (digest {digest[:12]}, this study "
                        f"{study.digest()[:12]}, stored name {g.attrs.get('study_name')!r}{_differences(path, study)}); "
                        "use another --store")
    if study is not None and g.attrs.get("model_digest") != model_digest():
        raise UserError(f"{path} was computed with other model code (model digest "
                        f"{str(g.attrs.get('model_digest'))[:12]}, this code {model_digest()[:12]}"
                        f"{_version_differences(g.attrs.get('code_versions'))}): resuming would mix "
                        "its results with new ones; use another --store")
    stored = store_study(path)
    on_disk = zarr.open_group(str(path), mode="r", use_consolidated=False)  # not as consolidated
    missing, unreadable = [], []
    for name in sorted(set(cube.variables(stored)) | set(cube.coordinates(stored))):
        try:
            node = on_disk[name]  # reads the array's own metadata (zarr.json)
        except KeyError:  # e.g. a directory deleted by hand: every later read or resume would fail on it
            if not (path / name / "zarr.json").exists():
                missing.append(name)
            else:  # there but incomplete
                unreadable.append(f"{name}: incomplete metadata")
            continue
        except (ValueError, OSError, TypeError) as err:  # metadata that is not JSON or not an array's
            unreadable.append(f"{name}: {type(err).__name__}")
            continue
        if not isinstance(node, zarr.Array):
            unreadable.append(f"{name}: not an array")
    for what, names in (("missing", missing), ("unreadable", unreadable)):
        if names:
            verb = "is" if len(names) == 1 else "are"
            raise UserError(f"{path} is damaged: {len(names)} of its arrays {verb} {what} ({', '.join(names[:5])}"
                            f"{' ...' if len(names) > 5 else ''}); it cannot be read or resumed, submit into a new --store")
    return stored


@contextlib.contextmanager
def damaged_store_errors(path: str | os.PathLike):
    """Report a failure to read or decode a store's chunks (a truncated or overwritten chunk
    file) as one line naming the store, for the reading commands (status, query, report) and
    submit's reads of the status flags."""
    from .cli import USER_ERRORS

    try:
        yield
    except (*USER_ERRORS, PermissionError):
        raise  # the user's input, or a store the user may not read: not damage
    except (ValueError, RuntimeError, OSError) as err:
        raise UserError(f"{path} is damaged: a chunk cannot be read ({type(err).__name__}: {err}); "
                        "submit into a new --store") from None


def check_worker_code(client, path: str | os.PathLike) -> None:
    """Refuse to run if a Dask worker's model code differs from the store's (this process's code
    for a store not allocated yet, which it will record): the identity check of
    :func:`open_store` runs in the client, while remote or long-lived workers (``--scheduler``)
    run the code they imported, whose results would be labelled with the client's digest. A
    worker that cannot import the project at all is named in one line (pipeline review
    2026-12-25: a traceback, after the store was allocated)."""
    allocated = Path(path).exists()
    expected = zarr.open_group(str(path), mode="r").attrs.get("model_digest") if allocated else model_digest()
    digests = client.run(model_digest, on_error="return")
    broken = sorted(worker for worker, digest in digests.items() if isinstance(digest, BaseException))
    if broken:
        err = digests[broken[0]]
        raise UserError(f"{len(broken)} of {len(digests)} Dask workers cannot run this project's code (e.g. {broken[0]}: "
                        f"{type(err).__name__}: {err}); install the project on every worker "
                        "(environments/cluster/README.md) and restart them")
    other = sorted(worker for worker, digest in digests.items() if digest != expected)
    if other:
        than = f"the store {path}" if allocated else "this submit"
        raise UserError(f"{len(other)} of {len(digests)} Dask workers run other model code than {than} (model digest "
                        f"{str(expected)[:12]}; e.g. {other[0]}: {digests[other[0]][:12]}); restart them from this checkout")


def require_store_code(path: str | os.PathLike) -> None:
    """Raise if this process's model code (:func:`model_digest`) is not the code of the store at
    ``path``: every task calls it before it writes, so a worker that joined after
    :func:`check_worker_code` ran, or runs a stale import, cannot write into the store (its task
    fails and the region is stored as failed with this message). Read every time (a few ms): a
    store path can be re-created by another submit with other code. A :class:`StoreRef` is also
    checked to be the same allocation (:class:`StoreReplacedError`)."""
    key = os.fspath(path)
    if isinstance(path, StoreRef):
        path.check()
    expected = zarr.open_group(key, mode="r", use_consolidated=False).attrs.get("model_digest")
    if expected != model_digest():
        raise RuntimeError(f"this worker runs other model code (digest {model_digest()[:12]}) than the store {key} "
                           f"({str(expected)[:12]}): restart the worker from the client's checkout")


def write_region(path: str | os.PathLike, values: dict[str, tuple[tuple, object]]) -> None:
    """Write ``{name: (index, array)}`` into the store (index: a tuple of ints/slices); to a
    :class:`StoreRef` only if the store at its path is still that allocation, checked just
    before the writes (a replacement within the milliseconds of the writes themselves is not
    caught: the arrays are addressed by path)."""
    if isinstance(path, StoreRef):
        path.check()
    g = zarr.open_group(str(path), mode="r+", use_consolidated=False)
    for name, (index, value) in values.items():
        arr = g[name]
        if arr.dtype.kind in "OTU" or str(arr.dtype).startswith("<U") or "str" in str(arr.dtype).lower():
            value = np.asarray(value, dtype=object)
        arr[index] = value


def read_arrays(path: str | os.PathLike, names: list[str], index: tuple | None = None) -> dict[str, np.ndarray]:
    """Read variables (optionally a region) with zarr, without xarray."""
    g = zarr.open_group(str(path), mode="r", use_consolidated=False)
    return {n: np.asarray(g[n][index] if index is not None else g[n][...]) for n in names}


def open_dataset(path: str | os.PathLike) -> xr.Dataset:
    """``xarray.open_zarr`` of a study store (lazy)."""
    return xr.open_zarr(str(path))
