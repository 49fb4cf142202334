"""Dataset layout (Capytaine conventions), on-disk cache and CLI of the hydrodynamics (coarse mesh)."""

import math
from pathlib import Path

import numpy as np
import pytest

from model.hull import design_platform
from model.hydrodynamics import RIGID_BODY_DOFS, solve_hydrodynamics
from pipeline.hydro_cache import cached_hydrodynamics, read_dataset, write_dataset

OMEGAS = [0.3, 0.7, 1.2]
MESH = 4.0


@pytest.fixture(scope="module")
def design():
    return design_platform(24.0, 4.5)


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("hydro_cache")


@pytest.fixture(scope="module")
def first(design, cache_dir):
    return cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir)


def test_dataset_follows_capytaine_conventions(first):
    ds = first
    assert list(ds.radiating_dof.values) == list(RIGID_BODY_DOFS) == list(ds.influenced_dof.values)
    assert ds.added_mass.dims == ("omega", "influenced_dof", "radiating_dof")
    assert ds.radiation_damping.dims == ("omega", "influenced_dof", "radiating_dof")
    assert ds.excitation_force.dims == ("omega", "wave_direction", "influenced_dof")
    assert np.iscomplexobj(ds.excitation_force.values)
    np.testing.assert_allclose(ds.excitation_force, ds.Froude_Krylov_force + ds.diffraction_force)
    np.testing.assert_allclose(ds.rotation_center.values, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(ds.omega.values, OMEGAS)
    assert ds.reference_added_mass.dims == ("influenced_dof", "radiating_dof")
    assert ds.mean_drift_force.dims == ("omega", "drift_dof") and list(ds.drift_dof.values) == ["Surge"]
    for name in ("added_mass", "radiation_damping", "excitation_force", "reference_added_mass", "hydrostatic_stiffness",
                 "mean_drift_force"):
        assert ds[name].attrs.get("units"), name
    assert ds.attrs["nb_hull_faces"] > 0 and ds.attrs["mesh_size"] == MESH


def test_coefficients_are_physical(first):
    a = first.added_mass.values
    np.testing.assert_allclose(a, np.swapaxes(a, 1, 2), atol=1e-3 * np.abs(a).max())  # reciprocity
    b = first.radiation_damping.values
    for i in range(b.shape[0]):
        # Surge, Heave, Pitch: radiated power >= 0. On this 4 m test mesh B15 and B51 differ by ~10 %
        # at 0.3 rad/s, which leaves an eigenvalue of -2.5e-5 x max; -1e-3 x max still fails for
        # a sign error in any coupling term.
        sub = b[i][np.ix_([0, 2, 4], [0, 2, 4])]
        assert np.all(np.linalg.eigvalsh(0.5 * (sub + sub.T)) > -1e-3 * np.abs(sub).max())
    x = first.excitation_force.sel(wave_direction=0.0)
    # head seas on a hull symmetric about x-z: no sway, roll or yaw excitation
    assert np.abs(x.sel(influenced_dof=["Sway", "Roll", "Yaw"])).max() < 1e-6 * np.abs(x).max()
    assert np.all(np.isfinite(first.mean_drift_force.values)) and np.all(first.mean_drift_force.values > 0)
    q = first.mean_drift_quadratic_form.values
    np.testing.assert_allclose(q, np.conj(np.swapaxes(q, 1, 2)), atol=1e-9 * np.abs(q).max())


def test_same_design_is_not_solved_twice(design, cache_dir, first):
    assert first.attrs["cache_hit"] == 0
    again = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir)
    assert again.attrs["cache_hit"] == 1
    for name in ("added_mass", "excitation_force", "mean_drift_force", "reference_added_mass"):
        np.testing.assert_allclose(again[name].values, first[name].values, rtol=1e-12)
    assert list(again.radiating_dof.values) == list(RIGID_BODY_DOFS)


