"""Design indicators: minimum control action and centre of rotation against hand values."""

from __future__ import annotations

import numpy as np
import pytest

from model.control import ClosedLoop, ControllerGains
from model.indicators import centre_line_response, control_action_lower_bound, minimum_control_action, mode_shape_along


def test_minimum_control_action_of_a_known_2x2_system():
    g = np.array([[[2.0, 0.0], [0.0, 4.0]], [[1.0, 1.0], [0.0, 1.0]]], complex)
    g_d = np.array([[2.0, 4.0], [3.0, 1.0]], complex)
    # u = -G^-1 g_d: first [-1, -1] (norm sqrt 2); second G^-1 = [[1, -1], [0, 1]] -> [-2, -1].
    assert minimum_control_action(g, g_d) == pytest.approx([np.sqrt(2.0), np.sqrt(5.0)], rel=1e-12)


def test_control_action_of_complex_plants_against_direct_solves():
    """Complex G (as G(j omega) is): the SVD route equals the direct solve of G u = -g_d; the
    strongest-input bound ||g_d|| / sigma_max(G) never exceeds it and is reached when g_d lies
    along G's strongest output direction, not along the weakest; a singular G needs infinite input."""
    rng = np.random.default_rng(7)
    g = rng.normal(size=(50, 2, 2)) + 1j * rng.normal(size=(50, 2, 2))
    g_d = rng.normal(size=(50, 2)) + 1j * rng.normal(size=(50, 2))
    exact = np.linalg.norm(np.linalg.solve(g, -g_d[..., None])[..., 0], axis=-1)
    np.testing.assert_allclose(minimum_control_action(g, g_d), exact, rtol=1e-10)
    bound = control_action_lower_bound(g, g_d)
    assert np.all(bound <= exact * (1 + 1e-12))
    assert np.min(exact / bound) < 1.5 < np.max(exact / bound)  # a bound, not a rescaling
    u, s, _ = np.linalg.svd(g)
    strong, weak = 3.0 * u[:, :, 0], 3.0 * u[:, :, 1]
    np.testing.assert_allclose(minimum_control_action(g, strong), control_action_lower_bound(g, strong), rtol=1e-10)
    np.testing.assert_allclose(control_action_lower_bound(g, strong), 3.0 / s[:, 0], rtol=1e-12)
    np.testing.assert_allclose(minimum_control_action(g, weak), 3.0 / s[:, 1], rtol=1e-10)
    singular = np.array([[[1.0, 2.0], [2.0, 4.0]]], complex)
    assert minimum_control_action(singular, np.array([[1.0, 0.0]], complex))[0] == np.inf
    assert control_action_lower_bound(singular, np.array([[1.0, 0.0]], complex))[0] == pytest.approx(1 / 5.0)


def test_control_action_at_degenerate_frequencies():
    """A non-finite G or g_d at one frequency is NaN there and leaves the others (the batched SVD
    raised for all); G = 0 needs infinite input in both readings, g_d = 0 none."""
    g = np.array([[[2.0, 0.0], [0.0, 4.0]], [[np.nan, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, 1.0]],
                  np.zeros((2, 2)), np.zeros((2, 2))], complex)
    g_d = np.array([[2.0, 4.0], [1.0, 1.0], [np.inf, 0.0], [1.0, 0.0], [0.0, 0.0]], complex)
    exact, bound = minimum_control_action(g, g_d), control_action_lower_bound(g, g_d)
    assert exact[0] == pytest.approx(np.sqrt(2.0)) and bound[0] == pytest.approx(np.sqrt(20.0) / 4.0)
    assert np.isnan(exact[1:3]).all() and np.isnan(bound[1:3]).all()
    assert exact[3] == np.inf and bound[3] == np.inf
    assert exact[4] == 0.0 and bound[4] == 0.0


def test_tower_mode_shape_along_the_centre_line():
    """Zero on the platform (below the tower base), the node values at the nodes, linear between
    them, and held at the top value above the tower top (the RNA rides on the top)."""
    base, nodes, phi = 10.0, np.array([40.0, 70.0, 115.6]), np.array([0.1, 0.45, 1.0])
    z = np.array([-20.0, 9.99, 10.0, 25.0, 40.0, 55.0, 70.0, 115.6, 119.0])
    shape = mode_shape_along(z, base, nodes, phi)
    np.testing.assert_allclose(shape, [0.0, 0.0, 0.0, 0.05, 0.1, 0.275, 0.45, 1.0, 1.0], atol=1e-12)
    # on the assembled optimum: 1 at the top node, 0 at the base, rising in between
    from hydro_fixtures import coarse_design_model

    t = coarse_design_model(24.0, 4.5).turbine
    along = mode_shape_along(np.linspace(t.tower_base_z, t.tower_node_z[-1], 50), t.tower_base_z, t.tower_node_z, t.tower_node_phi)
    assert along[0] == 0.0 and along[-1] == pytest.approx(1.0) and np.all(np.diff(along) >= 0)


