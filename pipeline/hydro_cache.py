"""On-disk cache of :func:`model.hydrodynamics.solve_hydrodynamics` results (netCDF3 files).

Key: SHA-256 of the hull geometry (d, h_hp, draft, r, r_hp, freeboard), the mass properties that
enter the drift RAO, water depth, frequency grid, mesh size, reference frequency, rho, g, the
drift damping ratio, the dataset format version, the Capytaine version, the solver's numerical
settings (``model.hydrodynamics.NUMERICS``) and the code of ``model.hydrodynamics`` itself
(:func:`solver_source_digest`: a code change re-solves, a comment or docstring edit does not).
The key also holds the code of this module (:func:`cache_source_digest`), which reads and writes
the entries. Entries are written atomically (temporary file + rename) together with a ``.sha256``
digest of the file bytes; an entry whose digest, key or content does not check out is recomputed
and overwritten, never used. A process that finds no valid entry takes an exclusive lock on the
entry (``fcntl.flock`` on ``<entry>.lock``) before solving, and looks again once it holds it, so
two processes that want the same design (two Dask workers, two CLI runs) solve it once; the
lock files stay (empty; removing them would race a waiting process). A solve whose result
holds non-finite values raises :class:`model.validation.NonFiniteResultError` and is not cached. A cache that
cannot be written (read-only, disk full) warns (:class:`CacheWriteWarning`) and returns the
solve's result uncached; temporary files a killed writer left are removed by the next write
once they are an hour old.

netCDF3 (scipy backend, no extra dependency) has no complex type: complex variables are stored
as real arrays with a leading ``complex`` = (re, im) dimension (as Capytaine's
``separate_complex_values``) and merged back on reading; variable attributes are kept.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import hashlib
import json
import math
import os
import tempfile
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from model.hull import PlatformDesign, geometry_of
from model.hydrodynamics import (
    DEFAULT_MESH_SIZE, DRIFT_DAMPING_RATIO, FORMAT_VERSION, MESH_SCHEME, NUMERICS, REFERENCE_OMEGA, SITE_WATER_DEPTH,
    check_frequencies, check_water_depth, default_frequency_grid, solve_hydrodynamics,
)
from model.parameters import GRAVITY, WATER_DENSITY
from model.validation import NonFiniteResultError

# an empty $FOWT_HYDRO_CACHE is unset (Path("") would be the working directory); "~" is expanded
# and a relative path made absolute at import (a later chdir does not move it; a worker started in
# another directory resolves a relative $FOWT_HYDRO_CACHE there: give workers an absolute one)
DEFAULT_CACHE_DIR = Path(os.environ.get("FOWT_HYDRO_CACHE") or Path.home() / ".cache" / "fowt-hullshape" / "hydro"
                         ).expanduser().absolute()

NOT_SOLVER_MODULES = ("references.py",)  # analytic references for the tests; a solve never runs them


def solver_modules(package_dir: str | os.PathLike | None = None) -> tuple[str, ...]:
    """The modules of ``model/hydrodynamics`` whose code enters the key: every one but
    :data:`NOT_SOLVER_MODULES`, so a module added to the package is in the key unless it is
    listed there (a hand-kept list of what is in would silently leave a new module out)."""
    import model.hydrodynamics

    root = Path(package_dir) if package_dir is not None else Path(model.hydrodynamics.__file__).resolve().parent
    return tuple(sorted(p.name for p in root.glob("*.py") if p.name not in NOT_SOLVER_MODULES))


def _without_docstrings(tree: ast.AST) -> ast.AST:
    """``tree`` with the docstrings of its module, classes and functions removed (in place)."""
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and body
                and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return tree


def _source_digest(paths) -> str:
    """SHA-256 of the modules' syntax trees without docstrings (:func:`solver_source_digest`)."""
    h = hashlib.sha256()
    for path in sorted(Path(p) for p in paths):
        tree = _without_docstrings(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
        h.update(path.name.encode() + b"\0" + ast.dump(tree).encode() + b"\0")
    return h.hexdigest()


# The parts of this module that say what an entry's bytes mean: the file format, the complex
# split and merge, the read-back and its checks. Only they enter the key (cache_source_digest):
# the lock, the listing, pruning or a message can change without making every entry a miss
# (diff review 2026-12-25: the whole module's code was hashed).
ENTRY_FORMAT_CODE = ("NETCDF_FORMAT", "_split_complex", "_merge_complex", "read_dataset", "load_entry",
                     "non_finite_variables", "REQUIRED_VARIABLES", "REQUIRED_ATTRIBUTES")
NETCDF_FORMAT = {"engine": "scipy", "format": "NETCDF3_64BIT"}  # netCDF3: no extra dependency


@functools.lru_cache(maxsize=8)
def solver_source_digest(package_dir: str | os.PathLike | None = None) -> str:
    """SHA-256 of the code of the hydrodynamics solve (:func:`solver_modules` of
    ``model/hydrodynamics`` by default): each module's syntax tree without docstrings
    (``ast.dump``, no line numbers), so a change to the meshing or the solve gives new cache keys
    while comments, docstrings and layout do not. The dump's format belongs to the Python minor
    version: another interpreter re-solves once. Computed at this module's import (the code a
    worker loads then), not when the files on disk change later."""
    import model.hydrodynamics

    root = Path(package_dir) if package_dir is not None else Path(model.hydrodynamics.__file__).resolve().parent
    return _source_digest(root / name for name in solver_modules(root))


@functools.lru_cache(maxsize=4)
def cache_source_digest(module_file: str | os.PathLike | None = None) -> str:
    """SHA-256 of the code of this module that gives an entry its meaning
    (:data:`ENTRY_FORMAT_CODE`, syntax trees without docstrings): how an entry is written,
    split, merged and checked (review 2026-12-25: flipping the sign of the imaginary part in
    :func:`_merge_complex` served the old entries as hits). ``module_file``: another copy of
    this module (tests)."""
    path = Path(__file__).resolve() if module_file is None else Path(module_file)
    tree = _without_docstrings(ast.parse(path.read_text(encoding="utf-8")))
    parts = {}
    for node in tree.body:
        names = ([node.name] if isinstance(node, (ast.FunctionDef, ast.ClassDef)) else
                 [t.id for t in getattr(node, "targets", []) if isinstance(t, ast.Name)]
                 + ([node.target.id] if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) else []))
        for name in names:
            if name in ENTRY_FORMAT_CODE:
                parts[name] = ast.dump(node)
    missing = set(ENTRY_FORMAT_CODE) - set(parts)
    if missing:  # a renamed function would silently leave the key
        raise RuntimeError(f"pipeline.hydro_cache: ENTRY_FORMAT_CODE names {sorted(missing)}, which the module lacks")
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()


