"""End to end: submit/status/query on a tiny study; resume after SIGKILL; 1 vs 2 workers.

Tiny study: designs d = 15/20/24 m x h_hp = 1.0 m (d = 15 m is infeasible: draft > 80 m) x
2 wind speeds (below/above rated) x 3 Tp, 4 m panels and 8 wave frequencies; one hydrodynamics
cache for the session.
"""

import json
import os
import signal
import subprocess
import sys
import time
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
        return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *map(str, args)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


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
    assert x.attrs == y.attrs


def test_study_completes_with_failed_design_stored(reference):
    store, log = reference
    ds = xr.open_zarr(store)
    ok = ds.sel(design=[1, 2])
    assert bool((ok.case_status == 1).all())
    for name in ("std", "mean", "del_tower_base", "psd", "kp", "ki", "torque_gain"):
        assert bool(np.isfinite(ok[name]).all()), name
    assert list(ok.controller_region.values[0]) == [1, 2]  # 7.1 m/s below rated, 13.9 m/s above
    bad = ds.sel(design=0)
    assert int(bad.design_status) == 2 and "max_draft" in str(bad.design_message.values)
    assert bool((bad.case_status == 2).all()) and "design failed" in str(bad.case_message.values[0, 0])
    assert "computing 18 cases" in log and "2 hydrodynamic solves" in log
    info = collect(str(store))
    assert info["complete"] and info["cases"] == {"total": 18, "done": 12, "failed": 6, "pending": 0}
    assert [f["spacing"] for f in info["failed_designs"]] == [15.0]
    text = cli("status", store)
    assert text.returncode == 0 and "failed design 0 (d=15 m, h_hp=1 m)" in text.stdout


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
    onshore_ok = bool((ds.onshore_status == 1).all())
    assert int(ds.onshore_aggregate_status) == (1 if onshore_ok else 2)
    if onshore_ok:
        np.testing.assert_allclose(ds.normalised_lifetime_del.values[1:], ds.lifetime_del.values[1:] / float(ds.onshore_lifetime_del))
    else:  # onshore reference failed (reasons stored): no normalisation rather than a wrong one
        assert np.all(np.isnan(ds.normalised_lifetime_del.values))
        assert all(m for m in ds.onshore_message.values[ds.onshore_status.values == 2])


def test_query_formats(reference):
    store, _ = reference
    p = cli("query", store, "--var", "del_tower_base", "--sel", "spacing=24", "--sel", "wind_speed=13.9", "--format", "json")
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert [r["sea_state"] for r in rows] == [1, 2, 3] and all(r["del_tower_base"] > 0 for r in rows)
    p = cli("query", store, "--var", "std", "--sel", "output=pitch", "--format", "csv")
    assert p.returncode == 0 and p.stdout.splitlines()[0].startswith("design,wind_speed,sea_state,output,std")
    assert len(p.stdout.splitlines()) == 1 + 18
    p = cli("query", store, "--var", "lifetime_del")
    assert p.returncode == 0 and "lifetime_del" in p.stdout
    assert cli("query", store, "--var", "nonsense").returncode == 2
    assert cli("query", store, "--var", "std", "--sel", "spacing=99").returncode == 2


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
    done_at_kill = int(np.sum(_case_flags(store) == 1))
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


def test_report_renders_with_failed_design_and_marks_gaps(reference, tmp_path):
    """The tiny study has an infeasible design (d = 15 m, h_hp = 1 m) and not the paper's
    optimum: the report still writes every figure, lists the gap and marks the claims that need
    the optimum as not available (nothing asserted from constants)."""
    store, _ = reference
    out = tmp_path / "report"
    p = cli("report", store, "--out", out)
    assert p.returncode == 0, p.stderr
    for name in ("design_space.png", "weighted_response.png", "spectra.png", "harmonic_response.png", "u_min.png"):
        assert (out / name).stat().st_size > 10_000, name
    page = (out / "report.md").read_text()
    assert "design d = 15 m, h_hp = 1 m: failed" in page
    assert "| Optimum's lifetime DEL relative to onshore | about 1.5 | optimum or onshore not in the store | not available |" in page
    assert "| Design with the minimum lifetime tower-base DEL |" in page