def test_centre_of_rotation_of_a_pure_pitch_rotation():
    """Surge = -z0 * pitch, no tower bending: the amplitude vanishes at z0 and surge/pitch are in
    counter-phase for z0 > 0 (rotation about a point above the origin, the optimum's behaviour)."""
    z0 = 87.5
    names = ("surge", "pitch", "tower")
    a = -np.eye(3)
    bd = np.array([[-z0], [1.0], [0.0]])
    cl = ClosedLoop(a, bd, np.eye(3), np.zeros((3, 1)), names, ("d",), names, ControllerGains("below", 0, 0, 0))
    z = np.linspace(-20.0, 120.0, 1401)
    resp = centre_line_response(cl, np.ones((3, 1)), np.array([0.3, 0.6, 1.2]), z, np.zeros_like(z))
    assert resp.centre_of_rotation_z == pytest.approx([z0] * 3, abs=0.05)
    assert resp.amplitude[:, np.argmin(np.abs(z - z0))] == pytest.approx([0.0] * 3, abs=0.01 * np.abs(resp.amplitude).max())
    assert np.allclose(np.abs(resp.surge_pitch_phase_deg), 180.0)
    assert resp.centre_of_rotation_residual == pytest.approx([0.0] * 3, abs=1e-12)  # a true node


def test_a_pure_translation_has_no_centre_of_rotation():
    """Without pitch (a disturbance that only surges the platform) there is no centre of rotation:
    NaN, without a division warning, not the inf of surge / 0."""
    names = ("surge", "pitch", "tower")
    bd = np.array([[1.0], [0.0], [0.0]])
    cl = ClosedLoop(-np.eye(3), bd, np.eye(3), np.zeros((3, 1)), names, ("d",), names, ControllerGains("below", 0, 0, 0))
    z = np.linspace(-20.0, 120.0, 15)
    with np.errstate(all="raise"):
        resp = centre_line_response(cl, np.ones((2, 1)), np.array([0.3, 0.6]), z, np.zeros_like(z))
    assert np.all(np.isnan(resp.centre_of_rotation_z))
    assert np.all(np.isnan(resp.centre_of_rotation_residual))
    assert np.allclose(resp.amplitude, resp.amplitude[:, :1])  # the same amplitude at every elevation


@pytest.mark.parametrize("z0", [-250.0, 300.0])
def test_centre_of_rotation_beyond_the_elevation_grid_is_not_clipped(z0):
    """A centre below the keel (deep drafts nearly in surge) or far above the hub is returned as
    it is, not as the end of the elevation grid; with a phase lag between surge and pitch it is
    the point of least amplitude of the rigid line."""
    names = ("surge", "pitch", "tower")
    a = -np.diag([1.0, 2.0, 1.0])  # different poles: surge and pitch are not in phase
    bd = np.array([[-z0], [2.0], [0.0]])
    cl = ClosedLoop(a, bd, np.eye(3), np.zeros((3, 1)), names, ("d",), names, ControllerGains("below", 0, 0, 0))
    z = np.linspace(-80.0, 190.0, 541)
    omega = np.array([0.2, 0.7, 1.5])
    resp = centre_line_response(cl, np.ones((3, 1)), omega, z, np.zeros_like(z))
    fine = np.linspace(-2000.0, 2000.0, 400001)
    for k, w in enumerate(omega):
        g_surge, g_pitch = -z0 / (1j * w + 1), 2.0 / (1j * w + 2)
        assert resp.centre_of_rotation_z[k] == pytest.approx(fine[np.argmin(np.abs(g_surge + g_pitch * fine))], abs=0.02)
    assert np.all((resp.centre_of_rotation_z < z[0]) | (resp.centre_of_rotation_z > z[-1]))
    # The amplitude left at the centre, over the still-water-level amplitude, is the least of the
    # rigid line found by search (not zero: surge and pitch are out of phase here).
    for k, w in enumerate(omega):
        g_surge, g_pitch = -z0 / (1j * w + 1), 2.0 / (1j * w + 2)
        least = np.min(np.abs(g_surge + g_pitch * fine)) / abs(g_surge)
        assert resp.centre_of_rotation_residual[k] == pytest.approx(least, rel=1e-4)
        assert 0.05 < resp.centre_of_rotation_residual[k] < 1.0