solver_source_digest()  # at import: the solver code this process has loaded
cache_source_digest()


class CorruptCacheEntry(Exception):
    """A cache file that cannot be read back or fails its checks."""


class CacheWriteWarning(UserWarning):
    """The cache could not be written; the result was returned uncached."""


_CONFIG_LOCK = threading.Lock()

STALE_TEMPORARY_SECONDS = 3600.0
"""Age after which a writer's temporary file counts as left by a killed process (a temporary
exists only while one entry is written, well under a second)."""


def _split_complex(ds: xr.Dataset) -> xr.Dataset:
    out = ds.copy()
    for name in list(out.data_vars):
        da = out[name]
        if np.iscomplexobj(da.values):
            new = xr.DataArray(np.stack([da.values.real, da.values.imag]), dims=("complex",) + da.dims, attrs=dict(da.attrs))
            new.attrs["complex_split"] = 1
            out[name] = new
    if any("complex" in out[v].dims for v in out.data_vars):
        out = out.assign_coords(complex=["re", "im"])
    return out


def _merge_complex(ds: xr.Dataset) -> xr.Dataset:
    out = ds.copy()
    for name in list(out.data_vars):
        da = out[name]
        if "complex" in da.dims:
            attrs = {k: v for k, v in da.attrs.items() if k != "complex_split"}
            out[name] = xr.DataArray(da.sel(complex="re").values + 1j * da.sel(complex="im").values,
                                     dims=[d for d in da.dims if d != "complex"], attrs=attrs)
    return out.drop_vars("complex") if "complex" in out.coords else out


