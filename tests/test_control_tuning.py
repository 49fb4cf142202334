"""Controller: rigid-rotor pole placement, the coupled tuning and its failure mode, CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from hydro_fixtures import coarse_design_model
from model.control import (TuningError, TuningMargins, closed_loop, feedback_matrix, margin_violations,
                           pole_placement_gains, reference_gains, tune_controller)
from model.drag import borgman_coefficients
from model.frequency_domain import with_linear_damping
from model.system import linear_model, onshore_design_model


def test_pole_placement_places_the_rigid_rotor_poles():
    """J dW' = dQ/dW dW + dQ/dth dth with the PI law gives s^2 + 2 zeta w s + w^2."""
    inertia, dq_dw, dq_dth = 1.6e8, -2.0e7, -8.0e7
    kp, ki = pole_placement_gains(dq_dw, dq_dth, inertia, 0.3, 0.7)
    poles = np.roots([inertia, -dq_dw - dq_dth * kp, -dq_dth * ki])
    assert np.allclose(np.sort(np.abs(poles)), [0.3, 0.3], rtol=1e-9)
    assert np.allclose(-poles.real / np.abs(poles), 0.7, rtol=1e-9)


def test_positive_torque_sensitivity_is_rejected():
    with pytest.raises(TuningError, match="dQ/dtheta"):
        pole_placement_gains(-1e7, 1e6, 1.6e8, 0.2, 0.7)


def input_sensitivity_peak(lin, cl, gains, omega=np.geomspace(1e-3, 20.0, 4000)):
    """max |1 + F (jwI - A_cl)^-1 B_theta| over ``omega`` [rad/s], the loop broken at the pitch demand."""
    n = lin.a.shape[0]
    pitch_row = feedback_matrix(lin, gains)[1:2, :]  # over [states, speed-error integral]
    b_pitch = np.vstack([lin.b[:, 1:2], [[0.0]]])
    jw = 1j * omega[:, None, None]
    resolvent = np.linalg.solve(jw * np.eye(n + 1)[None] - cl.a[None], np.broadcast_to(b_pitch, (omega.size, n + 1, 1)))
    return float(np.max(np.abs(1.0 + (pitch_row[None] @ resolvent)[:, 0, 0])))


def test_sensitivity_peak_equals_the_closed_loop_input_sensitivity_onshore():
    """The tuner's |1/(1 - C G)| against the state-space input sensitivity, onshore at three
    above-rated wind speeds (a sign error in the loop transfer gives 1.0-1.4 instead of 1.7-2.0)."""
    dm = onshore_design_model()
    for wind in (13.9, 17.9, 25.0):
        lin, op = linear_model(dm, wind)
        gains = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
        peak = input_sensitivity_peak(lin, closed_loop(lin, gains), gains)
        assert gains.sensitivity_peak == pytest.approx(peak, rel=2e-3), wind
        assert peak <= TuningMargins().max_sensitivity * (1 + 1e-3), wind


@pytest.fixture(scope="module")
def optimum_linear():
    dm = coarse_design_model(24.0, 4.5)
    lin, op = linear_model(dm, 17.9)
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    return with_linear_damping(lin, jac.T @ (b[:, None] * jac)), op, dm


def test_tuned_loop_is_stable_and_meets_its_margins(optimum_linear):
    lin, op, dm = optimum_linear
    margins = TuningMargins()
    gains = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above", margins)
    cl = closed_loop(lin, gains)
    assert all(m.damping_ratio > 0 for m in cl.modes())
    # Independent of the tuner's loop-transfer formula: the input sensitivity at the blade-pitch
    # demand from the closed-loop state space, u = F z + d  ->  u/d = 1 + F (jwI - A_cl)^-1 B.
    peak = input_sensitivity_peak(lin, cl, gains)
    assert peak <= margins.max_sensitivity * (1 + 1e-3)
    assert gains.sensitivity_peak == pytest.approx(peak, rel=2e-3)
    # The end of the admissible band from below: every slower grid bandwidth meets the margins,
    # the next faster one violates the margin the result names.
    grid = sorted(margins.bandwidth_grid)
    i = grid.index(gains.bandwidth)
    assert gains.limited_by in ("sensitivity", "stability", "pitch damping")
    assert i < len(grid) - 1
    for w in grid[:i + 1]:
        one = TuningMargins(bandwidth_grid=(w,))
        assert tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above", one).bandwidth == w
    faster = TuningMargins(bandwidth_grid=(grid[i + 1],))
    with pytest.raises(TuningError, match=gains.limited_by):
        tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above", faster)