def test_optimum_rotates_about_a_high_point_in_counter_phase():
    """Paper Section 6.1 on the optimum vs the deep-draft hull at 13.9 m/s: counter-phase surge
    and pitch with the centre of rotation high up (near/above the hub) for wind-sea periods, and
    the smallest minimum control action for waves."""
    from hydro_fixtures import coarse_design_model
    from model.control import closed_loop
    from model.environment import paper_load_cases
    from model.frequency_domain import with_linear_damping
    from model.indicators import design_indicators
    from model.load_case import solve_wind_speed
    from model.system import linear_model

    case = [c for c in paper_load_cases() if c.wind_speed == 13.9][1]
    out = {}
    for d in (24.0, 15.0):
        dm = coarse_design_model(d, 4.5)
        res = solve_wind_speed(dm, [case]).cases[0]
        lin, _ = linear_model(dm, 13.9)
        lin = with_linear_damping(lin, res.platform_damping)
        out[d] = design_indicators(dm, lin, closed_loop(lin, res.gains), node_damping=res.node_damping)
    wind_sea = (out[24.0].wave_periods >= 7) & (out[24.0].wave_periods <= 12)
    assert np.all(out[24.0].centre_of_rotation_z[wind_sea] > 60.0)  # coarse hydro: lowest at 7 s, above the hub from 9 s
    assert np.all(np.abs(out[24.0].surge_pitch_phase_deg[wind_sea]) > 90.0)
    assert np.all(out[15.0].centre_of_rotation_z[wind_sea] < 0.0)
    assert np.all(np.abs(out[15.0].surge_pitch_phase_deg[wind_sea]) < 90.0)
    assert np.all(out[24.0].u_min_wave[wind_sea] < out[15.0].u_min_wave[wind_sea])
    assert np.all(out[24.0].u_min_bound_wave[wind_sea] < out[15.0].u_min_bound_wave[wind_sea])
    for d in (24.0, 15.0):
        assert np.all(out[d].u_min_bound_wave <= out[d].u_min_wave * (1 + 1e-12))
        assert np.all(out[d].u_min_bound_wind <= out[d].u_min_wind * (1 + 1e-12))


def test_harmonic_wave_response_is_the_frequency_domain_transfer_function():
    """The centre-line amplitude at the still-water line is |G_surge| of the waves; it must be the
    transfer function behind the frequency-domain spectra (first-order force plus the linearised
    drag excitation), read here from a wave-only spectral solve: |G|^2 = S_surge / (S_zeta w),
    w the one-hour record window of the spectra (1 - 3e-6 at a 20 s wave)."""
    import dataclasses

    from hydro_fixtures import coarse_design_model
    from model.control import closed_loop
    from model.environment import paper_load_cases
    from model.frequency_domain import record_window, spectral_response, with_linear_damping
    from model.indicators import design_indicators
    from model.load_case import sea_and_wind, solve_wind_speed
    from model.system import linear_model

    case = [c for c in paper_load_cases() if c.wind_speed == 13.9][1]
    dm = coarse_design_model(24.0, 4.5)
    res = solve_wind_speed(dm, [case]).cases[0]
    lin, _ = linear_model(dm, 13.9)
    cl = closed_loop(with_linear_damping(lin, res.platform_damping), res.gains)
    ind = design_indicators(dm, with_linear_damping(lin, res.platform_damping), cl, node_damping=res.node_damping)
    frequency = 1.0 / ind.wave_periods[::-1]
    env = sea_and_wind(case, dm.hydro, dm.nodes, frequency, slow_drift=False)
    env = dataclasses.replace(env, wind_psd=np.zeros_like(env.wind_psd))
    resp = spectral_response(cl, env, dm.nodes, res.node_damping)
    surge = np.sqrt(resp.psd[:, resp.output_names.index("surge")] / (env.wave_psd * record_window(frequency)))[::-1]
    at_still_water = ind.wave_amplitude[:, np.argmin(np.abs(ind.elevations))]
    np.testing.assert_allclose(at_still_water, surge, rtol=1e-6)
    # The drag excitation matters where surge and pitch nearly cancel: it lowers the optimum's
    # centre of rotation (coarse mesh, 8 s: 122 m without it, 99 m with it).
    without_drag = design_indicators(dm, with_linear_damping(lin, res.platform_damping), cl)
    assert np.max(np.abs(without_drag.centre_of_rotation_z - ind.centre_of_rotation_z)) > 10.0