def test_corrupt_entry_is_recomputed(design, cache_dir, first):
    (path,) = [p for p in cache_dir.glob("hydro-*.nc") if first.attrs["cache_key"][:32] in p.name]
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF  # one flipped byte in the middle of the data
    path.write_bytes(bytes(data))
    redone = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir)
    assert redone.attrs["cache_hit"] == 0
    np.testing.assert_allclose(redone.added_mass.values, first.added_mass.values, rtol=1e-10)
    path.write_bytes(b"not a netcdf file")
    assert cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir).attrs["cache_hit"] == 0
    assert cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir).attrs["cache_hit"] == 1


def test_a_solve_reports_its_progress_per_frequency_and_a_cache_hit_does_not(design, cache_dir, first, tmp_path):
    calls = []
    hit = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir,
                               progress=lambda done, total: calls.append((done, total)))
    assert hit.attrs["cache_hit"] == 1 and calls == []
    solved = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path,
                                  progress=lambda done, total: calls.append((done, total)))
    assert solved.attrs["cache_hit"] == 0
    n = len(OMEGAS) + 1  # the reference frequency 2 pi / 10 s is off the grid: solved too
    assert calls == [(i, n) for i in range(1, n + 1)]
    assert solved.attrs["cache_key"] == first.attrs["cache_key"]  # the callback is not part of the key
    np.testing.assert_allclose(solved.added_mass.values, first.added_mass.values, rtol=1e-10)


def test_panel_solve_progress_prints_about_every_tenth_and_the_end():
    import io

    from pipeline.output import panel_solve_progress

    stream = io.StringIO()
    report = panel_solve_progress("panel solve", stream=stream)
    for done in range(1, 42):
        report(done, 41)
    lines = stream.getvalue().splitlines()
    assert [line.split(":")[1].split()[0] for line in lines] == [f"{k}/41" for k in (*range(4, 41, 4), 41)]
    assert "left" in lines[0] and "left" not in lines[-1] and lines[-1].startswith("panel solve: 41/41 frequencies solved (")
    stream = io.StringIO()
    report = panel_solve_progress("x", stream=stream)
    for done in range(1, 4):
        report(done, 3)
    assert len(stream.getvalue().splitlines()) == 3


def test_key_depends_on_inputs(design, first):
    from pipeline.hydro_cache import cache_key

    base = dict(omegas=OMEGAS, water_depth=math.inf, mesh_size=MESH, reference_omega=0.6283, rho=1025.0, g=9.81,
                drift_damping_ratio=0.05)
    k0 = cache_key(design, **base)
    for change in (dict(mesh_size=3.9), dict(water_depth=130.0), dict(omegas=[0.3, 0.7, 1.25])):
        assert cache_key(design, **{**base, **change}) != k0
    assert cache_key(design_platform(23.0, 4.5), **base) != k0
    for change in (dict(reference_omega=0.7), dict(rho=1000.0), dict(g=9.80665), dict(drift_damping_ratio=0.1)):
        assert cache_key(design, **{**base, **change}) != k0, change


@pytest.mark.parametrize("setting", ["mesh_scheme", "min_panels_around", "waterline_panel_fraction",
                                     "deep_water_kh", "deep_water_keel_kh", "green_function_precision",
                                     "kochin_directions"])
def test_key_depends_on_the_numerical_settings(design, monkeypatch, setting):
    """The solver's own settings (model.hydrodynamics.NUMERICS) are in the key: a result of other
    numerics is never reused (before 2026-12-16 only the mesh scheme and format version were)."""
    import pipeline.hydro_cache as hc

    base = dict(omegas=OMEGAS, water_depth=math.inf, mesh_size=MESH, reference_omega=0.6283, rho=1025.0, g=9.81,
                drift_damping_ratio=0.05)
    k0 = hc.cache_key(design, **base)
    value = hc.NUMERICS[setting]
    monkeypatch.setitem(hc.NUMERICS, setting, value + "-x" if isinstance(value, str) else value * 2)
    assert hc.cache_key(design, **base) != k0


