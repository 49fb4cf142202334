"""End to end: submit/status/query on a tiny study; resume after SIGKILL; 1 vs 2 workers.

Tiny study: designs d = 15/20/24 m x h_hp = 1.0 m (d = 15 m is infeasible: draft > 80 m) x
2 wind speeds (below/above rated) x 3 Tp, 4 m panels and 8 wave frequencies; one hydrodynamics
cache for the session.
"""

import contextlib
import csv
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import psutil
import pytest
import xarray as xr
import zarr

from model.fatigue import lifetime_del
from pipeline.commands.status import collect

ROOT = Path(__file__).resolve().parents[1]
TINY = (ROOT / "workflows" / "ci.toml").read_text()
TINY = TINY.replace("spacing = [18.0, 24.0]", "spacing = [15.0, 20.0, 24.0]").replace(
    "heave_plate_height = [4.5]", "heave_plate_height = [1.0]").replace("n_omega = 12", "n_omega = 8")
assert "spacing = [15.0, 20.0, 24.0]" in TINY and "n_omega = 8" in TINY


def submit(study, store, cache, *args, wait=True):
    cmd = [sys.executable, "-m", "pipeline", "submit", str(study), "--store", str(store), "--hydro-cache", str(cache),
           "--no-progress", *args]
    if not wait:
        # SIGINT as a terminal delivers it: a run started in the background of a script inherits
        # it ignored (POSIX), and the Ctrl-C test then saw the study run to its end
        return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True, preexec_fn=_default_sigint)
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *map(str, args)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def cli_here(capsys, *args):
    """``cli`` in this process (``pipeline.cli.main``): for read-only commands, without the ~3 s
    of a new interpreter's imports per call; the entry point itself is run by ``cli``/``submit``."""
    import types

    from pipeline.cli import main

    capsys.readouterr()
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return types.SimpleNamespace(returncode=code, stdout=out.out, stderr=out.err)


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    d = tmp_path_factory.mktemp("pipeline")
    study = d / "tiny.toml"
    study.write_text(TINY)
    return study, d / "hydro"


@pytest.fixture(scope="session")
def reference(tiny, tmp_path_factory):
    study, cache = tiny
    store = tmp_path_factory.mktemp("ref") / "ref.zarr"
    p = submit(study, store, cache, "--workers", "2")
    assert p.returncode == 0, p.stderr
    return store, p.stderr


def assert_identical(a, b):
    x, y = xr.open_zarr(a), xr.open_zarr(b)
    assert set(x.variables) == set(y.variables)
    for name in x.variables:
        u, v = x[name].values, y[name].values
        assert u.dtype == v.dtype and u.shape == v.shape, name
        if u.dtype.kind == "f":
            assert np.array_equal(u, v, equal_nan=True), name  # bit for bit (NaN where NaN)
            assert np.array_equal(u.view("u8"), v.view("u8")), name
        else:
            assert [str(t) for t in u.ravel()] == [str(t) for t in v.ravel()], name
    assert x.attrs["store_id"] and y.attrs["store_id"]  # each allocation's own (not a result)
    assert {k: v for k, v in x.attrs.items() if k != "store_id"} == {k: v for k, v in y.attrs.items() if k != "store_id"}


def test_study_completes_with_failed_design_stored(reference):
    store, log = reference
    ds = xr.open_zarr(store)
    ok = ds.sel(design=[1, 2])
    assert bool((ok.case_status == 1).all())
    for name in ("std", "mean", "del_tower_base", "psd", "kp", "ki", "torque_gain"):
        assert bool(np.isfinite(ok[name]).all()), name
    assert list(ok.controller_region.values[0]) == [1, 2]  # 7.1 m/s below rated, 13.9 m/s above
    # Closed-loop modes of every done case (model.control.structural_modes): a moored semi's
    # surge, pitch and heave, the floating tower mode above 3P (not the 1 Hz actuator); onshore
    # only the tower, near the clamped tower's 0.25 Hz.
    f = ok.natural_frequency.sel(mode=["surge", "pitch", "heave", "tower"]).values
    assert np.all((f[..., 0] < 0.01) & (0.02 < f[..., 1]) & (f[..., 1] < 0.05) & (0.04 < f[..., 2]) & (f[..., 2] < 0.08)
                  & (0.5 < f[..., 3]) & (f[..., 3] < 0.7)), f
    assert bool(((ok.damping_ratio > 0) & (ok.damping_ratio < 1)).all())
    frac = ok.heave_plate_clipped_fraction
    assert bool(((frac >= 0) & (frac <= 1)).all()) and bool((ok.heave_plate_kc_max > 0).all())
    # all clipped <=> even the largest plate KC is below the data's 0.2
    assert bool(((frac == 1) == (ok.heave_plate_kc_max < 0.2)).all())
    on = ds.onshore_natural_frequency
    assert bool(on.sel(mode=["surge", "heave", "pitch"]).isnull().all())
    assert bool(((on.sel(mode="tower") > 0.2) & (on.sel(mode="tower") < 0.26)).all())
    assert bool(ds.sel(design=0).natural_frequency.isnull().all())  # the failed design
    bad = ds.sel(design=0)
    assert int(bad.design_status) == 2 and "max_draft" in str(bad.design_message.values)
    assert bool((bad.case_status == 2).all()) and "design failed" in str(bad.case_message.values[0, 0])
    assert "computing 18 cases" in log and "2 hydrodynamic solves" in log
    info = collect(str(store))
    assert info["complete"] and info["cases"] == {"total": 18, "done": 12, "failed": 6, "pending": 0}
    assert [f["spacing"] for f in info["failed_designs"]] == [15.0]
    text = cli("status", store)
    assert text.returncode == 0 and "failed design 0 (d=15 m, h_hp=1 m)" in text.stdout
    # the store says what wrote it, readably (its digest hashes these)
    import platform
    from importlib import metadata

    assert info["code_versions"]["python"] == platform.python_version()
    assert info["code_versions"]["numpy"] == metadata.version("numpy")
    assert f"written by fowt-hullshape {metadata.version('fowt-hullshape')}, python {platform.python_version()}" in text.stdout
    # --check for scripts: complete, and the only failure is the infeasible design
    assert cli("status", store, "--check").returncode == 0 and cli("status", store, "--check", "--json").returncode == 0


def test_cases_store_the_points_they_added_and_their_spectra_on_the_shared_grid(reference):
    """Each done case counts the points it added (on the wind's 3P and 6P peaks, and around
    resonances narrower than the shared grid); its stored psd is on the study's grid, so its STDs
    are close to the trapezoid sums of that psd (its peaks under-sampled there: heave 1.4 % off at
    most, measured; the deep drafts in small seas of the paper study up to 34 %), not equal."""
    store, _ = reference
    ds = xr.open_zarr(store)
    ok = ds.sel(design=[1, 2])
    added = ok.added_frequencies.values
    assert added.dtype.kind == "i" and np.all(added > 0), added
    assert ok.psd.sizes["frequency"] == ds.sizes["frequency"]
    shared = np.sqrt(np.trapezoid(ok.psd.values, ds.frequency.values, axis=-2))  # (design, wind, sea, output)
    stored = ok["std"].values
    np.testing.assert_allclose(shared, stored, rtol=0.05, atol=1e-300)
    assert not np.allclose(shared, stored, rtol=1e-9, atol=0.0)
    assert bool((ds.sel(design=0).added_frequencies == 0).all())  # the failed design: nothing solved
    # onshore (no narrow resonance) the points are exactly the graded 3P and 6P ones at its rotor speed
    from model.environment import rotational_sampling_frequencies

    speed = ds.onshore_mean.sel(output="rotor_speed").values
    for j, v in enumerate(ds.wind_speed.values):
        expected = rotational_sampling_frequencies(ds.frequency.values, float(v), float(speed[j, 0])).size
        assert expected > 0 and np.all(ds.onshore_added_frequencies.values[j] == expected), (v, expected)


def test_aggregates_follow_model_fatigue(reference):
    store, _ = reference
    ds = xr.open_zarr(store).load()
    p = ds.probability.values.ravel()
    for i in (1, 2):
        expected = lifetime_del(ds.del_tower_base.values[i].ravel(), p, 4.0)
        assert float(ds.lifetime_del[i]) == pytest.approx(float(expected), rel=1e-13)
        wstd = np.sqrt(np.sum(p[:, None] * ds["std"].values[i].reshape(p.size, -1) ** 2, axis=0))
        np.testing.assert_allclose(ds.weighted_std.values[i], wstd, rtol=1e-13)
        assert int(ds.aggregate_status[i]) == 1
    assert np.isnan(ds.lifetime_del.values[0]) and int(ds.aggregate_status[0]) == 2
    # The onshore reference solves (its failure, with no normalisation, is tested apart).
    assert bool((ds.onshore_status == 1).all()), ds.onshore_message.values
    assert int(ds.onshore_aggregate_status) == 1
    np.testing.assert_allclose(ds.normalised_lifetime_del.values[1:], ds.lifetime_del.values[1:] / float(ds.onshore_lifetime_del))


def test_a_failed_onshore_case_leaves_the_designs_aggregated_and_unnormalised(tiny, tmp_path):
    """One failed onshore case: the onshore aggregate is failed (no lifetime DEL), each design's
    own lifetime DEL and weighted STDs are still written, and its normalised values are NaN, not
    a ratio to a partial reference."""
    from pipeline import aggregate, cube
    from pipeline.store import create_store, write_region

    study = _tiny_study(tiny)
    store = tmp_path / "onshore-failed.zarr"
    create_store(store, study)
    n_v, n_tp = _arrays(store, "onshore_status")["onshore_status"].shape
    every = (slice(None),)
    write_region(store, {"case_status": (every, cube.DONE), "std": (every, 2.0), "del_tower_base": (every, 3.0e7),
                         "onshore_status": (every, cube.DONE), "onshore_std": (every, 1.0),
                         "onshore_del_tower_base": (every, 1.0e7)})
    write_region(store, {"onshore_status": ((n_v - 1, n_tp - 1), cube.FAILED)})
    onshore = aggregate.aggregate_onshore_task(study, str(store))
    assert not onshore["ok"] and np.isnan(onshore["lifetime_del"])
    aggregate.aggregate_design_task(onshore, study, str(store), 1)
    a = _arrays(store, "onshore_aggregate_status", "aggregate_status", "lifetime_del", "weighted_std",
                "normalised_lifetime_del", "normalised_weighted_std")
    assert int(a["onshore_aggregate_status"]) == cube.FAILED and int(a["aggregate_status"][1]) == cube.DONE
    assert a["lifetime_del"][1] == pytest.approx(3.0e7, rel=1e-12)  # equal DELs: (sum p DEL^m)^(1/m) = DEL
    np.testing.assert_allclose(a["weighted_std"][1], 2.0, rtol=1e-12)
    assert np.isnan(a["normalised_lifetime_del"][1]) and np.all(np.isnan(a["normalised_weighted_std"][1]))


def test_query_formats(reference, capsys):
    store, _ = reference
    p = cli_here(capsys, "query", store, "--var", "del_tower_base", "--sel", "spacing=24", "--sel", "wind_speed=13.9",
                 "--format", "json")
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert [r["sea_state"] for r in rows] == [1, 2, 3] and all(r["del_tower_base"] > 0 for r in rows)
    p = cli_here(capsys, "query", store, "--var", "std", "--sel", "output=pitch", "--format", "csv")
    assert p.returncode == 0 and p.stdout.splitlines()[0].startswith("design,wind_speed,sea_state,output,std")
    assert len(p.stdout.splitlines()) == 1 + 18
    p = cli_here(capsys, "query", store, "--var", "lifetime_del")
    assert p.returncode == 0 and "lifetime_del [N m]" in p.stdout and "spacing [m]" in p.stdout
    # per-output variables: the selected output's unit, or none when the rows have several
    # (the header read "std [see output_unit]"; audit 2026-12-24)
    p = cli_here(capsys, "query", store, "--var", "weighted_std", "--sel", "output=pitch")
    assert p.returncode == 0 and "weighted_std [rad]" in p.stdout.splitlines()[0], p.stdout
    p = cli_here(capsys, "query", store, "--var", "weighted_std", "--sel", "design=1")
    assert p.returncode == 0 and "weighted_std " in p.stdout.splitlines()[0] and "see output_unit" not in p.stdout
    assert cli_here(capsys, "query", store, "--var", "nonsense").returncode == 2
    assert cli_here(capsys, "query", store, "--var", "std", "--sel", "spacing=99").returncode == 2
    # a scalar first among several variables was a traceback (review 2026-12-16): it is repeated per row
    p = cli_here(capsys, "query", store, "--var", "onshore_lifetime_del", "--var", "lifetime_del", "--format", "json")
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert len(rows) == 3 and len({r["onshore_lifetime_del"] for r in rows}) == 1
    assert [r["design"] for r in rows] == [0, 1, 2]
    assert "note: onshore_lifetime_del does not depend on design: its value repeats" in p.stderr, p.stderr
    assert "note: lifetime_del" not in p.stderr  # it has a value per row
    # the spectra's unit is the selected output's (it read "(output unit)^2/Hz"; walkthrough 2026-12-25)
    p = cli_here(capsys, "query", store, "--var", "psd", "--sel", "output=pitch", "--sel", "design=1", "--sel", "wind_speed=13.9")
    assert p.returncode == 0 and "psd [(rad)^2/Hz]" in p.stdout.splitlines()[0], p.stdout.splitlines()[0]
    p = cli_here(capsys, "query", store, "--sel", "design=0")
    assert p.returncode == 2 and "--sel needs --var" in p.stderr
    # one name repeated selects each value (it was "no such value", user-level review 2026-12-24)
    p = cli_here(capsys, "query", store, "--var", "std", "--sel", "output=pitch", "--sel", "output=surge", "--sel", "design=2",
                 "--format", "json")
    assert p.returncode == 0, p.stderr
    assert sorted({r["output"] for r in json.loads(p.stdout)}) == ["pitch", "surge"] and len(json.loads(p.stdout)) == 2 * 6
    # the infeasible design's missing lifetime DEL reads NaN in the table (it was an empty cell), null in JSON
    p = cli_here(capsys, "query", store, "--var", "lifetime_del", "--sel", "spacing=15")
    assert p.returncode == 0 and p.stdout.splitlines()[2].split()[:2] == ["0", "NaN"], p.stdout
    p = cli_here(capsys, "query", store, "--var", "lifetime_del", "--sel", "spacing=15", "--format", "json")
    assert json.loads(p.stdout)[0]["lifetime_del"] is None


def test_resubmit_of_finished_store_computes_nothing(reference, tiny):
    study, cache = tiny
    store, _ = reference
    p = submit(study, store, cache, "--workers", "1")
    assert p.returncode == 0, p.stderr
    # failed cases (the infeasible design) are retried; done cases are not
    assert "12 already done; computing 6 cases in 2 wind-speed tasks over 1 designs" in p.stderr
    assert "0 hydrodynamic solves" in p.stderr


def test_other_study_refused(reference, tmp_path):
    store, _ = reference
    other = tmp_path / "other.toml"
    other.write_text(TINY.replace("max_outer = 10", "max_outer = 9"))
    before = sorted(p.stat().st_mtime_ns for p in Path(store).rglob("*") if p.is_file())
    p = submit(other, store, tmp_path / "h")
    assert p.returncode == 2 and "different study definition" in p.stderr
    assert "differing: iteration.max_outer (store 10, this study 9))" in p.stderr, p.stderr  # names what changed
    assert sorted(p.stat().st_mtime_ns for p in Path(store).rglob("*") if p.is_file()) == before