def test_square_plant_is_the_scaled_state_space_response():
    """square_plant's G and g_wind against python-control's frequency response of the same
    linear model, scaled by hand (y / y_max, u * u_max as in Skogestad's scaling); and the
    finding of docs/response.md: for a square plant the output scaling drops out of
    U*_min = ||G^-1 g_d|| (only the input limits matter), and the wind's U*_min is nearly
    frequency-independent (thrust and torque react to wind and blade pitch alike)."""
    import dataclasses

    import control

    from hydro_fixtures import coarse_design_model
    from model.indicators import IndicatorScaling, square_plant
    from model.system import linear_model

    lin, _ = linear_model(coarse_design_model(24.0, 4.5), 13.9)
    omega = 2 * np.pi * np.array([0.01, 0.04, 0.1])
    wave_force = np.zeros((omega.size, 3), complex)
    scaling = IndicatorScaling()
    g, g_wind, _ = square_plant(lin, omega, wave_force, scaling)
    out = [lin.output_names.index("rotor_speed"), lin.output_names.index("tower_deflection")]
    plant = control.ss(lin.a, np.hstack([lin.b, lin.bd[:, :1]]), lin.c[out],
                       np.hstack([lin.d[out], lin.dd[out][:, :1]]))
    response = np.moveaxis(plant(1j * omega), -1, 0)  # (n_omega, 2 outputs, 3 inputs)
    y_max = np.array([scaling.rotor_speed, scaling.tower_deflection])
    u_max = np.array([scaling.generator_torque, scaling.blade_pitch])
    np.testing.assert_allclose(g, response[:, :, :2] / y_max[:, None] * u_max[None, :], rtol=1e-9)
    np.testing.assert_allclose(g_wind, response[:, :, 2] / y_max * scaling.wind, rtol=1e-9)

    u_wind = minimum_control_action(g, g_wind)
    other = dataclasses.replace(scaling, rotor_speed=3 * scaling.rotor_speed, tower_deflection=0.1)
    g2, g_wind2, _ = square_plant(lin, omega, wave_force, other)
    np.testing.assert_allclose(minimum_control_action(g2, g_wind2), u_wind, rtol=1e-9)
    assert np.ptp(u_wind) < 1e-2 * u_wind.mean()