def test_key_depends_on_the_solver_code_not_its_comments(design, tmp_path, monkeypatch):
    """A change to the code of model.hydrodynamics (here one constant of the mesh module) gives
    new cache keys, so a new store never reuses a solve of older code; a comment, docstring or
    blank-line edit keeps them (review 2026-12-16: the key held only the NUMERICS settings)."""
    import shutil

    import model.hydrodynamics
    import pipeline.hydro_cache as hc

    package = tmp_path / "hydrodynamics"
    shutil.copytree(Path(model.hydrodynamics.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__"))

    def digest():  # the function memoises per directory; the files change under it here
        hc.solver_source_digest.cache_clear()
        return hc.solver_source_digest(package)

    d0 = digest()
    assert d0 == hc.solver_source_digest()
    mesh = package / "mesh.py"
    text = mesh.read_text()
    assert text.startswith('"""') and "DEFAULT_MESH_SIZE = 2.5  #" in text
    mesh.write_text(text.replace('"""', '"""Edited docstring.\n', 1).replace("  # [m] target", "  # [m] edited", 1)
                    + "\n\n# a comment\n")
    assert digest() == d0
    references = package / "references.py"  # analytic references of the tests: not part of a solve
    references.write_text(references.read_text() + "\nEXTRA = 1\n")
    assert digest() == d0
    mesh.write_text(text.replace("DEFAULT_MESH_SIZE = 2.5  #", "DEFAULT_MESH_SIZE = 2.4  #", 1))
    d1 = digest()
    assert d1 != d0
    base = dict(omegas=OMEGAS, water_depth=math.inf, mesh_size=MESH, reference_omega=0.6283, rho=1025.0, g=9.81,
                drift_damping_ratio=0.05)
    k0 = hc.cache_key(design, **base)
    monkeypatch.setattr(hc, "solver_source_digest", lambda: d1)
    assert hc.cache_key(design, **base) != k0


@pytest.mark.parametrize("variable", ["mean_drift_quadratic_form", "reference_radiation_damping"])
def test_entry_without_the_drift_quadratic_form_is_recomputed(design, cache_dir, first, variable):
    """The slow drift that follows the motion needs Q, the radiation-damping option the reference
    damping (model.system fell back to None without it until 2026-12-24); an entry without a
    variable the model reads is not served."""
    from pipeline.hydro_cache import _digest

    (path,) = [p for p in cache_dir.glob("hydro-*.nc") if first.attrs["cache_key"][:32] in p.name]
    write_dataset(first.drop_vars(variable), path)
    path.with_suffix(path.suffix + ".sha256").write_text(_digest(path) + "\n")
    redone = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=cache_dir)
    assert redone.attrs["cache_hit"] == 0 and variable in redone


def _fake_solver(result, calls, delay=0.0, spoil=None):
    """A stand-in for the panel solve that returns ``result`` (optionally spoiled) and counts its calls."""
    import time

    def solve(*args, **kwargs):
        calls.append(1)
        time.sleep(delay)
        ds = result.copy(deep=True)
        ds.attrs.pop("cache_key", None)
        return ds if spoil is None else spoil(ds)

    return solve


def test_two_processes_wanting_one_design_solve_it_once(design, first, tmp_path, monkeypatch):
    """The second caller waits on the entry's lock and reads what the first wrote; the digest on
    disk is the file's (review 2026-12-25: both solved, and a late digest could describe the
    other writer's file). Two threads stand for two processes: each opens the lock file itself,
    and flock locks conflict between open file descriptions, as between processes."""
    import threading

    import pipeline.hydro_cache as hc

    calls = []
    monkeypatch.setattr(hc, "solve_hydrodynamics", _fake_solver(first, calls, delay=0.5))
    results = []
    threads = [threading.Thread(target=lambda: results.append(
        cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path))) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1 and sorted(r.attrs["cache_hit"] for r in results) == [0, 1]
    (path,) = tmp_path.glob("hydro-*.nc")
    assert path.with_suffix(".nc.sha256").read_text().strip() == hc._digest(path)
    np.testing.assert_allclose(results[0].added_mass.values, results[1].added_mass.values, rtol=1e-12)


def test_a_non_finite_solve_is_an_error_and_not_cached(design, first, tmp_path, monkeypatch):
    import pipeline.hydro_cache as hc
    from model.validation import NonFiniteResultError

    def spoil(ds):
        ds["mean_drift_force"][0] = np.nan
        return ds

    calls = []
    monkeypatch.setattr(hc, "solve_hydrodynamics", _fake_solver(first, calls, spoil=spoil))
    with pytest.raises(NonFiniteResultError, match="mean_drift_force"):
        cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path)
    assert not list(tmp_path.glob("hydro-*.nc"))