def test_one_worker_equals_two_workers(reference, tiny, tmp_path):
    study, cache = tiny
    store = tmp_path / "one.zarr"
    p = submit(study, store, cache, "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert_identical(reference[0], store)


def _case_flags(store):
    try:
        g = zarr.open_group(str(store), mode="r", use_consolidated=False)
        return np.asarray(g["case_status"][...])
    except Exception:  # store not allocated yet
        return None


def _kill_when_started(proc, store, victim):
    """SIGKILL the client (or one worker) once the first wind-speed task has written its flags."""
    deadline = time.time() + 600
    while time.time() < deadline:
        flags = _case_flags(store)
        if flags is not None and np.any(flags[1:] == 1):
            break
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    else:
        pytest.fail("no wind-speed task wrote its flags within 600 s")
    assert proc.poll() is None, "the run finished before the kill"
    done_at_kill = int(np.sum(_case_flags(store) == 1))
    assert done_at_kill < 18, "every case was done before the kill"
    if victim == "client":
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        # the orphaned worker processes lose their scheduler; make sure none still writes
        for child in [p for p in psutil.process_iter(["pid"]) if _in_session(p, proc.pid)]:
            child.wait(timeout=60) if child.is_running() else None
    else:
        workers = [c for c in psutil.Process(proc.pid).children(recursive=True) if "spawn" in " ".join(c.cmdline())]
        assert workers, "no worker processes found"
        workers[0].send_signal(signal.SIGKILL)
    return done_at_kill


def _in_session(p, sid):
    try:
        return os.getsid(p.pid) == sid and p.pid != sid
    except (ProcessLookupError, PermissionError):
        return False


def _wait_session_gone(sid, timeout=90):
    end = time.time() + timeout
    while time.time() < end:
        if not any(_in_session(p, sid) for p in psutil.process_iter()):
            return
        time.sleep(0.2)
    for p in psutil.process_iter():
        if _in_session(p, sid):
            p.kill()


def test_kill_client_midway_then_resume_is_bit_identical(reference, tiny, tmp_path):
    study, cache = tiny
    store = tmp_path / "killed.zarr"
    proc = submit(study, store, cache, "--workers", "2", wait=False)
    done_at_kill = _kill_when_started(proc, store, "client")
    _wait_session_gone(proc.pid)
    flags = _case_flags(store)
    n_done = int(np.sum(flags == 1))
    assert 0 < n_done < 12, f"kill did not land midway ({n_done} done)"
    p = submit(study, store, cache, "--workers", "2")
    assert p.returncode == 0, p.stderr
    n_todo = 18 - n_done
    assert f"{n_done} already done; computing {n_todo} cases" in p.stderr, (done_at_kill, p.stderr)
    assert "0 hydrodynamic solves" in p.stderr
    assert_identical(reference[0], store)


def test_kill_worker_midway_run_still_finishes_identically(reference, tiny, tmp_path):
    study, cache = tiny
    store = tmp_path / "worker_killed.zarr"
    proc = submit(study, store, cache, "--workers", "2", wait=False)
    _kill_when_started(proc, store, "worker")
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    _wait_session_gone(proc.pid)
    assert_identical(reference[0], store)


def test_a_damaged_store_is_refused_with_one_line(reference, tiny, tmp_path, capsys):
    """A store with an array deleted (by hand, or a copy cut short) is refused by every command
    with one line naming what is missing, not a KeyError traceback later (status and submit), nor
    a report calling its cases pending (found in a user-level review, 2026-12-24)."""
    import shutil

    broken = tmp_path / "broken.zarr"
    shutil.copytree(reference[0], broken)
    shutil.rmtree(broken / "case_status")
    shutil.rmtree(broken / "std")
    for args in (("status", broken), ("query", broken, "--var", "lifetime_del"), ("report", broken, "--out", tmp_path / "r")):
        p = cli_here(capsys, *args)
        assert p.returncode == 2 and "Traceback" not in p.stderr, (args, p.stderr)
        assert "is damaged: 2 of its arrays are missing (case_status, std)" in p.stderr, p.stderr
    assert not (tmp_path / "r").exists()
    p = submit(tiny[0], broken, tiny[1])
    assert p.returncode == 2 and "is damaged" in p.stderr and "Traceback" not in p.stderr, p.stderr
    # one array for the store: the store's directory is named (zarr's "An array already exists" before)
    shutil.rmtree(broken / "lifetime_del")
    p = cli_here(capsys, "query", reference[0] / "lifetime_del", "--var", "lifetime_del")
    assert p.returncode == 2 and f"is one array of a store, not a study store: give the store's directory ({reference[0]})" in p.stderr
    # a zarr array on its own: its directory is not named, it is no store either (CLI review 2026-12-25)
    import zarr

    zarr.open_array(str(tmp_path / "alone.zarr"), mode="w", shape=(3,), dtype="f8")
    p = cli_here(capsys, "status", tmp_path / "alone.zarr")
    assert p.returncode == 2 and "alone.zarr is a zarr array, not a study store" in p.stderr, p.stderr
    p = cli_here(capsys, "status", broken)
    assert "is damaged: 3 of its arrays are missing" in p.stderr
    shutil.copytree(reference[0], tmp_path / "one.zarr")
    shutil.rmtree(tmp_path / "one.zarr" / "std")
    assert "is damaged: 1 of its arrays is missing (std)" in cli_here(capsys, "status", tmp_path / "one.zarr").stderr


def test_a_store_of_an_older_cube_format_is_refused_as_older_not_damaged(reference, tmp_path, capsys):
    """A store written before a layout change (cube format below this code's) is named as
    written by an older version, with what to do; and status shows the store's model digest
    and whether it is this code's (a walkthrough of 2026-12-25 found a format-4 store called
    damaged, its new arrays missing, and no model digest in status)."""
    import shutil
    import warnings

    from pipeline import cube

    p = cli_here(capsys, "status", reference[0], "--json")
    info = json.loads(p.stdout)
    assert p.returncode == 0 and info["model_digest_matches_this_code"] is True and len(info["model_digest"]) == 64
    old = tmp_path / "old.zarr"
    shutil.copytree(reference[0], old)
    group = zarr.open_group(str(old), mode="r+")
    group.attrs["cube_format"] = cube.CUBE_FORMAT - 1
    with warnings.catch_warnings():  # zarr's note that consolidated metadata is not in the v3 spec
        warnings.simplefilter("ignore")
        zarr.consolidate_metadata(str(old))  # readers open the consolidated copy, as the pipeline writes it
    for args in (("status", old), ("query", old, "--var", "lifetime_del"), ("report", old, "--out", tmp_path / "r")):
        p = cli_here(capsys, *args)
        assert p.returncode == 2 and "Traceback" not in p.stderr and "damaged" not in p.stderr, (args, p.stderr)
        assert f"written by an older version of the pipeline (cube format {cube.CUBE_FORMAT - 1}" in p.stderr, p.stderr
        assert "new --store" in p.stderr, p.stderr
    group.attrs["cube_format"] = cube.CUBE_FORMAT + 1  # a newer one is not called older
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        zarr.consolidate_metadata(str(old))
    p = cli_here(capsys, "status", old)
    assert p.returncode == 2 and "written by another version" in p.stderr, p.stderr
    # a store of other code: status shows the store's digest, not this code's, and says so
    group.attrs["cube_format"] = cube.CUBE_FORMAT
    group.attrs["model_digest"] = "0" * 64
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        zarr.consolidate_metadata(str(old))
    info = json.loads(cli_here(capsys, "status", old, "--json").stdout)
    assert info["model_digest"] == "0" * 64 and info["model_digest_matches_this_code"] is False
    assert "model:   digest 000000000000 (not this code's" in cli_here(capsys, "status", old).stdout


def test_a_store_with_unreadable_metadata_or_chunks_is_refused_with_one_line(reference, tiny, tmp_path, capsys):
    """An array whose metadata is not JSON is refused like a missing one; a chunk that does not
    decode (overwritten, cut short) stops the command that reads it with one line naming the
    store, and the commands that do not read it still work (audit of 2026-12-24: tracebacks)."""
    import shutil

    bad_metadata = tmp_path / "metadata.zarr"
    shutil.copytree(reference[0], bad_metadata)
    (bad_metadata / "std" / "zarr.json").write_text("garbage{")
    for args in (("status", bad_metadata), ("query", bad_metadata, "--var", "std")):
        p = cli_here(capsys, *args)
        assert p.returncode == 2 and "Traceback" not in p.stderr, (args, p.stderr)
        assert "is damaged: 1 of its arrays is unreadable (std: JSONDecodeError)" in p.stderr, p.stderr
    bad_chunk = tmp_path / "chunk.zarr"
    shutil.copytree(reference[0], bad_chunk)
    chunks = sorted(p for p in (bad_chunk / "lifetime_del").rglob("*") if p.is_file() and p.name != "zarr.json")
    assert chunks
    chunks[0].write_bytes(b"not a zstd frame")
    for args in (("query", bad_chunk, "--var", "lifetime_del"), ("report", bad_chunk, "--out", tmp_path / "r")):
        p = cli_here(capsys, *args)
        assert p.returncode == 2 and "Traceback" not in p.stderr, (args, p.stderr)
        assert "is damaged: a chunk cannot be read" in p.stderr and str(bad_chunk) in p.stderr, p.stderr
    assert cli_here(capsys, "status", bad_chunk).returncode == 0  # status reads only the status arrays
    # a bad chunk of a status array: one line, without the event-loop noise zarr's own reads printed
    bad_status = tmp_path / "status.zarr"
    shutil.copytree(reference[0], bad_status)
    chunks = sorted(p for p in (bad_status / "case_status").rglob("*") if p.is_file() and p.name != "zarr.json")
    chunks[0].write_bytes(b"not a zstd frame")
    p = subprocess.run([sys.executable, "-m", "pipeline", "status", str(bad_status)], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "is damaged: a chunk cannot be read" in p.stderr, p.stderr
    p = submit(tiny[0], bad_status, tiny[1])  # its first read of the flags (a traceback until review 2026-12-24)
    assert p.returncode == 2 and "is damaged: a chunk cannot be read" in p.stderr and "Traceback" not in p.stderr, p.stderr
    bad_flags = tmp_path / "aggregate.zarr"  # read when the submit flags its aggregates pending, on the cluster
    shutil.copytree(reference[0], bad_flags)
    chunks = sorted(p for p in (bad_flags / "aggregate_status").rglob("*") if p.is_file() and p.name != "zarr.json")
    chunks[0].write_bytes(b"not a zstd frame")
    p = submit(tiny[0], bad_flags, tiny[1])
    assert p.returncode == 2 and "is damaged: a chunk cannot be read" in p.stderr and "Traceback" not in p.stderr, p.stderr
    # metadata that is JSON but not an array's
    (bad_metadata / "std" / "zarr.json").write_text('{"zarr_format": 3, "node_type": "group"}')
    p = cli_here(capsys, "status", bad_metadata)
    assert p.returncode == 2 and "(std: not an array)" in p.stderr, p.stderr


def test_report_hull_shapes_are_drawn_from_the_stored_designs(reference, tmp_path):
    """The report's hull shapes, drawn from the store's hull variables, are the drawing of the
    model's own designs (same pixels): the store-to-drawing adapter reads the right fields and
    marks the infeasible design."""
    from matplotlib.image import imread

    from model.hull import design_platform
    from model.validation import InfeasibleDesignError
    from pipeline.report import figure_hull_shapes
    from pipeline.report_hull import figure_hull_shapes as draw, infeasible_mark
    from pipeline.store import open_dataset

    store, _ = reference
    ds = open_dataset(store)
    figure_hull_shapes(ds, tmp_path / "from_store.png")
    designs, marks = [], []
    for d, h in zip(ds["spacing"].values, ds["heave_plate_height"].values):
        try:
            designs.append(design_platform(float(d), float(h)).to_dict())
        except InfeasibleDesignError as err:
            marks.append((float(d), float(h), infeasible_mark(str(err))))
    assert marks == [(15.0, 1.0, "no draft\n<= 80 m\nreaches C55")]
    draw(designs, tmp_path / "from_model.png", marks)
    np.testing.assert_array_equal(imread(tmp_path / "from_store.png"), imread(tmp_path / "from_model.png"))


def test_a_bad_tracking_tsr_is_refused_before_the_panel_solve(tmp_path, capsys):
    """--tracking-tsr out of range on a floating design was refused only after a cold panel
    solve of minutes (review 2026-12-25): now before it, with an empty cache."""
    p = cli_here(capsys, "linearize", "--spacing", 24, "--heave-plate-height", 4.5, "--wind-speed", 13.9,
                 "--tracking-tsr", 20, "--cache-dir", tmp_path / "empty")
    assert p.returncode == 2 and "--tracking-tsr = 20.0 is not allowed" in p.stderr, p.stderr
    assert "solving the hydrodynamics" not in p.stderr and not any((tmp_path / "empty").glob("*.nc"))


def test_a_wind_speed_off_table_6_asks_only_for_what_is_missing(capsys):
    """It said "give --hs and --tp" with --tp given (review 2026-12-25)."""
    base = ("case", "--spacing", 24, "--heave-plate-height", 4.5, "--wind-speed", 7.3)
    p = cli_here(capsys, *base, "--tp", 9)
    assert p.returncode == 2 and p.stderr.rstrip().endswith("give --hs"), p.stderr
    p = cli_here(capsys, *base)
    assert p.returncode == 2 and p.stderr.rstrip().endswith("give --hs and --tp"), p.stderr


def test_report_refuses_an_output_directory_inside_the_store(reference, capsys):
    """--out equal to the store or inside it put report.md and the figures among the arrays
    (review 2026-12-25): refused before anything is written."""
    store, _ = reference
    before = sorted(p.name for p in store.iterdir())
    for out in (store, store / "report"):
        p = cli_here(capsys, "report", store, "--out", out)
        assert p.returncode == 2 and "is inside the store" in p.stderr, p.stderr
    assert sorted(p.name for p in store.iterdir()) == before


def test_report_renders_with_failed_design_and_marks_gaps(reference, tmp_path):
    """The tiny study has an infeasible design (d = 15 m, h_hp = 1 m) and not the paper's
    optimum: the report still writes every figure, lists the gap and marks the claims that need
    the optimum as not available (nothing asserted from constants)."""
    store, _ = reference
    out = tmp_path / "report"
    p = cli("report", store, "--out", out)
    assert p.returncode == 0, p.stderr
    for name in ("design_space.png", "hull_shapes.png", "weighted_response.png", "spectra.png", "harmonic_response.png", "u_min.png", "modes.png"):
        assert (out / name).stat().st_size > 10_000, name
    assert (out / "tradeoff.png").stat().st_size > 10_000
    page = (out / "report.md").read_text()
    assert "design d = 15 m, h_hp = 1 m: failed" in page
    # every claim row says where the docs discuss it (the table's last column)
    table = page.split("## The paper's claims")[1].split("\n\n")[2].splitlines()[2:]
    assert len(table) > 10
    assert [row for row in table if not row.rstrip(" |").rsplit("| ", 1)[1].startswith(("docs/", "not modelled"))] == []
    assert "The turbulence is rotationally sampled at each operating point's rotor speed" in page  # the default
    # the ranking: every design with aggregates, least DEL first, the infeasible one not ranked
    import csv

    with open(out / "ranking.csv") as fh:
        listed = list(csv.DictReader(fh))
    ranked = [r for r in listed if r["rank"]]
    assert [(r["spacing_m"], r["heave_plate_height_m"], r["not_ranked"]) for r in listed if not r["rank"]] == [
        ("15.0", "1.0", "infeasible (no hull within the design bounds)")]
    dels = [float(r["lifetime_del_mnm"]) for r in ranked]
    assert len(ranked) >= 2 and dels == sorted(dels)
    stored = _arrays(store, "lifetime_del")["lifetime_del"]
    assert sorted(dels) == pytest.approx(sorted(v / 1e6 for v in stored if np.isfinite(v)), rel=1e-12)  # MN m
    assert "- d = 15 m, h_hp = 1 m: infeasible (no hull within the design bounds)" in page
    assert ("| Optimum's lifetime DEL relative to onshore | about 1.5 | the paper's optimum (d = 24 m, h_hp = 4.5 m) is "
            "not in this study's grid | not available | docs/response.md finding 6 |") in page
    assert "| Design with the minimum lifetime tower-base DEL |" in page
    # every claims row has its five cells: the bars of a norm (||g_d||) are escaped
    import re
    rows = [l for l in page.splitlines() if l.startswith("| ") and "U*min" in l]  # per reading: wave, predictor, wind
    assert len(rows) == 6 and any("\\|\\|g_d\\|\\|" in l for l in rows)
    assert all(len(re.findall(r"(?<!\\)\|", l)) == 6 for l in rows), rows
    # The controller section: per above-rated wind speed, the store's limits counted.
    limit, = _arrays(store, "controller_limit").values()
    import xarray as xr
    winds = xr.open_zarr(store)["wind_speed"].values
    assert any(limit[:, j].any() for j in range(winds.size))  # the tiny study has an above-rated wind speed
    for j, v in enumerate(winds):
        tuned = [x for x in limit[:, j] if x]
        if tuned:
            line = next(l for l in page.splitlines() if l.startswith(f"- v = {v:g} m/s: omega_c"))
            for name in set(tuned):
                assert f"{name} ({tuned.count(name)})" in line, line


def test_report_of_an_interrupted_store_says_pending_not_missing(tiny, tmp_path):
    """Before any task ran, the claims said "not in the store" and the Gaps lines ended in an
    empty reason (walkthrough review 2026-12-17): pending results say how to get them."""
    import xarray as xr

    from pipeline import report
    from pipeline.store import create_store

    study = _tiny_study(tiny)
    store = tmp_path / "pending.zarr"
    create_store(store, study)
    ds = xr.open_zarr(store)
    lines = report.gaps(ds)
    assert lines and all(line.endswith("pending (run submit again to resume)") for line in lines), lines
    assert report._why_missing(ds, 0, ("aggregate_status", "onshore_aggregate_status")) == "pending (run submit again to resume)"
    # the whole report renders before anything ran: every figure written, the hulls marked pending
    page = report.write_report(ds, tmp_path / "report").read_text()
    assert (tmp_path / "report" / "hull_shapes.png").stat().st_size > 5_000
    assert "No design has lifetime aggregates." in page and "pending (run submit again to resume)" in page


# ---- defects fixed: errors stored per task, resume, indicators, query, CLI paths -----------------

def _tiny_study(tiny):
    from pipeline.study import load_study

    return load_study(tiny[0])


def _arrays(store, *names):
    from pipeline.store import read_arrays

    return read_arrays(str(store), list(names))


def test_case_time_domain_uses_the_drag_fixed_point(reference, tiny, monkeypatch, capsys):
    """`case --time-domain` gives the nonlinear model the frequency domain's fixed-point C_D
    (KC-dependent heave plates), not the nodes' initial values."""
    import pipeline.commands.case as case_cmd
    from model import time_domain
    from model.environment import LoadCase
    from model.load_case import solve_wind_speed
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))  # d = 24 m, h_hp = 1 m from the session cache
    monkeypatch.setattr(case_cmd, "model_for", lambda args: dm)
    seen, real = {}, time_domain.simulate

    def spy(*args, **kwargs):
        seen.update(kwargs)
        return real(*args, **{**kwargs, "transient": 5.0})

    monkeypatch.setattr(time_domain, "simulate", spy)
    rc = main(["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--tp", "9.5",
               "--time-domain", "--duration", "10", "--cache-dir", str(tiny[1]), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc in (0, 1) and "time_domain" in out
    expected = solve_wind_speed(dm, [LoadCase(13.9, 3.0, 9.5, 1.0)]).cases[0].drag_coefficients
    assert seen.get("drag_coefficients") is not None
    np.testing.assert_array_equal(seen["drag_coefficients"], expected)
    assert not np.array_equal(expected, dm.nodes.drag_coefficient)  # the fixed point moved the plates' C_D
    # a 10 s record is compared with the FD spectra through a 10 s record's window, not with the
    # one-hour statistics (review 2026-12-24: a 200 s run's "TD/FD 0.59" in surge)
    td = out["time_domain"]
    for name in ("surge", "pitch", "tower_base_moment"):
        assert td["fd_std_of_this_record"][name] < (0.5 if name != "tower_base_moment" else 1) * out["std"][name], name
        assert td["std_ratio_to_fd"][name] == pytest.approx(td["std"][name] / td["fd_std_of_this_record"][name], rel=1e-12)
    for name in out["std"]:  # the record's extremes bracket its mean (to its round-off: a constant torque)
        slack = 1e-12 * abs(td["mean"][name])
        assert td["min"][name] - slack <= td["mean"][name] <= td["max"][name] + slack, name
    assert td["max"]["rotor_speed"] > td["mean"]["rotor_speed"]


def test_case_second_order_aero_flag_reaches_the_solver_and_the_json(tiny, monkeypatch, capsys):
    """`case --second-order-aero` solves with the second-order aerodynamic response: its STDs are
    the linear ones plus its own (variances add) and the JSON reports both."""
    import pipeline.commands.case as case_cmd
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))
    monkeypatch.setattr(case_cmd, "model_for", lambda args: dm)
    args = ["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--tp", "9.5", "--json"]
    assert main(args) in (0, 1)
    linear = json.loads(capsys.readouterr().out)
    assert main(args + ["--second-order-aero"]) in (0, 1)
    second = json.loads(capsys.readouterr().out)
    assert linear["second_order_aero"] is False and "second_order" not in linear and second["second_order_aero"] is True
    assert linear["rotor"] == {"induction_correction": "buhl", "tracking_tsr": None}  # the model's rotor, recorded
    assert linear["rotational_sampling"] == "operating"
    # below rated (7.1 m/s: the rotor at 6 rpm) sampling at the rated speed moves the wind's 3P
    low = ["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "7.1", "--tp", "8", "--json"]
    runs = {}
    for rule in ("operating", "rated"):
        assert main(low + ["--rotational-sampling", rule]) in (0, 1)
        runs[rule] = json.loads(capsys.readouterr().out)
        assert runs[rule]["rotational_sampling"] == rule
    assert runs["rated"]["del_tower_base"] != pytest.approx(runs["operating"]["del_tower_base"], rel=1e-3)
    for name in ("pitch", "tower_base_moment", "rotor_speed"):
        total = math.hypot(linear["std"][name], second["second_order"]["std"][name])
        assert second["std"][name] == pytest.approx(total, rel=1e-9), name
        assert second["std"][name] > linear["std"][name]
    assert second["del_tower_base"] > linear["del_tower_base"]


def test_case_time_domain_is_printed_and_reports_progress(reference, tiny, monkeypatch, capsys):
    """Without --json, `case --time-domain` prints the time-domain statistics next to the
    frequency domain's (it printed only the latter after minutes of simulation; walkthrough
    review), and its progress goes to stderr."""
    import pipeline.commands.case as case_cmd
    from model import time_domain
    from model.coupled import OUTPUT_NAMES
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))
    monkeypatch.setattr(case_cmd, "model_for", lambda args: dm)
    monkeypatch.setattr(case_cmd, "TRANSIENT", 5.0)
    real = time_domain.simulate
    monkeypatch.setattr(time_domain, "simulate", lambda *a, **k: real(*a, **{**k, "time_step": 0.1}))
    tops = []  # the table-edge check gets the model's table top; its warning is printed
    monkeypatch.setattr(time_domain, "pitch_beyond_table_warning", lambda ts, top: tops.append(top) or "stand-in warning")
    rc = main(["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--tp", "9.5",
               "--time-domain", "--duration", "20"])
    captured = capsys.readouterr()
    assert rc in (0, 1)
    assert tops == [pytest.approx(math.radians(30.0))] and "  warning: stand-in warning" in captured.out
    lines = captured.out.splitlines()
    (head,) = [i for i, line in enumerate(lines) if line.startswith("time domain (20 s after a 5 s transient, seed 1)")]
    assert "seen through a 20 s record's window" in lines[head]
    td_rows = [line for line in lines[head + 1:] if "TD/FD" in line and "rainflow" not in line]
    assert [line.split()[0] for line in td_rows] == list(OUTPUT_NAMES)
    assert lines[-1].startswith("  tower-base DEL (rainflow, m=4, 1 Hz eq.)")
    progress = [line for line in captured.err.splitlines() if line.startswith("time domain:")]
    assert progress[0].startswith("time domain:   0 % of 25 s") and progress[-1].startswith("time domain: 100 %")