def _write_atomically(path: Path, write) -> None:
    """``write(tmp)`` a temporary file beside ``path``, then rename it onto ``path``: a reader
    sees the old file or the whole new one, never a part (the temporary is removed on failure)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; a cache shared with other users must be readable
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_dataset(ds: xr.Dataset, path: str | os.PathLike, on_written=None) -> Path:
    """Write ``ds`` to ``path`` as netCDF3 (complex split into re/im), atomically.
    ``on_written(tmp)`` is called with the complete temporary file before it is renamed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)

    def write(tmp):
        import dask

        # xarray asks dask which scheduler runs (for its file locks); inside a Dask task that
        # made the worker open a Client to the scheduler, which fails once the run is
        # interrupted and was stored as the design's failure ("RuntimeError: ConnectionPool is
        # closed", CLI review 2026-12-25). The data is in memory: no scheduler is needed.
        # dask.config.set is process-global: one write at a time, so overlapping threads cannot
        # restore each other's setting out of order (diff review 2026-12-25).
        with _CONFIG_LOCK, dask.config.set(scheduler="synchronous"):
            _split_complex(ds).to_netcdf(tmp, **NETCDF_FORMAT)
        if on_written is not None:
            on_written(Path(tmp))

    _write_atomically(path, write)
    return path