def test_a_cache_that_cannot_be_written_warns_and_returns_the_solve(design, first, tmp_path, monkeypatch):
    """A full disk or a read-only cache keeps the finished solve (it raised after it until 2026-12-25)."""
    import pipeline.hydro_cache as hc

    def full(ds, path):
        raise OSError(28, "No space left on device")

    calls = []
    monkeypatch.setattr(hc, "solve_hydrodynamics", _fake_solver(first, calls))
    monkeypatch.setattr(hc, "_write_entry", full)
    with pytest.warns(hc.CacheWriteWarning, match="No space left on device"):
        ds = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path)
    assert ds.attrs["cache_hit"] == 0 and len(calls) == 1
    np.testing.assert_allclose(ds.added_mass.values, first.added_mass.values)


def test_a_killed_writer_s_old_temporary_is_removed_by_the_next_write(first, tmp_path):
    import os
    import time

    import pipeline.hydro_cache as hc

    old, fresh = tmp_path / "hydro-aaaa.nc1234.tmp", tmp_path / "hydro-bbbb.nc5678.tmp"
    for p in (old, fresh):
        p.write_bytes(b"partial")
    two_hours_ago = time.time() - 2 * 3600
    os.utime(old, (two_hours_ago, two_hours_ago))
    hc._write_entry(first, tmp_path / "hydro-cccc.nc")
    assert not old.exists() and fresh.exists()  # a temporary younger than an hour may be being written