def _failing_solve(real):
    """solve_wind_speed whose first case comes back not converged, as the reference gains on a
    deep draft do (closed loop unstable with the fixed-point drag)."""
    import dataclasses

    def solve(*args, **kwargs):
        result = real(*args, **kwargs)
        bad = dataclasses.replace(result.cases[0], converged=False, message="closed loop unstable with the fixed-point drag")
        return dataclasses.replace(result, cases=[bad, *result.cases[1:]], converged=False)

    return solve


def test_case_table_names_why_a_case_failed(reference, tiny, monkeypatch, capsys):
    """Without --json, a failed case said only converged=False above a normal-looking table
    (walkthrough review 2026-12-17): it now prints the reason and says the statistics are not
    meaningful, and exits 1."""
    import pipeline.commands.case as case_cmd
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))
    monkeypatch.setattr(case_cmd, "model_for", lambda args: dm)
    monkeypatch.setattr(case_cmd, "solve_wind_speed", _failing_solve(case_cmd.solve_wind_speed))
    rc = main(["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--tp", "9.5"])
    out = capsys.readouterr().out
    assert rc == 1
    assert "NOT CONVERGED: closed loop unstable with the fixed-point drag; the statistics below are not meaningful" in out


def test_case_table_shows_a_round_off_mean_as_zero(tiny, monkeypatch, capsys):
    """The tower-top acceleration's mean is the static solve's round-off (about 1e-13 m/s^2): the
    table shows 0, --json the computed value; a mean that is not round-off prints as computed."""
    import re

    import pipeline.commands.case as case_cmd
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))
    monkeypatch.setattr(case_cmd, "model_for", lambda args: dm)
    args = ["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--tp", "9.5"]
    assert main([*args, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert abs(data["mean"]["tower_top_acceleration"]) < 1e-9 * data["std"]["tower_top_acceleration"]
    assert main(args) == 0
    table = capsys.readouterr().out
    assert re.search(r"tower_top_acceleration +mean  0  std ", table), table
    assert re.search(r"pitch +mean  0\.04\d* ", table), table


def test_indicators_take_the_rotational_sampling_rule(tiny, monkeypatch, capsys):
    """`indicators --rotational-sampling rated` solves its drag case with that rule, as a study's
    indicators task does with its [response] section, and says so in the JSON."""
    import pipeline.commands.indicators as ind_cmd
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))
    monkeypatch.setattr(ind_cmd, "model_for", lambda args: dm)
    seen, real = [], ind_cmd.solve_wind_speed

    def recording(*args, **kwargs):
        seen.append(kwargs.get("rotational_sampling"))
        return real(*args, **kwargs)

    monkeypatch.setattr(ind_cmd, "solve_wind_speed", recording)
    assert main(["indicators", "--spacing", "24", "--heave-plate-height", "1", "--rotational-sampling", "rated", "--json"]) == 0
    assert seen == ["rated"] and json.loads(capsys.readouterr().out)["rotational_sampling"] == "rated"