def read_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Read a file written by :func:`write_dataset` (fully loaded, file closed)."""
    # mmap=False: the arrays are read into memory, so closing the file cannot warn about live
    # memory-mapped views.
    with xr.open_dataset(path, engine=NETCDF_FORMAT["engine"], mmap=False) as raw:
        ds = raw.load()
    ds = _merge_complex(ds)
    for name in ("radiating_dof", "influenced_dof", "drift_dof", "drift_term_i", "drift_term_j", "space_coordinate"):
        if name in ds.coords:
            ds = ds.assign_coords({name: [str(v) for v in ds[name].values]})
    return ds


def code_identity() -> str:
    """The code-dependent part of every key (format version, Capytaine version, numerical
    settings, solver and cache code digests) as JSON. Written into each entry (attribute
    ``cache_code``), so :func:`list_entries` can tell an entry this code can never hit again."""
    import capytaine

    return json.dumps({
        "format_version": FORMAT_VERSION,
        "capytaine": capytaine.__version__,
        "numerics": {k: (repr(v) if isinstance(v, float) else v) for k, v in NUMERICS.items()},
        "solver_source": solver_source_digest(),
        "cache_source": cache_source_digest(),
    }, sort_keys=True)


def cache_key(design: PlatformDesign, omegas, water_depth, mesh_size, reference_omega, rho, g,
              drift_damping_ratio) -> str:
    """Hex SHA-256 identifying one solve (module docstring): the inputs and :func:`code_identity`."""
    geom = geometry_of(design)
    depth = check_water_depth(water_depth)
    payload = {
        **json.loads(code_identity()),
        "geometry": [repr(float(v)) for v in (geom.spacing, geom.heave_plate_height, geom.draft, geom.column_radius,
                                              geom.heave_plate_radius, geom.freeboard)],
        "mass": [repr(float(v)) for v in (design.system_mass, design.system_cog_z, design.system_pitch_inertia)],
        "water_depth": "inf" if math.isinf(depth) else repr(float(depth)),
        "omegas": [repr(float(w)) for w in check_frequencies(omegas)],
        "mesh_size": repr(float(mesh_size)),
        "mesh_scheme": MESH_SCHEME,  # also in NUMERICS; kept so the key of the mesh rule stays where it was
        "reference_omega": repr(float(reference_omega)),
        "rho": repr(float(rho)), "g": repr(float(g)),
        "drift_damping_ratio": repr(float(drift_damping_ratio)),
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_entry(path: Path, key: str) -> xr.Dataset:
    """Read and check one cache entry; raises :class:`CorruptCacheEntry`."""
    digest_file = path.with_suffix(path.suffix + ".sha256")
    try:
        if digest_file.read_text().strip() != _digest(path):
            raise CorruptCacheEntry(f"{path}: digest mismatch")
        ds = read_dataset(path)
    except CorruptCacheEntry:
        raise
    except Exception as err:  # unreadable/truncated netCDF, missing digest, ...
        raise CorruptCacheEntry(f"{path}: {err}") from err
    if ds.attrs.get("cache_key") != key or any(v not in ds for v in REQUIRED_VARIABLES) \
            or any(a not in ds.attrs for a in REQUIRED_ATTRIBUTES):
        raise CorruptCacheEntry(f"{path}: wrong key or missing variables")
    if non_finite_variables(ds):
        raise CorruptCacheEntry(f"{path}: non-finite values")
    return ds


# every variable the model reads: an entry without one (an older or hand-edited file) is re-solved,
# not read with a silent fallback (review 2026-12-24: reference_radiation_damping fell back to None)
REQUIRED_VARIABLES = ("added_mass", "radiation_damping", "excitation_force", "reference_added_mass",
                      "reference_radiation_damping", "reference_excitation_force", "mean_drift_force",
                      "mean_drift_quadratic_form", "drift_motion_rao", "hydrostatic_stiffness")
# the attributes `pipeline hydro` prints (a missing one was a KeyError traceback: review 2026-12-25)
REQUIRED_ATTRIBUTES = ("nb_hull_faces", "nb_lid_faces", "solve_seconds", "reference_omega", "largest_panel_radius",
                       "resolved_wave_omega", "panels_around", "mesh_size")


def non_finite_variables(ds: xr.Dataset) -> list[str]:
    """The :data:`REQUIRED_VARIABLES` of ``ds`` holding NaN or infinite values."""
    return [v for v in REQUIRED_VARIABLES if v in ds and not np.all(np.isfinite(ds[v].values))]


def check_finite(ds: xr.Dataset, design: PlatformDesign, mesh_size: float) -> None:
    """Raise :class:`model.validation.NonFiniteResultError` naming the variables of a solve that
    hold NaN or infinite values (never cached, never written by `hydro --no-cache`)."""
    if (bad := non_finite_variables(ds)):
        raise NonFiniteResultError(
            f"panel solve of d = {design.spacing:g} m, h_hp = {design.heave_plate_height:g} m at {mesh_size:g} m panels "
            f"returned non-finite {', '.join(bad)} (not cached): try another mesh size")


@contextlib.contextmanager
def _entry_lock(path: Path):
    """Hold an exclusive ``flock`` on ``<path>.lock`` (blocking) while the block runs; without
    one where the lock file cannot be made (a read-only cache: nothing will be written there)."""
    try:
        import fcntl
    except ImportError:  # no fcntl (Windows): solve unlocked, as store.submit_lock
        fcntl = None
    fd = None
    if fcntl is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            # read-only is enough for flock, so another user's lock file of a shared cache locks too
            fd = os.open(path.with_suffix(path.suffix + ".lock"), os.O_RDONLY | os.O_CREAT, 0o644)
        except OSError:
            fd = None
    try:
        if fd is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX)
            except OSError:  # a filesystem without locks (ENOLCK): solve unlocked, as before the lock existed
                pass
        yield
    finally:
        if fd is not None:
            os.close(fd)  # releases the lock


def _remove_stale_temporaries(directory: Path) -> None:
    """Remove writers' temporary files older than :data:`STALE_TEMPORARY_SECONDS`."""
    now = time.time()
    for tmp in directory.glob("hydro-*.tmp"):
        try:
            if now - tmp.stat().st_mtime > STALE_TEMPORARY_SECONDS:
                tmp.unlink()
        except OSError:  # gone already, or not ours to remove
            pass


def _write_entry(ds: xr.Dataset, path: Path) -> None:
    """Write one entry and its digest; the digest is of the bytes written (hashed before the
    rename, so it can never describe another process's file)."""
    digest: list[str] = []
    write_dataset(ds, path, on_written=lambda tmp: digest.append(_digest(tmp)))
    _write_atomically(path.with_suffix(path.suffix + ".sha256"), lambda tmp: Path(tmp).write_text(digest[0] + "\n"))
    _remove_stale_temporaries(path.parent)


