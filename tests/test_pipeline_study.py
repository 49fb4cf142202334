"""Study definitions (TOML): the shipped workflows and the validation of every field."""

import contextlib
import copy
import math
import dataclasses
import subprocess
import sys
import json
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from model.environment import paper_load_cases
from model.hull import PlatformDesign, paper_grid
from pipeline.cube import HULL_UNITS
from pipeline.study import StudyError, load_study, study_from_dict

ROOT = Path(__file__).resolve().parents[1]
CI = ROOT / "workflows" / "ci.toml"
PAPER = ROOT / "workflows" / "paper.toml"


def raw(path=CI):
    return tomllib.loads(path.read_text())


def test_paper_study_is_the_paper_grid_and_table_6():
    s = load_study(PAPER)
    assert s.designs == paper_grid()
    cases = paper_load_cases()
    assert [c.wind_speed for c in cases] == [v for v in s.wind_speed for _ in range(3)]
    assert [c.peak_period for c in cases] == [t for row in s.peak_period for t in row]
    assert [c.significant_wave_height for c in cases] == [h for h in s.significant_wave_height for _ in range(3)]
    np.testing.assert_allclose(s.case_probability().ravel(), [c.probability for c in cases], rtol=1e-14)
    assert len(s.designs) * s.case_probability().size == 30 * 21


def test_ci_study_is_small_and_probabilities_sum_to_one():
    s = load_study(CI)
    assert len(s.designs) * s.case_probability().size <= 12
    assert abs(s.case_probability().sum() - 1) < 1e-12


def test_digest_ignores_name_but_not_numbers():
    r = raw()
    base = study_from_dict(r).digest()
    r2 = copy.deepcopy(r)
    r2["study"]["name"] = "renamed"
    assert study_from_dict(r2).digest() == base
    r2["iteration"]["max_outer"] = 11
    assert study_from_dict(r2).digest() != base


def test_every_hull_field_has_a_unit():
    assert {f.name for f in dataclasses.fields(PlatformDesign)} <= set(HULL_UNITS)


BAD = [
    (lambda r: r["study"].__setitem__("colour", "red"), "study.colour"),
    (lambda r: r.__setitem__("extra", {}), "extra"),
    (lambda r: r["load_cases"]["sea_state_probability"][0].__setitem__(0, -0.1), "load_cases.sea_state_probability[0][0]"),
    (lambda r: r["load_cases"]["sea_state_probability"][1].__setitem__(2, 0.5), "load_cases.sea_state_probability[1]"),
    (lambda r: r["load_cases"].__setitem__("wind_probability", [0.5, 0.4]), "load_cases.wind_probability"),
    (lambda r: r["design_grid"].__setitem__("spacing", []), "design_grid.spacing"),
    (lambda r: r["design_grid"].__setitem__("heave_plate_height", [50.0]), "design_grid.heave_plate_height[0]"),
    (lambda r: r["load_cases"].__setitem__("significant_wave_height", [1.7]), "load_cases.significant_wave_height"),
    (lambda r: r["load_cases"]["peak_period"].__setitem__(1, [7.0, 9.5]), "load_cases.peak_period[1]"),
    (lambda r: r["load_cases"]["peak_period"][0].__setitem__(0, 1.0), "load_cases.peak_period[0][0]"),  # breaking
    (lambda r: r["load_cases"].__setitem__("turbulence_class", "A"), "load_cases.turbulence_class"),
    # a sea above the panel-code grid: its forces were zero, the case "done" (user-level review 2026-12-24)
    (lambda r: r["hydrodynamics"].__setitem__("omega_max", 1.5), "load_cases.peak_period[0][0]"),  # 7 s: 15 % above
    (lambda r: r.setdefault("analysis", {}).update(significant_wave_height=0.1, peak_period=3.0), "analysis.peak_period"),
    (lambda r: r["hydrodynamics"].__setitem__("mesh_size", 5.0), "hydrodynamics.mesh_size"),
    (lambda r: r["hydrodynamics"].update(omega_min=3.0, omega_max=2.5), "hydrodynamics.omega_max"),
    # a panel-code grid that cannot sample the seas: accepted and "done", 9 % and 4.6x off (review 2026-12-25)
    (lambda r: r["hydrodynamics"].update(omega_min=2.0, n_omega=3), "load_cases.peak_period[0][0]"),  # Tp 5 s: 82 % below
    (lambda r: r["hydrodynamics"].__setitem__("n_omega", 2), "load_cases.peak_period[0][0]"),  # 1 point in Tp 5 s's band
    (lambda r: r["hydrodynamics"].__setitem__("n_omega", 3), "load_cases.peak_period[0][1]"),  # 1 point in Tp 8 s's band
    # tolerances below round-off and limits past any use ran on without end (review 2026-12-25)
    (lambda r: r["iteration"].__setitem__("drag_tolerance", 1e-300), "iteration.drag_tolerance"),
    (lambda r: r["iteration"].__setitem__("gain_tolerance", 1e-300), "iteration.gain_tolerance"),
    (lambda r: r["iteration"].__setitem__("drag_max_iterations", 10**9), "iteration.drag_max_iterations"),
    (lambda r: r["iteration"].__setitem__("max_outer", 10**9), "iteration.max_outer"),
    (lambda r: r["hydrodynamics"].__setitem__("n_omega", 10**19), "hydrodynamics.n_omega"),  # was a traceback
    # beyond a float's range (TOML integers are unbounded): an OverflowError traceback (review 2026-12-24)
    (lambda r: r["hydrodynamics"].__setitem__("n_omega", 10**300), "hydrodynamics.n_omega"),
    (lambda r: r["hydrodynamics"].__setitem__("mesh_size", 10**400), "hydrodynamics.mesh_size"),
    (lambda r: r["hydrodynamics"].__setitem__("water_depth", 10.0), "hydrodynamics.water_depth"),  # k h < 0.14 at omega_min
    (lambda r: r["iteration"].__setitem__("max_outer", 2.5), "iteration.max_outer"),
    (lambda r: r["iteration"].pop("gain_tolerance"), "iteration.gain_tolerance"),
    (lambda r: r["spectral"].__setitem__("bogus", 1), "spectral.bogus"),
    # Hs is checked on its own (it was blamed on peak_period[0][0]):
    (lambda r: r["load_cases"]["significant_wave_height"].__setitem__(0, -1.7), "load_cases.significant_wave_height[0]"),
    (lambda r: r["load_cases"]["significant_wave_height"].__setitem__(1, 31.0), "load_cases.significant_wave_height[1]"),
    (lambda r: r["iteration"].__setitem__("drag_max_iterations", 0), "iteration.drag_max_iterations"),
    # below the DTU 10 MW's 4 m/s cut-in the turbine does not operate (no torque balance)
    (lambda r: r["load_cases"]["wind_speed"].__setitem__(0, 3.5), "load_cases.wind_speed[0]"),
    (lambda r: r.setdefault("analysis", {}).__setitem__("wind_speed", 3.5), "analysis.wind_speed"),
    (lambda r: r.setdefault("controller", {}).__setitem__("onshore", "dtu"), "controller.onshore"),
    # grids the model rejects, or too large to allocate, are refused here (review 2026-12-16:
    # they passed and failed every case at run time, or took gigabytes to validate)
    (lambda r: r["spectral"].__setitem__("f_max", 0.001), "spectral.f_max"),
    (lambda r: r["spectral"].__setitem__("f_max", 0.2), "spectral.f_max"),  # below 3P
    (lambda r: r["spectral"].__setitem__("f_max", 0.8), "spectral.f_max"),  # below 6P at rated speed
    (lambda r: r["spectral"].__setitem__("spacing", 0.01), "spectral.spacing"),  # too coarse at 3P
    (lambda r: r["spectral"].__setitem__("spacing", 1e-8), "spectral.spacing"),
    (lambda r: r["spectral"].__setitem__("n_low", 10**7), "spectral.n_low"),
    (lambda r: r["spectral"].__setitem__("f_min", 100.0), "spectral.f_min"),
    (lambda r: r["spectral"].__setitem__("f_split", 0.5), "spectral.f_split"),  # 3P in the log part
    (lambda r: r.setdefault("analysis", {}).__setitem__("significant_wave_height", 100.0), "analysis.significant_wave_height"),
    (lambda r: r.setdefault("controller", {}).__setitem__("rotor", "tuned"), "controller.rotor"),
    (lambda r: r.setdefault("response", {}).__setitem__("second_order_aero", "yes"), "response.second_order_aero"),
    (lambda r: r.setdefault("response", {}).__setitem__("third_order", True), "response.third_order"),
    # [time_domain]: its designs must be grid values, the run settings in range
    (lambda r: r.__setitem__("time_domain", {"spacing": [20.0]}), "time_domain.heave_plate_height"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [21.0], "heave_plate_height": [4.5]}), "time_domain.spacing[0]"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [8.0]}), "time_domain.heave_plate_height[0]"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0, 18.0], "heave_plate_height": [4.5]}), "time_domain.spacing"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "seeds": [3, 3]}), "time_domain.seeds"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "seeds": [1.5]}), "time_domain.seeds[0]"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "duration": 0.0}), "time_domain.duration"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "duration": 1e6}), "time_domain.duration"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "transient": -1.0}), "time_domain.transient"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "time_step": 0.5}), "time_domain.time_step"),
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "step": 0.1}), "time_domain.step"),
    # a record of a few samples has no statistics (one sample made rainflow raise an IndexError; review)
    (lambda r: r.__setitem__("time_domain", {"spacing": [24.0], "heave_plate_height": [4.5], "duration": 0.5}), "time_domain.duration"),
]


@pytest.mark.parametrize("mutate,field", BAD, ids=[f for _, f in BAD])
def test_bad_field_is_named(mutate, field):
    r = raw()
    mutate(r)
    with pytest.raises(StudyError) as err:
        study_from_dict(r, "x.toml")
    assert err.value.field == field
    assert field in str(err.value)


def test_a_frequency_grid_upside_down_names_both_ends():
    r = raw()
    r["hydrodynamics"].update(omega_min=3.0, omega_max=2.5)
    with pytest.raises(StudyError, match=re.escape("2.5 rad/s must exceed hydrodynamics.omega_min = 3 rad/s")):
        study_from_dict(r, "x.toml")