def test_indicators_of_a_failed_case_are_refused(reference, tiny, monkeypatch, capsys):
    """`indicators` printed the harmonic response of an unstable closed loop with exit 0 (the
    store marks the same analysis failed; walkthrough review 2026-12-17)."""
    import pipeline.commands.indicators as ind_cmd
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))
    monkeypatch.setattr(ind_cmd, "model_for", lambda args: dm)
    monkeypatch.setattr(ind_cmd, "solve_wind_speed", _failing_solve(ind_cmd.solve_wind_speed))
    rc = main(["indicators", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--json"])
    captured = capsys.readouterr()
    assert rc == 1 and captured.out == ""
    assert "closed loop unstable with the fixed-point drag; no indicators for this case" in captured.err


def test_task_exception_is_stored_as_failed_and_the_study_carries_on(reference, tiny, tmp_path, monkeypatch):
    """A task raising an error the model does not report (here the cache write of design 1:
    NotADirectoryError) marks that design's regions failed with the message; the other designs,
    the onshore reference and the aggregates still run."""
    from distributed import Client

    from pipeline import schedule
    from pipeline.store import create_store

    study, cache = _tiny_study(tiny), str(tiny[1])
    store = tmp_path / "raised.zarr"
    create_store(store, study)
    real = schedule._hydro

    def hydro(s, design, cache_dir):
        if design.spacing == 20.0:
            raise NotADirectoryError(20, "Not a directory", "/dev/null/cache/hydro-x.nc")
        return real(s, design, cache_dir)

    monkeypatch.setattr(schedule, "_hydro", hydro)
    logs = []
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        summary = schedule.run_study(client, study, str(store), cache_dir=cache, progress=False, log=logs.append)
    assert [e.split(":")[0] for e in summary.task_errors] == ["design-1"], summary.task_errors
    assert any("design-1 raised NotADirectoryError" in m for m in logs)
    ds = xr.open_zarr(store).load()
    assert list(ds.design_status.values) == [2, 2, 1]
    assert "NotADirectoryError" in str(ds.design_message.values[1]) and np.isnan(float(ds.hull_draft[1]))
    assert bool((ds.case_status[1] == 2).all())
    assert all("NotADirectoryError" in str(m) for m in ds.case_message.values[1].ravel())
    assert int(ds.indicator_status[1]) == 2 and "NotADirectoryError" in str(ds.indicator_message.values[1])
    assert bool((ds.case_status[2] == 1).all()) and int(ds.aggregate_status[2]) == 1
    ref = xr.open_zarr(reference[0])
    np.testing.assert_allclose(ds.del_tower_base.values[2], ref.del_tower_base.values[2], rtol=1e-12)
    info = collect(str(store))
    assert info["complete"] and info["cases"] == {"total": 18, "done": 6, "failed": 12, "pending": 0}


def test_dependent_tasks_that_solve_the_panel_model_again_are_counted_and_said(reference, tiny, tmp_path, monkeypatch):
    """Workers that do not see the design task's cache entry (an unshared or unwritable cache)
    solve the hydrodynamics again in their wind-speed, indicator and time-domain tasks: minutes
    each, silent until the cache review of 2026-12-25. Simulated by every lookup reporting a
    solve; one worker builds each feasible design's model once (memoised), so 2 re-solves."""
    from distributed import Client

    from pipeline import schedule
    from pipeline.store import create_store

    study, cache = _tiny_study(tiny), str(tiny[1])
    store = tmp_path / "unshared.zarr"
    create_store(store, study)
    real = schedule._hydro

    def hydro(s, design, cache_dir):
        ds = real(s, design, cache_dir).copy()
        ds.attrs["cache_hit"] = 0
        return ds

    monkeypatch.setattr(schedule, "_hydro", hydro)
    monkeypatch.setattr(schedule, "_MODELS", {})
    logs = []
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        summary = schedule.run_study(client, study, str(store), cache_dir=cache, progress=False, log=logs.append)
    assert summary.hydro_resolved == 2 and summary.hydro_solved == 2  # design 0 (d = 15 m, h_hp = 1 m) is infeasible
    assert sum(r.get("hydro_resolved", 0) for r in summary.results if r["task"] in ("wind", "indicators")) == 2
    assert any(m.startswith("warning: 2 dependent task(s) found no cache entry") for m in logs), logs
    ref = xr.open_zarr(reference[0])
    np.testing.assert_allclose(xr.open_zarr(store).del_tower_base.values[1:], ref.del_tower_base.values[1:], rtol=1e-12)


def test_dependent_solves_are_counted_per_task_with_threads_side_by_side():
    """Two tasks running at once in one worker process (--nthreads 2) each report their own
    re-solve, not each other's (diff review 2026-12-25: 2 + 2 for 2 solves)."""
    import threading

    from pipeline import schedule

    started = threading.Barrier(2)

    @schedule._counting_dependent_solves
    def task():
        started.wait()  # both inside their task before either solves
        schedule._DEPENDENT_SOLVES.count = getattr(schedule._DEPENDENT_SOLVES, "count", 0) + 1
        started.wait()  # both solved before either returns
        return {}

    results = []
    threads = [threading.Thread(target=lambda: results.append(task())) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [r["hydro_resolved"] for r in results] == [1, 1]


def test_an_interrupted_resume_leaves_the_recomputed_designs_aggregates_pending(reference, tiny, tmp_path, monkeypatch):
    """A store whose design 2 had a failed wind speed (so its aggregates failed) is resumed and
    stopped after the cases, before the aggregation: the aggregates of design 2 (and of the
    infeasible design 0, whose failed cases every resume recomputes) are pending then,
    and `status` is not complete (it said "complete" with the stale failed flag; review
    2026-12-24); the other designs' aggregates are kept. The next resume aggregates them."""
    import shutil

    from distributed import Client

    from pipeline import cube, schedule
    from pipeline.store import write_region

    study, cache = _tiny_study(tiny), str(tiny[1])
    store = tmp_path / "stale.zarr"
    shutil.copytree(reference[0], store)
    write_region(store, {"case_status": ((2, 0, slice(None)), cube.FAILED), "aggregate_status": ((2,), cube.FAILED)})

    def interrupt(self):  # Ctrl-C after the last case, before the aggregation tasks
        raise KeyboardInterrupt

    monkeypatch.setattr(schedule.Progress, "close", interrupt)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        with pytest.raises(KeyboardInterrupt):
            schedule.run_study(client, study, str(store), cache_dir=cache, progress=False, log=lambda m: None)
        a = _arrays(store, "case_status", "aggregate_status")
        # design 0 (infeasible: its cases fail) is recomputed by every resume, so it is pending too
        assert bool((a["case_status"][1:] == cube.DONE).all()) and list(a["aggregate_status"]) == [0, 1, 0]
        info = collect(str(store))
        assert not info["complete"] and info["pending"]["aggregates"] == 2, info
        monkeypatch.undo()
        schedule.run_study(client, study, str(store), cache_dir=cache, progress=False, log=lambda m: None)
    assert list(_arrays(store, "aggregate_status")["aggregate_status"]) == [2, 1, 1]
    assert collect(str(store))["complete"]


def test_design_failing_on_resume_keeps_done_cases_and_clears_hull_values(reference, tiny, tmp_path, monkeypatch):
    """Resume with one case of design 2 pending: the design task re-runs and now fails. Cases
    done earlier stay done (their payload is valid); the pending one fails; hull_* is cleared."""
    import shutil

    from pipeline import cube, schedule
    from pipeline.store import write_region

    study = _tiny_study(tiny)
    store = tmp_path / "resume.zarr"
    shutil.copytree(reference[0], store)
    write_region(store, {"case_status": ((2, 0, 1), cube.PENDING)})
    before = _arrays(store, "case_message")["case_message"][2]

    def broken(*args):
        raise RuntimeError("solver crashed")

    monkeypatch.setattr(schedule, "_hydro", broken)
    r = schedule.design_task(study, str(store), 2, str(tiny[1]))
    assert not r["ok"]
    a = _arrays(store, "case_status", "case_message", "design_status", "design_message",
                *(f"hull_{n}" for n in cube.HULL_FIELDS))
    assert a["case_status"][2].tolist() == [[1, 2, 1], [1, 1, 1]]
    assert a["case_message"][2, 0, 1] == "design failed: RuntimeError: solver crashed"
    done = a["case_status"][2] == 1
    assert [str(m) for m in a["case_message"][2][done]] == [str(m) for m in before[done]]
    assert int(a["design_status"][2]) == 2 and "solver crashed" in str(a["design_message"][2])
    assert all(np.isnan(a[f"hull_{n}"][2]) for n in cube.HULL_FIELDS)
    assert all(np.isfinite(a[f"hull_{n}"][1]) for n in cube.HULL_FIELDS)  # other designs untouched


def test_kill_between_payload_and_flag_leaves_the_region_pending(reference, tiny, tmp_path, monkeypatch):
    """A wind speed that failed before is recomputed and the process dies after the payload and
    messages are written but before the completion flags: the region reads pending (recomputed
    on resume), not "failed" with the new run's empty message (review 2026-12-16)."""
    import shutil

    from pipeline import cube, schedule
    from pipeline.store import write_region

    study = _tiny_study(tiny)
    store = tmp_path / "killed.zarr"
    shutil.copytree(reference[0], store)
    region = (2, 1, slice(None))
    write_region(store, {"case_message": (region, np.array(["old failure"] * 3, dtype=object)),
                         "case_status": (region, np.full(3, cube.FAILED, "i1"))})
    real = schedule.write_region

    class Killed(BaseException):
        pass

    def dies_before_the_flag(path, values):
        flag = values.get("case_status")
        if flag is not None and np.any(np.asarray(flag[1]) != cube.PENDING):
            raise Killed
        real(path, values)

    monkeypatch.setattr(schedule, "write_region", dies_before_the_flag)
    with pytest.raises(Killed):
        schedule.wind_speed_task({"ok": True}, study, str(store), 2, 1, str(tiny[1]))
    a = _arrays(store, "case_status", "case_message", "del_tower_base")
    assert a["case_status"][2, 1].tolist() == [cube.PENDING] * 3
    assert a["case_status"][2, 0].tolist() == [cube.DONE] * 3  # the other wind speed untouched
    info = collect(str(store))
    assert info["cases"]["pending"] == 3 and info["cases"]["failed"] == 6  # d = 15 m infeasible: 6 failed


def test_indicators_not_converged_are_stored_failed(reference, tiny, tmp_path, monkeypatch):
    """indicator_status is done only for a converged analysis case (done = converged)."""
    import dataclasses

    import model.load_case
    from pipeline import schedule
    from pipeline.store import create_store

    assert int(xr.open_zarr(reference[0]).indicator_status[2]) == 1  # converged in the reference run
    study = _tiny_study(tiny)
    store = tmp_path / "indicators.zarr"
    create_store(store, study)
    real = model.load_case.solve_wind_speed

    def unstable(*args, **kwargs):
        r = real(*args, **kwargs)
        cases = tuple(dataclasses.replace(c, converged=False, message="closed loop unstable with the fixed-point drag")
                      for c in r.cases)
        return dataclasses.replace(r, cases=cases, converged=False)

    monkeypatch.setattr(model.load_case, "solve_wind_speed", unstable)
    r = schedule.indicators_task({"ok": True}, study, str(store), 2, str(tiny[1]))
    a = _arrays(store, "indicator_status", "indicator_message", "centre_of_rotation_z")
    assert not r["ok"] and int(a["indicator_status"][2]) == 2
    assert "closed loop unstable" in str(a["indicator_message"][2])
    assert np.isfinite(a["centre_of_rotation_z"][2]).any()  # payload kept, flagged failed


@pytest.fixture()
def shared_tp_store(tmp_path):
    """A store (no solves) whose two wind speeds share Tp = 8 s at different sea-state indices,
    with synthetic case values: del_tower_base = 100 i + 10 j + k, case_status done."""
    from pipeline.store import create_store, write_region
    from pipeline.study import load_study

    study_path = tmp_path / "shared_tp.toml"
    study_path.write_text(TINY.replace("peak_period = [[5.0, 8.0, 11.0], [7.0, 9.5, 12.0]]",
                                       "peak_period = [[5.0, 8.0, 11.0], [8.0, 9.5, 12.0]]"))
    study = load_study(study_path)
    store = tmp_path / "shared_tp.zarr"
    create_store(store, study)
    i, j, k = np.meshgrid(np.arange(3), np.arange(2), np.arange(3), indexing="ij")
    write_region(store, {"del_tower_base": ((slice(None),) * 3, (100.0 * i + 10 * j + k)),
                         "case_status": ((slice(None),) * 3, np.ones((3, 2, 3), "i1"))})
    return store


def test_query_sel_peak_period_prints_only_matching_rows(shared_tp_store, capsys):
    p = cli_here(capsys, "query", shared_tp_store, "--var", "del_tower_base", "--sel", "peak_period=8", "--format", "json")
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert [(r["design"], r["wind_speed"], r["sea_state"]) for r in rows] == [
        (i, w, s) for i in range(3) for w, s in ((7.1, 2), (13.9, 1))]
    assert all(r["peak_period"] == 8.0 for r in rows)
    assert [r["del_tower_base"] for r in rows] == [100.0 * i + 10 * j + k for i in range(3) for j, k in ((0, 1), (1, 0))]
    p = cli_here(capsys, "query", shared_tp_store, "--var", "case_status", "--sel", "peak_period=8", "--sel", "design=1",
            "--format", "csv")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(io.StringIO(p.stdout)))
    assert [(r["wind_speed"], r["sea_state"], r["peak_period"], r["case_status"]) for r in rows] == [
        ("7.1", "2", "8.0", "1"), ("13.9", "1", "8.0", "1")]  # only the matching rows; ints stay ints


def test_query_masks_results_that_are_not_done_unless_raw(shared_tp_store, capsys):
    """A failed case's payload (kept in the store for diagnosis) reads NaN with a note, as the
    report masks it, and --raw prints it; a value read off the table's six digits selects, and a
    value on no coordinate names the nearest ones (user review 2026-12-25)."""
    from pipeline import cube
    from pipeline.store import write_region

    status = np.ones((3, 2, 3), "i1")
    status[1, 0, 2] = cube.FAILED
    write_region(shared_tp_store, {"case_status": ((slice(None),) * 3, status)})
    args = ("query", shared_tp_store, "--var", "del_tower_base", "--sel", "design=1", "--sel", "wind_speed=7.1", "--format", "json")
    p = cli_here(capsys, *args)
    assert p.returncode == 0, p.stderr
    assert [r["del_tower_base"] for r in json.loads(p.stdout)] == [100.0, 101.0, None]
    assert "note: 1 value(s) of results not done (failed or pending) read NaN; --raw" in p.stderr
    p = cli_here(capsys, *args, "--raw")
    assert [r["del_tower_base"] for r in json.loads(p.stdout)] == [100.0, 101.0, 102.0] and "note" not in p.stderr
    p = cli_here(capsys, "query", shared_tp_store, "--var", "probability", "--format", "json")
    probability = json.loads(p.stdout)[0]["probability"]
    p = cli_here(capsys, "query", shared_tp_store, "--var", "del_tower_base", "--sel", f"probability={probability:.6g}",
                 "--sel", "design=0", "--format", "json")
    assert p.returncode == 0 and len(json.loads(p.stdout)) >= 1, p.stderr
    p = cli_here(capsys, "query", shared_tp_store, "--var", "psd", "--sel", "frequency=0.10001", "--sel", "design=0")
    assert p.returncode == 2 and "no such value (" in p.stderr and "nearest: " in p.stderr, p.stderr


def test_status_check_exit_status():
    """status --check: 0 complete (an infeasible design's failures do not count), 1 incomplete,
    3 complete with any other failure (review 2026-12-25: scripts could not tell them apart)."""
    from pipeline.commands.status import FAILED, INCOMPLETE, check_status

    infeasible = {"design": 0, "message": "InfeasibleDesignError: d = 15 m needs a draft beyond 80 m"}
    followed = {"design": 0, "message": "design failed: InfeasibleDesignError: ..."}
    info = {"complete": True, "failed_designs": [infeasible], "failed_cases": [followed], "failed_indicators": [followed],
            "failed_time_domain_runs": [], "failed_onshore_cases": []}
    assert check_status(info) == 0
    assert check_status({**info, "complete": False}) == INCOMPLETE
    assert check_status({**info, "failed_cases": [followed, {"design": 1, "message": "drag fixed point not converged"}]}) == FAILED
    assert check_status({**info, "failed_designs": [{"design": 0, "message": "RuntimeError: hydro"}]}) == FAILED
    assert check_status({**info, "failed_onshore_cases": [{"message": "unstable"}]}) == FAILED


def test_query_sel_of_a_dimension_the_variable_lacks_is_named(shared_tp_store, capsys):
    p = cli_here(capsys, "query", shared_tp_store, "--var", "onshore_lifetime_del", "--sel", "design=0")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip() == ("error: --sel design: onshore_lifetime_del has no dimension or coordinate 'design' "
                                "(dimensions: none, a scalar)")
    p = cli_here(capsys, "query", shared_tp_store, "--var", "onshore_std", "--sel", "spacing=24")
    assert p.returncode == 2 and "has no dimension or coordinate 'spacing' (dimensions: wind_speed, sea_state, output)" in p.stderr
    p = cli_here(capsys, "query", shared_tp_store, "--var", "std", "--sel", "colour=red")
    assert p.returncode == 2 and "unknown; use one of" in p.stderr and "design" in p.stderr


FIGURE_SUFFIXES = ".png, .pdf, .svg, .svgz, .eps, .ps, .jpg, .jpeg, .tif, .tiff, .webp"


def _no_compute(*args, **kwargs):
    raise AssertionError("computed before the output path was checked")


@pytest.mark.parametrize("argv,expected", [
    (["case", "--onshore", "--wind-speed", "17.9", "--spectra", "{tmp}"], "--spectra {tmp}: is a directory, give a file name"),
    (["case", "--onshore", "--wind-speed", "17.9", "--spectra", "{tmp}/no/x.nc"],
     "--spectra {tmp}/no/x.nc: directory {tmp}/no does not exist"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "17.9", "--tp", "10", "--cache-dir", "/dev/null/cache"],
     "--cache-dir /dev/null/cache: cannot create directory (/dev/null is not a directory)"),
    (["case", "--onshore", "--wind-speed", "17.9", "--plot", "{tmp}"], "--plot {tmp}: is a directory, give a file name"),
    # pgf needs a TeX install: it failed at the save, after the solve, with a traceback (review 2026-12-24)
    (["case", "--onshore", "--wind-speed", "17.9", "--plot", "{tmp}/x.pgf"],
     "--plot {tmp}/x.pgf: unknown figure format 'pgf'; give a file name ending in one of " + FIGURE_SUFFIXES),
    (["case", "--onshore", "--wind-speed", "17.9", "--plot", "{tmp}/spectra"],
     "--plot {tmp}/spectra: has no suffix; give a file name ending in one of " + FIGURE_SUFFIXES),
    (["case", "--onshore", "--wind-speed", "17.9", "--plot", ""], "--plot: the path is empty; give a file or directory name"),
    (["indicators", "--spacing", "24", "--heave-plate-height", "4.5", "--plot", "{tmp}/u.dat"],
     "--plot {tmp}/u.dat: unknown figure format 'dat'; give a file name ending in one of " + FIGURE_SUFFIXES),
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "{tmp}/x.nc", "--plot", "{tmp}/x.dat"],
     "--plot {tmp}/x.dat: unknown figure format 'dat'; give a file name ending in one of " + FIGURE_SUFFIXES),
    (["turbine", "--cp-table", "{tmp}"], "--cp-table {tmp}: is a directory, give a file name"),
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "{tmp}", "--cache-dir", "{tmp}/h"],
     "--out {tmp}: is a directory, give a file name"),
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "/dev/null/x.nc", "--cache-dir", "{tmp}/h"],
     "--out /dev/null/x.nc: cannot create directory /dev/null (/dev/null is not a directory)"),
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "{tmp}/x.nc", "--cache-dir", "/dev/null/c"],
     "--cache-dir /dev/null/c: cannot create directory (/dev/null is not a directory)"),
    # refused after "solving the hydrodynamics ..." was announced (user review 2026-12-24)
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "{tmp}/x.nc", "--cache-dir", "{tmp}/h",
      "--water-depth", "20"], "--water-depth = '20 m' is not allowed: expected deeper than the hull's draft 21.94 m"),
    # linearize and indicators went into a silent panel solve before failing at the cache write
    (["linearize", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--cache-dir", "/dev/null"],
     "--cache-dir /dev/null: exists and is not a directory"),
    (["indicators", "--spacing", "24", "--heave-plate-height", "4.5", "--cache-dir", "/dev/null"],
     "--cache-dir /dev/null: exists and is not a directory"),
    (["linearize", "--wind-speed", "13.9"], "--spacing and --heave-plate-height are required (the design)"),
    (["case", "--heave-plate-height", "4.5", "--wind-speed", "13.9"], "--spacing is required (the design)"),
    # a huge --duration ran into a 74.5 GiB allocation (walkthrough review 2026-12-17)
    (["case", "--onshore", "--wind-speed", "17.9", "--tp", "10", "--time-domain", "--duration", "1e9"],
     "duration = 1000000000.0 is not allowed: expected a finite value in [0.5, 86400] s (at least 10 time steps of 0.05 s)"),
    # a 0.1 s record printed STDs and a rainflow DEL (user-level review 2026-12-24); the study refused it
    (["case", "--onshore", "--wind-speed", "17.9", "--tp", "10", "--time-domain", "--duration", "0.1"],
     "duration = 0.1 is not allowed: expected a finite value in [0.5, 86400] s (at least 10 time steps of 0.05 s)"),
])
def test_bad_output_path_is_one_line_exit_2_before_computing(tmp_path, monkeypatch, capsys, argv, expected):
    import model.hydrodynamics
    import pipeline.commands.case as case_cmd
    import pipeline.hydro_cache
    from model import rotor
    from pipeline.cli import main

    for module, name in ((case_cmd, "solve_wind_speed"), (pipeline.hydro_cache, "cached_hydrodynamics"),
                         (model.hydrodynamics, "solve_hydrodynamics"), (rotor, "default_surfaces")):
        monkeypatch.setattr(module, name, _no_compute)
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {expected.format(tmp=tmp_path)}\n"