def test_wave_control_action_and_tower_term_against_an_independent_rebuild():
    """u_min_wave rebuilt outside the module: python-control's open-loop response to the case's
    whole wave excitation (first-order force plus the fixed point's drag excitation, paper Sec.
    3.4), scaled by hand and solved with np.linalg.solve; and the centre line at the tower top
    (phi = 1 there) equal to the closed loop's tower_top_displacement output, which the model
    forms as surge + z_top pitch + tower. Review 2026-12-25: the wave disturbance's output scaling,
    its force columns, its drag part and the tower term of Eq. 3 could each be broken with every
    other test passing."""
    import math

    import control

    from hydro_fixtures import coarse_design_model
    from model.control import closed_loop
    from model.drag import drag_wave_excitation, wave_particle_velocity
    from model.environment import paper_load_cases
    from model.frequency_domain import FORCE_INPUTS, with_linear_damping
    from model.indicators import IndicatorScaling, centre_line_response, design_indicators, mode_shape_along
    from model.load_case import interpolate_complex, solve_wind_speed
    from model.system import linear_model

    case = [c for c in paper_load_cases() if c.wind_speed == 13.9][1]
    dm = coarse_design_model(24.0, 4.5)
    res = solve_wind_speed(dm, [case]).cases[0]
    lin, _ = linear_model(dm, 13.9)
    lin = with_linear_damping(lin, res.platform_damping)
    cl = closed_loop(lin, res.gains)
    ind = design_indicators(dm, lin, cl, node_damping=res.node_damping)

    omega = 2 * math.pi / ind.wave_periods
    force = interpolate_complex(omega, dm.hydro.omega, dm.hydro.excitation) + drag_wave_excitation(
        dm.nodes, res.node_damping, wave_particle_velocity(dm.nodes, omega, dm.hydro.water_depth))
    out = [lin.output_names.index("rotor_speed"), lin.output_names.index("tower_deflection")]
    inputs = np.hstack([lin.b, lin.bd[:, FORCE_INPUTS]])
    plant = control.ss(lin.a, inputs, lin.c[out], np.hstack([lin.d[out], lin.dd[out][:, FORCE_INPUTS]]))
    h = np.moveaxis(plant(1j * omega), -1, 0)  # (n, 2 outputs, 2 controls + 3 wave forces)
    s = IndicatorScaling()
    y_max = np.array([s.rotor_speed, s.tower_deflection])
    g = h[:, :, :2] / y_max[:, None] * np.array([s.generator_torque, s.blade_pitch])
    g_wave = np.einsum("nij,nj->ni", h[:, :, 2:], force) / y_max * s.wave
    expected = np.linalg.norm(np.linalg.solve(g, g_wave[..., None])[..., 0], axis=-1)
    np.testing.assert_allclose(ind.u_min_wave, expected, rtol=1e-8)

    t = dm.turbine
    z_top = np.array([t.tower_top_z])
    phi_top = mode_shape_along(z_top, t.tower_base_z, t.tower_node_z, t.tower_node_phi)
    assert phi_top[0] == pytest.approx(1.0)
    wave_in = np.zeros((omega.size, cl.bd.shape[1]), complex)
    wave_in[:, FORCE_INPUTS] = force
    top = centre_line_response(cl, wave_in, omega, z_top, phi_top).amplitude[:, 0]
    h = cl.frequency_response(omega)
    g = {name: np.einsum("nj,nj->n", h[:, cl.output_names.index(name)], wave_in)
         for name in ("surge", "pitch", "tower_deflection", "tower_top_displacement")}
    # Eq. 3 at the top: surge + z_top pitch + phi(top) tower, from the model's output channels
    np.testing.assert_allclose(top, np.abs(g["surge"] + t.tower_top_z * g["pitch"] + g["tower_deflection"]), rtol=1e-9)
    # the model's tower-top output is the same point linearised about the mean tilt theta_0 and
    # deflection q_0 (x = q0 + q3 cos(theta) + z_top sin(theta)): Eq. 3 is its upright form
    theta0, q0 = (lin.output_at_operating[lin.output_names.index(n)] for n in ("pitch", "tower_deflection"))
    tilted = g["surge"] + math.cos(theta0) * g["tower_deflection"] + (
        t.tower_top_z * math.cos(theta0) - q0 * math.sin(theta0)) * g["pitch"]
    np.testing.assert_allclose(g["tower_top_displacement"], tilted, rtol=1e-9)


def test_indicators_plot_draws_the_design_figure(tmp_path, monkeypatch, capsys):
    """`indicators --plot` on the coarse optimum (the CLI's default-mesh solve replaced by the
    coarse model): the figure is written and the JSON on stdout stays one object."""
    import json

    from matplotlib.image import imread

    import pipeline.commands.indicators as indicators_cmd
    from hydro_fixtures import coarse_design_model
    from pipeline.cli import main

    monkeypatch.setattr(indicators_cmd, "model_for", lambda args: coarse_design_model(24.0, 4.5))
    path = tmp_path / "ind.png"
    assert main(["indicators", "--spacing", "24", "--heave-plate-height", "4.5", "--plot", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["spacing"] == 24.0
    # the figure's data: amplitude per period (per wind frequency) and elevation, null below the keel only
    for key, n in (("wave_amplitude", len(out["wave_periods"])), ("wind_amplitude", len(out["wind_frequencies_hz"]))):
        amp = np.array(out[key], dtype=float)
        assert amp.shape == (n, len(out["elevations"]))
        below = np.isnan(amp[0])
        assert below.any() and not below[-1] and np.all(np.isnan(amp) == below)
        assert np.all(np.diff(below.astype(int)) <= 0)  # a bottom run of elevations
    assert f"written: {path} (indicators figure)" in captured.err
    image = imread(path)
    assert image.shape[0] > 800 and image.shape[1] > 1000 and image[..., :3].std() > 0.05


def test_every_scaling_limit_in_the_json_has_a_unit():
    """`indicators --json` gives a unit for each of its fields, the scaling limits too (review 2026-12-25)."""
    from model.indicators import IndicatorScaling
    from pipeline.commands.indicators import INDICATOR_UNITS

    assert all(INDICATOR_UNITS.get(f"scaling.{name}") for name in vars(IndicatorScaling()))