def _write(tmp_path, text):
    p = tmp_path / "study.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("edit,field", [
    (("sea_state_probability = [\n    [0.3333333333333333,", "sea_state_probability = [\n    [-0.3333333333333333,"),
     "sea_state_probability[0][0]"),
    (("spacing = [18.0, 24.0]", "spacing = []"), "design_grid.spacing"),
    (("[spectral]", "[spectral]\nresolution = 3"), "spectral.resolution"),
    (("[0.3333333333333333, 0.3333333333333333, 0.3333333333333333],\n]",
      "[0.3333333333333333, 0.3333333333333333, 0.5],\n]"), "sea_state_probability[1]"),
])
def test_cli_rejects_bad_study_and_touches_no_store(tmp_path, edit, field):
    text = CI.read_text()
    assert edit[0] in text
    study = _write(tmp_path, text.replace(edit[0], edit[1], 1))
    store = tmp_path / "out.zarr"
    p = subprocess.run([sys.executable, "-m", "pipeline", "submit", str(study), "--store", str(store), "--workers", "1"],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 2, p.stderr
    assert field in p.stderr and "Traceback" not in p.stderr
    assert not store.exists() and not any(tmp_path.glob(".out.zarr*"))


def test_probabilities_at_the_tolerance_still_aggregate():
    """Each probability sum may be off 1 by up to the tolerance; the case probabilities are
    normalised, so the lifetime DEL accepts them (review 2026-12-16: two sums each 9e-10 high
    passed validation and then made every lifetime aggregate fail)."""
    from model.fatigue import lifetime_del
    from pipeline.study import PROBABILITY_TOLERANCE

    r = raw()
    lc = r["load_cases"]
    lc["wind_probability"][0] += 0.9 * PROBABILITY_TOLERANCE
    lc["sea_state_probability"][0][0] += 0.9 * PROBABILITY_TOLERANCE
    s = study_from_dict(r, "test")
    p = s.case_probability().ravel()
    assert p.sum() == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(p, load_study(CI).case_probability().ravel(), rtol=1e-8)
    dels = np.full(p.size, 2.0e7)
    assert float(lifetime_del(dels, p)) == pytest.approx(2.0e7, rel=1e-12)


def test_study_file_that_is_not_utf8_is_one_line(tmp_path):
    study = tmp_path / "latin1.toml"
    study.write_bytes(CI.read_text().replace('name = "ci"', 'name = "ci \u00e9t\u00e9"').encode("latin-1"))
    p = subprocess.run([sys.executable, "-m", "pipeline", "submit", str(study), "--store", str(tmp_path / "x.zarr")],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert "(encoding)" in p.stderr and "UTF-8" in p.stderr


def test_an_integer_too_long_for_python_is_one_line(tmp_path):
    """More than 4300 digits: tomllib raises Python's int-string ValueError, which was a
    traceback (review 2026-12-24; shorter huge integers are range errors of their field)."""
    from pipeline.study import StudyError, load_study

    study = tmp_path / "long.toml"
    study.write_text(CI.read_text() + "\n[extra]\nn = " + "9" * 5000 + "\n")
    with pytest.raises(StudyError) as err:
        load_study(study)
    assert err.value.field == "(syntax)" and "more than 4300 digits" in str(err.value)


def test_paths_that_are_not_what_they_should_be_are_named(tmp_path):
    """A directory given as the study file, and `status` of a path that does not exist or is not
    a store made by submit, are one line each (walkthrough review 2026-12-16)."""
    def run(*args):
        return subprocess.run([sys.executable, "-m", "pipeline", *map(str, args)], capture_output=True, text=True,
                              cwd=ROOT, timeout=120)

    p = run("submit", "workflows", "--store", tmp_path / "x.zarr")
    assert p.returncode == 2 and p.stderr == "error: study file workflows is a directory, give a study TOML file (e.g. workflows/ci.toml)\n"
    p = run("status", tmp_path / "missing.zarr")
    assert p.returncode == 2 and p.stderr == f"error: {tmp_path / 'missing.zarr'} does not exist\n"
    import zarr

    zarr.open_group(str(tmp_path / "plain.zarr"), mode="w", zarr_format=3)
    p = run("status", tmp_path / "plain.zarr")
    assert p.returncode == 2 and "no 'study_digest' attribute" in p.stderr and "Traceback" not in p.stderr


def test_study_deeper_than_no_draft_is_refused(tmp_path):
    """A finite water depth below a design's draft is refused when the study is loaded (every
    design would fail at its solve; review 2026-12-16: only the k h limit was checked)."""
    text = CI.read_text()
    assert "water_depth = 130.0" in text
    study = _write(tmp_path, text.replace("water_depth = 130.0", "water_depth = 40.0"))
    with pytest.raises(StudyError, match=r"hydrodynamics.water_depth: 40 m is not deeper than the draft 55.8\d m of d = 18 m"):
        load_study(study)


def _closed_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("args,message", [
    (["--hydro-cache", "/dev/null/cache", "--workers", "1"],
     "error: --hydro-cache /dev/null/cache: cannot create directory (/dev/null is not a directory)"),
    (["--workers", "0"], "error: --workers 0: need at least 1"),
    (["--scheduler", "tcp://127.0.0.1:{port}"], "error: --scheduler tcp://127.0.0.1:{port}: cannot connect"),
    (["--scheduler", "{tmp}/missing.json"], "error: --scheduler {tmp}/missing.json: no such scheduler file"),
    (["--store", "/dev/null/x.zarr", "--workers", "1"], "error: --store /dev/null/x.zarr: cannot create it (/dev/null is not"),
    # an existing file that is not a scheduler file was a traceback from distributed (review 2026-12-16)
    (["--scheduler", "{tmp}/garbage"], "error: --scheduler {tmp}/garbage: not a Dask scheduler file"),
    # the file's address is checked up front too (it was found only after a 30 s connect timeout)
    (["--scheduler", "{tmp}/unreachable.json"], "error: --scheduler {tmp}/unreachable.json: cannot connect (address tcp://127.0.0.1:{port} in the file)"),
    # a directory whose permission bits allow writing but which refuses new entries (for root
    # too): the store's temporary allocation failed after the cluster had started, naming it
    (["--store", "/proc/x.zarr", "--workers", "1"], "error: --store /proc/x.zarr: cannot create it in /proc ("),
    # the same for the cache (its permission bits passed; the design task failed on the worker: review 2026-12-25)
    # ("refuses new files" for root, whom the permission bits let through; "is not writable" for others)
    (["--hydro-cache", "/proc/cache", "--workers", "1"], "error: --hydro-cache /proc/cache: directory /proc "),
    # a typo started local workers without end (review 2026-12-25)
    (["--workers", "100000"], "error: --workers 100000: at most "),
], ids=["hydro-cache", "workers", "scheduler-address", "scheduler-file", "store", "scheduler-garbage", "scheduler-file-address",
        "store-unwritable", "hydro-cache-unwritable", "workers-too-many"])
def test_submit_checks_arguments_before_allocating_the_store(tmp_path, args, message):
    """A cache directory that cannot be created, --workers < 1 or an unreachable scheduler is a
    one-line error (status 2) before any store is allocated or anything is computed."""
    port = _closed_port()
    store = tmp_path / "out.zarr"
    args = [a.format(port=port, tmp=tmp_path) for a in args]
    (tmp_path / "garbage").write_text("garbage\n")
    (tmp_path / "unreachable.json").write_text(f'{{"address": "tcp://127.0.0.1:{port}"}}')
    p = subprocess.run([sys.executable, "-m", "pipeline", "submit", str(CI), "--store", str(store), "--no-progress", *args],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert p.stderr.startswith(message.format(port=port, tmp=tmp_path)), p.stderr
    assert not store.exists() and not any(tmp_path.glob(".out.zarr*"))


def _claims_store(centre_of_rotation, phase, del_24=6.0e7, onshore_ratio=1.5):
    """A two-design store with just what pipeline.report.claims reads."""
    import xarray as xr

    from pipeline import cube

    tp = np.arange(5.0, 21.0)
    n = tp.size
    return xr.Dataset(
        {
            "lifetime_del": ("design", [9.0e7, del_24]),
            "normalised_lifetime_del": ("design", [9.0e7 / del_24 * onshore_ratio, onshore_ratio]),
            "indicator_status": ("design", [cube.DONE, cube.DONE]),
            "design_status": ("design", [cube.DONE, cube.DONE]),
            "aggregate_status": ("design", [cube.DONE, cube.DONE]),
            "centre_of_rotation_z": (("design", "wave_period"), np.stack([np.full(n, -40.0), centre_of_rotation])),
            "surge_pitch_phase": (("design", "wave_period"), np.stack([np.full(n, 10.0), phase])),
            "centre_of_rotation_residual": (("design", "wave_period"),
                                            np.abs(np.sin(np.radians(np.stack([np.full(n, 10.0), phase]))))),
            # |Phi| at still water 1.0 and at the hub 0.5 for every design and period
            "wave_centre_line_amplitude": (("design", "wave_period", "elevation"), np.broadcast_to([1.0, 0.5], (2, n, 2))),
            "u_min_wave": (("design", "wave_period"), np.stack([np.full(n, 3.0), np.full(n, 1.5)])),
        },
        coords={"spacing": ("design", [15.0, 24.0]), "heave_plate_height": ("design", [4.5, 4.5]), "wave_period": tp,
                "elevation": [0.0, 119.0]},
    )


def _response_claims_store(wave_ratio=0.2, pitch_ratio=0.5, surge_ratio=3.0, rotor_std=(1.2, 1.0, 1.05),
                           pitch_std=(0.5, 0.4, 0.3), blade_std=(1.00, 1.05, 1.02), cost=(10.0e6, 10.5e6, 10.2e6),
                           pending_case=None, blade_ratio=None):
    """Designs (15, 4.5), (24, 4.5), (24, 1) m with what pipeline.report_response reads: the
    shallow (24, 4.5) design's spectra are the deep (15, 4.5) one's times ``wave_ratio`` in the
    wave band (pitch there times ``pitch_ratio`` instead, blade pitch times ``blade_ratio`` if
    given), times ``pitch_ratio`` around its pitch mode and times ``surge_ratio`` in surge below
    0.02 Hz."""
    import xarray as xr

    from pipeline import cube

    outputs = ["surge", "pitch", "tower_deflection", "tower_base_moment", "rotor_speed", "electrical_power", "blade_pitch"]
    f = np.linspace(0.001, 0.5, 1000)
    winds, tp = [17.9, 25.0], np.array([[8.0, 10.0, 12.0], [9.0, 12.0, 14.0]])
    fn = {"deep": 0.025, "shallow": 0.035}
    psd = np.ones((3, 2, 3, f.size, len(outputs)))
    for j in range(2):
        band = (f >= 0.8 / tp[j, 1]) & (f <= 1.25 / tp[j, 1])
        psd[1, j, :, band, :] *= wave_ratio
        psd[1, j, :, band, outputs.index("pitch")] *= pitch_ratio / wave_ratio
        if blade_ratio is not None:
            psd[1, j, :, band, outputs.index("blade_pitch")] *= blade_ratio / wave_ratio
        around = (f >= 0.8 * fn["shallow"]) & (f <= 1.25 * fn["shallow"])
        psd[1, j, :, around, outputs.index("pitch")] *= pitch_ratio
        psd[1, j, :, f <= 0.02, outputs.index("surge")] *= surge_ratio
    std = np.ones((3, len(outputs)))
    std[:, outputs.index("rotor_speed")] = rotor_std
    std[:, outputs.index("pitch")] = pitch_std
    std[:, outputs.index("blade_pitch")] = blade_std
    modes = ["surge", "heave", "pitch", "tower"]
    natural = np.full((3, 2, 3, len(modes)), 0.1)
    natural[0, ..., modes.index("pitch")], natural[1:, ..., modes.index("pitch")] = fn["deep"], fn["shallow"]
    status = np.full((3, 2, 3), cube.DONE)
    if pending_case is not None:
        status[pending_case] = cube.PENDING
    return xr.Dataset(
        {"weighted_std": (("design", "output"), std), "lifetime_del": ("design", [9e7, 6e7, 6.5e7]),
         "design_status": ("design", [cube.DONE] * 3), "hull_material_cost": ("design", list(cost)),
         "psd": (("design", "wind_speed", "sea_state", "frequency", "output"), psd),
         "peak_period": (("wind_speed", "sea_state"), tp),
         "natural_frequency": (("design", "wind_speed", "sea_state", "mode"), natural),
         "case_status": (("design", "wind_speed", "sea_state"), status)},
        coords={"spacing": ("design", [15.0, 24.0, 24.0]), "heave_plate_height": ("design", [4.5, 4.5, 1.0]),
                "output": outputs, "frequency": f, "wind_speed": winds, "mode": modes})


def test_report_weighted_response_cost_and_spectra_claims_follow_the_store():
    """Paper Sec. 5.1's claims beyond the DEL (minimum rotor-speed and pitch STDs, constant blade
    pitch, the optimum's cost, the deep- vs shallow-draft spectra): each verdict is computed from
    the store and flips when the stored value does; a store without the variables has them not
    available."""
    from pipeline.report_response import claims

    def verdicts(ds):
        return {c[0].split(" (")[0]: (c[2], c[3]) for c in claims(ds)}

    good = verdicts(_response_claims_store())
    assert good["Design with the minimum weighted rotor speed STD"] == ("d = 24 m, h_hp = 4.5 m", "reproduced")
    assert good["Design with the minimum weighted platform pitch STD"] == ("d = 24 m, h_hp = 1 m", "reproduced")
    assert good["Blade-pitch activity over the design space"] == ("57.296 to 60.161 deg, spread (max - min) / min 5.0 %", "reproduced")
    assert good["Optimum's material cost against the deep draft d = 15 m, h_hp = 4.5 m"] == (
        "10.50 against 10.00 MEUR (+5.0 %)", "reproduced")
    wave = good["Shallow against deep draft at the first-order wave frequency"]
    assert wave[1] == "reproduced" and "17.9 m/s (Tp 10 s): pitch 0.50, tower deflection 0.20" in wave[0], wave
    pitch = good["Shallow against deep draft at the pitch eigenfrequency"]
    assert pitch[1] == "reproduced" and pitch[0].startswith("17.9 m/s: 0.50 (f_pitch 0.035 Hz shallow, 0.025 Hz deep)"), pitch
    assert good["Shallow against deep draft in surge below 0.02 Hz"] == ("17.9 m/s: 3.00; 25 m/s: 3.00", "reproduced")
    blade = "Shallow against deep draft, blade pitch at the first-order wave frequency"
    assert good[blade] == ("17.9 m/s (Tp 10 s): 0.20; 25 m/s (Tp 12 s): 0.20", "reproduced"), good[blade]
    more = verdicts(_response_claims_store(blade_ratio=2.5))[blade]  # the paper store's finding (2.48, 21.8)
    assert more == ("17.9 m/s (Tp 10 s): 2.50; 25 m/s (Tp 12 s): 2.50", "not reproduced"), more
    no_blade = _response_claims_store()
    no_blade = no_blade.sel(output=[o for o in no_blade.output.values if o != "blade_pitch"])
    assert verdicts(no_blade)[blade] == ("the store has no blade-pitch output", "not available")

    bad = verdicts(_response_claims_store(wave_ratio=0.7, pitch_ratio=1.5, surge_ratio=0.5, rotor_std=(0.9, 1.0, 1.05),
                                          pitch_std=(0.5, 0.3, 0.4), blade_std=(1.0, 1.2, 1.1), cost=(10.0e6, 11.5e6, 10.2e6)))
    assert bad["Design with the minimum weighted rotor speed STD"] == (
        "d = 15 m, h_hp = 4.5 m; the paper's is 11.1 % higher", "not reproduced")
    near = verdicts(_response_claims_store(rotor_std=(1.2, 1.0, 0.99)))  # the paper's spacing, another h_hp
    assert near["Design with the minimum weighted rotor speed STD"] == (
        "d = 24 m, h_hp = 1 m; the paper's is 1.0 % higher (the paper's spacing)", "not reproduced")
    assert bad["Design with the minimum weighted platform pitch STD"] == (
        "d = 24 m, h_hp = 4.5 m; the paper's is 33.3 % higher (the paper's spacing)", "not reproduced")
    assert bad["Blade-pitch activity over the design space"][1] == "not reproduced"  # 20 % spread
    assert bad["Optimum's material cost against the deep draft d = 15 m, h_hp = 4.5 m"][1] == "not reproduced"  # +15 %
    for name in ("first-order wave frequency", "pitch eigenfrequency", "surge below 0.02 Hz"):
        assert bad[f"Shallow against deep draft {'at the ' if 'surge' not in name else 'in '}{name}"][1] == "not reproduced", name
    # smaller but not "even more": the other outputs' ratios above the pitch's
    assert verdicts(_response_claims_store(wave_ratio=0.6, pitch_ratio=0.5))[
        "Shallow against deep draft at the first-order wave frequency"][1] == "not reproduced"
    # one of the four cases pending (the shallow design at 25 m/s, middle sea state): not "not reproduced"
    pending = verdicts(_response_claims_store(pending_case=(1, 1, 1)))
    for name in ("at the first-order wave frequency", "at the pitch eigenfrequency", "in surge below 0.02 Hz"):
        text, verdict = pending[f"Shallow against deep draft {name}"]
        assert verdict == "not available" and "d = 24 m, h_hp = 4.5 m at 25 m/s" in text, (name, text)
    # a store without the closed-loop modes: the pitch-peak claim is not available, the others judged
    no_modes = verdicts(_response_claims_store().drop_vars("natural_frequency"))
    assert no_modes["Shallow against deep draft at the pitch eigenfrequency"] == ("the store has no closed-loop modes", "not available")
    assert no_modes["Shallow against deep draft in surge below 0.02 Hz"][1] == "reproduced"
    # a store without the spectra or the costs: not available, nothing raised
    reduced = verdicts(_response_claims_store().drop_vars(["psd", "hull_material_cost"]))
    assert reduced["Shallow against deep draft in surge below 0.02 Hz"] == ("not in this store", "not available")
    assert reduced["Optimum's material cost against the deep draft d = 15 m, h_hp = 4.5 m"] == ("not in this store", "not available")


def test_ranking_orders_by_lifetime_del_and_marks_the_pareto_front(tmp_path):
    """The report's ranking: least lifetime DEL first, the DEL-cost Pareto front (no design both
    cheaper and of lower DEL; a tie in both keeps both), units converted, infeasible and
    incomplete designs listed as not ranked, and the CSV round-trips the values."""
    import csv

    import xarray as xr

    from pipeline import cube
    from pipeline.report_ranking import pareto_front, ranking, section, write_csv

    assert pareto_front([3.0, 2.0, 1.0, 2.5, 1.0, np.nan], [1.0, 2.0, 3.0, 2.5, 3.0, 0.5]).tolist() == [
        True, True, True, False, True, False]
    ds = xr.Dataset(
        {"lifetime_del": ("design", [9e7, 6e7, 7e7, np.nan, np.nan]),
         "normalised_lifetime_del": ("design", [3.0, 2.0, 2.3, np.nan, np.nan]),
         "hull_material_cost": ("design", [10e6, 12e6, 13e6, 11e6, np.nan]),
         "hull_draft": ("design", [70.0, 22.0, 25.0, 60.0, np.nan]),
         "hull_platform_mass": ("design", [3.6e7, 3.1e7, 3.2e7, 3.5e7, np.nan]),
         "weighted_std": (("design", "output"), np.full((5, 2), np.radians(1.0))),
         "design_status": ("design", [cube.DONE, cube.DONE, cube.DONE, cube.DONE, cube.FAILED]),
         "design_message": ("design", ["", "", "", "", "InfeasibleDesignError: no draft"]),
         "aggregate_status": ("design", [cube.DONE, cube.DONE, cube.DONE, cube.FAILED, cube.PENDING])},
        coords={"spacing": ("design", [15.0, 24.0, 23.0, 16.0, 15.0]), "heave_plate_height": ("design", [4.5, 4.5, 4.5, 4.5, 1.0]),
                "output": ["pitch", "rotor_speed"]})
    rows, left_out = ranking(ds)
    assert [(r["rank"], r["spacing_m"], r["pareto"]) for r in rows] == [(1, 24.0, True), (2, 23.0, False), (3, 15.0, True)]
    assert rows[0]["lifetime_del_mnm"] == pytest.approx(60.0) and rows[0]["material_cost_meur"] == pytest.approx(12.0)
    assert rows[0]["pitch_std_deg"] == pytest.approx(1.0) and rows[0]["rotor_speed_std_rpm"] == pytest.approx(np.radians(1.0) * 30 / np.pi)
    assert np.isnan(rows[0]["tower_top_acceleration_std_mps2"])  # not among the store's outputs
    assert rows[0]["heave_plate_top_depth_m"] == pytest.approx(22.0 - 4.5)  # draft - h_hp
    assert [(r["spacing_m"], r["heave_plate_height_m"], r["reason"]) for r in left_out] == [
        (16.0, 4.5, "no lifetime aggregates (a case failed, see Gaps)"),
        (15.0, 1.0, "infeasible (no hull within the design bounds)")]
    assert "- d = 16 m, h_hp = 4.5 m: no lifetime aggregates (a case failed, see Gaps)" in section(rows, left_out)
    write_csv(rows, tmp_path / "ranking.csv", left_out)
    with open(tmp_path / "ranking.csv") as fh:
        back = list(csv.DictReader(fh))
    # every design of the store, the ranked ones first; units in the column names
    assert len(back) == 5 and {"spacing_m", "draft_m", "material_cost_meur", "lifetime_del_mnm", "not_ranked"} <= set(back[0])
    assert [float(r["lifetime_del_mnm"]) for r in back[:3]] == [r["lifetime_del_mnm"] for r in rows]
    assert [r["pareto"] for r in back] == ["True", "False", "True", "", ""]
    assert [r["rank"] for r in back] == ["1", "2", "3", "", ""] and back[0]["not_ranked"] == ""
    # what the store has of a design left out (its hull), nothing where it has nothing
    assert float(back[3]["draft_m"]) == 60.0 and back[3]["lifetime_del_mnm"] == "" and back[4]["draft_m"] == ""
    assert back[4]["not_ranked"] == "infeasible (no hull within the design bounds)"
    assert back[0]["tower_top_acceleration_std_mps2"] == ""  # not among the store's outputs


def test_which_hull_conclusion_from_the_ranking():
    """The report's decision summary, from the ranked rows: the best with its margin to the next,
    the designs within the modelling margin, the grid edge with the change from the inner
    neighbour at the same h_hp, the cheapest design on the front and the own-controller note;
    a best inside the grid gets no edge line, and no rows say so."""
    from pipeline.report_ranking import NOT_TOLD_APART, conclusion

    def row(d, h, dl, cost, pareto):
        return {"spacing_m": d, "heave_plate_height_m": h, "lifetime_del_mnm": dl, "normalised_lifetime_del": dl / 25.0,
                "material_cost_meur": cost, "pareto": pareto}

    rows = [row(24, 4.5, 46.0, 11.5, True), row(24, 1.0, 46.6, 11.2, True), row(23, 4.5, 53.0, 11.7, False),
            row(15, 4.5, 84.0, 11.0, True)]
    text = "\n".join(conclusion(rows, [15, 23, 24, 15, 23, 24], [1.0, 1.0, 1.0, 4.5, 4.5, 4.5], "tuned"))
    assert "**Least lifetime tower-base DEL: d = 24 m, h_hp = 4.5 m**, 46.0 MN m (1.84 x the onshore turbine's); next " \
           "d = 24 m, h_hp = 1 m +1.3 %, d = 23 m, h_hp = 4.5 m +15.2 %." in text
    assert f"Within {NOT_TOLD_APART:.0%} of it" in text and "does not tell 1 design apart from it: d = 24 m, h_hp = 1 m." in text
    assert "the largest spacing of the grid (from d = 23 m at the same h_hp the DEL changes by -13.2 %) and on the " \
           "highest heave-plate height of the grid" in text
    assert "Cheapest design on the DEL-cost front: d = 15 m, h_hp = 4.5 m, material cost -4.3 % against the best's, " \
           "lifetime DEL +82.6 %." in text
    assert "its own controller" in text and "feasible_edge.toml" in text
    # an edge other than the largest spacing: no pointer to the study that walks past d = 24 m
    low = "\n".join(conclusion(rows, [15, 23, 24, 25], [4.5, 8.0], "tuned"))
    assert "on the lowest heave-plate height of the grid: a design beyond the grid may be better still." in low
    assert "feasible_edge" not in low
    inside = "\n".join(conclusion(rows, [15, 23, 24, 25], [1.0, 4.5, 8.0], "reference"))
    assert "It lies on" not in inside and "its own controller" not in inside
    assert conclusion([], [15], [1.0], "tuned")[0].startswith("No design has lifetime aggregates")


def test_report_says_which_code_computed_the_store():
    """report.md names the model code of the store and whether it is this checkout's (user review)."""
    from pipeline.report import _provenance
    from pipeline.store import model_digest

    store = lambda attrs: type("Store", (), {"attrs": attrs})()
    assert _provenance(store({"model_digest": model_digest()})) == \
        f"Computed by this checkout's model code (digest {model_digest()[:12]})."
    other = _provenance(store({"model_digest": "a" * 64}))
    assert other.startswith("Computed by other model code than this checkout's (store digest aaaaaaaaaaaa, this checkout ")
    assert _provenance(store({})) == "The store does not record the model code that computed it."


def test_report_claims_verdicts_follow_the_store():
    """The claims' verdicts are computed from the store: the optimum's centre of rotation near the
    hub (89-149 m) at Tp 8-10 s and over 7-12 s, counter-phase, DEL ratios; each flips when the
    stored value does."""
    from pipeline.report import claims

    tp = np.arange(5.0, 21.0)
    at_hub = np.where((tp >= 7) & (tp <= 12), 119.0 + 5.0 * (tp - 9.5), 0.0)
    verdict = lambda ds: {c.claim.split(" (")[0].split(",")[0]: c.verdict for c in claims(ds)}
    good = verdict(_claims_store(at_hub, np.full(tp.size, -150.0)))
    assert good["Optimum's centre of rotation under waves"] == "reproduced"
    assert good["Optimum's centre of rotation over Tp 7-12 s"] == "reproduced"
    assert good["Optimum's surge and pitch under waves"] == "reproduced"
    assert good["Design with the minimum lifetime tower-base DEL"] == "reproduced"
    assert good["Optimum's lifetime DEL relative to onshore"] == "reproduced"
    assert good["Design with the smallest wave U*min"] == "reproduced"
    # judged on the DEL (the paper's figure), with the damage (DEL^4) reading of "damage" beside it
    by_claim = {c.claim.split(" (")[0]: c for c in claims(_claims_store(at_hub, np.full(tp.size, -150.0)))}
    assert by_claim["Variation of the lifetime DEL across the grid"].store == "50 % (in damage, DEL^4: 406 %)"
    assert by_claim["Optimum's lifetime DEL relative to onshore"].store == "1.50 (in damage, DEL^4: 5.1)"
    rising = np.where((tp >= 7) & (tp <= 12), 66.0 + 30.0 * (tp - 7), 0.0)  # 66 -> 216 m, 126 m at 9 s
    moved = verdict(_claims_store(rising, np.full(tp.size, 150.0), del_24=9.5e7, onshore_ratio=2.5))
    assert moved["Optimum's centre of rotation under waves"] == "not reproduced"  # 96-156 m at 8-10 s
    assert moved["Optimum's centre of rotation over Tp 7-12 s"] == "not reproduced"
    assert moved["Optimum's surge and pitch under waves"] == "reproduced"  # |phase| 150 deg
    assert moved["Design with the minimum lifetime tower-base DEL"] == "not reproduced"
    assert moved["Optimum's lifetime DEL relative to onshore"] == "not reproduced"
    in_phase = verdict(_claims_store(at_hub, np.full(tp.size, 30.0)))
    assert in_phase["Optimum's surge and pitch under waves"] == "not reproduced"
    # "near-zero amplitude" at the centre: |sin(-150 deg)| = 50 % left is not; 10 deg off (17 %) is
    assert good["Optimum's amplitude at its centre of rotation"] == "not reproduced"
    sharp = claims(_claims_store(at_hub, np.full(tp.size, -170.0)))
    near_zero = next(c for c in sharp if c.claim.startswith("Optimum's amplitude at its centre of rotation"))
    assert near_zero.verdict == "reproduced" and "17% to 17%" in near_zero.store and "the hub moves 50% to 50%" in near_zero.store


def test_report_control_action_claims_for_both_readings():
    """Both U*min readings get the paper's two claims, each from its own variables: the smallest
    wave value names its design, and the wind's across-design spread (median over frequency) is
    judged small up to 10 %, with the largest spread and its frequency shown."""
    from pipeline import cube
    from pipeline.report import claims

    tp = np.arange(5.0, 21.0)
    ds = _claims_store(np.full(tp.size, 119.0), np.full(tp.size, -150.0))
    f = np.geomspace(0.005, 0.2, 9)
    ds = ds.assign_coords(wind_frequency=f)
    ds["u_min_wind"] = (("design", "wind_frequency"), np.full((2, f.size), 0.96))
    ds["u_min_bound_wave"] = (("design", "wave_period"), np.stack([np.full(tp.size, 0.1), np.full(tp.size, 0.2)]))
    bump = np.where(np.isclose(f, f[4]), 0.6, 0.36)  # one design differs near an eigenfrequency
    ds["u_min_bound_wind"] = (("design", "wind_frequency"), np.stack([np.full(f.size, 0.36), bump]))
    out = {c.claim: c for c in claims(ds)}
    assert out["Design with the smallest wave U*min (mean over 5-20 s)"].verdict == "reproduced"
    bound = out["Design with the smallest wave U*min bound ||g_d||/sigma_max(G) (mean over 5-20 s)"]
    assert bound.verdict == "not reproduced" and bound.store.startswith("d = 15")
    # the same for every design everywhere: small, but never apart, so only half the sentence holds
    exact_wind = next(c for k, c in out.items() if k.startswith("Wind U*min:"))
    assert exact_wind.verdict == "not reproduced"
    assert exact_wind.store == "median 0.0%, largest 0%: the same for every design at every frequency"
    bound_wind = next(c for k, c in out.items() if k.startswith("Wind U*min bound"))
    assert bound_wind.verdict == "reproduced" and f"largest 67% at {f[4]:.3g} Hz" in bound_wind.store
    ds["u_min_bound_wind"][1] = 0.5  # 39 % apart everywhere
    bound_wind = next(c for c in claims(ds) if c.claim.startswith("Wind U*min bound"))
    assert bound_wind.verdict == "not reproduced"
    # an infinite U*min (singular G) is the largest, not left out: d = 15 m is smaller elsewhere
    u = np.full(tp.size, 0.5)
    u[3] = np.inf
    ds["u_min_wave"][0] = u
    smallest = next(c for c in claims(ds) if c.claim.startswith("Design with the smallest wave U*min ("))
    assert smallest.store.startswith("d = 24") and smallest.verdict == "reproduced"
    # the periods behind the mean: a reversal at the long periods is named, not averaged away
    u = np.full(tp.size, 1.5)
    u[12:] = 4.0  # d = 24 m above d = 15 m's 3.0 at Tp 17-20 s, still lower on the mean
    ds["u_min_wave"][0] = 3.0
    ds["u_min_wave"][1] = u
    smallest = next(c for c in claims(ds) if c.claim.startswith("Design with the smallest wave U*min ("))
    assert smallest.verdict == "reproduced"
    assert "a d = 24 m design is lowest at 12 of 16 periods (Tp 5-16 s); d = 15 m" in smallest.store
    assert smallest.store.endswith("at Tp 17-20 s")
    u[[3, 14]] = np.nan, 1.0  # left out at 8 s; lowest again at 19 s
    ds["u_min_wave"][1] = u
    smallest = next(c for c in claims(ds) if c.claim.startswith("Design with the smallest wave U*min ("))
    assert "lowest at 12 of 16 periods (Tp 5-7, 9-16, 19 s)" in smallest.store
    assert smallest.store.endswith("at Tp 8, 17-18, 20 s")
    # a feasible design without indicators: all four rows are not available
    ds["indicator_status"][0] = cube.FAILED
    rows = [c for c in claims(ds) if "U*min" in c.claim]
    assert len(rows) == 6 and all(c.verdict == "not available" and "without indicators" in c.store for c in rows)


def test_report_optimum_parameters_claim():
    """The optimum's hull against the paper's Sec. 6 parameters within issue 2's tolerances, the
    calibration targets (draft, platform mass) marked; a CoG 1 m off fails it; a store without the
    hull variables has it not available."""
    import xarray as xr

    from pipeline.report import _optimum_parameters_claim

    values = {"hull_column_radius": 10.808, "hull_heave_plate_radius": 17.41, "hull_draft": 21.94,
              "hull_platform_mass": 3.115e7, "hull_platform_cog_z": -13.69}
    ds = xr.Dataset({k: ("design", [np.nan, v]) for k, v in values.items()})
    claim = _optimum_parameters_claim(ds, 1)
    assert claim.verdict == "reproduced", claim
    assert claim.store == ("10.81 m, 17.41 m, 21.94 m (calibrated to it), 31,150 t (calibrated to it), -13.69 m"), claim.store
    off = ds.copy()
    off["hull_platform_cog_z"] = ("design", [np.nan, -14.37])  # 1.01 m deeper than the paper's
    assert _optimum_parameters_claim(off, 1).verdict == "not reproduced"
    assert _optimum_parameters_claim(ds, 0).verdict == "not available"  # a failed hull
    assert _optimum_parameters_claim(ds.drop_vars("hull_draft"), 1).verdict == "not available"
    assert _optimum_parameters_claim(ds, None).verdict == "not available"


def test_report_u_min_as_a_predictor_of_the_lifetime_del():
    """Sec. 6.2 "can well predict the optimality": the Spearman rank correlation of the designs'
    mean wave U*min with their lifetime DEL, reproduced from 0.8; hand-computed ranks: equal order
    1.0, reversed -1.0, one swap of five 0.9, two 0.8; a design without a value is left out;
    fewer than three is not available."""
    import xarray as xr

    from pipeline.report import _predictor_claim

    ds = xr.Dataset({"lifetime_del": ("design", [4.0e7, 5.0e7, 6.0e7, 7.0e7])})
    status = np.ones(4, bool)
    same = _predictor_claim(ds, status, np.array([1.0, 2.0, 3.0, 4.0]), "U*min")
    assert same.store == "1.00 over 4 designs" and same.verdict == "reproduced"
    reversed_ = _predictor_claim(ds, status, np.array([4.0, 3.0, 2.0, 1.0]), "U*min")
    assert reversed_.store == "-1.00 over 4 designs" and reversed_.verdict == "not reproduced"
    five = xr.Dataset({"lifetime_del": ("design", [4.0e7, 5.0e7, 6.0e7, 7.0e7, 8.0e7])})
    swapped = _predictor_claim(five, np.ones(5, bool), np.array([2.0, 1.0, 3.0, 4.0, 5.0]), "U*min")  # 1 - 6 * 2 / (5 * 24)
    assert swapped.store == "0.90 over 5 designs" and swapped.verdict == "reproduced"
    two_swaps = _predictor_claim(five, np.ones(5, bool), np.array([2.0, 1.0, 3.0, 5.0, 4.0]), "U*min")  # 1 - 6 * 4 / 120
    assert two_swaps.store == "0.80 over 5 designs"
    missing = _predictor_claim(ds, status, np.array([1.0, np.nan, 3.0, 2.0]), "U*min")  # ranks (1, 3, 2) vs (1, 2, 3)
    assert missing.store == "0.50 over 3 designs" and missing.verdict == "not reproduced"
    few = _predictor_claim(ds, status, np.array([1.0, np.nan, np.nan, 2.0]), "U*min")
    assert few.verdict == "not available"


def test_report_centre_of_rotation_claims_for_wind_and_deep_drafts():
    """Paper Sec. 6.1: under wind the centre of rotation is the overall CoM (judged within 10 m
    from 0.02 Hz up; the far-off centres below are shown, not judged); under waves the deep drafts
    rotate about a point below the platform CoM. Each verdict flips with the stored values."""
    from pipeline.report import claims

    tp = np.arange(5.0, 21.0)
    ds = _claims_store(np.full(tp.size, 119.0), np.full(tp.size, -150.0))  # d = 15 m centre at -40 m
    f = np.array([0.005, 0.01, 0.02, 0.05, 0.1])
    ds = ds.assign_coords(wind_frequency=f)
    ds["hull_system_cog_z"] = ("design", [-47.0, -9.0])
    ds["hull_platform_cog_z"] = ("design", [-52.0, -13.7])
    ds["wind_centre_of_rotation_z"] = (("design", "wind_frequency"), [[500.0, 60.0, -40.0, -46.0, -49.0], [-900.0, 70.0, -3.0, -12.0, -15.0]])
    find = lambda ds, start: next(c for c in claims(ds) if c.claim.startswith(start))
    wind = find(ds, "Centre of rotation under harmonic wind")
    assert wind.verdict == "reproduced" and wind.store == "-6.0 to +7.0 m from it; below 0.02 Hz: 79 to 891 m away"
    ds["wind_centre_of_rotation_z"][1, 2] = 2.0  # 11 m above the CoM at 0.02 Hz
    assert find(ds, "Centre of rotation under harmonic wind").verdict == "not reproduced"
    deep = find(ds, "Deep drafts' centre of rotation under waves")
    assert deep.verdict == "not reproduced" and deep.store == "+12 to +12 m from it (1 design)"  # -40 m is above -52 m
    ds["hull_platform_cog_z"][0] = -30.0
    assert find(ds, "Deep drafts' centre of rotation under waves").verdict == "reproduced"
    bare = _claims_store(np.full(tp.size, 119.0), np.full(tp.size, -150.0))
    assert find(bare, "Centre of rotation under harmonic wind").store == "not in this store"
    # judged at the paper figure's h_hp = 4.5 m; another height off the CoM is shown, not judged
    ds = ds.assign_coords(heave_plate_height=("design", [4.5, 1.0]))
    wind = find(ds, "Centre of rotation under harmonic wind")
    assert wind.verdict == "reproduced" and wind.store.startswith("-2.0 to +7.0 m from it; every height: -6.0 to +11.0 m")


def test_report_band_claims_with_nan_values():
    """A centre of rotation that is NaN (G_pitch = 0) in the band makes its claim "not available"
    (no "nan to nan m"); a partly NaN band is not reproduced and says how many values are missing."""
    from pipeline.report import claims

    tp = np.arange(5.0, 21.0)
    cor = np.full(tp.size, 119.0)
    cor[(tp >= 8) & (tp <= 10)] = np.nan
    out = {c.claim.split(" (")[0].split(",")[0]: c for c in claims(_claims_store(cor, np.full(tp.size, -150.0)))}
    assert out["Optimum's centre of rotation under waves"].verdict == "not available"
    assert out["Optimum's centre of rotation under waves"].store == "no finite value"
    wide = out["Optimum's centre of rotation over Tp 7-12 s"]
    assert wide.verdict == "not reproduced" and wide.store == "119 to 119 m (3 of 6 not finite)"


def test_report_claims_need_every_feasible_design():
    """A feasible design whose aggregates or indicators failed could be the minimum: the grid
    claims are then "not available", not computed over the designs that are left (with the deep
    design's aggregates failed, the old code named d = 24 m the minimum and called the spread 0 %).
    A design that is infeasible (no hull) is left out, as the paper's bounds leave it out."""
    from pipeline import cube
    from pipeline.report import claims, masked

    tp = np.arange(5.0, 21.0)
    at_hub = np.where((tp >= 7) & (tp <= 12), 119.0, 0.0)
    verdict = lambda ds: {c.claim.split(" (")[0].split(",")[0]: c.verdict for c in claims(ds)}
    ds = _claims_store(at_hub, np.full(tp.size, -150.0))
    ds["aggregate_status"][0] = cube.FAILED
    assert np.isnan(masked(ds)["lifetime_del"].values[0]) and np.isfinite(ds["lifetime_del"].values[0])
    v = verdict(ds)
    assert v["Design with the minimum lifetime tower-base DEL"] == "not available"
    assert v["Spacing of the minimum lifetime tower-base DEL"] == "not available"
    assert v["Variation of the lifetime DEL across the grid"] == "not available"
    assert v["Optimum's lifetime DEL relative to onshore"] == "reproduced"  # the optimum's own aggregate is there
    ds["design_status"][0] = cube.PENDING  # not run yet: still a candidate (review finding)
    assert verdict(ds)["Design with the minimum lifetime tower-base DEL"] == "not available"
    ds["design_status"][0] = cube.FAILED
    ds["design_message"] = ("design", ["worker lost", ""])  # failed, but not found infeasible
    assert verdict(ds)["Design with the minimum lifetime tower-base DEL"] == "not available"
    ds["design_message"] = ("design", ["InfeasibleDesignError: needs a draft above 80 m", ""])
    assert verdict(ds)["Design with the minimum lifetime tower-base DEL"] == "reproduced"  # left out of the grid
    ds = _claims_store(at_hub, np.full(tp.size, -150.0))
    ds["indicator_status"][0] = cube.FAILED
    assert verdict(ds)["Design with the smallest wave U*min"] == "not available"


def test_masked_store_hides_results_of_cases_that_are_not_done():
    import xarray as xr

    from pipeline import cube
    from pipeline.report import masked

    ds = xr.Dataset({"case_status": (("design", "wind_speed"), [[cube.DONE, cube.FAILED]]),
                     "std": (("design", "wind_speed", "output"), np.ones((1, 2, 3))),
                     "psd": (("design", "wind_speed", "frequency"), np.ones((1, 2, 4)))})
    m = masked(ds)
    assert np.all(np.isfinite(m["std"].values[0, 0])) and np.all(np.isnan(m["std"].values[0, 1]))
    assert np.all(np.isnan(m["psd"].values[0, 1])) and np.all(ds["psd"].values == 1.0)


def test_controller_section_is_optional_and_reaches_the_solver():
    """Without [controller] both rules are "tuned" and the digest is the one a study had before
    the section existed (the stores made then stay resumable); a rule given reaches
    solve_wind_speed for the designs or the onshore reference only, and changes the digest."""
    r = raw()
    assert "controller" not in r
    base = study_from_dict(r)
    assert (base.floating_controller, base.onshore_controller) == ("tuned", "tuned")
    assert "controller" not in base.canonical_json()
    r["controller"] = {"floating": "tuned", "onshore": "tuned"}
    assert study_from_dict(r).digest() == base.digest()
    r["controller"]["onshore"] = "reference"
    s = study_from_dict(r)
    assert s.digest() != base.digest()
    assert s.solver_options(onshore=True)["controller"] == "reference"
    assert s.solver_options()["controller"] == "tuned"
    assert study_from_dict(s.to_dict()) == s


def test_response_section_is_optional_and_reaches_the_solver():
    """Without [response] the second-order aerodynamic response is off and the digest is the one
    a study had before the section existed; on, it reaches solve_wind_speed for the designs and
    the onshore reference and changes the digest."""
    r = raw()
    assert "response" not in r
    base = study_from_dict(r)
    assert base.second_order_aero is False and "response" not in base.canonical_json()
    assert base.solver_options()["second_order_aero"] is False
    r["response"] = {"second_order_aero": False}
    assert study_from_dict(r).digest() == base.digest()
    r["response"]["second_order_aero"] = True
    s = study_from_dict(r)
    assert s.digest() != base.digest()
    assert s.solver_options()["second_order_aero"] is True and s.solver_options(onshore=True)["second_order_aero"] is True
    assert study_from_dict(s.to_dict()) == s


def test_rotational_sampling_option_reaches_the_solvers_and_keeps_old_digests():
    """[response] rotational_sampling: "operating" (the default) leaves the digest of a study
    without it, and of one with only second_order_aero, as they were before the option existed;
    "rated" reaches solve_wind_speed (designs and onshore) and the time domain and changes the
    digest; anything else is an error naming the field and the allowed values."""
    r = raw()
    base = study_from_dict(r)
    assert base.rotational_sampling == "operating" and base.solver_options()["rotational_sampling"] == "operating"
    r["response"] = {"rotational_sampling": "operating"}
    assert study_from_dict(r).digest() == base.digest()
    r["response"] = {"second_order_aero": True, "rotational_sampling": "operating"}
    only_second = study_from_dict(r)
    assert '"response":{"second_order_aero":true}' in only_second.canonical_json()
    r["response"] = {"rotational_sampling": "rated"}
    s = study_from_dict(r)
    assert s.digest() not in (base.digest(), only_second.digest())
    assert s.solver_options()["rotational_sampling"] == s.solver_options(onshore=True)["rotational_sampling"] == "rated"
    assert s.time_domain_options()["rotational_sampling"] == "rated"
    assert study_from_dict(s.to_dict()) == s
    r["response"] = {"rotational_sampling": "nominal"}
    with pytest.raises(StudyError, match=r"response\.rotational_sampling: 'nominal' is not one of 'operating', 'rated'"):
        study_from_dict(r)


def test_rotor_section_is_optional_and_sets_the_design_models_rotor():
    """Without [rotor] the rotor is the committed Buhl table tracking its Cp optimum and the digest
    is the one a study had before the section existed; "hawc2" and a tracking TSR reach the design
    model (its schedule tracks TSR 8.5 below rated) and the onshore reference, change the digest
    and round-trip; bad values are named with the allowed ones."""
    from model.rotor import default_rotor_aerodynamics
    from pipeline.study import StudyError

    r = raw()
    base = study_from_dict(r)
    assert (base.induction_correction, base.tracking_tsr) == ("buhl", None) and "rotor" not in base.canonical_json()
    assert base.rotor_aerodynamics() is default_rotor_aerodynamics()
    r["rotor"] = {"induction_correction": "buhl"}
    assert study_from_dict(r).digest() == base.digest()
    r["rotor"] = {"induction_correction": "hawc2", "tracking_tsr": 8.5}
    s = study_from_dict(r)
    assert s.digest() != base.digest() and study_from_dict(s.to_dict()) == s
    rotor = s.rotor_aerodynamics()
    assert rotor.induction_correction == "hawc2" and rotor.tracking_tsr == 8.5
    op = rotor.steady_operation(8.0)
    assert op.tsr == pytest.approx(8.5, rel=1e-9) and op.rotor_speed * 60 / (2 * math.pi) == pytest.approx(7.28, rel=2e-3)
    r["rotor"] = {"tracking_tsr": 8.5}
    assert study_from_dict(r).digest() not in (base.digest(), s.digest())
    for table, message in (({"induction_correction": "glauert"}, "rotor.induction_correction: 'glauert' is not one of 'buhl', 'hawc2'"),
                           ({"tracking_tsr": 40.0}, "rotor.tracking_tsr: 40.0 is outside the allowed range [3, 15]"),
                           ({"tracking_tsr": "high"}, "rotor.tracking_tsr: 'high' is not a number"),
                           ({"tsr": 8.5}, "rotor.tsr: unknown key")):
        r["rotor"] = table
        with pytest.raises(StudyError, match=re.escape(message)):
            study_from_dict(r)
    r["rotor"] = {"tracking_tsr": True}  # shown as TOML writes it (it read "True is not a number")
    with pytest.raises(StudyError, match=re.escape("rotor.tracking_tsr: true is not a number")):
        study_from_dict(r)


def test_time_domain_section_is_optional_and_selects_grid_designs():
    """Without [time_domain] a study runs no time domain, has no time-domain variables and keeps
    its digest; with it, its designs are the grid's (spacing x height, in design order) and the
    run settings reach model.time_domain.simulate_case (the floating controller rule included)."""
    from pipeline import cube

    r = raw()
    base = study_from_dict(r)
    assert not base.has_time_domain and base.time_domain_designs == [] and "time_domain" not in base.canonical_json()
    assert not any(name.startswith("td_") for name in cube.variables(base)) and "seed" not in cube.coordinates(base)
    r["time_domain"] = {"spacing": [24.0], "heave_plate_height": [4.5]}
    s = study_from_dict(r)
    assert s.digest() != base.digest() and s.has_time_domain
    assert [s.designs[i] for i in s.time_domain_designs] == [(24.0, 4.5)]
    assert s.time_domain_seeds == (1,)
    assert s.time_domain_options() == {"controller": "tuned", "duration": 3600.0, "transient": 300.0, "time_step": 0.1,
                                       "output_step": 0.1, "rotational_sampling": "operating"}
    r["time_domain"].update(seeds=[4, 2], duration=600.0, transient=60.0, time_step=0.05)
    r["controller"] = {"floating": "reference"}
    s = study_from_dict(r)
    assert s.time_domain_seeds == (4, 2) and s.time_domain_options()["controller"] == "reference"
    assert study_from_dict(s.to_dict()) == s
    v = cube.variables(s)
    assert v["td_std"]["dims"] == ("design", "wind_speed", "sea_state", "seed", "output")
    # one run per chunk: the runs of a case are written by different tasks at once
    sizes = {"design": 2, "wind_speed": 2, "sea_state": 3, "seed": 2, "output": 13}
    assert cube.chunks_of(v["td_std"]["dims"], sizes, v["td_std"]["chunk_one"]) == (1, 1, 1, 1, 13)
    assert list(cube.coordinates(s)["time_domain"][1]) == [0, 1]


@pytest.mark.parametrize("name,designs", [
    ("paper_time_domain.toml", [(15.0, 4.5), (20.0, 4.5), (24.0, 4.5)]),
    ("paper_time_domain_heights.toml", [(16.0, 1.0), (20.0, 1.0), (24.0, 1.0), (16.0, 8.0), (20.0, 8.0), (24.0, 8.0)]),
])
def test_paper_time_domain_workflow_is_the_paper_study_plus_its_time_domain(name, designs):
    """The time-domain workflows must not drift from paper.toml: without their [time_domain]
    section they are the same study (same digest)."""
    import dataclasses

    td = load_study(ROOT / "workflows" / name)
    assert td.has_time_domain and [td.designs[i] for i in td.time_domain_designs] == designs
    plain = dataclasses.replace(td, time_domain_spacing=(), time_domain_heave_plate_height=())
    assert plain.digest() == load_study(PAPER).digest()


def test_feasible_edge_workflow_is_the_paper_study_on_another_grid():
    """workflows/feasible_edge.toml must not drift from paper.toml: with the paper's name,
    description and design grid it is the same study (same digest); its grid walks from 23 m in
    quarter metres towards the edge of the design space (docs/hull.md)."""
    import dataclasses

    edge, paper = load_study(ROOT / "workflows" / "feasible_edge.toml"), load_study(PAPER)
    assert edge.spacing == (23.0, 24.0, 24.25, 24.5, 24.75) and edge.heave_plate_height == paper.heave_plate_height
    same = dataclasses.replace(edge, name=paper.name, description=paper.description, spacing=paper.spacing)
    assert same.digest() == paper.digest()


def test_hull_section_sets_the_design_routines_parameters(tmp_path):
    """An optional [hull] section overrides HullParameters for every design of the study: checked
    per key (range with its unit, unknown keys named with the allowed ones), part of the digest
    (a study without it keeps its digest), round-tripped, and used by the design-grid check
    (thicker lids make a 1 m heave plate impossible)."""
    from model.hull import design_platform
    from model.parameters import HullParameters
    from pipeline.study import HULL_OVERRIDES, StudyError, hull_parameters_from_options

    plain = study_from_dict(raw())
    r = raw()
    r["hull"] = {"target_c55": 2.0e9, "concrete_cost": 450.0}
    s = study_from_dict(r)
    assert s.hull == (("concrete_cost", 450.0), ("target_c55", 2.0e9))
    params = s.hull_parameters()
    assert params.target_c55 == 2.0e9 and params.concrete_cost == 450.0 and params.freeboard == HullParameters().freeboard
    assert s.digest() != plain.digest() and study_from_dict(s.to_dict()) == s
    assert "hull" not in json.loads(plain.canonical_json())  # old studies' digests unchanged
    assert design_platform(24.0, 4.5, params).draft < design_platform(24.0, 4.5).draft - 2.0  # softer C55, shallower
    for table, message in (({"tower_mass": 1.0}, "hull.tower_mass: unknown key (allowed: target_c55, "),
                           ({"target_c55": 1.0}, "hull.target_c55: 1.0 N m/rad is outside the allowed range [1e+08, 1e+11]"),
                           ({"concrete_cost": 0.0}, "hull.concrete_cost: 0.0 EUR/t is outside the allowed range (0, 100000]"),
                           ({"steel_cost": "high"}, "hull.steel_cost: 'high' is not a number")):
        r["hull"] = table
        with pytest.raises(StudyError, match=re.escape(message)):
            study_from_dict(r)
    r["hull"] = {"heave_plate_lid_thickness": 0.6}
    r["design_grid"]["heave_plate_height"] = [1.0]
    with pytest.raises(StudyError, match=re.escape("design_grid.heave_plate_height[0]")):
        study_from_dict(r)
    # the CLI's --hull KEY=VALUE, checked the same way
    assert hull_parameters_from_options(["target_c55=2.1e9"]).target_c55 == 2.1e9
    for bad, message in ((["freeboard=10"], "--hull: hull.freeboard: give KEY=VALUE with KEY one of "),
                         (["target_c55=2e9", "target_c55=2.5e9"], "--hull: hull.target_c55: given twice"),
                         (["target_c55"], "give KEY=VALUE"), (["max_draft=deep"], "hull.max_draft: 'deep' is not a number"),
                         (["max_draft=200"], "hull.max_draft: 200.0 m is outside the allowed range [5, 125] m")):
        with pytest.raises(StudyError, match=re.escape(message)):
            hull_parameters_from_options(bad)
    assert set(HULL_OVERRIDES) <= {f.name for f in dataclasses.fields(HullParameters)}
    # a default given explicitly is no change: the same digest as without the section
    r = raw()
    r["hull"] = {"target_c55": HullParameters().target_c55}
    assert study_from_dict(r).digest() == plain.digest()
    # the draft bound must lie above every plate; a lid too thick for a plate says it is the lid's
    r["hull"], r["design_grid"]["heave_plate_height"] = {"max_draft": 5.0}, [4.5, 8.0]
    with pytest.raises(StudyError, match=re.escape("hull.max_draft: 5 m must exceed the largest heave_plate_height + 0.05 m")):
        study_from_dict(r)
    r["hull"] = {"heave_plate_lid_thickness": 3.0}
    with pytest.raises(StudyError, match=re.escape("(its lower bound is twice hull.heave_plate_lid_thickness = 3 m)")):
        study_from_dict(r)
    # the water-depth check uses the study's hull: a stiffer C55 needs deeper drafts (d = 18 m: 55.9 m
    # by default, 58.4 m with 2.6e9 N m/rad)
    for hull, refused in (({}, False), ({"target_c55": 2.6e9}, True)):
        path = tmp_path / f"depth{int(refused)}.toml"
        text = CI.read_text().replace("water_depth = 130.0", "water_depth = 57.0")
        path.write_text(text + ("\n[hull]\ntarget_c55 = 2.6e9\n" if hull else ""))
        if refused:
            with pytest.raises(StudyError, match=re.escape("hydrodynamics.water_depth: 57 m is not deeper than the draft 58.35 m")):
                load_study(path)
        else:
            load_study(path)


def test_report_names_the_study_s_hull_parameters():
    """The report says what a [hull] section changed (and draws and labels with it)."""
    import xarray as xr

    from pipeline.report import hull_parameters_line, study_hull_parameters

    r = raw()
    r["hull"] = {"target_c55": 2.0e9}
    ds = xr.Dataset(attrs={"study_json": json.dumps(study_from_dict(r).to_dict())})
    assert study_hull_parameters(ds).target_c55 == 2.0e9
    assert hull_parameters_line(ds).startswith("The study's [hull] section sets target_c55 = 2e+09 (default 2.255e+09);")
    old = xr.Dataset(attrs={"study_json": json.dumps({k: v for k, v in study_from_dict(raw()).to_dict().items() if k != "hull"})})
    assert hull_parameters_line(old).startswith("The defaults")  # a store from before the section


def test_report_names_the_study_s_rotor_and_the_rotor_workflow_is_the_paper_study():
    """The report's "Response model" names the rotor a [rotor] section chose (and the defaults for
    a study or store without it); workflows/rotor_hawc2.toml is the paper study with only [rotor]
    changed (docs/response.md "The rotor model")."""
    import xarray as xr

    from pipeline.report import rotor_model_line

    r = raw()
    r["rotor"] = {"induction_correction": "hawc2", "tracking_tsr": 8.5}
    ds = xr.Dataset(attrs={"study_json": json.dumps(study_from_dict(r).to_dict())})
    assert "HAWC2's high-induction cubic" in rotor_model_line(ds) and "tracks TSR 8.5" in rotor_model_line(ds)
    old = xr.Dataset(attrs={"study_json": json.dumps({k: v for k, v in study_from_dict(raw()).to_dict().items() if k != "rotor"})})
    assert "Buhl's" in rotor_model_line(old) and "the Cp optimum" in rotor_model_line(old)
    study, paper = load_study(ROOT / "workflows" / "rotor_hawc2.toml"), load_study(PAPER)
    assert (study.induction_correction, study.tracking_tsr) == ("hawc2", 8.5)
    same = dataclasses.replace(study, name=paper.name, description=paper.description, induction_correction="buhl",
                               tracking_tsr=None)
    assert same.digest() == paper.digest()


@pytest.mark.parametrize("name,c55", [("c55_softer.toml", 2.0e9), ("c55_stiffer.toml", 2.5e9)])
def test_c55_workflows_are_the_paper_study_with_another_target(name, c55):
    """workflows/c55_*.toml: the paper study's load cases and settings on four spacings at
    h_hp = 4.5 m, only the [hull] target C55 changed (docs/response.md "The pitch-restoring target")."""
    import dataclasses

    study, paper = load_study(ROOT / "workflows" / name), load_study(PAPER)
    assert study.hull == (("target_c55", c55),) and study.designs == [(d, 4.5) for d in (18.0, 20.0, 22.0, 24.0)]
    same = dataclasses.replace(study, name=paper.name, description=paper.description, spacing=paper.spacing,
                               heave_plate_height=paper.heave_plate_height, hull=())
    assert same.digest() == paper.digest()


def test_report_lists_modes_narrower_than_the_response_grid():
    """A closed-loop mode whose half-power width 2 zeta f_n is below the grid step at f_n is
    listed with its narrowest case; a wider one is not, and a case not done (NaN) is not counted.
    With the store's added_frequencies the line says how many of them refined their grid."""
    import xarray as xr

    from pipeline.report import under_resolved_modes

    f = np.geomspace(0.001, 0.08, 100)  # a 4.4 % step: 0.0022 Hz at 0.05 Hz
    fn = np.full((2, 1, 2, 2), 0.05)
    zeta = np.full((2, 1, 2, 2), 0.10)  # pitch-like, 0.01 Hz wide: resolved
    zeta[..., 0] = [[[0.01, 0.03]], [[0.002, np.nan]]]  # heave: 0.001 / 0.003 / 0.0002 Hz wide, one not done
    ds = xr.Dataset({"natural_frequency": (("design", "wind_speed", "sea_state", "mode"), fn),
                     "damping_ratio": (("design", "wind_speed", "sea_state", "mode"), zeta),
                     "peak_period": (("wind_speed", "sea_state"), [[7.0, 9.5]])},
                    coords={"frequency": f, "mode": ["heave", "pitch"], "spacing": ("design", [15.0, 24.0]),
                            "heave_plate_height": ("design", [8.0, 4.5]), "wind_speed": [5.0]})
    lines = under_resolved_modes(ds)
    assert len(lines) == 1 and lines[0].startswith("heave: 2 of 3 cases; the narrowest d = 24 m, h_hp = 4.5 m, v = 5 m/s, "
                                                    "Tp = 7 s: zeta 0.20 % at 0.0500 Hz, half-power width 0.0002 Hz"), lines
    assert under_resolved_modes(ds.drop_vars("damping_ratio")) == []
    added = np.array([[[120, 397]], [[250, 0]]], float)  # counted over the two narrow cases only
    lines = under_resolved_modes(ds.assign(added_frequencies=(("design", "wind_speed", "sea_state"), added)))
    assert len(lines) == 1 and lines[0].endswith("; 2 of these cases solved on a grid refined around their resonances "
                                                  "(120-250 points added, those on the wind's 3P and 6P peaks "
                                                  "included)"), lines
    added[1, 0, 0] = 0  # one narrow case without added points is not counted as refined
    lines = under_resolved_modes(ds.assign(added_frequencies=(("design", "wind_speed", "sea_state"), added)))
    assert "; 1 of these cases solved on a grid refined around their resonances" in lines[0], lines


def test_deep_water_is_accepted_and_negative_infinity_is_not():
    """water_depth = inf (TOML) is deep water, as `pipeline hydro --water-depth inf`; it was
    refused as "not finite" (review 2026-12-16)."""
    import math

    r = raw()
    r["hydrodynamics"]["water_depth"] = math.inf
    assert math.isinf(study_from_dict(r).water_depth)
    r["hydrodynamics"]["water_depth"] = -math.inf
    with pytest.raises(StudyError) as err:
        study_from_dict(r, "x.toml")
    assert err.value.field == "hydrodynamics.water_depth"


def test_spectral_section_is_optional():
    """Every [spectral] key has a default: a study without the section takes the model's grid."""
    from model.frequency_domain import response_frequency_grid

    r = raw()
    r.pop("spectral")
    np.testing.assert_array_equal(study_from_dict(r, "x.toml").frequency(), response_frequency_grid())


def test_submit_hands_the_workers_absolute_paths(tmp_path, monkeypatch):
    """A worker resolves a relative --store or --hydro-cache in its own working directory (a
    remote worker's is not the client's): submit makes both absolute before scheduling."""
    import argparse

    import pipeline.commands.submit as submit
    import pipeline.schedule as schedule

    seen = {}

    def fake_run_study(client, study, store, cache_dir=None, **kw):
        seen.update(store=store, cache=cache_dir)
        raise SystemExit(0)

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(schedule, "run_study", fake_run_study)
    monkeypatch.setattr(submit, "dask_client", lambda *a: _NullClient())
    import pipeline.store

    monkeypatch.setattr(submit, "allocate_store", lambda study, store: pipeline.store.StoreRef(store, None))
    monkeypatch.setattr(pipeline.store, "check_worker_code", lambda client, store: None)  # no store allocated here
    monkeypatch.setattr(pipeline.store, "submit_lock", lambda store: contextlib.nullcontext())
    args = argparse.Namespace(study=str(CI), store="rel/out.zarr", workers=1, scheduler=None, hydro_cache="rel/cache",
                              no_progress=True)
    with pytest.raises(SystemExit):
        submit.run(args)
    assert {"store": str(seen["store"]), "cache": seen["cache"]} == {"store": str(tmp_path / "rel" / "out.zarr"),
                                                                  "cache": str(tmp_path / "rel" / "cache")}


def test_submit_stops_with_one_line_when_its_store_is_replaced(tmp_path, monkeypatch):
    """run_study's StoreReplacedError (the store was deleted and allocated again under a running
    submit) ends the submit with a user error that says so, not a traceback."""
    import argparse

    import pipeline.commands.submit as submit
    import pipeline.schedule as schedule
    import pipeline.store
    from pipeline.cli import UserError

    def replaced(client, study, store, cache_dir=None, **kw):
        raise pipeline.store.StoreReplacedError(f"the store {store} was replaced while this submit ran")

    monkeypatch.setattr(schedule, "run_study", replaced)
    monkeypatch.setattr(submit, "dask_client", lambda *a: _NullClient())
    monkeypatch.setattr(submit, "allocate_store", lambda study, store: pipeline.store.StoreRef(store, "a"))
    monkeypatch.setattr(pipeline.store, "check_worker_code", lambda client, store: None)
    monkeypatch.setattr(pipeline.store, "submit_lock", lambda store: contextlib.nullcontext())
    args = argparse.Namespace(study=str(CI), store=str(tmp_path / "out.zarr"), workers=1, scheduler=None,
                              hydro_cache=str(tmp_path / "cache"), no_progress=True)
    with pytest.raises(UserError, match="stopped: the store .*out.zarr was replaced"):
        submit.run(args)


class _NullClient:
    class scheduler:
        address = "inproc://none"

    def scheduler_info(self):
        return {"workers": {"inproc://worker": {}}}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_report_reference_designs_with_one_design_done():
    """With one done design at the middle heave-plate height it is the deep-draft reference only,
    not drawn twice as deep and shallow (review 2026-12-16)."""
    import xarray as xr

    from pipeline import cube
    from pipeline.report import _reference_designs

    ds = xr.Dataset({"spacing": ("design", [15.0, 20.0, 24.0]), "heave_plate_height": ("design", [4.5] * 3),
                     "design_status": ("design", [cube.FAILED, cube.DONE, cube.FAILED])})
    assert _reference_designs(ds) == {"deep draft": 1}
    ds["design_status"][:] = cube.DONE
    assert _reference_designs(ds) == {"deep draft": 0, "medium draft": 1, "shallow draft": 2}


def _time_domain_claims_store(pitch_ratios):
    """Time-domain aggregates of designs (d, h_hp) -> nonlinear / linear platform-pitch STD ratio;
    the other compared outputs 1.2 x linear, the DELs equal in both models and falling with d."""
    import xarray as xr

    from pipeline.report_time_domain import COMPARED

    keys = list(pitch_ratios)
    outputs = [name for name, _ in COMPARED]
    linear = np.ones((len(keys), len(outputs)))
    nonlinear = 1.2 * linear
    nonlinear[:, outputs.index("pitch")] = [pitch_ratios[k] for k in keys]
    del_ = np.array([1e8 / d for d, _ in keys])
    return xr.Dataset(
        {"spacing": ("design", [d for d, _ in keys]), "heave_plate_height": ("design", [h for _, h in keys]),
         "time_domain": ("design", np.ones(len(keys), int)), "lifetime_del": ("design", del_),
         "td_lifetime_del": ("design", del_), "weighted_std": (("design", "output"), linear),
         "td_weighted_std": (("design", "output"), nonlinear)},
        coords={"output": outputs})


def test_report_time_domain_pitch_claims_read_the_deep_drafts_and_the_heights():
    """Section 5.3's pitch sentences: the shallowest draft underpredicted (ratio > 1), the
    underprediction particular to it (its excess at least twice the deepest's at every height) and
    distinct between the heights (excesses more than 25 % apart); each verdict flips with the store."""
    from pipeline.report_time_domain import claims

    def verdicts(ratios):
        return {c[0].split(" (")[0]: (c[2], c[3]) for c in claims(_time_domain_claims_store(ratios))}

    shallow = "Linear vs nonlinear model: lifetime-weighted platform-pitch STD of the shallowest draft"
    particular = "Linear vs nonlinear model: platform-pitch underprediction particular to the shallow drafts"
    distinct = "Linear vs nonlinear model: shallow-draft pitch underprediction between the heave-plate heights"
    # as measured on the heights study: every design underpredicted, the shallowest a little more
    v = verdicts({(16.0, 1.0): 1.078, (24.0, 1.0): 1.099, (16.0, 8.0): 1.085, (24.0, 8.0): 1.104})
    assert v[shallow] == ("d = 24 m, h_hp = 1 m: nonlinear / linear 1.10 (deepest, d = 16 m: 1.08); "
                          "d = 24 m, h_hp = 8 m: nonlinear / linear 1.10 (deepest, d = 16 m: 1.08)", "reproduced")
    assert v[particular][1] == "not reproduced" and "shallowest +9.9 %, deepest +7.8 % (1.27x)" in v[particular][0]
    assert v[distinct][1] == "not reproduced" and v[distinct][0].endswith("they differ by 5 %")
    # the paper's reading: deep drafts right, the two heights' shallow drafts apart
    v = verdicts({(16.0, 1.0): 1.01, (24.0, 1.0): 1.05, (16.0, 8.0): 0.99, (24.0, 8.0): 1.15})
    assert v[shallow][1] == v[particular][1] == v[distinct][1] == "reproduced"
    assert "h_hp = 8 m: shallowest +15.0 %, deepest -1.0 % (no deep excess)" in v[particular][0]
    assert v[distinct][0].endswith("they differ by 67 %")
    # h_hp = 1 m overpredicted: no underprediction there to be particular or distinct (review finding)
    v = verdicts({(16.0, 1.0): 1.01, (24.0, 1.0): 0.98, (16.0, 8.0): 1.0, (24.0, 8.0): 1.15})
    assert v[shallow][1] == v[particular][1] == v[distinct][1] == "not reproduced"
    assert "shallowest -2.0 %, deepest +1.0 % (no shallow excess)" in v[particular][0]
    v = verdicts({(16.0, 1.0): 0.95, (24.0, 1.0): 0.90, (16.0, 8.0): 0.95, (24.0, 8.0): 0.97})
    assert v[distinct] == ("d = 24 m, h_hp = 1 m -10.0 %; d = 24 m, h_hp = 8 m -3.0 %: they differ by 70 %", "not reproduced")
    one = verdicts({(24.0, 1.0): 1.10})
    assert one[shallow][1] == "reproduced" and one[particular][1] == one[distinct][1] == "not available"
    # a pitch STD aggregate missing beside the DELs: the pitch claims are not available, not judged on NaN
    v = verdicts({(16.0, 1.0): math.nan, (24.0, 1.0): 1.10, (16.0, 8.0): 1.08, (24.0, 8.0): 1.10})
    assert v[shallow] == v[particular] == v[distinct] == ("no platform-pitch STD ratio for d = 16 m, h_hp = 1 m", "not available")
    store = _time_domain_claims_store({(16.0, 1.0): 1.08, (24.0, 1.0): 1.10})
    store["td_weighted_std"][0, 1] = math.nan  # the rotor speed's
    rotor = {c[0]: (c[2], c[3]) for c in claims(store)}["Linear vs nonlinear model: lifetime-weighted STD of rotor speed and blade pitch"]
    assert rotor == ("no rotor-speed or blade-pitch STD ratio for d = 16 m, h_hp = 1 m", "not available")


def test_an_empty_hydro_cache_variable_means_the_default_cache():
    """FOWT_HYDRO_CACHE= (set, empty) is the default cache, not the working directory (a user-level
    review found a cached design solved again, its cache written into the current directory)."""
    import os

    code = "from pipeline.hydro_cache import DEFAULT_CACHE_DIR; print(DEFAULT_CACHE_DIR)"
    out = {}
    for value in ("", "/tmp/somewhere"):
        p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120,
                           env={**os.environ, "FOWT_HYDRO_CACHE": value})
        assert p.returncode == 0, p.stderr
        out[value] = p.stdout.strip()
    assert out[""] == str(Path.home() / ".cache" / "fowt-hullshape" / "hydro")
    assert out["/tmp/somewhere"] == "/tmp/somewhere"


@pytest.mark.parametrize("args,command,needle", [
    (["design", "--spacing", "abc"], "design", "argument --spacing: invalid float value: 'abc'"),
    (["linearize", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--controller", "foo"],
     "linearize", "argument --controller: invalid choice: 'foo'"),
    (["case", "--seed", "1.5"], "case", "argument --seed: invalid int value: '1.5'"),
    (["case"], "case", "the following arguments are required: --wind-speed"),
    (["indicators", "--spacing", "24", "--heave-plate-height", "4.5", "--onshore"], "indicators",
     "unrecognized arguments: --onshore"),
    (["nosuch"], None, "argument COMMAND: invalid choice: 'nosuch'"),
    (["--bogus", "design", "--spacing", "24"], None, "unrecognized arguments: --bogus"),
])
def test_argparse_errors_are_one_line_naming_the_command(args, command, needle, capsys):
    """argparse's own usage errors follow the rule of every other user error: status 2 and one
    line, naming the command the option was given to (an unknown option was blamed on the
    top-level program, after a usage block of up to 9 lines; audit of 2026-12-24)."""
    from pipeline.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(args)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    prog = "python -m pipeline" + (f" {command}" if command else "")
    assert err.count("\n") == 1 and err.startswith(f"error: {prog}: {needle}"), err
    assert f"(see {prog} --help)" in err


@pytest.mark.parametrize("args,needle", [
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "{tmp}/x.nc", "--water-depth", "1e400"],
     "--water-depth = '1e400' is not allowed: expected a finite depth [m] or 'inf' for deep water"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--time-domain",
      "--seed", "99999999999"], "--seed = 99999999999 is not allowed: expected a whole number in [0, 4294967295]"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--hs", "30"],
     "(from Table 6 by default: --tp 9.5 s)"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--tp", "3"],
     "(from Table 6 by default: --hs 3 m)"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--time-domain",
      "--seed", "9" * 401], "--seed = " + "9" * 401 + " is not allowed: expected a whole number >= 0"),
])
def test_case_and_hydro_refuse_before_any_solve(args, needle, tmp_path, capsys):
    """A number that overflows to inf is not deep water (it started an uncached panel solve); a
    time-domain seed has the study's range; a defaulted peak period that does not fit the given
    Hs says it was the default (audit of 2026-12-24)."""
    from pipeline.cli import main

    assert main([a.format(tmp=tmp_path) for a in args]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err
    assert not list(tmp_path.iterdir())


def test_every_claim_says_where_it_is_discussed():
    """The claims table's "discussed in" column: the time-domain claims (which a store without a
    time domain does not list; the end-to-end report test checks the others) name their doc
    section, and an unknown claim gets none rather than a wrong one."""
    from pipeline import report_time_domain as td
    from pipeline.report import discussed_in

    for name in ("_OPTIMUM_CLAIM", "_ROTOR_CLAIM", "_PITCH_CLAIM", "_PARTICULAR_CLAIM", "_DISTINCT_CLAIM"):
        assert discussed_in(getattr(td, name)) == 'docs/response.md "Time domain over the design space"', name
    assert discussed_in("Shallow against deep draft, blade pitch at the first-order wave frequency") == "docs/response.md finding 7"
    assert discussed_in("Shallow against deep draft in surge below 0.02 Hz").startswith("docs/pipeline.md")
    assert discussed_in("A claim nobody wrote") == ""


@pytest.mark.parametrize("argv,expected", [
    # a model field named after the option the user gave (it read peak_period, mesh_size, max_draft)
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--tp", "-1"],
     "error: --tp = -1.0 is not allowed"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--hs", "-1"],
     "error: --hs = -1.0 is not allowed"),
    (["hydro", "--spacing", "24", "--heave-plate-height", "4.5", "--out", "{tmp}/h.nc", "--mesh-size", "0"],
     "error: --mesh-size = 0.0 is not allowed"),
    (["design", "--spacing", "24", "--heave-plate-height", "8", "--hull", "max_draft=5"],
     "error: --hull max_draft = 5.0 is not allowed"),
    (["design", "--spacing", "24", "--heave-plate-height", "4.5", "--hull", "heave_plate_lid_thickness=3"],
     "(6, 12] m (its lower bound is twice heave_plate_lid_thickness = 3 m)"),
    (["design", "--spacing", "24", "--heave-plate-height", "13", "--hull", "heave_plate_lid_thickness=3"],
     "expected a finite value in (6, 12] m\n"),  # beyond the upper bound: the lid is not the reason
    # an empty path is not the working directory (report --out '' wrote its files there)
    (["report", "{tmp}/no.zarr", "--out", ""], "error: --out: the path is empty"),
    (["status", ""], "error: the store path is empty"),
    (["submit", "workflows/ci.toml", "--store", ""], "error: --store: the path is empty"),
    (["design", "--spacing", "24", "--heave-plate-height", "4.5", "--plot", ""], "error: --plot: the path is empty"),
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--cache-dir", ""],
     "error: --cache-dir: the path is empty"),
    # two outputs into one file: the figure overwrote the spectra
    (["case", "--spacing", "24", "--heave-plate-height", "4.5", "--wind-speed", "13.9", "--spectra", "{tmp}/s.png",
      "--plot", "{tmp}/s.png"], "error: --spectra and --plot are the same file"),
])
def test_cli_errors_name_the_option_and_refuse_empty_or_clashing_paths(argv, expected, tmp_path, capsys, monkeypatch):
    """CLI review of 2026-12-25; each is refused before any computation (status 2, one line)."""
    from pipeline.cli import main

    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err  # one line
    assert not list(tmp_path.iterdir())  # nothing written