def test_case_plot_draws_the_spectra_with_rotor_and_wave_marks(tmp_path, capsys):
    from matplotlib.image import imread

    from pipeline.cli import main
    from pipeline.report import figure_case_spectra

    path = tmp_path / "onshore.png"
    assert main(["case", "--onshore", "--wind-speed", "17.9", "--plot", str(path)]) == 0
    assert f"written: {path} (spectra figure)" in capsys.readouterr().err
    image = imread(path)
    assert image.shape[0] > 800 and image[..., :3].std() > 0.05  # drawn (onshore: empty wave-only panels say so)
    f = np.geomspace(1e-3, 1.0, 50)
    flat = tmp_path / "synthetic.svg"
    import matplotlib

    with matplotlib.rc_context({"svg.fonttype": "none"}):  # text as text, so the labels can be read back
        marks = figure_case_spectra(f, {"pitch": 1 / (1 + (f / 0.04) ** 4), "heave": np.zeros_like(f)},
                                    {"pitch": "rad", "heave": "m"}, flat, "synthetic", rotor_speed=1.0, peak_period=10.0)
    assert marks == pytest.approx({"1P": 1 / (2 * np.pi), "3P": 3 / (2 * np.pi), "1/Tp": 0.1})  # Hz, from rad/s and s
    text = flat.read_text()
    assert "no response" in text and "1P" in text and "3P" in text and "1/Tp" in text


def test_other_os_errors_are_one_line_exit_2(tmp_path, monkeypatch, capsys):
    """An OSError past the checks (here a read-only file system at the write) is one line, status 2."""
    from model import rotor
    from pipeline.cli import main

    target = tmp_path / "cp.txt"

    def read_only(*args):
        raise OSError(30, "Read-only file system", str(target))

    monkeypatch.setattr(rotor, "format_rosco_table", read_only)
    assert main(["turbine", "--cp-table", str(target)]) == 2
    assert capsys.readouterr().err == f"error: {target}: Read-only file system\n"
    p = cli("turbine", "--read-cp-table", tmp_path)
    assert p.returncode == 2 and p.stderr == f"error: --read-cp-table {tmp_path}: is a directory, give a file name\n"
    binary = tmp_path / "h.nc"
    binary.write_bytes(b"\x89HDF\r\n\x1a\n\x00\x90\xff")  # a netCDF-4 file's start (a traceback until 2026-12-24)
    p = cli("turbine", "--read-cp-table", binary)
    assert p.returncode == 2 and p.stderr == (f"error: --read-cp-table {binary}: not a text file (byte 0 is not UTF-8); "
                                              "give a ROSCO Cp_Ct_Cq text table\n"), p.stderr
    p = cli("turbine", "--cp-table", "/proc/fowt-cp.txt")  # the write itself fails: the message names the flag
    assert p.returncode == 2 and p.stderr.startswith("error: --cp-table /proc/fowt-cp.txt: "), p.stderr
    p = cli("case", "--onshore", "--wind-speed", "17.9", "--tp", "10", "--spectra", tmp_path)  # the reported command
    assert p.returncode == 2 and p.stderr == ("note: --tp ignored with --onshore (no waves on the fixed-base turbine)\n"
                                              f"error: --spectra {tmp_path}: is a directory, give a file name\n")


def test_status_is_complete_only_when_indicators_and_aggregates_ran(reference, tmp_path, capsys):
    """A client killed after the last case but before the indicator or aggregation tasks left a
    store that `status` called complete (so nobody resubmitted); it now counts those tasks."""
    import shutil

    from pipeline import cube
    from pipeline.store import write_region

    store, _ = reference
    copy = tmp_path / "copy.zarr"
    shutil.copytree(store, copy)
    assert collect(str(copy))["complete"]
    write_region(str(copy), {"indicator_status": ((1,), cube.PENDING), "aggregate_status": ((2,), cube.PENDING)})
    info = collect(str(copy))
    assert not info["complete"] and info["pending"]["indicators"] == 1 and info["pending"]["aggregates"] == 1
    text = cli_here(capsys, "status", copy)
    assert "incomplete (pending: indicators 1, aggregates 1)" in text.stdout, text.stdout
    write_region(str(copy), {"indicator_status": ((1,), cube.FAILED), "indicator_message": ((1,), "closed loop unstable")})
    text = cli_here(capsys, "status", copy).stdout
    assert "failed indicators design 1" in text and "closed loop unstable" in text


def test_ctrl_c_is_one_line_and_the_study_resumes(reference, tiny, tmp_path):
    """Ctrl-C (SIGINT to the process group, as a terminal sends it) mid-run: exit 130 with one
    line instead of dozens of traceback lines; the store resumes to the reference result."""
    study, cache = tiny
    # Interrupt once a case is done; should the whole study finish before the signal lands
    # (a fast machine), start again and interrupt as soon as the store exists: the test always
    # interrupts a running study (it used to skip itself then).
    triggers = [lambda flags: flags is not None and np.any(flags[1:] == 1), lambda flags: flags is not None]
    for attempt, trigger in enumerate(triggers):
        store = tmp_path / f"interrupted-{attempt}.zarr"
        proc = submit(study, store, cache, "--workers", "2", wait=False)
        deadline = time.time() + 600
        while time.time() < deadline and not trigger(_case_flags(store)):
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        _wait_session_gone(proc.pid)
        if proc.returncode != 0:
            break
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("interrupted: submit stopped"), err
    p = submit(study, store, cache, "--workers", "2")
    assert p.returncode == 0, p.stderr
    assert_identical(reference[0], store)


def test_ctrl_c_before_the_store_exists_says_nothing_was_written(tiny, tmp_path, monkeypatch, capsys):
    """A Ctrl-C while the local cluster starts (before the store is made) says nothing was
    written, not that results are kept (found in a user walkthrough, 2026-12-25)."""
    import contextlib

    from pipeline.cli import main
    from pipeline.commands import submit as submit_command

    @contextlib.contextmanager
    def interrupted_start(workers=None, scheduler=None):
        raise KeyboardInterrupt
        yield  # a generator, as dask_client

    monkeypatch.setattr(submit_command, "dask_client", interrupted_start)
    study, _ = tiny
    store = tmp_path / "never.zarr"
    assert main(["submit", str(study), "--store", str(store), "--no-progress"]) == 130
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert not store.exists() and "nothing was written yet" in err and "kept" not in err, err


def test_the_sync_cancel_race_traceback_is_dropped_and_nothing_else():
    """The traceback distributed logs when Ctrl-C lands before sync()'s coroutine started (a
    NameError on 'future' in distributed/utils.py; CI 2026-12-23) is filtered; other errors are not."""
    import logging
    import sys

    from distributed import utils as dask_utils
    from pipeline.commands.submit import SYNC_CANCEL_RACE

    def record_of(fn):
        try:
            fn()
        except Exception:
            return logging.LogRecord("tornado.application", logging.ERROR, "x", 1, "Exception in callback", None, sys.exc_info())

    code = compile("def cancel():\n    raise NameError(\"cannot access free variable 'future'\")\n", dask_utils.__file__, "exec")
    namespace = {}
    exec(code, namespace)
    assert not SYNC_CANCEL_RACE.filter(record_of(namespace["cancel"]))

    def elsewhere():
        raise NameError("cannot access free variable 'future'")

    assert SYNC_CANCEL_RACE.filter(record_of(elsewhere))
    assert SYNC_CANCEL_RACE.filter(record_of(lambda: 1 / 0))
    assert SYNC_CANCEL_RACE.filter(logging.LogRecord("tornado.application", logging.ERROR, "x", 1, "plain", None, None))


def test_allocation_left_by_a_killed_submit_is_removed(tiny, tmp_path):
    """A submit killed during allocation (SIGKILL skips the clean-up) left its hidden temporary
    directory beside the store for good (walkthrough review 2026-12-17); the next allocation
    removes it, but not a recent one, which may be a concurrent submit's."""
    import os
    import time

    from pipeline.store import STALE_ALLOCATION_AGE, create_store

    store = tmp_path / "s.zarr"
    old, recent = tmp_path / ".s.zarr.allocating-old", tmp_path / ".s.zarr.allocating-new"
    for d in (old, recent):
        d.mkdir()
        (d / "zarr.json").write_text("{}")
    then = time.time() - 2 * STALE_ALLOCATION_AGE
    os.utime(old, (then, then))
    assert create_store(store, _tiny_study(tiny))
    assert not old.exists() and recent.exists()
    assert not any(tmp_path.glob(".s.zarr.allocating-*.removing"))


def test_the_store_a_submit_checks_is_the_store_it_writes(tiny, tmp_path, monkeypatch):
    """allocate_store reads the store's id before checking its study and confirms it after: a
    store of another study allocated at the path between the two (here: inside the check) stops
    the submit instead of being written unchecked (review 2026-12-24: the id was read after the
    check)."""
    import dataclasses
    import shutil

    import pipeline.store
    from pipeline.commands.submit import allocate_store
    from pipeline.store import StoreReplacedError, create_store, store_ref

    study = _tiny_study(tiny)
    other = dataclasses.replace(study, drag_tolerance=study.drag_tolerance / 10)
    store = tmp_path / "swap.zarr"
    assert create_store(store, study)
    assert allocate_store(study, str(store)) == store_ref(store)  # resumed: the reference of the store there
    real = pipeline.store.open_store

    def check_then_swap(path, s=None):
        out = real(path, s)  # this study's store passes the check ...
        shutil.rmtree(path)  # ... and another study's takes its place before the submit writes
        create_store(path, other)
        return out

    monkeypatch.setattr(pipeline.store, "open_store", check_then_swap)
    with pytest.raises(StoreReplacedError, match="was replaced"):
        allocate_store(study, str(store))


def test_store_allocated_meanwhile_by_another_submit_is_checked(tiny, tmp_path, monkeypatch):
    """Two submits on one new store path: the check before the cluster starts sees no store, the
    other submit allocates it meanwhile. The later allocation must check the store it finds
    (another study is refused), and a lost rename leaves no temporary directory (review
    2026-12-16: the second submit of another study wrote its results into the first's store)."""
    import dataclasses

    from pipeline.cli import UserError
    from pipeline.commands.submit import allocate_store
    from pipeline.store import create_store, open_store

    study = _tiny_study(tiny)
    other = dataclasses.replace(study, drag_tolerance=study.drag_tolerance / 10)
    assert other.digest() != study.digest()
    store = tmp_path / "race.zarr"
    assert create_store(store, study)
    with pytest.raises(UserError, match="different study"):
        allocate_store(other, str(store))  # the path exists when allocation runs
    with pytest.raises(UserError, match="different study"):
        create_store(store, other)  # the path appeared between the check and the rename
    assert not create_store(store, study)  # the same study: resumed, not re-allocated
    assert sorted(p.name for p in tmp_path.iterdir()) == ["race.zarr"]
    assert open_store(store, study).digest() == study.digest()

    import xarray

    real = xarray.Dataset.to_zarr

    def interrupted(self, *args, **kwargs):  # Ctrl-C once the temporary store is written
        real(self, *args, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(xarray.Dataset, "to_zarr", interrupted)
    with pytest.raises(KeyboardInterrupt):
        create_store(tmp_path / "never.zarr", study)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["race.zarr"]



def test_a_replaced_store_is_not_written_by_the_submit_it_replaced(tmp_path, tiny):
    """A submit left running after its store was deleted and allocated again (same study and
    code, so the digests agree) must not write into the new store (seen 2026-12-22: a client
    left over from an earlier start wrote into a store re-made under it). Writes through the old
    allocation's StoreRef and its tasks raise StoreReplacedError, run_study stops with it, and
    the new store stays untouched."""
    import shutil

    from distributed import Client

    from pipeline import cube, schedule
    from pipeline.store import StoreReplacedError, create_store, require_store_code, store_ref, write_region

    study = _tiny_study(tiny)
    store = tmp_path / "replaced.zarr"
    assert create_store(store, study)
    old = store_ref(store)
    write_region(old, {"case_message": ((0, 0, 0), "own allocation")})  # its own store: written
    shutil.rmtree(store)
    with pytest.raises(StoreReplacedError, match="was deleted"):  # gone, not yet re-made
        write_region(old, {"case_message": ((0, 0, 0), "stale writer")})
    assert not store.exists()
    assert create_store(store, study)
    new = store_ref(store)
    assert old.store_id and new.store_id and new.store_id != old.store_id and str(new) == str(store)
    with pytest.raises(StoreReplacedError, match="was replaced"):
        write_region(old, {"case_message": ((0, 0, 0), "stale writer")})
    with pytest.raises(StoreReplacedError):
        require_store_code(old)
    require_store_code(new)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        with pytest.raises(StoreReplacedError):
            schedule.run_study(client, study, old, cache_dir=str(tiny[1]), progress=False, log=lambda m: None)
    flags = ["design_status", "case_status", "onshore_status", "indicator_status", "aggregate_status",
             "onshore_aggregate_status"]
    a = _arrays(store, *flags, "case_message")
    assert all(np.all(a[name] == cube.PENDING) for name in flags)
    assert set(a["case_message"].ravel()) <= {"", None}

def test_workers_with_other_model_code_are_refused(tiny, tmp_path, monkeypatch):
    """With --scheduler the workers run the code they imported; the store's digest is checked on
    every worker, not only in the client (review 2026-12-16)."""
    from distributed import Client

    import pipeline.store as store_module
    from pipeline.cli import UserError

    store = tmp_path / "workers.zarr"
    store_module.create_store(store, _tiny_study(tiny))
    with Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=":0") as client:
        store_module.check_worker_code(client, store)  # same code: accepted
        monkeypatch.setattr(store_module, "model_digest", lambda: "f" * 64)  # what a stale worker would report
        with pytest.raises(UserError, match="2 of 2 Dask workers run other model code"):
            store_module.check_worker_code(client, store)


def test_a_worker_that_cannot_import_the_project_is_named_in_one_line(tiny, tmp_path, monkeypatch):
    """A worker without the project installed (its model_digest raises) is refused by name with
    the install advice (it was a traceback, after the store was allocated: pipeline review)."""
    from distributed import Client

    import pipeline.store as store_module
    from pipeline.cli import UserError

    store = tmp_path / "workers.zarr"
    store_module.create_store(store, _tiny_study(tiny))

    def broken():
        raise ModuleNotFoundError("No module named 'model'")

    monkeypatch.setattr(store_module, "model_digest", broken)
    with Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=":0") as client:
        with pytest.raises(UserError, match=r"2 of 2 Dask workers cannot run this project's code \(e.g. .*"
                                            r"ModuleNotFoundError: No module named 'model'\); install the project"):
            store_module.check_worker_code(client, store)