def test_unreachable_margins_raise_instead_of_returning_gains(optimum_linear):
    lin, op, dm = optimum_linear
    impossible = TuningMargins(max_sensitivity=1.0001, bandwidth_grid=(0.5, 0.3, 0.1))
    with pytest.raises(TuningError, match="no controller bandwidth"):
        tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above", impossible)


def test_linearize_cli_onshore_json():
    out = subprocess.run([sys.executable, "-m", "pipeline", "linearize", "--onshore", "--wind-speed", "17.9", "--json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["controller_status"] == "tuned" and data["kp"] > 0 and data["ki"] > 0
    assert 0.2 < data["frequencies_hz"]["tower"] < 0.3  # the onshore tower's 0.25 Hz, with the rotor
    ref = subprocess.run([sys.executable, "-m", "pipeline", "linearize", "--onshore", "--wind-speed", "17.9", "--json",
                          "--controller", "reference"], capture_output=True, text=True, timeout=300)
    assert ref.returncode == 0, ref.stderr
    ref = json.loads(ref.stdout)
    assert ref["controller_status"] == "reference gains" and ref["bandwidth_limited_by"] == "reference"
    assert 0 < ref["kp"] < data["kp"] and ref["margins_violated"] is None


def test_linearize_names_closed_loop_modes_as_the_store(optimum_linear):
    """model.control.named_closed_loop_modes (what `linearize` prints) names the closed loop's
    structural modes as the store does (followed from the open loop,
    model.control.structural_modes) and the remaining eigenvalues controller_1, ...
    (by energy alone the onshore rotor-controller mode was called "actuator_2"): every
    eigenvalue of the closed loop appears exactly once."""
    from model.control import named_closed_loop_modes, structural_modes

    lin, op, dm = optimum_linear
    gains = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    modes = named_closed_loop_modes(lin, gains)
    names = [m.name for m in modes]
    assert names[:4] == ["surge", "heave", "pitch", "tower"]
    assert all(n.startswith("controller_") for n in names[4:]) and len(set(names)) == len(names)
    expected = structural_modes(lin, gains)
    for m in modes[:4]:
        assert m.frequency_hz == expected[m.name].frequency_hz
    eig = np.linalg.eigvals(closed_loop(lin, gains).a)
    upper = np.sort_complex(eig[eig.imag >= 0])
    np.testing.assert_allclose(np.sort_complex(np.array([m.eigenvalue for m in modes])), upper, rtol=1e-9, atol=1e-12)


def test_design_commands_choose_the_rotor():
    """``--induction`` and ``--tracking-tsr`` set the rotor of ``linearize`` (and ``case``,
    ``indicators``: the same options) as a study's [rotor] section does: onshore at 8 m/s with
    TSR 8.5 (the committed table, to keep it fast; ``--induction hawc2`` takes the same path) the
    rotor runs at 7.28 rpm (TSR x v / R: this shows the option reached the model, not an agreement
    with HAWCStab2), with Buhl's relation at its best pitch there (1.39 deg);
    the default at its Cp optimum (TSR 7.30, 6.26 rpm); a TSR outside 3-15 exits 2 naming the
    option."""
    run = lambda *args: subprocess.run([sys.executable, "-m", "pipeline", "linearize", "--onshore", "--wind-speed", "8",
                                        "--json", *args], capture_output=True, text=True, timeout=300)
    tracking = run("--induction", "buhl", "--tracking-tsr", "8.5")
    assert tracking.returncode == 0, tracking.stderr
    rotor = json.loads(tracking.stdout)["rotor"]
    assert rotor["induction_correction"] == "buhl" and rotor["tracking_tsr"] == 8.5
    assert rotor["rotor_speed_rpm"] == pytest.approx(7.28, rel=2e-3) and rotor["blade_pitch_deg"] == pytest.approx(1.39, abs=0.01)
    default = json.loads(run().stdout)["rotor"]
    assert default["induction_correction"] == "buhl" and default["tracking_tsr"] is None
    assert default["rotor_speed_rpm"] == pytest.approx(6.26, abs=0.01)
    bad = run("--tracking-tsr", "16")
    assert bad.returncode == 2 and "--tracking-tsr = 16.0 is not allowed: expected a finite value in [3, 15]" in bad.stderr


@pytest.mark.parametrize("spacing,wind_speed,controller,curves", [(24.0, 13.9, "tuned", 2), (24.0, 8.0, "tuned", 1),
                                                                   (15.0, 13.9, "reference", 2)])
def test_linearize_plot_draws_the_transfer_functions(tmp_path, monkeypatch, capsys, spacing, wind_speed, controller, curves):
    """`linearize --plot` on the coarse designs (the CLI's default-mesh solve replaced by the
    coarse model): above rated the tuned loop and the pitch loop opened, and the sensitivity
    below the tuning's bound; below rated the torque law alone; the DTU gains on the deep draft
    (unstable, test_onshore_gains_destabilise_the_deep_draft_floater) are labelled unstable, and
    so is their |S|. The marks are the modes the JSON reports; the JSON on stdout stays one
    object. A bad suffix is refused before any solve."""
    from matplotlib.image import imread

    import pipeline.commands.linearize as linearize_cmd
    import pipeline.report_linear as report_linear
    from pipeline.cli import main

    import importlib

    from pipeline.cli import COMMAND_MODULES

    for name in COMMAND_MODULES:  # first: case, indicators, ... bind linearize.model_for when imported
        importlib.import_module(f"pipeline.commands.{name}")
    monkeypatch.setattr(linearize_cmd, "model_for", lambda args: coarse_design_model(spacing, 4.5))
    drawn = {}
    figure = report_linear.figure_transfer_functions

    def spy(curves_, path, title, modes, band, sensitivity=None, bound=None, sensitivity_label="|S|"):
        drawn.update(curves=[label for _, label in curves_], sensitivity=sensitivity, bound=bound, band=band,
                     sensitivity_label=sensitivity_label)
        drawn["marks"] = figure(curves_, path, title, modes, band, sensitivity, bound, sensitivity_label)
        return drawn["marks"]

    monkeypatch.setattr(report_linear, "figure_transfer_functions", spy)
    path = tmp_path / "tf.png"
    args = ["linearize", "--spacing", f"{spacing:g}", "--heave-plate-height", "4.5", "--wind-speed", str(wind_speed),
            "--controller", controller]
    unstable = controller == "reference"
    assert main(args + ["--plot", str(path), "--json"]) == (1 if unstable else 0)  # an unstable loop exits 1, drawn
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert f"written: {path} (transfer-function figure)" in captured.err
    assert data["controller_status"] == ("reference gains: closed loop unstable" if unstable else "tuned")
    # a K_p the pole placement clipped at 0 is said to be (review 2026-12-24: "kp 0" unexplained)
    assert ("kp_note" in data) == (curves == 2 and not unstable and data["kp"] == 0.0)
    assert len(drawn["curves"]) == curves and ("UNSTABLE" in drawn["curves"][0]) == unstable
    assert ("unstable" in drawn["sensitivity_label"]) == unstable
    assert drawn["marks"] == {k: v for k, v in data["frequencies_hz"].items() if k in ("surge", "heave", "pitch", "tower")}
    assert drawn["band"][1] == pytest.approx(2.5 / (2 * np.pi))  # the coarse panel grid's top
    if curves == 2 and not unstable:
        f, s = drawn["sensitivity"]
        assert s.max() < drawn["bound"] == TuningMargins().max_sensitivity
        assert s.max() == pytest.approx(data["sensitivity_peak"], rel=0.05)  # the tuning's refined peak
    assert (drawn["sensitivity"] is None) == (curves == 1)  # no pitch loop below rated
    image = imread(path)
    assert image.shape[0] > 800 and image.shape[1] > 1000 and image[..., :3].std() > 0.05
    assert main(args + ["--plot", str(tmp_path / "tf.xyz")]) == 2
    assert "--plot" in capsys.readouterr().err and not (tmp_path / "tf.xyz").exists()


def test_linearize_cli_bad_wind_speed():
    out = subprocess.run([sys.executable, "-m", "pipeline", "linearize", "--onshore", "--wind-speed", "40", "--json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "--wind-speed = 40.0 is not allowed: expected a finite value in [4, 25] m/s" in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize("command", ["linearize", "case", "indicators"])
@pytest.mark.parametrize("design,field", [(("50", "4.5"), "spacing"), (("15", "1.0"), "max_draft")])
def test_single_design_commands_refuse_a_design_that_does_not_exist(command, design, field):
    """A spacing outside its range, or a design deeper than 80 m, is one line naming the field
    and exit 2, before any panel solve."""
    out = subprocess.run([sys.executable, "-m", "pipeline", command, "--spacing", design[0], "--heave-plate-height",
                          design[1], "--wind-speed", "13.9", "--json"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and field in out.stderr and "Traceback" not in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_platform_pitch_mode_is_found_whatever_its_name(optimum_linear):
    """At 17.9 and 13.9 m/s on the optimum, over bandwidths 0.05-0.5 rad/s the platform-pitch
    mode (found by its kinetic energy) stays at 0.03-0.04 Hz and equals the mode named "pitch"
    where there is one; at 13.9 m/s and 0.4-0.5 rad/s the naming calls it "actuator" (the blade
    pitch dominates its eigenvector) and only the energy finder sees that it is unstable, so the
    tuner's pitch-damping margin cannot pass by default."""
    from model.control import ControllerGains
    from model.coupled import platform_pitch_mode

    _, _, dm = optimum_linear
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    unnamed = 0
    for wind in (17.9, 13.9):
        lin, op = linear_model(dm, wind)
        lin = with_linear_damping(lin, jac.T @ (b[:, None] * jac))
        for bandwidth in (0.05, 0.1, 0.2, 0.3, 0.4, 0.5):
            kp, ki = pole_placement_gains(op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, bandwidth, 0.7)
            cl = closed_loop(lin, ControllerGains("above", kp, ki, 0.0, bandwidth))
            mode = platform_pitch_mode(cl.a, cl.state_names, cl.mass_diagonal)
            assert 0.03 < mode.frequency_hz < 0.04, (wind, bandwidth, mode)
            named = [m for m in cl.modes() if m.name == "pitch"]
            if named:
                assert named[0].eigenvalue == pytest.approx(mode.eigenvalue, rel=1e-9)
            else:
                unnamed += 1
                assert mode.damping_ratio < 0  # the unstable pitch-controller mode
    assert unnamed >= 1


def test_sensitivity_peak_resolves_peaks_between_grid_points(optimum_linear):
    """The tuner's 600-point peak (refined between the neighbours of its maximum) against a
    40,000-point grid, for loops with peaks from 1.2 to 20."""
    from model.control import ControllerGains, pitch_loop_plant, sensitivity_peak

    _, _, dm = optimum_linear
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    dense = np.geomspace(1e-3, 20.0, 40000)
    for wind in (13.9, 17.9, 25.0):
        lin, op = linear_model(dm, wind)
        lin = with_linear_damping(lin, jac.T @ (b[:, None] * jac))
        plant = pitch_loop_plant(lin, 0.0, dense)
        for bandwidth in (0.05, 0.1, 0.2, 0.3):
            kp, ki = pole_placement_gains(op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, bandwidth, 0.7)
            gains = ControllerGains("above", kp, ki, 0.0, bandwidth)
            exact = np.max(np.abs(1.0 / (1.0 - (kp + ki / (1j * dense)) * plant)))
            peak = sensitivity_peak(lin, gains, np.geomspace(1e-3, 20.0, 600))
            assert peak == pytest.approx(exact, rel=1.5e-3), (wind, bandwidth)  # either may be the higher


def _two_oscillators(w1, zeta1, zeta2, w2=2.0):
    """State matrix of two uncoupled oscillators (natural frequencies w1, w2 [rad/s])."""
    a = np.zeros((4, 4))
    for k, (w, z) in enumerate(((w1, zeta1), (w2, zeta2))):
        a[2 * k, 2 * k + 1] = 1.0
        a[2 * k + 1, 2 * k], a[2 * k + 1, 2 * k + 1] = -w * w, -2 * z * w
    return a


def test_follow_eigenvalues_keeps_identity_through_a_crossing():
    """Two uncoupled oscillators; the path raises the first one's frequency from 1 to 3 rad/s
    through the second's 2 rad/s (its damping stays 5 %, the second's 20 %): the followed
    eigenvalue is the first oscillator's at the end, not the nearest to where it started."""
    from model.control import follow_eigenvalues

    oscillators = lambda w1: _two_oscillators(w1, 0.05, 0.2)  # noqa: E731
    lam1 = complex(-0.05, np.sqrt(1 - 0.05**2))
    lam2 = complex(-0.4, 2.0 * np.sqrt(1 - 0.2**2))
    ends = follow_eigenvalues(oscillators(1.0), oscillators(3.0), [lam1, lam2])
    # The end eigenvalue nearest to lam1 is the second oscillator's (-0.4 + 1.96j), which a
    # tracker matching the end points alone would return.
    end_first = np.linalg.eigvals(oscillators(3.0)[:2, :2])
    end_first = end_first[np.argmax(end_first.imag)]
    assert ends[0] == pytest.approx(end_first, rel=1e-9)
    assert ends[1] == pytest.approx(lam2, rel=1e-9)


def test_follow_eigenvalues_halves_its_step_through_a_close_crossing():
    """Oscillators at 5 % and 5.5 % damping; the first passes the second (2 rad/s) on its way
    from 1.5 to 2.5 rad/s. Steps of 0.125 swap them at the crossing (max_halvings = 0 returns
    the second oscillator); the halving keeps the first."""
    from model.control import follow_eigenvalues

    oscillators = lambda w1: _two_oscillators(w1, 0.05, 0.055)  # noqa: E731
    first = lambda a: (lambda e: e[np.argmax(e.imag)])(np.linalg.eigvals(a[:2, :2]))  # noqa: E731
    start, end = first(oscillators(1.5)), first(oscillators(2.5))
    assert follow_eigenvalues(oscillators(1.5), oscillators(2.5), [start])[0] == pytest.approx(end, rel=1e-9)
    assert follow_eigenvalues(oscillators(1.5), oscillators(2.5), [start], max_halvings=0)[0] != pytest.approx(end, rel=1e-3)


def test_follow_eigenvalues_ends_through_a_double_root():
    """A pair that meets on the real axis (damping 0.5 -> 2 passes critical damping: no step
    resolves the double root) used to shrink the step without end; it now ends on an
    eigenvalue of the end matrix (the slower of the two real roots, the continuation of the
    upper branch)."""
    import time

    from model.control import follow_eigenvalues

    osc = lambda z: np.array([[0.0, 1.0], [-1.0, -2.0 * z]])  # noqa: E731
    start = np.linalg.eigvals(osc(0.5))
    t0 = time.perf_counter()
    end = follow_eigenvalues(osc(0.5), osc(2.0), [start[np.argmax(start.imag)]])[0]
    assert time.perf_counter() - t0 < 10.0
    assert np.min(np.abs(np.linalg.eigvals(osc(2.0)) - end)) < 1e-9


def test_structural_modes_follow_the_open_loop_modes(optimum_linear):
    """Below rated (5 m/s) the closed loop's tower mode is the open-loop structural tower mode
    (0.6 Hz, the torque law hardly touches it), not the undriven 1 Hz actuator, whose
    eigenvector carries more tower energy (the share criterion alone would pick it). Above rated
    (13.9, 25 m/s) the followed pitch mode is the one the tuner's kinetic-energy finder sees, and
    every followed mode is an eigenvalue of the closed loop."""
    from model.control import structural_modes
    from model.coupled import dominant_modes, platform_pitch_mode

    _, _, dm = optimum_linear
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    for wind in (5.0, 13.9, 25.0):
        lin, op = linear_model(dm, wind)
        lin = with_linear_damping(lin, jac.T @ (b[:, None] * jac))
        region = "above" if wind > 12 else "below"
        gains = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, region)
        modes = structural_modes(lin, gains)
        cl = closed_loop(lin, gains)
        eig = np.linalg.eigvals(cl.a)
        for mode in modes.values():
            assert np.min(np.abs(eig - mode.eigenvalue)) < 1e-9 * abs(mode.eigenvalue)
        assert 0.5 < modes["tower"].frequency_hz < 0.7 and 0.03 < modes["pitch"].frequency_hz < 0.045
        assert modes["surge"].frequency_hz < 0.01 and 0.05 < modes["heave"].frequency_hz < 0.07
        if wind == 5.0:
            shares = dominant_modes(cl.a, cl.state_names, cl.mass_diagonal)
            assert shares["tower"].frequency_hz == pytest.approx(1.0, rel=0.02)  # the actuator
            mech = [i for i, n in enumerate(lin.state_names) if not n.startswith("blade_pitch")]
            open_tower = dominant_modes(lin.a[np.ix_(mech, mech)], tuple(lin.state_names[i] for i in mech),
                                        lin.mass_diagonal)["tower"]
            assert modes["tower"].frequency_hz == pytest.approx(open_tower.frequency_hz, rel=0.01)
        else:
            assert modes["pitch"].eigenvalue == pytest.approx(platform_pitch_mode(cl.a, cl.state_names, cl.mass_diagonal).eigenvalue, rel=1e-9)


def test_a_faster_band_beyond_a_violation_is_not_taken(optimum_linear, monkeypatch):
    """The scan rises from the slowest bandwidth and stops at the first violation, even when
    every faster bandwidth passes again (the fastest passing one was taken before; review of
    2026-12-16). A violation is planted between 0.1 and 0.2 rad/s, everything above passes."""
    import model.control as control

    lin, op, dm = optimum_linear
    args = (op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    slow_grid = tuple(w for w in TuningMargins().bandwidth_grid if w <= 0.1)
    unplanted = tune_controller(lin, *args, TuningMargins(bandwidth_grid=slow_grid))
    real = control._margin_failure

    def gap(lin_, gains, margins, plant, floor):
        if 0.1 < gains.bandwidth < 0.2:
            return "sensitivity", "planted gap", 3.0
        return ("", "", 1.0) if gains.bandwidth >= 0.2 else real(lin_, gains, margins, plant, floor)

    monkeypatch.setattr(control, "_margin_failure", gap)
    gains = tune_controller(lin, *args)
    assert gains.bandwidth == unplanted.bandwidth <= 0.1
    if unplanted.limited_by == "grid top":  # the real margins hold up to 0.1: the planted gap stops it
        assert gains.limited_by == "sensitivity"


def test_margins_hold_on_every_model_tuned_on(optimum_linear):
    """Tuned on a lightly and a heavily drag-damped variant of one operating point, the gains are
    no faster than either alone allows, and meet the margins on both."""
    from model.control import margin_violations

    heavy, op, dm = optimum_linear
    lin, _ = linear_model(dm, 17.9)
    jac = dm.nodes.jacobian()
    light = with_linear_damping(lin, jac.T @ (borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.01))[:, None] * jac))
    args = (op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    alone = [tune_controller(m, *args).bandwidth for m in (light, heavy)]
    for pair in ([light, heavy], [heavy, light]):  # the binding model first and last
        both = tune_controller(pair, *args)
        assert both.bandwidth == min(alone)
        assert margin_violations(light, both) == "" and margin_violations(heavy, both) == ""


def test_a_violation_on_the_last_model_only_limits_the_tuning(optimum_linear, monkeypatch):
    """Every model is checked, not the first alone: a violation planted on the second of two
    identical models above 0.1 rad/s stops the scan there."""
    import model.control as control

    lin, op, dm = optimum_linear
    twin = with_linear_damping(lin, np.zeros((3, 3)) + 1e-9 * np.eye(3))  # a distinct object, same dynamics
    args = (op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    free = tune_controller([lin, twin], *args)
    assert free.bandwidth > 0.1
    real = control._margin_failure

    def second_fails(m, gains, margins, plant, floor):
        if m is twin and gains.bandwidth > 0.1:
            return "pitch damping", "planted on the second model", 1.0
        return real(m, gains, margins, plant, floor)

    monkeypatch.setattr(control, "_margin_failure", second_fails)
    limited = tune_controller([lin, twin], *args)
    assert limited.bandwidth <= 0.1 and limited.limited_by == "pitch damping"


def test_a_failing_slowest_bandwidth_is_an_error(optimum_linear, monkeypatch):
    """No faster window is picked above a slowest bandwidth that already fails."""
    import model.control as control

    lin, op, dm = optimum_linear
    real = control._margin_failure
    slowest = min(TuningMargins().bandwidth_grid)

    def slow_fails(m, gains, margins, plant, floor):
        if gains.bandwidth == slowest:
            return "stability", "stability lost: planted", 1.0
        return real(m, gains, margins, plant, floor)

    monkeypatch.setattr(control, "_margin_failure", slow_fails)
    with pytest.raises(TuningError, match="slowest on the grid fails.*planted"):
        tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")


def test_margin_violations_name_the_margin(optimum_linear):
    """Gains tuned with heavy drag, checked on the model without drag: the pitch damping the
    drag supplied is missing and the check says so."""
    from model.control import margin_violations

    heavy, op, dm = optimum_linear
    bare, _ = linear_model(dm, 17.9)
    args = (op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    gains = tune_controller(heavy, *args)
    assert margin_violations(heavy, gains) == ""
    assert margin_violations(bare, gains) != ""


def test_reference_gains_are_the_dtu_gain_schedule():
    """K = K_0 / (1 + theta/KK1 + theta^2/KK2) with the htc's K_p0 1.06713, K_i0 0.242445, KK1
    11.4 deg, KK2 402.9 deg^2: at theta = KK1 the factor is 1 / (2 + 11.4^2/402.9) = 0.43056."""
    lin, _ = linear_model(onshore_design_model(), 17.9)
    at_fine = reference_gains(lin, 0.0, "above")
    assert (at_fine.kp, at_fine.ki) == pytest.approx((1.06713, 0.242445), rel=1e-12)
    at_kk1 = reference_gains(lin, np.radians(11.4), "above")
    assert at_kk1.kp == pytest.approx(1.06713 * 0.430563, rel=1e-5)
    assert at_kk1.ki == pytest.approx(0.242445 * 0.430563, rel=1e-5)
    assert at_kk1.limited_by == "reference" and np.isnan(at_kk1.bandwidth)
    below = reference_gains(lin, 0.0, "below")
    assert (below.region, below.kp, below.ki) == ("below", 0.0, 0.0)


def test_reference_gains_keep_the_onshore_turbine_stable_with_margin():
    """The DTU controller was designed for the onshore turbine: on this model it is stable at
    every above-rated wind speed of Table 6 with a sensitivity peak of about 1.2 (measured
    1.18-1.19), inside the 6 dB the tuner allows; the tuner then goes faster (|S| up to 2)."""
    dm = onshore_design_model()
    for wind in (13.9, 17.9, 22.1, 25.0):
        lin, op = linear_model(dm, wind)
        ref = reference_gains(lin, op.pitch, "above")
        assert min(m.damping_ratio for m in closed_loop(lin, ref).modes()) > 0.05, wind
        assert 1.0 < ref.sensitivity_peak < 1.5, wind
        assert margin_violations(lin, ref) == "", wind
        tuned = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
        assert tuned.kp > ref.kp and tuned.sensitivity_peak > ref.sensitivity_peak, wind


def test_onshore_gains_destabilise_the_deep_draft_floater():
    """The negative-damping problem the per-design tuning exists for (paper Sections 1 and 3.5):
    the onshore DTU gains on d = 15 m, h_hp = 4.5 m at 13.9 m/s leave its platform-pitch mode
    unstable (measured zeta -0.08 on the coarse mesh with 0.1 m/s drag velocities), where the
    gains tuned on the same model damp it above the 5 % margin."""
    from model.control import _pitch_mode_damping

    dm = coarse_design_model(15.0, 4.5)
    lin, op = linear_model(dm, 13.9)
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    lin = with_linear_damping(lin, jac.T @ (b[:, None] * jac))
    ref = reference_gains(lin, op.pitch, "above")
    assert _pitch_mode_damping(closed_loop(lin, ref)) < 0
    assert margin_violations(lin, ref).startswith("stability lost")
    tuned = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    assert _pitch_mode_damping(closed_loop(lin, tuned)) >= TuningMargins().min_pitch_damping