def cache_directory(cache_dir=None) -> Path:
    """The cache directory: ``cache_dir`` or, if None, DEFAULT_CACHE_DIR ($FOWT_HYDRO_CACHE);
    "~" expanded, made absolute."""
    return Path(DEFAULT_CACHE_DIR if cache_dir is None else cache_dir).expanduser().absolute()


def _entry(design, omegas, water_depth, mesh_size, cache_dir, reference_omega=REFERENCE_OMEGA, rho=WATER_DENSITY,
           g=GRAVITY, drift_damping_ratio=DRIFT_DAMPING_RATIO) -> tuple[np.ndarray, str, Path]:
    """(frequency grid, cache key, entry path) of one solve's arguments."""
    omegas = default_frequency_grid() if omegas is None else check_frequencies(omegas)
    key = cache_key(design, omegas, water_depth, mesh_size, reference_omega, rho, g, drift_damping_ratio)
    return omegas, key, cache_directory(cache_dir) / f"hydro-{key[:32]}.nc"


def is_cached(design: PlatformDesign, omegas=None, water_depth=SITE_WATER_DEPTH, mesh_size: float = DEFAULT_MESH_SIZE,
              *, cache_dir: str | os.PathLike | None = None) -> bool:
    """Whether :func:`cached_hydrodynamics` with these arguments (and the default reference
    frequency, rho, g, drift damping) has an entry to read (not checked for corruption): lets a
    command say before a cold panel solve that one is coming."""
    return _entry(design, omegas, water_depth, mesh_size, cache_dir)[2].exists()


def cached_hydrodynamics(
    design: PlatformDesign,
    omegas=None,
    water_depth=SITE_WATER_DEPTH,
    mesh_size: float = DEFAULT_MESH_SIZE,
    *,
    cache_dir: str | os.PathLike | None = None,
    reference_omega: float = REFERENCE_OMEGA,
    rho: float = WATER_DENSITY,
    g: float = GRAVITY,
    drift_damping_ratio: float = DRIFT_DAMPING_RATIO,
    progress=None,
) -> xr.Dataset:
    """:func:`model.hydrodynamics.solve_hydrodynamics` through the on-disk cache.

    The returned Dataset carries ``attrs['cache_key']`` and ``attrs['cache_hit']`` (1 if read
    from the cache, 0 if solved now). ``progress(done, total)`` is called per frequency of a
    solve (not for a cache hit; not part of the key).
    """
    if not isinstance(design, PlatformDesign):
        from model.validation import InputError

        raise InputError("design", type(design).__name__, "a model.hull.PlatformDesign")
    omegas, key, path = _entry(design, omegas, water_depth, mesh_size, cache_dir, reference_omega, rho, g,
                               drift_damping_ratio)
    if (ds := _valid_entry(path, key)) is not None:
        return ds
    with _entry_lock(path):
        # another process may have written it while this one waited for the lock
        if (ds := _valid_entry(path, key)) is not None:
            return ds
        ds = solve_hydrodynamics(design, omegas, water_depth, mesh_size, reference_omega=reference_omega, rho=rho, g=g,
                                 drift_damping_ratio=drift_damping_ratio, progress=progress)
        check_finite(ds, design, mesh_size)
        ds.attrs["cache_key"] = key
        ds.attrs["cache_code"] = code_identity()
        try:
            _write_entry(ds, path)
        except OSError as err:  # read-only cache, disk full: the solve is still good
            warnings.warn(f"hydrodynamics cache {path.parent}: could not write {path.name} ({err.strerror or err}); "
                          "the result is used but not cached", CacheWriteWarning, stacklevel=2)
    ds.attrs["cache_hit"] = 0
    return ds


def _valid_entry(path: Path, key: str) -> xr.Dataset | None:
    """The entry at ``path`` marked as a hit, or None if there is none or it fails its checks."""
    if not path.exists():
        return None
    try:
        ds = load_entry(path, key)
    except CorruptCacheEntry:
        return None  # recomputed and overwritten
    ds.attrs["cache_hit"] = 1
    return ds