def test_a_second_submit_of_a_store_is_refused_while_the_first_runs(tiny, tmp_path, monkeypatch, capsys):
    """The store's submit lock (an flock): held, a second submit is refused with the holder's
    host and pid, before any cluster starts (both ran before and computed every unfinished task
    twice: pipeline review); a holder killed with SIGKILL leaves nothing to clean up; a lock file
    that is only left over (no holder) is no obstacle."""
    import json
    import socket

    import pipeline.store as store_module
    from pipeline.cli import UserError, main
    from pipeline.commands import submit as submit_command

    study = _tiny_study(tiny)
    store = tmp_path / "locked.zarr"
    store_module.create_store(store, study)
    lock = store / store_module.SUBMIT_LOCK
    with store_module.submit_lock(store):
        holder = json.loads(lock.read_text())
        assert holder["host"] == socket.gethostname() and holder["pid"] == os.getpid()
        with pytest.raises(UserError, match=rf"being computed by another submit \(host .*, pid {os.getpid()}, since"):
            with store_module.submit_lock(store):
                pass
        # the CLI: one line, exit 2, before a cluster starts
        monkeypatch.setattr(submit_command, "dask_client", lambda *a: pytest.fail("a cluster was started"))
        assert main(["submit", str(tiny[0]), "--store", str(store), "--no-progress"]) == 2
        assert "is being computed by another submit" in capsys.readouterr().err
    assert lock.exists()  # the file stays, with its last holder; the lock itself is gone
    with store_module.submit_lock(store):
        pass
    holder_code = (f"import sys, time; sys.path.insert(0, {str(ROOT)!r}); import pipeline.store as s\n"
                   f"with s.submit_lock({str(store)!r}):\n    print('held', flush=True); time.sleep(60)")
    proc = subprocess.Popen([sys.executable, "-c", holder_code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        with pytest.raises(UserError, match=rf"pid {proc.pid}, since"):
            with store_module.submit_lock(store):
                pass
    finally:
        proc.kill()
        proc.wait()
    with store_module.submit_lock(store):  # released by the kernel with the killed process
        assert json.loads(lock.read_text())["pid"] == os.getpid()


def test_a_cancelled_run_stays_pending_and_submit_says_resume(tiny, tmp_path, monkeypatch, capsys):
    """Dask cancelling the tasks (a lost scheduler: FutureCancelledError, a CancelledError) is an
    interruption: run_study stops with RunInterrupted and leaves every region pending, not stored
    as failed (pipeline review: all outstanding tasks were stored failed and status called the
    store complete); submit says so in one line and exits 1. A design task raising the
    CancelledError stands in for the cancellation here."""
    from concurrent.futures import CancelledError

    from distributed import Client

    from pipeline import cube, schedule
    from pipeline.cli import main
    from pipeline.commands import submit as submit_command
    from pipeline.store import create_store, store_ref

    study = _tiny_study(tiny)
    store = tmp_path / "cancelled.zarr"
    assert create_store(store, study)

    def cancelled(*args, **kwargs):
        raise CancelledError("design-0 cancelled for reason: scheduler-connection-lost.")

    monkeypatch.setattr(schedule, "design_task", cancelled)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        with pytest.raises(schedule.RunInterrupted, match="Dask cancelled the run's tasks"):
            schedule.run_study(client, study, store_ref(store), cache_dir=str(tiny[1]), progress=False, log=lambda m: None)
        monkeypatch.setattr(submit_command, "dask_client", lambda *a: contextlib.nullcontext(client))
        assert main(["submit", str(tiny[0]), "--store", str(store), "--hydro-cache", str(tiny[1]), "--no-progress"]) == 1
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("[submit] stopped: Dask cancelled the run's tasks") and last.endswith("submit again to resume"), last
    flags = ["design_status", "case_status", "onshore_status", "indicator_status"]
    a = _arrays(store, *flags)
    assert not any(np.any(a[name] == cube.FAILED) for name in flags)
    assert np.all(a["design_status"] == cube.PENDING)


def test_submit_on_a_cluster_without_workers_says_it_waits(capsys):
    """A scheduler without workers (worker jobs still queued): submit says it is waiting, again
    every interval, and goes on when one joins (it sat silent: pipeline review)."""
    from pipeline.commands.submit import wait_for_workers

    class Queued:
        class scheduler:
            address = "tcp://scheduler:8786"

        def __init__(self):
            self.waits = 0

        def scheduler_info(self):
            return {"workers": {"tcp://worker:1": {}, "tcp://worker:2": {}} if self.waits >= 2 else {}}

        def wait_for_workers(self, n, timeout=None):
            self.waits += 1
            assert n == 1 and timeout == 2.0
            if self.waits < 2:
                raise TimeoutError

    assert wait_for_workers(Queued(), interval=2.0) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["[submit] waiting for Dask workers to join tcp://scheduler:8786 (none yet; e.g. worker jobs still queued)",
                     "[submit] waiting for Dask workers to join tcp://scheduler:8786 (none yet, 2 s so far; e.g. worker "
                     "jobs still queued)"]


def test_a_run_says_when_its_workers_are_gone_and_back():
    """Mid-run, every worker gone (worker jobs ended): one note, not one per check, and one when
    workers are back; an error asking the scheduler is left to the futures (pipeline review)."""
    import threading

    from pipeline.schedule import WorkerWatch

    counts = iter([2, 0, 0, RuntimeError("scheduler gone"), 0, 3, 3])
    said, done = [], threading.Event()

    def count():
        value = next(counts, None)
        if value is None:
            done.set()
            return 3
        if isinstance(value, Exception):
            raise value
        return value

    watch = WorkerWatch(count, said.append, interval=0.001)
    watch.start()
    assert done.wait(5.0)
    watch.stop()
    assert said == ["no Dask worker is connected any more: the run waits for workers to join the scheduler "
                    "(start some; Ctrl-C stops and keeps what is done)",
                    "3 Dask workers connected again: the run goes on"]


def test_a_note_on_a_terminal_clears_and_redraws_the_progress_line():
    import io

    from pipeline.schedule import Progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    out, logged = Terminal(), []
    bar = Progress(10, stream=out)
    bar.update(3, 0, force=True)
    before = out.getvalue()
    bar.note("a note", lambda m: logged.append((m, out.getvalue())))
    assert logged == [("a note", before + "\r\x1b[K")]
    assert out.getvalue()[len(before) + 4:].startswith("\r[#########") and "cases 3/10" in out.getvalue()[len(before):]


def test_an_unwritable_existing_store_is_refused_before_the_cluster_starts(tiny, tmp_path, monkeypatch, capsys):
    """An existing store that cannot be written (read-only, immutable: here a probe that fails,
    since root writes through permission bits) is refused in one line before a cluster starts
    (it failed at the first write, after the start: pipeline review); a finished one is still
    'nothing to compute' without writing."""
    import tempfile

    import pipeline.store as store_module
    from pipeline.cli import main
    from pipeline.commands import submit as submit_command

    store = tmp_path / "readonly.zarr"
    store_module.create_store(store, _tiny_study(tiny))
    real = tempfile.mkstemp

    def refused(*args, dir=None, **kwargs):
        if dir is not None and Path(dir) == store:
            raise PermissionError(1, "Operation not permitted")
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", refused)
    monkeypatch.setattr(submit_command, "dask_client", lambda *a: pytest.fail("a cluster was started"))
    assert main(["submit", str(tiny[0]), "--store", str(store), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"error: --store {store}: cannot write into it: the directory refuses new files (Operation not "
                   "permitted); resuming it needs write access")
    monkeypatch.setattr(submit_command, "_finished", lambda study, path: True)
    assert main(["submit", str(tiny[0]), "--store", str(store), "--no-progress"]) == 0


def test_sigterm_stops_a_submit_as_ctrl_c_does(tiny, tmp_path, monkeypatch, capsys):
    """SIGTERM (scancel, a walltime, kill) in a submit: exit 130 and the one 'interrupted' line,
    as Ctrl-C (it exited 143 with a leaked-semaphore warning: pipeline review); the handler is
    the previous one again afterwards."""
    from pipeline.cli import main
    from pipeline.commands import submit as submit_command

    @contextlib.contextmanager
    def terminated_start(workers=None, scheduler=None):
        os.kill(os.getpid(), signal.SIGTERM)
        yield  # not reached: the handler raises at the signal
        raise AssertionError("SIGTERM did not stop the submit")

    monkeypatch.setattr(submit_command, "dask_client", terminated_start)
    before = signal.getsignal(signal.SIGTERM)
    store = tmp_path / "never.zarr"
    assert main(["submit", str(tiny[0]), "--store", str(store), "--no-progress"]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("interrupted: submit stopped")
    assert signal.getsignal(signal.SIGTERM) is before


def test_tasks_of_a_worker_with_other_code_write_nothing(tiny, tmp_path, monkeypatch):
    """Every task checks its process's model digest against the store's before it writes (a
    worker that joined after submit's check, or with a stale import, cannot write; review
    2026-12-16); the digest is that of the code the process loaded, not of the files now on disk."""
    import pathlib

    import pipeline.store as store_module
    from pipeline import schedule

    study = _tiny_study(tiny)
    store = tmp_path / "stale.zarr"
    store_module.create_store(store, study)
    digest = store_module.model_digest()
    monkeypatch.setattr(pathlib.Path, "read_bytes", lambda self: b"edited after the import")
    assert store_module.model_digest() == digest  # memoised: what this process runs
    monkeypatch.undo()
    monkeypatch.setattr(store_module, "model_digest", lambda: "e" * 64)
    with pytest.raises(RuntimeError, match="runs other model code"):
        schedule.design_task(study, str(store), 1, str(tiny[1]))
    with pytest.raises(RuntimeError, match="runs other model code"):
        schedule.onshore_task(study, str(store), 0)
    a = _arrays(store, "design_status", "onshore_status")
    assert not a["design_status"].any() and not a["onshore_status"].any()  # nothing written: still pending


def test_version_names_the_package_and_the_model_digest():
    """`python -m pipeline --version` (it asked for a COMMAND; user review 2026-12-24): the
    installed version and the digest a store of this checkout records, on stdout."""
    from importlib import metadata

    from pipeline.store import model_digest

    p = subprocess.run([sys.executable, "-m", "pipeline", "--version"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    assert p.stdout == f"python -m pipeline {metadata.version('fowt-hullshape')} (model digest {model_digest()[:12]})\n"


_CLI_THREAD_SETTINGS = """
import os, runpy, sys
sys.argv = ["pipeline", "--version"]
try:
    runpy.run_module("pipeline", run_name="__main__")
except SystemExit:
    pass
print({v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}, file=sys.stderr)
"""


def test_the_cli_limits_blas_threads_not_the_panel_solves_openmp():
    """`python -m pipeline` sets one BLAS thread (the low-order model's small algebra) but leaves
    OpenMP, Capytaine's panel solve, to every core: with OMP_NUM_THREADS=1 `hydro` took 105.9 s
    for d = 15 m against 56.9 s (docs/hydrodynamics.md, "Cost"). A user's own setting is kept."""
    import ast

    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    run = subprocess.run([sys.executable, "-c", _CLI_THREAD_SETTINGS], capture_output=True, text=True,
                         timeout=120, env=env)
    assert ast.literal_eval(run.stderr.strip().splitlines()[-1]) == {
        "OMP_NUM_THREADS": None, "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    run = subprocess.run([sys.executable, "-c", _CLI_THREAD_SETTINGS], capture_output=True, text=True,
                         timeout=120, env=env | {"OMP_NUM_THREADS": "3", "OPENBLAS_NUM_THREADS": "2"})
    assert ast.literal_eval(run.stderr.strip().splitlines()[-1]) == {
        "OMP_NUM_THREADS": "3", "OPENBLAS_NUM_THREADS": "2", "MKL_NUM_THREADS": "1"}


def test_the_digested_code_is_loaded_when_the_digest_is_taken():
    """A worker takes the digest when it imports pipeline.schedule; every module the digest
    covers is imported then, so none is read from disk later (model.time_domain and
    pipeline.aggregate were first imported inside their tasks, minutes or hours after the
    digest: an edit meanwhile ran under the old digest; review of 2026-12-24)."""
    code = ("import pkgutil, sys, model, pipeline.schedule\n"
            "from pipeline.store import DIGESTED_PIPELINE_MODULES\n"
            "names = [m.name for m in pkgutil.walk_packages(model.__path__, 'model.')]\n"
            "names += ['pipeline.' + n[:-3] for n in DIGESTED_PIPELINE_MODULES]\n"
            "print(len(names), [n for n in names if n not in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    count, missing = out.stdout.split(" ", 1)
    assert int(count) > 20 and missing.strip() == "[]", out.stdout


def test_resubmit_of_a_finished_store_starts_no_cluster(tiny, tmp_path, monkeypatch, capsys):
    """A store whose every case, indicator and aggregate is done is not resubmitted to a new
    cluster (which took 10-20 s to do nothing; walkthrough review 2026-12-16)."""
    import argparse

    import pipeline.commands.submit as submit
    from pipeline import cube
    from pipeline.store import create_store, write_region

    study = _tiny_study(tiny)
    store = tmp_path / "finished.zarr"
    create_store(store, study)
    everything = (slice(None),)
    flags = ("case_status", "onshore_status", "indicator_status", "aggregate_status", "design_status")
    write_region(store, {name: (everything, cube.DONE) for name in flags})
    write_region(store, {"onshore_aggregate_status": ((), cube.DONE)})

    def no_cluster(*args):
        raise AssertionError("a cluster was started for a finished store")

    monkeypatch.setattr(submit, "dask_client", no_cluster)
    args = argparse.Namespace(study=str(tiny[0]), store=str(store), workers=1, scheduler=None, hydro_cache=None,
                              no_progress=True)
    assert submit.run(args) == 0
    assert "nothing to compute" in capsys.readouterr().err
    write_region(store, {"onshore_aggregate_status": ((), cube.PENDING)})
    with pytest.raises(AssertionError, match="a cluster was started"):
        submit.run(args)


def test_store_of_other_model_code_is_not_resumed(reference, tiny, monkeypatch):
    """Resuming a store computed by other model code would mix two model versions in one
    aggregate: submit refuses it (query, status and report still read it)."""
    import pipeline.store as store_module
    from pipeline.cli import UserError

    store, _ = reference
    study = _tiny_study(tiny)
    assert store_module.open_store(store, study).digest() == study.digest()
    monkeypatch.setattr(store_module, "model_digest", lambda: "0" * 64)
    with pytest.raises(UserError, match="other model code.*; the same versions: the model's source differs"):
        store_module.open_store(store, study)
    store_module.open_store(store)  # reading is fine
    # the error names the versions that differ from the store's record
    here = store_module.code_versions()
    monkeypatch.setattr(store_module, "code_versions", lambda: {**here, "numpy": "0.0.1"})
    with pytest.raises(UserError, match=re.escape(f"; written with numpy {here['numpy']} (here 0.0.1))")):
        store_module.open_store(store, study)


def test_onshore_reference_controller_reaches_the_store_and_the_report(tiny, tmp_path):
    """[controller] onshore = "reference": the onshore task stores the DTU gains at the operating
    pitch (no bandwidth; limit "reference"), and the report's controller section says so."""
    from model.control import reference_gains
    from model.system import linear_model, onshore_design_model
    from pipeline import schedule
    from pipeline.report import controller_limits, controller_rules
    from pipeline.store import create_store
    from pipeline.study import study_from_dict

    raw = tomllib.loads(tiny[0].read_text())
    raw["controller"] = {"onshore": "reference"}
    study = study_from_dict(raw, "reference.toml")
    store = tmp_path / "reference.zarr"
    create_store(store, study)
    j = study.wind_speed.index(13.9)
    assert schedule.onshore_task(study, str(store), j)["done"] == study.n_sea_states
    lin, op = linear_model(onshore_design_model(), 13.9)
    expected = reference_gains(lin, op.pitch, "above")
    a = _arrays(store, "onshore_kp", "onshore_ki", "onshore_controller_bandwidth", "onshore_controller_limit")
    assert (a["onshore_kp"][j], a["onshore_ki"][j]) == pytest.approx((expected.kp, expected.ki), rel=1e-12)
    assert np.isnan(a["onshore_controller_bandwidth"][j]) and a["onshore_controller_limit"][j] == "reference"
    ds = xr.open_zarr(store)
    assert controller_rules(ds) == {"floating": "tuned", "onshore": "reference"}
    assert controller_limits(ds) == [f"onshore: 13.9 m/s K_p {expected.kp:.3g} rad/(rad/s) (reference)"]


def test_second_order_aero_option_reaches_the_store_and_the_report(tiny, tmp_path):
    """[response] second_order_aero = true: the onshore task stores the DELs of the solve with the
    second-order aerodynamic response (above the linear ones at 13.9 m/s), and the report reads
    the option back."""
    from model.load_case import solve_wind_speed
    from model.system import onshore_design_model
    from pipeline import schedule
    from pipeline.report import response_options
    from pipeline.store import create_store
    from pipeline.study import study_from_dict

    raw = tomllib.loads(tiny[0].read_text())
    raw["response"] = {"second_order_aero": True}
    study = study_from_dict(raw, "second-order.toml")
    store = tmp_path / "second-order.zarr"
    create_store(store, study)
    j = study.wind_speed.index(13.9)
    assert schedule.onshore_task(study, str(store), j)["done"] == study.n_sea_states
    stored = _arrays(store, "onshore_del_tower_base")["onshore_del_tower_base"][j]
    options = study.solver_options(onshore=True)
    with_it = solve_wind_speed(onshore_design_model(), study.load_cases(j), **options)
    without = solve_wind_speed(onshore_design_model(), study.load_cases(j), **(options | {"second_order_aero": False}))
    np.testing.assert_allclose(stored, [c.del_tower_base for c in with_it.cases], rtol=1e-12)
    assert all(a.del_tower_base < b.del_tower_base for a, b in zip(without.cases, with_it.cases))
    assert response_options(xr.open_zarr(store)) == {"second_order_aero": True, "rotational_sampling": "operating"}


def test_rated_rotational_sampling_reaches_the_store_and_the_report(tiny, tmp_path):
    """[response] rotational_sampling = "rated": the onshore task's DELs are those of the solve
    sampling the wind at 9.6 rpm; below rated they differ from the default's (the rotor turns
    slower there), and the report says which speed was used."""
    from model.load_case import solve_wind_speed
    from model.system import onshore_design_model
    from pipeline import schedule
    from pipeline.report import response_options
    from pipeline.store import create_store
    from pipeline.study import study_from_dict

    raw = tomllib.loads(tiny[0].read_text())
    raw["response"] = {"rotational_sampling": "rated"}
    study = study_from_dict(raw, "rated-sampling.toml")
    below = [j for j, v in enumerate(study.wind_speed) if v < 11.0]
    assert below, "the tiny study needs a wind speed below rated"
    j = below[0]
    store = tmp_path / "rated-sampling.zarr"
    create_store(store, study)
    assert schedule.onshore_task(study, str(store), j)["done"] == study.n_sea_states
    stored = _arrays(store, "onshore_del_tower_base")["onshore_del_tower_base"][j]
    options = study.solver_options(onshore=True)
    rated = solve_wind_speed(onshore_design_model(), study.load_cases(j), **options)
    operating = solve_wind_speed(onshore_design_model(), study.load_cases(j), **(options | {"rotational_sampling": "operating"}))
    np.testing.assert_allclose(stored, [c.del_tower_base for c in rated.cases], rtol=1e-12)
    assert all(abs(a.del_tower_base / b.del_tower_base - 1) > 1e-3 for a, b in zip(operating.cases, rated.cases))
    assert response_options(xr.open_zarr(store)) == {"second_order_aero": False, "rotational_sampling": "rated"}
    # the report's rotor harmonics are those the wind was sampled at: the rated 1P, not the 6-8 rpm rotor's
    from pipeline.report import _rotor_harmonics

    f1p = _rotor_harmonics(xr.open_zarr(store))[j]
    np.testing.assert_allclose(f1p, 9.6 / 60, rtol=1e-12)
    assert np.all(np.isnan(np.delete(_rotor_harmonics(xr.open_zarr(store)), j, axis=0)))  # not computed: NaN
    from pipeline.report import write_report
    from pipeline.store import open_dataset

    page = write_report(open_dataset(store).load(), tmp_path / "report").read_text()
    assert "The turbulence is rotationally sampled at the rated rotor speed, 9.6 rpm, at every wind speed" in page


def test_time_domain_options_without_time_domain_are_an_error():
    """--duration and --seed were silently ignored without --time-domain (review 2026-12-16)."""
    p = cli("case", "--onshore", "--wind-speed", "13.9", "--duration", "100")
    assert p.returncode == 2 and p.stderr.strip() == "error: --duration applies only with --time-domain", p.stderr
    p = cli("case", "--onshore", "--wind-speed", "13.9", "--duration", "100", "--seed", "3")
    assert p.returncode == 2 and "--duration and --seed apply only with --time-domain" in p.stderr


def test_a_controller_that_cannot_be_tuned_is_one_line_status_1(monkeypatch, capsys):
    """TuningError is a model outcome ("a controller that cannot be stabilised is reported as
    such"), not a traceback."""
    import pipeline.commands.case as case_command
    from model.control import TuningError
    from pipeline.cli import main

    monkeypatch.setattr(case_command, "solve_wind_speed", lambda *a, **k: (_ for _ in ()).throw(TuningError("slowest fails")))
    assert main(["case", "--onshore", "--wind-speed", "13.9"]) == 1
    err = capsys.readouterr().err.strip()
    assert err == "error: controller: slowest fails"


def test_design_options_with_onshore_are_noted_not_silently_ignored(capsys):
    """`linearize --onshore --spacing 24` ran the fixed-base turbine and said nothing about the
    design it was given (walkthrough review 2026-12-17)."""
    from pipeline.cli import main

    assert main(["linearize", "--onshore", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--json"]) == 0
    captured = capsys.readouterr()
    assert "note: --spacing and --heave-plate-height ignored with --onshore" in captured.err
    assert json.loads(captured.out)["spacing"] is None
    # the sea state too (user review 2026-12-24: `case --onshore --hs 3` said nothing)
    assert main(["case", "--onshore", "--wind-speed", "13.9", "--hs", "3", "--json"]) == 0
    captured = capsys.readouterr()
    assert "note: --hs ignored with --onshore (no waves on the fixed-base turbine)" in captured.err
    assert json.loads(captured.out)["significant_wave_height"] is None
    # a wind speed off Table 6 needs no sea state onshore (it asked for --hs and --tp, then ignored them)
    assert main(["case", "--onshore", "--wind-speed", "8", "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and json.loads(captured.out)["peak_period"] is None
    assert json.loads(captured.out)["std"]["rotor_speed"] > 0


def _numeric_leaves(value, path=""):
    """Dotted paths of the numbers (and lists of numbers) in a JSON object."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _numeric_leaves(item, f"{path}{key}.")
    elif (isinstance(value, (int, float)) and not isinstance(value, bool)) or (
            isinstance(value, list) and value and all(isinstance(v, (int, float)) for v in value)):
        yield path[:-1]


@pytest.mark.parametrize("command", [["linearize", "--onshore", "--wind-speed", "13.9"],
                                     ["case", "--onshore", "--wind-speed", "13.9"]])
def test_json_carries_a_unit_for_every_number(command, capsys):
    """`linearize --json` and `case --json` name a unit for every number they print: by its
    dotted path, a parent's, or (per-output maps such as std.NAME) its own name. `linearize` had no
    units block, `case`'s lacked the DEL and the drift force (walkthrough 2026-12-25)."""
    from pipeline.cli import main

    assert main([*command, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    units = data.pop("units")

    def has_unit(leaf):
        parts = leaf.split(".")
        return any(".".join(parts[:n]) in units for n in range(1, len(parts) + 1)) or parts[-1] in units

    missing = [leaf for leaf in _numeric_leaves(data) if not has_unit(leaf)]
    assert not missing, missing
    if command[0] == "case":  # and the units are the right ones
        assert units["del_tower_base"].startswith("N m") and units["pitch"] == "rad"
        assert units["mean_drift_force"].startswith("N ") and units["wind_speed"] == "m/s"
        assert units["controller.kp"] == "rad/(rad/s)" and units["controller.ki"] == "rad/rad"
    else:
        assert units["mean_pitch_deg"] == "deg" and units["frequencies_hz"] == "Hz" and units["kp"] == "rad/(rad/s)"


def test_case_spectra_file_records_the_floating_design(reference, tiny, tmp_path, monkeypatch, capsys):
    """A floating `case --spectra` file names its design, hull parameters, sea state and gains, so
    files of different designs can be told apart (walkthrough 2026-12-25)."""
    import xarray as xr

    import pipeline.commands.case as case_cmd
    from pipeline.cli import main
    from pipeline.schedule import _design_model

    dm = _design_model(_tiny_study(tiny), 2, str(tiny[1]))  # d = 24 m, h_hp = 1 m from the session cache
    monkeypatch.setattr(case_cmd, "model_for", lambda args: dm)
    path = tmp_path / "floating.nc"
    assert main(["case", "--spacing", "24", "--heave-plate-height", "1", "--wind-speed", "13.9", "--tp", "9.5",
                 "--hull", "target_c55=2.255e9", "--spectra", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    with xr.open_dataset(path) as ds:
        assert ds.attrs["spacing"] == 24.0 and ds.attrs["heave_plate_height"] == 1.0
        assert ds.attrs["hull_parameters"] == "target_c55=2.255e9" and ds.attrs["onshore"] == 0
        assert ds.attrs["peak_period"] == 9.5 and ds.attrs["significant_wave_height"] == out["significant_wave_height"]
        assert ds.attrs["kp"] == out["controller"]["kp"] and ds.attrs["ki"] == out["controller"]["ki"]


def test_case_spectra_file_integrates_to_the_reported_variances(tmp_path, capsys):
    """`case --spectra FILE` writes the one-sided output spectra the reported STDs come from (their
    trapezoid integrals are the variances, to round-off) with the case in its attributes (onshore:
    no sea state, it has none; until 2026-12-24 a placeholder Hs and Tp were written)."""
    import xarray as xr

    from pipeline.cli import main

    path = tmp_path / "spectra.nc"
    assert main(["case", "--onshore", "--wind-speed", "8", "--spectra", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    with xr.open_dataset(path) as ds:
        assert ds.attrs["onshore"] == 1 and ds.attrs["wind_speed"] == 8.0
        assert "significant_wave_height" not in ds.attrs and "peak_period" not in ds.attrs and "spacing" not in ds.attrs
        # what set the spectra travels with them (the controller, its gains, the rotor, the code)
        assert ds.attrs["controller"] == "tuned" and ds.attrs["kp"] == out["controller"]["kp"]
        assert ds.attrs["ki"] == out["controller"]["ki"] and ds.attrs["induction_correction"] == "buhl"
        from pipeline.store import model_digest

        assert ds.attrs["model_digest"] == model_digest()
        for name in ("rotor_speed", "tower_base_moment", "electrical_power"):  # below rated: no blade-pitch motion
            variance = np.trapezoid(ds[name].values, ds["frequency"].values)
            assert out["std"][name] > 0 and variance == pytest.approx(out["std"][name] ** 2, rel=1e-9), name


TD_SECTION = "\n[time_domain]\nspacing = [15.0, 24.0]\nheave_plate_height = [1.0]\nseeds = [1, 7]\nduration = 10.0\ntransient = 5.0\n"


def _stand_in_tasks(monkeypatch, n_s, wind_seconds=0.01, run_seconds=0.02):
    """Replace every task of run_study by a stand-in that sleeps (the scheduling alone)."""
    from pipeline import aggregate, schedule

    monkeypatch.setattr(schedule, "design_task", lambda study, store, i, cache: {
        "task": "design", "design": i, "ok": True, "message": "", "seconds": 0.0, "hydro_solved": False})

    def wind(d, study, store, i, j, cache):
        time.sleep(wind_seconds)
        return {"task": "wind", "design": i, "wind": j, "done": n_s, "failed": 0, "seconds": 0.0}

    monkeypatch.setattr(schedule, "wind_speed_task", wind)
    monkeypatch.setattr(schedule, "onshore_task", lambda study, store, j: {
        "task": "onshore", "wind": j, "done": n_s, "failed": 0, "seconds": 0.0})
    monkeypatch.setattr(schedule, "indicators_task", lambda d, study, store, i, cache: {
        "task": "indicators", "design": i, "ok": True, "seconds": 0.0})

    def run(d, study, store, i, j, k, r, cache):
        time.sleep(run_seconds)
        return {"task": "td", "design": i, "done": 1, "failed": 0, "seconds": 0.0}

    monkeypatch.setattr(schedule, "time_domain_task", run)
    monkeypatch.setattr(aggregate, "aggregate_onshore_task", lambda study, store: {
        "task": "aggregate-onshore", "ok": True, "lifetime_del": 1.0, "weighted_std": [], "seconds": 0.0})
    monkeypatch.setattr(aggregate, "aggregate_design_task", lambda onshore, study, store, i: {
        "task": "aggregate", "design": i, "ok": True, "seconds": 0.0, "td_error": ""})


def _task_order(study, store) -> list[str]:
    from distributed import Client

    from pipeline import schedule

    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        summary = schedule.run_study(client, study, str(store), progress=False, log=lambda m: None)
    return [r["task"] for r in summary.results if not r["task"].startswith("aggregate")]  # the aggregates come after the loop


def test_time_domain_runs_start_after_every_frequency_domain_task(tmp_path, monkeypatch):
    """Dask queues tasks without dependencies of a large group (the design and onshore tasks)
    until a worker has a free slot, while ready dependent tasks go to the workers at once: runs
    submitted with the rest filled the workers and held the queued design tasks back (seen
    2026-12-23: the paper study's frequency-domain cases stood still for the two hours of its
    runs). run_study submits the runs once every other task is done. Eight designs make the
    design tasks a queued group on one worker thread (the first two go to the worker's slots at
    once, the rest wait in the queue; the runs' designs are those two, so runs became ready first)."""
    from pipeline.store import create_store
    from pipeline.study import load_study

    path = tmp_path / "eight.toml"
    path.write_text((ROOT / "workflows" / "ci.toml").read_text().replace(
        "spacing = [18.0, 24.0]", "spacing = [17.0, 18.0, 19.0, 20.0, 21.0, 22.0, 23.0, 24.0]")
        + "\n[time_domain]\nspacing = [17.0, 18.0]\nheave_plate_height = [4.5]\nduration = 10.0\ntransient = 5.0\n")
    study = load_study(path)
    _stand_in_tasks(monkeypatch, study.n_sea_states)
    store = tmp_path / "eight.zarr"
    create_store(store, study)
    order = _task_order(study, store)
    assert order.count("design") == 8 and order.count("td") == 2 * 2 * study.n_sea_states
    assert max(n for n, t in enumerate(order) if t != "td") < order.index("td"), order


def test_a_resumed_small_study_runs_its_last_run_after_its_cases(tmp_path, monkeypatch):
    """A small study (two designs) resumed with one run left: its wind-speed tasks form a group on
    few dependencies, which the scheduler queues too, so a run submitted once the design and
    onshore tasks were done (the rule until 2026-12-24) took the only worker slot ahead of them
    (found in review: 'wind', 'wind', 'td', 'wind', ...). Fails with that rule, passes now."""
    from pipeline import cube
    from pipeline.store import create_store, write_region
    from pipeline.study import load_study

    path = tmp_path / "small.toml"
    path.write_text((ROOT / "workflows" / "ci.toml").read_text()
                    + "\n[time_domain]\nspacing = [24.0]\nheave_plate_height = [4.5]\nduration = 10.0\ntransient = 5.0\n")
    study = load_study(path)
    _stand_in_tasks(monkeypatch, study.n_sea_states, wind_seconds=0.05, run_seconds=0.5)
    store = tmp_path / "small.zarr"
    create_store(store, study)
    status = np.full((len(study.wind_speed), study.n_sea_states, len(study.time_domain_seeds)), cube.DONE, "i1")
    status[0, 0, 0] = cube.PENDING
    write_region(str(store), {"td_status": ((study.time_domain_designs[0],), status)})
    order = _task_order(study, store)
    assert order.count("td") == 1 and order[-1] == "td", order


@pytest.fixture(scope="module")
def time_domain_store(tiny, tmp_path_factory):
    """The tiny study with short time-domain runs of d = 15 m (infeasible) and d = 24 m, two seeds,
    on an in-process cluster (run_study) so a test can check it against the model directly."""
    from distributed import Client

    from pipeline import schedule
    from pipeline.store import create_store
    from pipeline.study import load_study

    d = tmp_path_factory.mktemp("td")
    path = d / "td.toml"
    path.write_text(TINY + TD_SECTION)
    study = load_study(path)
    store = d / "td.zarr"
    create_store(store, study)
    with Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=":0") as client:
        summary = schedule.run_study(client, study, str(store), cache_dir=str(tiny[1]), progress=False, log=lambda m: None)
    return study, store, summary


def test_time_domain_runs_are_stored_per_case_and_seed(time_domain_store, reference, tiny):
    """Each run's statistics are the model's for that case and seed (one recomputed directly with
    model.time_domain.simulate_case, bit for bit); the infeasible design's runs are failed with its
    reason, the design without runs stays pending; the frequency-domain results equal a study's
    without [time_domain]."""
    from model.load_case import solve_wind_speed
    from model.time_domain import rainflow_del, simulate_case
    from pipeline import schedule

    study, store, summary = time_domain_store
    assert summary.time_domain_computed == 24 and summary.time_domain_done == 12 and summary.time_domain_failed == 12
    ds = xr.open_zarr(store).load()
    assert list(ds.time_domain.values) == [1, 0, 1] and list(ds.seed.values) == [1, 7]
    assert bool((ds.td_status[2] == 1).all()) and bool((ds.td_status[1] == 0).all()) and bool((ds.td_status[0] == 2).all())
    assert all("design failed" in str(m) and "InfeasibleDesignError" in str(m) for m in ds.td_message.values[0].ravel())
    assert np.all(np.isfinite(ds.td_std.values[2])) and np.all(ds.td_seconds.values[2] > 0)
    # the seeds differ (their own wind and waves)
    assert not np.allclose(ds.td_std.values[2, :, :, 0], ds.td_std.values[2, :, :, 1])
    j, k, r = 0, 2, 1  # 7.1 m/s (below rated), Tp 11 s, seed 7: three different indices
    dm = schedule._design_model(study, 2, str(tiny[1]))
    res = solve_wind_speed(dm, study.load_cases(j), **study.solver_options()).cases[k]
    assert res.case.peak_period == float(ds.peak_period.values[j, k])
    series = simulate_case(dm, res, seed=7, **study.time_domain_options()).series
    assert np.array_equal(ds.td_std.values[2, j, k, r], series.std())
    assert np.array_equal(ds.td_mean.values[2, j, k, r], series.mean())
    assert np.array_equal(ds.td_max.values[2, j, k, r], series.max())
    assert np.array_equal(ds.td_min.values[2, j, k, r], series.min())
    slack = 1e-12 * np.abs(ds.td_mean.values[2])  # the mean's round-off (a constant torque)
    assert np.all(ds.td_min.values[2] - slack <= ds.td_mean.values[2]) and np.all(ds.td_mean.values[2] <= ds.td_max.values[2] + slack)
    assert float(ds.td_del_tower_base.values[2, j, k, r]) == rainflow_del(series)
    ref = xr.open_zarr(reference[0])
    assert np.array_equal(ds.case_status.values, ref.case_status.values)
    for name in ("std", "del_tower_base", "lifetime_del"):  # in-process threads vs worker processes: BLAS rounding (5e-12 seen)
        np.testing.assert_allclose(ds[name].values, ref[name].values, rtol=1e-10, err_msg=name)


def test_time_domain_aggregates_follow_model_fatigue(time_domain_store):
    """td_lifetime_del is (sum p mean_seeds DEL^4)^(1/4) by model.fatigue.lifetime_del on the
    seeds' mean damage; td_weighted_std the probability-weighted mean variance; the infeasible
    design's aggregates are failed, the design without runs pending."""
    study, store, _ = time_domain_store
    ds = xr.open_zarr(store).load()
    p = study.case_probability()
    dels = np.mean(ds.td_del_tower_base.values[2] ** 4, axis=-1) ** 0.25
    assert float(ds.td_lifetime_del[2]) == pytest.approx(lifetime_del(dels.ravel(), p.ravel(), wohler_exponent=4.0), rel=1e-12)
    var = np.mean(ds.td_std.values[2] ** 2, axis=2)  # (wind, sea, output)
    np.testing.assert_allclose(ds.td_weighted_std.values[2], np.sqrt(np.einsum("ws,wso->o", p, var)), rtol=1e-12)
    assert list(ds.td_aggregate_status.values) == [2, 0, 1] and np.isnan(float(ds.td_lifetime_del[0]))


def test_time_domain_status_report_and_resume(time_domain_store, tiny, tmp_path, capsys):
    """`status` counts the runs and names the failed ones; the report draws the comparison (one
    design per height: its ranking claim not available) and lists no run of a failed design
    twice; on a resubmit a run reset to pending is recomputed with the same result, beside the
    failed design's runs (retried, as its cases), and the done runs are kept. In process (the
    commands' own code, no cluster start-up)."""
    import argparse
    import shutil

    from distributed import Client

    from pipeline import cube, schedule
    from pipeline.commands import status as status_cmd
    from pipeline.report import write_report
    from pipeline.store import open_dataset, write_region

    study, store, _ = time_domain_store
    info = collect(str(store))
    assert info["complete"] and {k: info["time_domain"][k] for k in ("total", "done", "failed", "pending")} == {
        "total": 24, "done": 12, "failed": 12, "pending": 0}
    status_cmd.run(argparse.Namespace(store=str(store), json=False, check=False))
    text = capsys.readouterr().out
    assert "time domain: 12 done, 12 failed, 0 pending of 24 runs" in text
    # the infeasible design's cases, indicators and runs on its own line, not 19 lines of one reason
    assert "complete: every task has run; failed: 1 design, 6 cases, 1 indicator task, 12 time-domain runs" in text
    assert "[with it: 6 cases, its indicators, 12 time-domain runs]" in text and "failed time-domain run design 0" not in text
    out = tmp_path / "report"
    page = write_report(open_dataset(store).load(), out).read_text()
    assert (out / "time_domain.png").stat().st_size > 10_000 and "## Linear vs nonlinear model (time domain)" in page
    assert "| d = 24 m, h_hp = 1 m | 12/12 |" in page and "one design only, nothing to rank | not available |" in page
    assert "time-domain run d = 15 m" not in page  # the failed design's own line covers its runs
    # the largest rotor speed of the design's runs, against rated, where it occurred
    ds = xr.open_zarr(store)
    k = list(ds.output.values).index("rotor_speed")
    peak = float(np.nanmax(ds.td_max.values[2, ..., k]))
    assert f"- d = 24 m, h_hp = 1 m: rotor speed {peak * 60 / (2 * math.pi):.3g} rpm ({peak / (9.6 * 2 * math.pi / 60):.3f} x rated) at " in page
    pitch = math.degrees(float(np.nanmax(ds.td_max.values[2, ..., list(ds.output.values).index("blade_pitch")])))
    assert f"; blade pitch {pitch:.3g} deg (within the Cp table's 30 deg) at " in page
    copy = tmp_path / "copy.zarr"
    shutil.copytree(store, copy)
    n_o = len(xr.open_zarr(store).output)
    write_region(str(copy), {"td_status": ((2, 0, 1, 0), cube.PENDING), "td_std": ((2, 0, 1, 0), np.full(n_o, np.nan)),
                             "td_del_tower_base": ((2, 0, 1, 0), np.nan)})  # the recomputation must write them again
    info = collect(str(copy))
    assert not info["complete"] and info["pending"]["time_domain_runs"] == 1
    logs = []
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        summary = schedule.run_study(client, study, str(copy), cache_dir=str(tiny[1]), progress=False, log=logs.append)
    # the failed design's runs are retried (as its cases), the pending one recomputed, the done ones kept
    assert any("24 runs of 10 s over 2 designs, 11 already done; computing 13 (" in m for m in logs), logs
    assert (summary.time_domain_computed, summary.time_domain_done, summary.time_domain_failed) == (13, 1, 12)
    a, b = xr.open_zarr(store), xr.open_zarr(copy)
    for name in ("td_std", "td_del_tower_base", "td_lifetime_del", "td_status"):
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


def test_a_time_domain_task_that_raises_is_stored_failed_and_the_others_run(tiny, tmp_path, monkeypatch):
    """A run raising an error the model does not report (here an OSError) is stored failed with
    the task's name, listed in the summary's task errors; the design's other runs, its cases and
    frequency-domain aggregates are done, its time-domain aggregates failed (not all runs done)."""
    from distributed import Client

    from pipeline import schedule
    from pipeline.store import create_store
    from pipeline.study import load_study

    path = tmp_path / "one.toml"
    path.write_text(TINY.replace("spacing = [15.0, 20.0, 24.0]", "spacing = [24.0]")
                    + "\n[time_domain]\nspacing = [24.0]\nheave_plate_height = [1.0]\nduration = 5.0\ntransient = 0.0\n")
    study = load_study(path)
    store = tmp_path / "one.zarr"
    create_store(store, study)
    real = schedule.time_domain_task

    def task(design_result, s, st, i, j, k, r, cache_dir):
        if (j, k) == (1, 0):
            raise OSError(28, "No space left on device")
        return real(design_result, s, st, i, j, k, r, cache_dir)

    monkeypatch.setattr(schedule, "time_domain_task", task)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        summary = schedule.run_study(client, study, str(store), cache_dir=str(tiny[1]), progress=False, log=lambda m: None)
    assert [e.split(":")[0] for e in summary.task_errors] == ["td-0-1-0-0"], summary.task_errors
    ds = xr.open_zarr(store).load()
    status = ds.td_status.values[0, :, :, 0]
    assert status[1, 0] == 2 and "time-domain task raised OSError" in str(ds.td_message.values[0, 1, 0, 0])
    assert int(np.sum(status == 1)) == 5 and bool((ds.case_status == 1).all()) and int(ds.aggregate_status[0]) == 1
    assert int(ds.td_aggregate_status[0]) == 2 and np.isnan(float(ds.td_lifetime_del[0]))


def _one_design_study(tiny, tmp_path, name: str, sections: str):
    """Submit the tiny study on d = 24 m alone with ``sections`` appended (one worker); returns the
    study file and the loaded store."""
    path = tmp_path / f"{name}.toml"
    path.write_text(TINY.replace("spacing = [15.0, 20.0, 24.0]", "spacing = [24.0]") + sections)
    store = tmp_path / f"{name}.zarr"
    p = submit(path, store, tiny[1], "--workers", "1")
    assert p.returncode == 0, p.stderr
    return path, xr.open_zarr(store).load()


def test_hull_section_reaches_every_task(tiny, tmp_path):
    """A study's [hull] section is the design routines' parameters in the design task (stored
    hull) and in the coupled model of the cases: the stored draft and cost are those of
    design_platform with the same parameters (not the defaults), and the cases and lifetime
    aggregates are computed on that hull."""
    import dataclasses

    from model.hull import design_platform
    from model.parameters import HullParameters

    path, ds = _one_design_study(tiny, tmp_path, "hull", "\n[hull]\ntarget_c55 = 2.1e9\nconcrete_cost = 450.0\n")
    mine = design_platform(24.0, 1.0, dataclasses.replace(HullParameters(), target_c55=2.1e9, concrete_cost=450.0))
    default = design_platform(24.0, 1.0)
    assert float(ds.hull_draft[0]) == pytest.approx(mine.draft, rel=1e-12) and mine.draft < default.draft - 1.0
    assert float(ds.hull_c55[0]) == pytest.approx(2.1e9, rel=1e-9)
    assert float(ds.hull_material_cost[0]) == pytest.approx(mine.material_cost, rel=1e-12)
    assert bool((ds.case_status == 1).all()) and np.isfinite(float(ds.lifetime_del[0]))
    # the cases' coupled model is built on that hull (its hydrodynamics cached by the submit)
    from pipeline import schedule
    from pipeline.study import load_study

    model = schedule._design_model(load_study(path), 0, str(tiny[1]))
    assert model.design == mine


def test_rotor_section_reaches_every_task(tiny, tmp_path):
    """A study's [rotor] section is the rotor of every case, floating and onshore: with tracking
    TSR 8.5 the stored mean rotor speed at 7.1 m/s (below rated) is TSR 8.5 at the rotor's inflow
    for the design and the onshore reference (the default rotor is held at its 6 rpm minimum
    there, TSR 7.89). On the committed table, to keep the test short: "hawc2" takes the same path
    (Study.rotor_aerodynamics, test_pipeline_study.py) and solves its surfaces once per worker."""
    from model.rotor import rotor_aerodynamics
    from model.turbine import DTU10MW

    _, ds = _one_design_study(tiny, tmp_path, "rotor", '\n[rotor]\ninduction_correction = "buhl"\ntracking_tsr = 8.5\n')
    assert bool((ds.case_status == 1).all())
    radius = DTU10MW().rotor_radius
    floating = ds["mean"].sel(output="rotor_speed", wind_speed=7.1).values[0]
    onshore = ds["onshore_mean"].sel(output="rotor_speed", wind_speed=7.1).values
    # the inflow of the tilted rotor is 0.1-1 % below 7.1 m/s: TSR 8.5 at it
    for omega in (*floating, *onshore):
        assert 8.5 * 7.1 * 0.99 / radius < omega <= 8.5 * 7.1 / radius * (1 + 1e-9)
    # the default would run at its 6 rpm minimum there
    assert rotor_aerodynamics().steady_operation(7.1).rotor_speed == pytest.approx(DTU10MW().min_rotor_speed, rel=1e-9)


def test_progress_counts_the_designs_until_they_are_done():
    from pipeline.schedule import Progress

    stream = io.StringIO()
    bar = Progress(6, stream=stream, designs=2)
    bar.update(0, 0, force=True)
    bar.design_done(True)  # not a TTY: a line at most every 5 s unless forced
    bar.update(0, 0, force=True)
    bar.design_done(False)  # the last design: always shown, without the designs part
    lines = stream.getvalue().splitlines()
    tty = io.StringIO()
    tty.isatty = lambda: True
    bar = Progress(6, stream=tty, designs=1)
    bar.update(0, 0, force=True)
    bar.design_done(False)
    # on a terminal each line overwrites the last: the shorter one clears the longer one's tail
    assert tty.getvalue().count("\r") == 2 and tty.getvalue().count("\x1b[K") == 2
    assert lines[0].endswith("; designs 0/2 done (0 by a panel solve)")
    assert lines[1].endswith("; designs 1/2 done (1 by a panel solve)")
    assert len(lines) == 3 and "designs" not in lines[2] and "cases 0/6" in lines[2]


def test_progress_writes_a_held_back_update_when_its_interval_ends():
    """Not a terminal: an update inside the interval is written when the interval ends (it
    waited for the next event, minutes later behind a panel solve; review 2026-12-24), once; a
    line written meanwhile carries it, and a timer that fires after that, or after close,
    writes nothing (a race found in review). A fake clock and timers fired by hand: no sleeps."""
    from pipeline.schedule import Progress

    now = [0.0]
    timers = []

    class Timer:
        def __init__(self, delay, function):
            self.delay, self.function, self.args, self.cancelled = delay, function, (), False
            timers.append(self)

        def start(self):
            pass

        def cancel(self):
            self.cancelled = True

        def fire(self):  # what threading.Timer does, cancelled or not once it is past its wait
            self.function(*self.args)

    stream = io.StringIO()
    lines = lambda: stream.getvalue().splitlines()  # noqa: E731
    bar = Progress(6, stream=stream, interval=5.0, clock=lambda: now[0], timer=Timer)
    bar.update(0, 0, force=True)
    now[0] = 1.0
    bar.update(1, 0)  # held back: one timer, for the rest of the interval
    bar.update(1, 0)  # held back too, on the same timer
    assert len(lines()) == 1 and len(timers) == 1 and timers[0].delay == pytest.approx(4.0)
    now[0] = 5.0
    timers[0].fire()
    assert len(lines()) == 2 and "cases 2/6" in lines()[1]
    now[0] = 6.0
    bar.update(1, 0)  # held back: a new timer
    now[0] = 7.0
    bar.update(0, 0, force=True)  # written now, with it: the timer is cancelled
    assert len(timers) == 2 and timers[1].cancelled and "cases 3/6" in lines()[-1]
    timers[1].fire()  # it had already fired and waited for the lock: it writes nothing
    assert len(lines()) == 3
    now[0] = 8.0
    bar.update(1, 0)  # held back
    bar.close()
    timers[2].fire()  # after close: nothing
    bar.update(1, 0, force=True)  # nor an update after close
    assert len(lines()) == 3


def test_progress_counts_time_domain_runs_apart():
    from pipeline.schedule import Progress

    stream = io.StringIO()
    bar = Progress(6, stream=stream, runs=4)
    bar.update(6, 0, force=True)
    bar.update(1, 0, force=True, run=True)
    bar.update(0, 1, force=True, run=True)
    lines = stream.getvalue().splitlines()
    assert "cases 6/6 (floating and onshore; done 6, failed 0)" in lines[-1]
    assert "time-domain runs 2/4 (done 1, failed 1), remaining ~" in lines[-1] and lines[-1].endswith("min")
    assert "time-domain runs 1/4" in lines[-2] and "time-domain runs 0/4 (done 0, failed 0), remaining: after the first runs" in lines[0]