def test_key_depends_on_the_cache_s_own_code_and_on_every_solver_module(design, tmp_path, monkeypatch):
    """How an entry is read back is part of its meaning (review 2026-12-25: a flipped sign in the
    complex merge served old entries as hits); a module added to model/hydrodynamics enters the
    key without anyone listing it."""
    import shutil

    import model.hydrodynamics
    import pipeline.hydro_cache as hc

    base = dict(omegas=OMEGAS, water_depth=math.inf, mesh_size=MESH, reference_omega=0.6283, rho=1025.0, g=9.81,
                drift_damping_ratio=0.05)
    k0 = hc.cache_key(design, **base)
    monkeypatch.setattr(hc, "cache_source_digest", lambda: "0" * 64)
    assert hc.cache_key(design, **base) != k0
    package = tmp_path / "hydrodynamics"
    shutil.copytree(Path(model.hydrodynamics.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__"))
    hc.solver_source_digest.cache_clear()
    d0 = hc.solver_source_digest(package)
    (package / "new_module.py").write_text("FACTOR = 2.0\n")
    hc.solver_source_digest.cache_clear()
    assert "new_module.py" in hc.solver_modules(package) and hc.solver_source_digest(package) != d0
    assert "references.py" not in hc.solver_modules(package)


def test_only_the_code_that_gives_an_entry_its_meaning_enters_the_key(tmp_path):
    """A change to the complex merge (what an entry's numbers mean) changes the cache code's digest;
    a change to a message, the lock or the listing does not, so it costs no re-solve (diff review
    2026-12-25: every edit of the module made every entry a miss)."""
    import pipeline.hydro_cache as hc

    source = Path(hc.__file__).read_text()
    d0 = hc.cache_source_digest()

    def digest_of(text, name):
        path = tmp_path / name
        path.write_text(text)
        return hc.cache_source_digest(path)

    assert digest_of(source, "same.py") == d0
    assert "+ 1j * da.sel" in source and "the result is used but not cached" in source
    assert digest_of(source.replace("+ 1j * da.sel", "- 1j * da.sel", 1), "merge.py") != d0
    assert digest_of(source.replace('"engine": "scipy"', '"engine": "netcdf4"', 1), "format.py") != d0
    assert digest_of(source.replace("the result is used but not cached", "kept uncached", 1), "message.py") == d0
    assert digest_of(source.replace("fcntl.LOCK_EX", "fcntl.LOCK_EX | 0", 1), "lock.py") == d0
    with pytest.raises(RuntimeError, match="_merge_complex"):  # a renamed part cannot drop out of the key
        digest_of(source.replace("def _merge_complex(", "def _merge_complex_values("), "renamed.py")


def test_cache_directory_expands_the_home_directory(tmp_path, monkeypatch):
    from pipeline.hydro_cache import cache_directory

    monkeypatch.chdir(tmp_path)
    assert cache_directory("~/hydro-cache") == Path.home() / "hydro-cache"
    assert cache_directory("relative") == tmp_path / "relative"  # absolute: workers elsewhere find it


def test_writing_an_entry_in_a_dask_task_opens_no_client(first, tmp_path):
    """xarray's to_netcdf asks dask for the running scheduler; in a task that made the worker open a
    Client to the scheduler, which fails once submit is interrupted and was stored as the design's
    failure ("RuntimeError: ConnectionPool is closed", CLI review 2026-12-25)."""
    from distributed import Client, LocalCluster, get_worker

    def task(path):
        write_dataset(first, path)
        return get_worker()._client is None

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        assert client.submit(task, tmp_path / "entry.nc").result()
    np.testing.assert_allclose(read_dataset(tmp_path / "entry.nc").added_mass.values, first.added_mass.values)


def test_cache_command_lists_entries_and_prunes_those_no_code_of_this_version_reads(design, first, tmp_path, capsys,
                                                                                    monkeypatch):
    """`pipeline cache` lists each entry with its design and whether this code reads it;
    `--prune` removes entries of other code (here: written under another solver digest) and
    unreadable ones, never an entry this code reads (cache review 2026-12-25: no way to see or
    bound the cache's growth)."""
    import json as json_module

    import pipeline.hydro_cache as hc
    from pipeline.cli import main

    calls = []
    monkeypatch.setattr(hc, "solve_hydrodynamics", _fake_solver(first, calls))
    cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path)  # current
    real_digest = hc.solver_source_digest()
    monkeypatch.setattr(hc, "solver_source_digest", lambda: "0" * 64)  # another code version writes one
    cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path)
    monkeypatch.setattr(hc, "solver_source_digest", lambda: real_digest)
    (tmp_path / "hydro-garbage.nc").write_bytes(b"not a netcdf file")
    rows = hc.list_entries(tmp_path)
    assert sorted(r["state"] for r in rows) == ["current", "other code", "unreadable"]
    current = next(r for r in rows if r["state"] == "current")
    assert (current["spacing"], current["heave_plate_height"], current["mesh_size"], current["frequencies"]) == (
        24.0, 4.5, MESH, len(OMEGAS)) and math.isinf(current["water_depth"])
    assert main(["cache", "--cache-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "3 entries" in out and "2 of other code or unreadable" in out and "deep" in out
    assert main(["cache", "--cache-dir", str(tmp_path), "--prune", "--json"]) == 0
    report = json_module.loads(capsys.readouterr().out)
    assert len(report["removed"]) == 2 and [r["state"] for r in report["entries"]] == ["current"]
    kept = sorted(p.name for p in tmp_path.iterdir() if p.suffix != ".lock")  # lock files stay (a waiter may hold one)
    assert kept == [current["file"], current["file"] + ".sha256"]
    hit = cached_hydrodynamics(design, OMEGAS, math.inf, MESH, cache_dir=tmp_path)
    assert hit.attrs["cache_hit"] == 1 and len(calls) == 2
    # an entry a writer replaced after the listing is looked at again under its lock and kept
    monkeypatch.setattr(hc, "list_entries", lambda cache_dir=None: [{"file": current["file"], "state": "unreadable"}])
    assert hc.prune(tmp_path) == [] and (tmp_path / current["file"]).exists()


def test_netcdf_roundtrip(first, tmp_path):
    path = write_dataset(first, tmp_path / "h.nc")
    back = read_dataset(path)
    np.testing.assert_allclose(back.excitation_force.values, first.excitation_force.values)
    assert back.excitation_force.attrs["units"] == first.excitation_force.attrs["units"]


def test_cli_writes_dataset_and_summary(tmp_path, capsys, cache_dir, first):
    from pipeline.cli import main

    out = tmp_path / "cli.nc"
    # the CLI always solves the default 40-frequency grid (benchmarks/hydro.py times it); here the
    # user errors and the summary of a solved dataset
    assert main(["hydro", "--spacing", "15", "--heave-plate-height", "1.0", "--out", str(out)]) == 2
    assert "d=15" in capsys.readouterr().err
    assert main(["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", str(out), "--mesh-size", "9"]) == 2
    assert "--mesh-size = 9.0 is not allowed" in capsys.readouterr().err  # the option, not the model's mesh_size
    assert main(["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", str(out), "--water-depth", "-3"]) == 2
    assert "--water-depth = '-3' is not allowed" in capsys.readouterr().err  # the option, as given
    bad_plot = tmp_path / "hydro.xyz"
    assert main(["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", str(out), "--plot", str(bad_plot)]) == 2
    err = capsys.readouterr().err
    assert "--plot" in err and "'xyz'" in err and ".png" in err and not out.exists()  # refused before any solve
    missing = tmp_path / "no_such_dir" / "hydro.png"  # a --plot in a missing directory, as --spectra and --cp-table
    assert main(["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", str(out), "--plot", str(missing)]) == 2
    err = capsys.readouterr().err
    assert "--plot" in err and "does not exist" in err and not missing.parent.exists() and not out.exists()
    from pipeline.commands.hydro import summary

    s = summary(first)
    assert s["panels"] == first.attrs["nb_hull_faces"] + first.attrs["nb_lid_faces"]
    assert s["A33_ref"] > 0 and s["X3_abs_10s"] > 0
    assert s["green_function_precision"] == "float32"  # docs/hydrodynamics.md, "Precision"


def test_cli_reports_what_the_mesh_resolves_and_where_the_water_is_deep(design, first):
    """`hydro` says up to which frequency the mesh resolves the waves (Capytaine's wavelength >= 8
    panel radii, whose own warning the solver switches off) and from which frequency the Green
    function is deep-water (review 2026-12-24)."""
    from model.hydrodynamics import hull_body
    from model.hull import geometry_of
    from model.parameters import GRAVITY
    from pipeline.commands.hydro import resolution

    body, _ = hull_body(geometry_of(design), MESH)
    radius = float(np.max(body.mesh.faces_radiuses))
    deep = resolution(first, math.inf)
    wavelength = 2 * math.pi * GRAVITY / deep["resolved_omega"] ** 2
    assert deep["largest_panel_radius"] == radius and wavelength == pytest.approx(8 * radius, rel=1e-12)
    # 4 m panels resolve to 1.73 rad/s (measured): every test frequency, not the default grid's top (2.5)
    assert 1.2 < deep["resolved_omega"] < 2.0 and deep["frequencies_above_resolved"] == 0
    assert deep["deep_water_green_function_from_omega"] is None  # deep water everywhere: no switch
    finite = first.copy()
    finite["green_function_depth"] = ("omega", [130.0, math.inf, math.inf])
    assert resolution(finite, 130.0)["deep_water_green_function_from_omega"] == 0.7


def test_hydrodynamics_figure_is_drawn(first, tmp_path):
    from matplotlib.image import imread

    from pipeline.report import figure_hydrodynamics

    path = tmp_path / "hydro.png"
    figure_hydrodynamics(first, path, {"Heave": 0.7, "Pitch": None})
    image = imread(path)
    assert image.shape[0] > 500 and image.shape[1] > 800 and image[..., :3].std() > 0.05  # drawn, not blank


def test_reference_frequency_is_solved_exactly(design):
    """On the grid the reference added mass is that grid point's; off the grid (the default
    2 pi / 10 s lies between grid points) it is solved there, not interpolated (review: the test
    used to check the on-grid case only)."""
    ds = solve_hydrodynamics(design, [0.5, 0.7], math.inf, 5.0, reference_omega=0.7)
    np.testing.assert_allclose(ds.reference_added_mass.values, ds.added_mass.sel(omega=0.7).values, rtol=1e-9)
    off = solve_hydrodynamics(design, [0.5, 0.9], math.inf, 5.0, reference_omega=0.7)
    np.testing.assert_allclose(off.reference_added_mass.values, ds.added_mass.sel(omega=0.7).values, rtol=1e-9)
    np.testing.assert_allclose(off.reference_radiation_damping.values, ds.radiation_damping.sel(omega=0.7).values,
                               rtol=1e-9, atol=1e-9 * float(np.abs(ds.radiation_damping.values).max()))


def test_half_written_green_function_tabulation_is_recomputed_not_fatal(tmp_path):
    """A Dask worker that opens Capytaine's tabulation while another worker is still writing it
    sees a truncated zip; Capytaine 3.0 raises BadZipFile there. The solver recomputes the
    tabulation in memory (same values) and leaves the file to its writer."""
    from pathlib import Path

    from model.hydrodynamics.solve import green_function, load_green_function

    shared = green_function()  # ensures the machine's tabulation file exists
    # the cache directory may hold other tabulations (other precisions or grids used on this
    # machine): take the one the solver's Green function was loaded from
    (source,) = [f for f in Path(shared.tabulation_cache_dir).glob("tabulation_*.npz")
                 if np.array_equal(np.load(f)["values"], shared.tabulated_integrals)]
    partial = source.read_bytes()[: source.stat().st_size // 2]
    (tmp_path / source.name).write_bytes(partial)
    with pytest.warns(RuntimeWarning, match="unreadable"):
        recomputed = load_green_function(tmp_path)
    np.testing.assert_array_equal(recomputed.tabulated_integrals, shared.tabulated_integrals)
    assert (tmp_path / source.name).read_bytes() == partial


_PRONY_DIGEST = """
import hashlib, sys
import numpy as np
from model.hydrodynamics.solve import green_function
decomposition = green_function().find_best_exponential_decomposition(float(sys.argv[1]))
print(hashlib.sha256(np.ascontiguousarray(decomposition).tobytes()).hexdigest())
"""


def test_finite_depth_green_function_is_the_same_in_every_process():
    """Capytaine 3.0 fits the finite-depth Prony decomposition on a domain jittered by an
    unseeded module-level generator, so each process solved with a slightly different Green
    function (solves differed by 2e-8 to 4e-7). The solver's Green function seeds the jitter
    from k h: the same decomposition in any process, whatever the generator's state."""
    import hashlib
    import subprocess
    import sys

    from capytaine.green_functions.delhommeau import Delhommeau
    from capytaine.tools import prony_decomposition

    from model.hydrodynamics.solve import green_function, reproducible_delhommeau_class

    gf = green_function()  # the one solve_body uses
    assert isinstance(gf, reproducible_delhommeau_class())
    kh = 2.0  # k h of about 0.38 rad/s in the site's 130 m, a finite-depth frequency
    unseeded = Delhommeau.find_best_exponential_decomposition.__wrapped__
    # precondition: Capytaine's own fit does depend on its generator (else the workaround is moot)
    assert not np.array_equal(unseeded(gf, kh), unseeded(gf, kh))

    type(gf).find_best_exponential_decomposition.cache_clear()
    first = gf.find_best_exponential_decomposition(kh)
    prony_decomposition.RNG.uniform(size=7)  # another state of Capytaine's generator
    type(gf).find_best_exponential_decomposition.cache_clear()
    np.testing.assert_array_equal(gf.find_best_exponential_decomposition(kh), first)
    # the seeded fit meets Capytaine's own tolerance (mean square error 1e-4 on its domain)
    lamda, a = first
    x = np.linspace(-0.1, 20.0, 8 * lamda.size + 1)
    t = np.tanh(kh)
    exact = ((x + kh * t) * np.exp(x)) / (x * np.sinh(x) - kh * t * np.cosh(x)) \
        - (1 + t) ** 2 / (1 - t**2 + t / kh) / (x - kh) - 2
    fit = (a[:, None] * np.exp(lamda[:, None] * x[None, :])).sum(axis=0)
    assert np.mean((fit - exact) ** 2) < 1e-4

    digest = hashlib.sha256(np.ascontiguousarray(first).tobytes()).hexdigest()
    for _ in range(2):
        run = subprocess.run([sys.executable, "-c", _PRONY_DIGEST, repr(kh)], capture_output=True,
                             text=True, check=True, cwd=Path(__file__).resolve().parents[1])
        assert run.stdout.strip() == digest