ENTRY_GLOB = "hydro-*.nc"


def list_entries(cache_dir=None) -> list[dict]:
    """One dict per entry of the cache directory: ``file``, ``bytes`` (the entry and its digest),
    ``modified`` (UTC, ISO 8601), the design and resolution it holds (``spacing``,
    ``heave_plate_height``, ``draft`` [m], ``mesh_size`` [m], ``water_depth`` [m, inf: deep],
    ``frequencies``) and ``state``: ``current`` (written by this code: a solve with the same
    inputs reads it), ``other code`` (another code version, Capytaine or numerical settings
    wrote it, or it predates the ``cache_code`` attribute of 2026-12-25: this code never reads it)
    or ``unreadable``. Reads attributes only; the digest is not checked here."""
    directory = cache_directory(cache_dir)
    current = code_identity()
    rows = []
    for path in sorted(directory.glob(ENTRY_GLOB)):
        digest = path.with_suffix(path.suffix + ".sha256")
        try:
            stat = path.stat()
            digest_bytes = digest.stat().st_size if digest.exists() else 0
        except FileNotFoundError:  # removed since the listing (a prune elsewhere)
            continue
        row = {"file": path.name, "bytes": stat.st_size + digest_bytes,
               "modified": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(stat.st_mtime))}
        attrs, n = _entry_attributes(path)
        if attrs is None:
            rows.append({**row, "state": "unreadable"})
            continue
        row.update({k: float(attrs[k]) if k in attrs else None
                    for k in ("spacing", "heave_plate_height", "draft", "mesh_size", "water_depth")})
        row["frequencies"] = n
        row["state"] = _state_of(attrs, current)
        rows.append(row)
    return rows


def _entry_attributes(path: Path) -> tuple[dict | None, int]:
    """(global attributes, number of frequencies) of an entry file, (None, 0) if unreadable."""
    try:
        with xr.open_dataset(path, engine=NETCDF_FORMAT["engine"], mmap=False) as ds:
            return dict(ds.attrs), int(ds.sizes.get("omega", 0))
    except Exception:  # noqa: BLE001 - truncated, garbage, not netCDF, gone: reported, never raised
        return None, 0


def _entry_state(path: Path, current: str) -> str:
    """``current``, ``other code`` or ``unreadable`` (:func:`list_entries`) of one entry file."""
    return _state_of(_entry_attributes(path)[0], current)


def _state_of(attrs: dict | None, current: str) -> str:
    """An entry's state from its attributes (None: unreadable) and this code's :func:`code_identity`."""
    if attrs is None:
        return "unreadable"
    return "current" if attrs.get("cache_code") == current else "other code"


def prune(cache_dir=None) -> list[str]:
    """Remove the entries :func:`list_entries` calls ``other code`` or ``unreadable`` (with their
    digests; each looked at again under its lock), digests without an entry and writers'
    temporaries older than :data:`STALE_TEMPORARY_SECONDS`; returns the entry files removed. Lock
    files stay (removing one would race a process waiting on it). An entry of another code
    version that another checkout sharing this cache still uses is solved again there."""
    directory = cache_directory(cache_dir)
    removed = []
    for row in list_entries(directory):
        if row["state"] == "current":
            continue
        path = directory / row["file"]
        with _entry_lock(path):  # not under a writer that is replacing it right now
            # looked at again once the lock is held: a writer may have just replaced an
            # unreadable file with a good entry (diff review 2026-12-25)
            if _entry_state(path, code_identity()) == "current":
                continue
            for p in (path, path.with_suffix(path.suffix + ".sha256")):
                with contextlib.suppress(FileNotFoundError):
                    p.unlink()
        removed.append(row["file"])
    if directory.is_dir():
        for digest in directory.glob(ENTRY_GLOB + ".sha256"):  # a digest whose entry is gone
            if not digest.with_suffix("").exists():
                with contextlib.suppress(FileNotFoundError):
                    digest.unlink()
        _remove_stale_temporaries(directory)
    return removed
