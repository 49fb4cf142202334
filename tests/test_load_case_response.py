"""Load-case response in the frequency domain: vectorised solve, drag linearisation, Table 6
cases on the optimum and the deep-draft design, onshore reference, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydro_fixtures import coarse_design_model
from model.control import closed_loop, tune_controller
from model.coupled import linearize, static_equilibrium, with_viscous_damping
from model.environment import LoadCase, paper_load_cases
from model.frequency_domain import (
    PLATFORM_VELOCITY_STATES, SeaAndWind, _batched_response, _Resolvent, check_response_grid, response_frequency_grid,
    spectral_response, with_linear_damping,
)
from model.load_case import NEWMAN_GRID, newman_wave_spectrum, sea_and_wind, solve_wind_speed
from model.system import linear_model, onshore_design_model
from model.validation import InputError

CASES = paper_load_cases()
WIND_SPEEDS = sorted({c.wind_speed for c in CASES})


@pytest.fixture(scope="module")
def optimum():
    return coarse_design_model(24.0, 4.5)


@pytest.fixture(scope="module")
def deep():
    return coarse_design_model(15.0, 4.5)


def _cases(v):
    return [c for c in CASES if c.wind_speed == v]


@pytest.fixture(scope="module")
def solved(optimum, deep):
    """solve_wind_speed for every wind speed of Table 6 on both designs and onshore, once."""
    onshore = onshore_design_model()
    return {
        name: {v: solve_wind_speed(dm, _cases(v)) for v in WIND_SPEEDS}
        for name, dm in (("optimum", optimum), ("deep", deep), ("onshore", onshore))
    }


def test_linear_drag_update_equals_relinearisation(optimum):
    """Adding drag damping through the force columns equals linearising a model that carries
    the same damping in its equations (independent path through structure.py)."""
    damping = np.array([[2e5, 0, 1e6], [0, 3e6, 0], [1e6, 0, 4e9]])
    lin, op = linear_model(optimum, 13.9)
    fast = with_linear_damping(lin, damping)
    model = with_viscous_damping(optimum.turbine, damping)
    slow = linearize(model, static_equilibrium(model, 13.9, op.rotor_speed, op.pitch, op.generator_torque))
    assert np.allclose(fast.a, slow.a, rtol=1e-5, atol=1e-8 * np.abs(slow.a).max())
    assert np.allclose(fast.c, slow.c, rtol=1e-5, atol=1e-6 * np.abs(slow.c).max())


def test_modal_resolvent_equals_batched_solve(optimum):
    lin, op = linear_model(optimum, 17.9)
    a, b = lin.a, lin.bd
    omega = 2 * np.pi * response_frequency_grid()
    u = np.random.default_rng(0).normal(size=(omega.size, b.shape[1])) + 0j
    fast = _Resolvent(a, b, omega).apply(u)
    loop = np.array([np.linalg.solve(1j * w * np.eye(a.shape[0]) - a, b @ uk) for w, uk in zip(omega, u)])
    assert np.allclose(fast, loop, rtol=1e-8, atol=1e-12 * np.abs(loop).max())
    assert np.allclose(_batched_response(a, b, omega[:5]) @ np.ones(b.shape[1]), _Resolvent(a, b, omega[:5]).apply(np.ones(b.shape[1])))


def test_sea_state_spectra_are_per_hertz_with_the_sea_state_variance(optimum):
    """The environment's spectra are per Hz on the response grid: the wave elevation's variance
    is Hs^2/16 for every sea state of Table 6, and with a constant drift coefficient D the slow
    drift force's variance is Newman's 4 D^2 m0^2 (one-sided, T = D; m0 of the wave spectrum on
    the slow-drift sum's grid, which ends at 4 rad/s: 1.2 % of Hs^2/16 lies above it at Tp 5 s).
    A lost 2 pi in either conversion from rad/s changes them by that factor."""
    import dataclasses

    f = response_frequency_grid()
    coefficient = 2.0e4  # [N/m^2]
    hydro = dataclasses.replace(optimum.hydro, mean_drift=np.full(optimum.hydro.omega.size, coefficient))
    for case in CASES:
        env = sea_and_wind(case, hydro, optimum.nodes, f, rotor_speed=1.0)
        assert np.trapezoid(env.wave_psd, f) == pytest.approx(case.significant_wave_height**2 / 16, rel=1e-9), case
        wave = newman_wave_spectrum(case)
        m0 = np.trapezoid(wave, NEWMAN_GRID)
        # The response grid starts at f_min = 1/18000 Hz; below it lies S_F(0) f_min, with Newman's
        # S_F(0) = 2 pi 8 D^2 int S^2 domega per Hz (0.05-0.15 % of the variance here).
        below_grid = 2 * math.pi * 8 * coefficient**2 * np.trapezoid(wave**2, NEWMAN_GRID) * f[0]
        assert np.trapezoid(env.drift_psd[:, 0, 0], f) + below_grid == pytest.approx(4 * coefficient**2 * m0**2, rel=2e-4), case


@pytest.mark.parametrize("wind_speed", [5.0, 13.9])
def test_one_hour_statistics_are_the_mean_variance_of_one_hour_records(wind_speed):
    """The frequency domain's variance of the rotor-effective wind (record window on the response
    grid) equals the mean variance, each about its own mean, of one-hour records cut from series
    synthesised as the time domain does (random phases, periodic over transient + duration =
    3900 s): independent of the window's formula, a Monte Carlo over 300 records (standard error
    0.2-0.3 %; measured 2026-12-24: window / records - 1 = +0.30 % / +0.26 % at 5 / 13.9 m/s). The
    hard cut at 1/3600 Hz used until then was 5.9 % / 2.1 % low against the records, which the
    test rejects."""
    from model import environment, fatigue
    from model.frequency_domain import RECORD_DURATION, record_window

    f = response_frequency_grid()
    s = environment.rotor_effective_wind_spectrum(f, wind_speed)
    windowed = np.trapezoid(s * record_window(f), f)
    hard_cut = np.trapezoid(s[f >= 1 / RECORD_DURATION], f[f >= 1 / RECORD_DURATION])
    total, dt = 3900.0, 0.5
    f_synth = np.arange(int(total / dt) // 2 + 1) / total
    s_synth = environment.rotor_effective_wind_spectrum(f_synth, wind_speed)
    record = int(RECORD_DURATION / dt)
    variances = [np.var(fatigue.synthesize_gaussian(f_synth, s_synth, total, dt, seed=seed, allow_truncation=True)[1][-record:])
                 for seed in range(300)]
    mean, error = np.mean(variances), np.std(variances) / np.sqrt(len(variances))
    assert error < 0.005 * mean
    assert windowed == pytest.approx(mean, abs=3 * error)
    assert abs(hard_cut / mean - 1) > 6 * error / mean


def _tuned_closed_loop_at_13_9(dm):
    """The 13.9 m/s Tp 9.5 s case's environment on the response grid and the loop tuned with
    made-up nodal Borgman coefficients b: (frequency, env, nodes, b, closed loop)."""
    lin, op = linear_model(dm, 13.9)
    f = response_frequency_grid()
    env = sea_and_wind(_cases(13.9)[1], dm.hydro, dm.nodes, f, rotor_speed=op.rotor_speed)
    nodes = dm.nodes
    jac = nodes.jacobian()
    b = np.linspace(1e3, 5e4, nodes.count)
    damped = with_linear_damping(lin, jac.T @ (b[:, None] * jac))
    gains = tune_controller(damped, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    return f, env, nodes, b, closed_loop(damped, gains)


def test_transfer_functions_compose_the_output_spectra(optimum):
    """model.frequency_domain.transfer_functions (what `linearize --plot` draws) are the spectra's
    transfer functions: sum over wind, waves and slow drift of |H|^2 S times the record window
    is spectral_response's psd; the unit wave forcing is the case's per-amplitude forcing."""
    from model.frequency_domain import record_window, transfer_functions
    from model.load_case import unit_wave_forcing

    f, env, nodes, b, cl = _tuned_closed_loop_at_13_9(optimum)
    unit = unit_wave_forcing(optimum.hydro, optimum.nodes, f)
    assert np.array_equal(unit.wave_force, env.wave_force) and np.array_equal(unit.node_water_velocity, env.node_water_velocity)
    drift = np.zeros_like(env.drift_psd)
    drift[:, 0, 0] = 1e8 * np.exp(-((f - 0.01) / 0.005) ** 2)  # a slow-drift spectrum, so its column counts
    env = SeaAndWind(f, env.wind_psd, env.wave_psd, env.wave_force, env.node_water_velocity, drift)
    tf = transfer_functions(cl, unit, nodes, b)
    composed = (np.abs(tf.wind) ** 2 * env.wind_psd[:, None] + np.abs(tf.wave) ** 2 * env.wave_psd[:, None]
                + np.abs(tf.drift) ** 2 * drift[:, 0, 0][:, None]) * record_window(f)[:, None]
    psd = spectral_response(cl, env, nodes, b).psd
    assert np.allclose(composed, psd, rtol=1e-9, atol=1e-12 * psd.max(axis=0))
    wind, wave, _ = tf.output("pitch")
    assert np.array_equal(wind, tf.wind[:, tf.output_names.index("pitch")]) and np.array_equal(wave, tf.wave[:, 2])


def test_transfer_functions_static_limits_onshore():
    """Onshore at 17.9 m/s, the rotor-speed response to wind at 1e-5 Hz: with the blade-pitch loop
    open (constant generator torque above rated) the static balance dQ/dv dv + dQ/dOmega dOmega = 0
    of the steady BEM gradients (model.rotor, central differences: independent of the linear
    model's Jacobian) gives dOmega/dv = -(dQ/dv) / (dQ/dOmega); with the tuned PI loop the
    integral action takes the static speed error to zero."""
    from model.control import ControllerGains
    from model.frequency_domain import transfer_functions

    dm = onshore_design_model()
    lin, op = linear_model(dm, 17.9)
    f = np.array([1e-5, 1e-4])
    env = SeaAndWind(f, np.zeros(2), np.zeros(2), np.zeros((2, 3), complex), np.zeros((2, 0), complex), np.zeros((2, 3, 3)))
    speed = lin.output_names.index("rotor_speed")
    held = transfer_functions(closed_loop(lin, ControllerGains("below", 0.0, 0.0, 0.0)), env)
    static = -op.dtorque_dwind / op.dtorque_drotor_speed
    assert held.wind[0, speed].real == pytest.approx(static, rel=1e-3)
    gains = tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    tuned = transfer_functions(closed_loop(lin, gains), env)
    assert abs(tuned.wind[0, speed]) < 1e-3 * abs(static)
    assert abs(tuned.wind[1, speed]) == pytest.approx(10 * abs(tuned.wind[0, speed]), rel=1e-2)  # rises as j omega


def test_node_velocity_moments_equal_direct_integration(optimum):
    """The drag iteration's nodal STD and mean period (expanded into 3x3 weighted cross-spectra)
    equal a direct trapezoid integration of |u_w - J x_wave|^2 S_w + |J x_wind|^2 S_v +
    |J x_drift|^2 S_drift per node."""
    f, env, nodes, b, cl = _tuned_closed_loop_at_13_9(optimum)
    jac = nodes.jacobian()
    resp = spectral_response(cl, env, nodes, b, spectra=False)
    res = _Resolvent(cl.a, cl.bd, 2 * np.pi * f)
    vel = [cl.state_names.index(n) for n in PLATFORM_VELOCITY_STATES]
    wave_input = np.zeros((f.size, cl.bd.shape[1]), complex)
    wave_input[:, 1:4] = env.wave_force + (env.node_water_velocity * b) @ jac
    rel_wave = env.node_water_velocity - res.apply(wave_input)[:, vel] @ jac.T
    body_wind = res.apply(np.eye(cl.bd.shape[1])[0])[:, vel] @ jac.T
    body_drift = res.apply(np.eye(cl.bd.shape[1])[1])[:, vel] @ jac.T
    psd = (np.abs(rel_wave) ** 2 * env.wave_psd[:, None] + np.abs(body_wind) ** 2 * env.wind_psd[:, None]
           + np.abs(body_drift) ** 2 * env.drift_psd[:, 0, 0][:, None])
    m0 = np.trapezoid(psd, f, axis=0)
    m2 = np.trapezoid(psd * f[:, None] ** 2, f, axis=0)
    assert np.allclose(resp.node_velocity_std, np.sqrt(m0), rtol=1e-9)
    assert np.allclose(resp.node_velocity_period, np.sqrt(m0 / m2), rtol=1e-9)


def _pitch_resonance_peak(res, low: float, high: float):
    """Frequency [Hz] of the highest local maximum (not a band edge) of the case's platform-pitch
    spectrum strictly inside (low, high) Hz, or None if it has none there."""
    f, psd = res.frequency, res.psd[:, res.output_names.index("pitch")]
    inner = np.flatnonzero((f > low) & (f < high))[1:-1]
    local = inner[(psd[inner] > psd[inner - 1]) & (psd[inner] > psd[inner + 1])]
    return float(f[local[np.argmax(psd[local])]]) if local.size else None


@pytest.mark.parametrize("which", ["optimum", "deep"])
@pytest.mark.xfail(strict=True, raises=AssertionError, reason="known disagreement, docs/response.md findings 2-3: above rated the "
                   "pitch resonance peaks at 0.028-0.036 Hz (optimum; 0.028-0.030 Hz at 13.9 m/s) and "
                   "0.022-0.026 Hz (d = 15 m), not inside 0.03-0.05 Hz for every case")
def test_pitch_resonance_peak_in_the_paper_band(which, solved):
    """The acceptance's 'platform-pitch spectral peak near 0.04 Hz', read as the 0.03-0.05 Hz band
    of the pitch natural frequency, for every above-rated Table 6 case."""
    peaks = {}
    for v in WIND_SPEEDS:
        if solved[which][v].gains.region == "above":
            for res in solved[which][v].cases:
                peaks[(v, res.case.peak_period)] = _pitch_resonance_peak(res, 0.015, 0.06)
    if len(peaks) != 12:  # a precondition, not the acceptance's miss
        pytest.fail(f"expected the 12 above-rated cases, got {sorted(peaks)}")
    outside = {k: p for k, p in peaks.items() if p is None or not 0.03 <= p <= 0.05}
    assert not outside, outside


@pytest.mark.parametrize("which", ["optimum", "deep"])
def test_every_table6_case_converges_with_physical_spectra(which, request, solved):
    dm = request.getfixturevalue(which)
    for v in WIND_SPEEDS:
        result = solved[which][v]
        low = 0.03 if which == "optimum" else 0.02
        lin, _ = linear_model(dm, v)
        modes = closed_loop(with_linear_damping(lin, result.cases[1].platform_damping), result.gains).modes()
        pitch = [m for m in modes if m.name == "pitch"]
        # Finding (docs/response.md): the deep-draft hull's pitch inertia (6.3e10 kg m^2 about its
        # CoG, 6.8e10 added) puts its pitch mode at 0.023-0.029 Hz, below the paper's ~0.04 Hz.
        assert pitch and low < pitch[0].frequency_hz < 0.05, (v, modes)
        assert result.converged, v
        for res in result.cases:
            assert res.converged, (v, res.case.peak_period, res.message)
            assert np.all(np.isfinite(res.std)) and res.del_tower_base > 0
            names = res.output_names
            f, pitch_psd = res.frequency, res.psd[:, names.index("pitch")]
            # Platform-pitch resonance near 0.04 Hz: a spectral peak above rated; below rated the
            # aerodynamic damping flattens it (docs/response.md), so there the closed-loop pitch
            # mode is checked instead.
            # A resonance peak is a local maximum of the spectrum inside the band (not its edge):
            # in the longest seas (Tp = 14-15 s) the wave response has a peak of its own near
            # 0.065 Hz that can be higher than the resonance's.
            if result.gains.region == "above":
                f_pitch_peak = _pitch_resonance_peak(res, low - 0.005, 0.06)
                assert f_pitch_peak is not None, (v, res.case.peak_period, "no pitch resonance peak")
            # First-order wave response around the case's peak frequency.
            fp = 1.0 / res.case.peak_period
            wave_band = (f > 0.6 * fp) & (f < 1.6 * fp)
            f_wave_peak = f[wave_band][np.argmax(pitch_psd[wave_band])]
            assert abs(f_wave_peak - fp) < 0.35 * fp, (v, res.case.peak_period, f_wave_peak)


def test_record_std_rewindows_the_one_hour_spectra(solved):
    """model.frequency_domain.record_std (what `case --time-domain` compares a record of another
    length with): at one hour it is the case's STD; shorter records hold less of the slow surge
    and pitch (a 60 s record, a third of a surge period: much less), a very long one tends to the
    ensemble's (the window 1 - sinc^2 -> 1)."""
    from model.frequency_domain import RECORD_DURATION, record_std, record_window, trapezoid_weights

    res = solved["optimum"][13.9].cases[1]
    f = res.frequency
    np.testing.assert_allclose(record_std(f, res.psd, RECORD_DURATION), res.std, rtol=1e-12)
    durations = (60.0, 200.0, 600.0, RECORD_DURATION, 1e7)
    stds = np.array([record_std(f, res.psd, t) for t in durations])
    ensemble = np.sqrt(trapezoid_weights(f) @ (res.psd / record_window(f)[:, None]))
    for name in ("surge", "pitch"):
        k = res.output_names.index(name)
        assert np.all(np.diff(stds[:, k]) > 0) and stds[-1, k] <= ensemble[k] * (1 + 1e-12), (name, stds[:, k])
        assert stds[-1, k] == pytest.approx(ensemble[k], rel=1e-3), name
    surge = res.output_names.index("surge")
    assert stds[0, surge] < 0.7 * res.std[surge]  # a 60 s record: 0.60 of the hour's surge STD (coarse mesh)


def test_onshore_del_below_every_floating_del(solved):
    for v in WIND_SPEEDS:
        land = solved["onshore"][v].cases
        for name in ("optimum", "deep"):
            sea = solved[name][v].cases
            for a, b in zip(land, sea):
                assert a.del_tower_base < b.del_tower_base, (v, a.del_tower_base, b.del_tower_base)


def test_gains_differ_between_deep_and_shallow(solved):
    """The paper's point that each design needs its own controller: the tuned bandwidth and
    gains differ between the deep- and shallow-draft hulls at every above-rated wind speed."""
    for v in WIND_SPEEDS:
        g_opt, g_deep = solved["optimum"][v].gains, solved["deep"][v].gains
        assert g_opt.region == g_deep.region
        if g_opt.region == "above":
            assert abs(g_opt.ki - g_deep.ki) > 0.05 * abs(g_opt.ki), v
            assert g_opt.bandwidth != g_deep.bandwidth


def test_bad_sea_state_and_coarse_grid_are_errors(optimum):
    with pytest.raises(InputError, match="significant_wave_height"):
        LoadCase(13.9, -1.0, 9.5, 1.0)
    with pytest.raises(InputError, match="peak_period"):
        LoadCase(13.9, 3.0, -2.0, 1.0)
    coarse = np.geomspace(0.002, 1.2, 60)
    with pytest.raises(InputError, match="frequency"):
        check_response_grid(coarse, 9.6 * math.pi / 30)
    short = response_frequency_grid(f_max=0.8)  # beyond 3P (0.48 Hz), short of 6P (0.96 Hz)
    with pytest.raises(InputError, match="beyond 6P = 0.96 Hz"):
        check_response_grid(short, 9.6 * math.pi / 30)
    check_response_grid(response_frequency_grid(), 9.6 * math.pi / 30)  # the default reaches 1.2 Hz
    with pytest.raises(InputError, match="frequency"):
        solve_wind_speed(optimum, _cases(13.9), frequency=coarse)


def test_drift_follows_the_closed_loop_motion(optimum, solved):
    """Each case's surge drift is re-evaluated with the closed loop's own RAO inside the drag
    fixed point (model.frequency_domain.SlowDrift). Checks: the stored D is the one of the final
    closed loop; the closed loop's surge RAO has the phase and size of the hydrodynamics' own
    free-floating RAO where both are inertia-dominated (a lost conjugation between the Laplace and
    Capytaine conventions flips its phase); in short waves, where the hull hardly moves, D tends to
    the hydrodynamics' drift; in long waves, where it moves, it differs."""
    from hydro_fixtures import coarse_hydro_dataset
    from model.drag import drag_wave_excitation
    from model.frequency_domain import FORCE_INPUTS, PLATFORM_STATES, _Resolvent
    from model.hydrodynamics import drift_from_quadratic_form
    from model.load_case import mean_drift_force, slow_drift_following_motion

    ds = coarse_hydro_dataset(24.0, 4.5)
    hydro = optimum.hydro
    free_surge = ds["drift_motion_rao"].sel(radiating_dof="Surge").values  # Capytaine convention
    for v in (10.3, 13.9, 22.1):
        lin, _ = linear_model(optimum, v)
        result = solved["optimum"][v]
        for res in result.cases:
            cl = closed_loop(with_linear_damping(lin, res.platform_damping), res.gains)
            drift = slow_drift_following_motion(res.case, hydro, optimum.nodes, res.frequency)
            np.testing.assert_allclose(drift.coefficient(cl, optimum.nodes, res.node_damping), res.drift_coefficient,
                                       rtol=1e-9, atol=1e-9 * np.abs(res.drift_coefficient).max())
            assert res.mean_drift_force == pytest.approx(mean_drift_force(res.case, hydro, drift_coefficient=res.drift_coefficient,
                                                                          drift_omega=res.drift_omega))
            np.testing.assert_array_equal(res.drift_omega, drift.omega)
            force = drift.wave_force + drag_wave_excitation(optimum.nodes, res.node_damping, drift.node_water_velocity)
            u = np.zeros((drift.omega.size, cl.bd.shape[1]), complex)
            u[:, FORCE_INPUTS] = force
            rao = _Resolvent(cl.a, cl.bd, drift.omega).apply(u, [cl.state_names.index(n) for n in PLATFORM_STATES])
            # D is the quadratic form of the RAO in Capytaine's convention (the conjugate of ours).
            np.testing.assert_allclose(drift_from_quadratic_form(drift.quadratic_form, np.conj(rao)), res.drift_coefficient,
                                       rtol=1e-9, atol=1e-9 * np.abs(res.drift_coefficient).max())
            # on the panel-code frequencies, which the drift grid contains, the inputs are the panel code's
            at_panel = np.isin(drift.omega, hydro.omega)
            np.testing.assert_array_equal(drift.omega[at_panel], hydro.omega)
            np.testing.assert_allclose(drift.quadratic_form[at_panel], hydro.drift_quadratic_form, rtol=1e-12)
            rao, coefficient = rao[at_panel], res.drift_coefficient[at_panel]
            band = hydro.omega >= 0.7
            ratio = np.conj(rao[band, 0]) / free_surge[band]
            # Inertia-dominated, |RAO| ~ 1 / (m11 + A11): the coupled model holds A11 at the reference
            # frequency, the free RAO uses A11(omega), which has a resonance trough near 1.36 rad/s
            # (docs/hydrodynamics.md); divide that known difference out before comparing sizes.
            m11 = ds["inertia_matrix"].sel(influenced_dof="Surge", radiating_dof="Surge").item()
            a11 = ds["added_mass"].sel(influenced_dof="Surge", radiating_dof="Surge").values[band]
            a11_ref = ds["reference_added_mass"].sel(influenced_dof="Surge", radiating_dof="Surge").item()
            inertia = (m11 + a11) / (m11 + a11_ref)
            assert np.all(np.abs(np.abs(ratio) / inertia - 1) < 0.1), np.abs(ratio) / inertia  # measured <= 7.4 %
            assert np.all(np.abs(np.degrees(np.angle(ratio))) < 20), np.degrees(np.angle(ratio))
            short = hydro.omega >= 2.0
            np.testing.assert_allclose(coefficient[short], hydro.mean_drift[short], rtol=0.03)
        # Long-period sea states: the drag-damped closed loop lowers the mean drift (measured:
        # -13 to -30 % at Tp = 11-15 s on the paper grid's hydrodynamics).
        longest = result.cases[-1]
        assert longest.mean_drift_force < 0.95 * mean_drift_force(longest.case, hydro)


def test_drift_grid_resolves_the_heave_resonance(optimum, solved):
    """The drift that follows the motion is evaluated on drift_frequency_grid (0.01 rad/s): the
    mean drift force of the longest sea state at 22.1 m/s equals, within 1 %, the one with the
    same RAO on a grid 4x finer; on the 0.063 rad/s panel-code grid alone it does not (found in
    review 2026-12-16: the heave resonance is narrower than the panel grid's step)."""
    from model.frequency_domain import SlowDrift
    from model.load_case import interpolate_complex, mean_drift_force, slow_drift_following_motion

    hydro = optimum.hydro
    lin, _ = linear_model(optimum, 22.1)
    res = solved["optimum"][22.1].cases[-1]
    cl = closed_loop(with_linear_damping(lin, res.platform_damping), res.gains)
    default = slow_drift_following_motion(res.case, hydro, optimum.nodes, res.frequency)

    def drift_force_on(omega):
        from model.drag import wave_particle_velocity

        grid = SlowDrift(omega, interpolate_complex(omega, hydro.omega, hydro.drift_quadratic_form),
                         interpolate_complex(omega, hydro.omega, hydro.excitation),
                         wave_particle_velocity(optimum.nodes, omega, hydro.water_depth),
                         default.newman_omega, default.newman_spectrum, default.response_frequency)
        coefficient = grid.coefficient(cl, optimum.nodes, res.node_damping)
        return mean_drift_force(res.case, hydro, drift_coefficient=coefficient, drift_omega=omega)

    fine = drift_force_on(np.linspace(hydro.omega[0], hydro.omega[-1], 4 * default.omega.size))
    assert res.mean_drift_force == pytest.approx(fine, rel=0.01)
    assert abs(drift_force_on(hydro.omega) / fine - 1) > 0.01


def test_drift_of_the_hydrodynamics_when_asked(optimum):
    """drift_follows_motion=False keeps the hydrodynamics' free-floating drift."""
    from model.load_case import mean_drift_force

    res = solve_wind_speed(optimum, _cases(13.9), drift_follows_motion=False).cases[2]
    np.testing.assert_array_equal(res.drift_coefficient, optimum.hydro.mean_drift)
    np.testing.assert_array_equal(res.drift_omega, optimum.hydro.omega)
    assert res.mean_drift_force == pytest.approx(mean_drift_force(res.case, optimum.hydro))


@pytest.mark.parametrize("bad", [dict(max_iterations=0), dict(max_iterations=2.5), dict(relaxation=0.0),
                                 dict(relaxation=1.5), dict(tolerance=-1e-3), dict(initial_velocity_std=float("nan"))])
def test_drag_iteration_settings_are_range_checked(bad):
    """max_iterations = 0 used to end in an UnboundLocalError inside the fixed point."""
    from model.frequency_domain import DragIteration
    from model.validation import InputError

    with pytest.raises(InputError, match=next(iter(bad))):
        DragIteration(**bad)


def test_heave_plate_kc_is_the_one_that_set_the_drag_coefficient(optimum, solved):
    """Each case's stored heave-plate KC gives back (through Tao & Dray) the plate C_D of its
    fixed point (to the iteration's tolerance), and the clipped share counts exactly the nodes
    outside the data's KC 0.2-1.2; the coarse model's plates sit below KC 0.2 in calm seas."""
    from model.drag import HEAVE_PLATE_KC, heave_plate_drag_coefficient

    plates = optimum.nodes.kc_dependent
    seen_clipped = False
    for res in solved["optimum"].values():
        for c in res.cases:
            assert c.heave_plate_kc.shape == (int(plates.sum()),) and np.all(c.heave_plate_kc > 0)
            np.testing.assert_allclose(heave_plate_drag_coefficient(c.heave_plate_kc), c.drag_coefficients[plates], rtol=5e-3)
            outside = (c.heave_plate_kc < HEAVE_PLATE_KC[0]) | (c.heave_plate_kc > HEAVE_PLATE_KC[-1])
            assert c.heave_plate_clipped_fraction == pytest.approx(outside.mean())
            seen_clipped |= bool(outside.all())
    assert seen_clipped


def test_mean_surge_includes_the_mean_drift_offset(optimum, solved):
    """Each case's mean surge is the operating point's plus the static offset of its mean wave
    drift force: F_drift / K11 of the mooring at the mean position (waves along +x push the hull
    downwind), within 3 % (the pitch coupling of a force at the waterline adds 1 %). A sign or
    factor error in the drift offset fails it (test audit 2026-12-16: no test checked the mean
    surge)."""
    from model.mooring import mooring_stiffness

    for v in (13.9, 25.0):
        lin, _ = linear_model(optimum, v)
        names = solved["optimum"][v].cases[0].output_names
        surge, heave, pitch = (lin.output_at_operating[names.index(n)] for n in ("surge", "heave", "pitch"))
        k11 = mooring_stiffness(surge, heave, pitch)[0, 0]
        for c in solved["optimum"][v].cases:
            assert c.mean_drift_force > 0
            offset = c.mean[names.index("surge")] - surge
            assert offset == pytest.approx(c.mean_drift_force / k11, rel=0.03), (v, c.case.peak_period)


@pytest.mark.parametrize("source", ["wind", "waves", "drift"])
def test_output_variance_of_an_oscillator_under_white_forcing(source):
    """spectral_response on a single-DoF oscillator m x'' + c x' + k x = F with a white one-sided
    force spectrum S_F [N^2/Hz] through each of its three paths (wind gain, first-order wave
    force per unit amplitude, slow-drift force): the displacement variance is the closed form
    S_F / (4 c k) (int_0^inf |H|^2 domega = pi / (2 c k)), within 0.2 % on a 0.001-30 Hz grid.
    A scaled term in the output PSD fails it (test audit 2026-12-16: no variance check)."""
    from model.control import ClosedLoop, ControllerGains
    from model.frequency_domain import SeaAndWind, spectral_response

    m, k, zeta = 2.0e7, 4.0e6, 0.05  # 0.071 Hz, 5 % damped
    c = 2 * zeta * math.sqrt(k * m)
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    bd = np.zeros((2, 4))
    wind_gain, wave_force, s_force = 3.0e5, 2.0e6, 1.0e10  # [N/(m/s)], [N/m], [N^2/Hz]
    bd[1, 0] = wind_gain / m  # wind_speed -> force
    bd[1, 1] = 1.0 / m  # surge force (waves and slow drift)
    f = np.linspace(0.001, 30.0, 300_000)
    zeros = np.zeros_like(f)
    wave_force_per_amplitude = np.zeros((f.size, 3), complex)
    wave_force_per_amplitude[:, 0] = wave_force
    drift = np.zeros((f.size, 3, 3))
    env = SeaAndWind(
        frequency=f,
        wind_psd=np.full(f.size, s_force / wind_gain**2) if source == "wind" else zeros,
        wave_psd=np.full(f.size, s_force / wave_force**2) if source == "waves" else zeros,
        wave_force=wave_force_per_amplitude, node_water_velocity=np.zeros((f.size, 0)), drift_psd=drift)
    if source == "drift":
        drift[:, 0, 0] = s_force
    cl = ClosedLoop(a, bd, np.array([[1.0, 0.0]]), np.zeros((1, 4)), ("surge", "surge_rate"),
                    ("wind_speed", "wave_force_surge", "wave_force_heave", "wave_moment_pitch"), ("surge",),
                    ControllerGains("above", 0.0, 0.0, 0.0))
    resp = spectral_response(cl, env, None, None)
    assert resp.std[0] ** 2 == pytest.approx(s_force / (4 * c * k), rel=2e-3)  # measured -0.09 % (grid ends)


def _white_forced_oscillator(natural_frequency: float, damping_ratio: float, frequency: np.ndarray):
    """(closed loop, environment, variance of a one-hour record) of m x'' + c x' + k x = F with a
    white one-sided force spectrum on ``frequency``: S_F / (4 c k) less what the record window
    removes, S_F |H(0)|^2 / (2 T) (int_0^inf sinc^2(pi f T) df = 1 / (2 T))."""
    from model.control import ClosedLoop, ControllerGains
    from model.frequency_domain import RECORD_DURATION

    m, s_force = 2.0e7, 1.0e10
    k = m * (2 * math.pi * natural_frequency) ** 2
    c = 2 * damping_ratio * math.sqrt(k * m)
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    bd = np.zeros((2, 4))
    bd[1, 1] = 1.0 / m  # the surge force column, driven by the slow-drift spectrum
    zeros = np.zeros(frequency.size)
    drift = np.zeros((frequency.size, 3, 3))
    drift[:, 0, 0] = s_force
    env = SeaAndWind(frequency, zeros, zeros, np.zeros((frequency.size, 3), complex), np.zeros((frequency.size, 0)), drift)
    cl = ClosedLoop(a, bd, np.array([[1.0, 0.0]]), np.zeros((1, 4)), ("surge", "surge_rate"),
                    ("wind_speed", "wave_force_surge", "wave_force_heave", "wave_moment_pitch"), ("surge",),
                    ControllerGains("above", 0.0, 0.0, 0.0))
    return cl, env, s_force / (4 * c * k) - s_force / (2 * RECORD_DURATION * k**2)


@pytest.mark.parametrize("natural_frequency, damping_ratio, unrefined_error", [
    (0.0464, 0.0023, 0.53),  # the heave of d = 15 m, h_hp = 8 m at 5 m/s, Tp 5 s, on the log grid
    (0.0470, 0.0023, 0.37),  # the same, moved against the grid points
    (0.005, 0.02, 0.024),  # a surge resonance
    (0.301, 0.002, 0.26),  # on the uniform part of the grid
    (0.03, 0.2, None),  # a well-damped pitch mode: nothing added
])
def test_added_frequencies_resolve_a_narrow_resonance(natural_frequency, damping_ratio, unrefined_error):
    """A lightly damped oscillator under white forcing on the shared response grid with the
    points of resonance_frequencies: its one-hour variance within 5e-4 of the closed form
    (measured at most 4.0e-4, the bound of the grading on a Lorentzian being 4.1e-4), where the
    shared grid alone misses it by up to 53 % (measured; asserted above half of it)."""
    from model.frequency_domain import resonance_frequencies

    grid = response_frequency_grid()
    a = _white_forced_oscillator(natural_frequency, damping_ratio, grid)[0].a
    added = resonance_frequencies(grid, a)
    cl, env, variance = _white_forced_oscillator(natural_frequency, damping_ratio, np.union1d(grid, added))
    assert spectral_response(cl, env, None, None).std[0] ** 2 == pytest.approx(variance, rel=5e-4)
    cl, env, variance = _white_forced_oscillator(natural_frequency, damping_ratio, grid)
    shared_error = abs(spectral_response(cl, env, None, None).std[0] ** 2 / variance - 1)
    if unrefined_error is None:
        assert added.size == 0 and shared_error < 5e-4
    else:
        assert added.size > 0 and shared_error > 0.5 * unrefined_error


def _dense_grid(dm, wind_speed: float) -> np.ndarray:
    """The response grid with 32 times its log points and 0.00005 Hz steps over +-0.03 Hz of the
    wind's 3P and 6P peaks at the operating rotor speed: the reference of the refined grids."""
    rotor = linear_model(dm, wind_speed)[1].rotor_speed / (2 * math.pi)
    bands = [np.linspace(k * rotor - 0.03, k * rotor + 0.03, 1201) for k in (3, 6)]
    return np.union1d(response_frequency_grid(n_low=32 * 257), np.concatenate(bands))


def test_cases_refine_their_grid_around_narrow_resonances(deep):
    """The deep-draft design at 5 m/s (heave 0.24-1.2 % damped, surge 2.7 %): every case adds
    points, and every output STD is within 5e-4 of the solution on a grid with 32 times the log
    points and fine steps over the 3P and 6P peaks (measured 2.1e-4), where the shared grid alone
    has the heave STD 3.0 % off (measured; asserted > 1.5 %). The case's spectra on its own grid
    integrate to its STDs; psd_on gives them at the shared grid's points, within 1 % of the
    shared grid's own solution there."""
    cases = _cases(5.0)
    grid = response_frequency_grid()
    refined = solve_wind_speed(deep, cases)
    shared = solve_wind_speed(deep, cases, refine_grid=False)
    reference = solve_wind_speed(deep, cases, frequency=_dense_grid(deep, 5.0), refine_grid=False)
    heave = refined.cases[0].output_names.index("heave")
    for r, s, ref in zip(refined.cases, shared.cases, reference.cases):
        assert r.converged and r.added_frequencies > 0 and np.isin(grid, r.frequency).all()
        assert "still narrower than the grid" not in r.message  # resolved within the refinements allowed
        moving = ref.std > 0  # the blade pitch is still below rated
        np.testing.assert_allclose(r.std[moving], ref.std[moving], rtol=5e-4)
        # psd, frequency and std of a CaseResult belong together (not the shared grid's psd)
        np.testing.assert_allclose(np.sqrt(np.trapezoid(r.psd, r.frequency, axis=0)), r.std, rtol=1e-12)
        assert s.added_frequencies == 0 and np.array_equal(s.frequency, grid)
        on_grid = r.psd_on(grid)
        # the same points; the fixed point moved a little with the resolved heave (measured 0.23 %)
        significant = s.psd > 1e-6 * s.psd.max(axis=0)
        np.testing.assert_allclose(on_grid[significant], s.psd[significant], rtol=0.01)
    assert abs(shared.cases[0].std[heave] / reference.cases[0].std[heave] - 1) > 0.015
    with pytest.raises(ValueError, match="not on the case's grid"):
        refined.cases[0].psd_on(np.array([0.5 * (grid[300] + grid[301])]))


def test_the_rotationally_sampled_peaks_get_graded_points():
    """The 3P and 6P peaks of the rotor-effective wind (a cusp at k f_1P, 0.0013 Hz half-power
    half-width at 5 m/s) on the 0.002 Hz part of the grid: the onshore turbine's tower-base DEL
    at 5 m/s within 5e-4 of a grid with 0.00005 Hz steps there (measured 1.6e-4), where the
    shared grid alone is 6.8e-3 high (measured; asserted above 3e-3); one point on each cusp;
    none where the grid is already fine enough, none beyond it."""
    from model.environment import rotational_sampling_frequencies

    onshore = onshore_design_model()
    grid = response_frequency_grid()
    rotor = linear_model(onshore, 5.0)[1].rotor_speed
    added = rotational_sampling_frequencies(grid, 5.0, rotor)
    for k in (3, 6):
        assert np.min(np.abs(added - k * rotor / (2 * math.pi))) < 1e-15
    assert rotational_sampling_frequencies(np.linspace(0.01, 1.2, 200_001), 5.0, rotor).size == 0
    assert rotational_sampling_frequencies(np.linspace(0.01, 0.2, 100), 5.0, rotor).size == 0  # 3P = 0.3 Hz beyond
    case = _cases(5.0)[:1]
    reference = solve_wind_speed(onshore, case, frequency=_dense_grid(onshore, 5.0), refine_grid=False).cases[0]
    refined = solve_wind_speed(onshore, case).cases[0]
    shared = solve_wind_speed(onshore, case, refine_grid=False).cases[0]
    assert refined.del_tower_base == pytest.approx(reference.del_tower_base, rel=5e-4)
    assert shared.del_tower_base / reference.del_tower_base - 1 > 3e-3
    assert refined.added_frequencies == added.size  # onshore: no resonance narrower than the grid


def test_rotational_sampling_at_the_rated_speed_moves_the_wind_s_3p_peak():
    """``rotational_sampling="rated"`` (the paper's "nominal rotor speed" read literally) samples
    the wind at 9.6 rpm: below rated (5 m/s, the rotor at 6 rpm) the rotor-effective wind's 3P
    cusp moves from the rotor's 3P to the rated 3P, 0.48 Hz, and the grid is graded there; above
    rated, where the rotor turns at rated speed, the two rules are the same solve. Any other rule
    is refused by name."""
    onshore = onshore_design_model()
    rated_speed = onshore.rotor.turbine.rated_rotor_speed
    case = _cases(5.0)[:1]
    operating = solve_wind_speed(onshore, case).cases[0]
    rated = solve_wind_speed(onshore, case, rotational_sampling="rated").cases[0]
    rotor = linear_model(onshore, 5.0)[1].rotor_speed
    assert rotor < 0.7 * rated_speed
    for res, speed in ((operating, rotor), (rated, rated_speed)):
        f3p = 3 * speed / (2 * math.pi)
        assert np.min(np.abs(res.frequency - f3p)) < 1e-15  # graded onto its own 3P
    # the tower-base moment's spectrum follows the wind's 3P: at the rated 3P it is larger with "rated"
    k = rated.output_names.index("tower_base_moment")
    f3p_rated = 3 * rated_speed / (2 * math.pi)
    at = lambda res: np.interp(f3p_rated, res.frequency, res.psd[:, k])
    assert at(rated) > 10 * at(operating)
    assert rated.del_tower_base != pytest.approx(operating.del_tower_base, rel=1e-2)
    above = _cases(17.9)[:1]
    a = solve_wind_speed(onshore, above).cases[0]
    b = solve_wind_speed(onshore, above, rotational_sampling="rated").cases[0]
    np.testing.assert_array_equal(a.std, b.std)
    with pytest.raises(InputError, match="rotational_sampling"):
        solve_wind_speed(onshore, case, rotational_sampling="nominal")


def _resonance(fd, gamma):
    """The state matrix with eigenvalues -2 pi gamma +- 2 pi i fd [Hz]."""
    w = 2 * math.pi
    return np.array([[-w * gamma, -w * fd], [w * fd, -w * gamma]])


def _lorentzian_error(grid, fd, gamma):
    """Trapezoid sum of the Lorentzian 1 / (gamma^2 + (f - fd)^2) over ``grid`` against its exact integral, - 1."""
    exact = (math.atan((grid[-1] - fd) / gamma) - math.atan((grid[0] - fd) / gamma)) / gamma
    return np.trapezoid(1.0 / (gamma**2 + (grid - fd) ** 2), grid) / exact - 1


def test_a_resonance_inside_another_s_refined_band_is_graded_for_itself():
    """A grid refined around one resonance (0.046 Hz, gamma 1e-4 Hz) holds, 0.025 Hz either side,
    points graded for it, among which a second, narrower resonance (gamma 3e-5 Hz) can fall into
    an interval far too coarse or, beside a response-grid point, a very short one: judged by the
    interval at its peak alone it passed unrefined at 37 of 2001 positions, up to +544 % off
    (found in review), and without points of its own it is up to +950 % off.
    resonance_frequencies judges every interval of its band against its own grading, and after
    its points the trapezoid sum of each is within 5e-4 (measured 4.2e-4). The
    first resonance on its own refined grid needs nothing; moved by half its half-width it needs
    nothing; moved by two, or twice as narrow, it is graded again."""
    from model.frequency_domain import resonance_frequencies

    resonance, error = _resonance, _lorentzian_error

    base = response_frequency_grid()
    refined = np.union1d(base, resonance_frequencies(base, resonance(0.046, 1e-4)))
    assert abs(error(refined, 0.046, 1e-4)) < 5e-4
    assert resonance_frequencies(refined, resonance(0.046, 1e-4), base).size == 0
    assert resonance_frequencies(refined, resonance(0.046 + 0.5e-4, 1e-4), base).size == 0
    assert resonance_frequencies(refined, resonance(0.046 + 2e-4, 1e-4), base).size > 0
    assert resonance_frequencies(refined, resonance(0.046, 0.5e-4), base).size > 0
    before, after = [], []
    for fd in np.linspace(0.021, 0.071, 2001):
        before.append(abs(error(refined, fd, 3e-5)))
        after.append(abs(error(np.union1d(refined, resonance_frequencies(refined, resonance(fd, 3e-5), base)), fd, 3e-5)))
    assert max(before) > 1.0 and max(after) < 5e-4


def test_a_resonance_that_moved_a_little_on_its_refined_grid_is_resolved_at_the_band_edges():
    """The drag fixed point re-solved on a refined grid moves a resonance by a fraction of its
    half-width. Over 0.01-0.07 Hz (61 positions), gamma 2e-4 to 1.5e-3 Hz and moves of +-1/2 and
    +1/4 half-width (732 cases), a resonance on the grid refined for its first position is judged
    resolved in at least 99 % of them (measured 729), and each judged resolved is within 1e-3 in
    its Lorentzian's trapezoid sum (measured 5.9e-4). Where the band's edge meets the log grid's
    coarser step above the peak, the grading asks for more than the step it grades down from; the
    check leaves those intervals to the grid. Judged without that exemption, 51 of the 732 (7 %)
    would never count as resolved, as three paper-study cases did after three refinements
    (2026-12-25, commit daccccb; mutation review)."""
    from model.frequency_domain import resonance_frequencies

    resonance, error = _resonance, _lorentzian_error

    base = response_frequency_grid()
    resolved, total, worst = 0, 0, 0.0
    for fd in np.linspace(0.01, 0.07, 61):
        for gamma in (2e-4, 5e-4, 1e-3, 1.5e-3):
            refined = np.union1d(base, resonance_frequencies(base, resonance(fd, gamma)))
            for move in (0.25, 0.5, -0.5):
                moved = fd + move * gamma
                total += 1
                if resonance_frequencies(refined, resonance(moved, gamma), base).size == 0:
                    resolved += 1
                    worst = max(worst, abs(error(refined, moved, gamma)))
    assert total == 732 and resolved >= 0.99 * total, resolved
    assert worst < 1e-3, worst


def test_a_case_whose_resonance_outruns_the_refinements_says_so(deep, monkeypatch):
    """With no refinement allowed, a case with a narrow resonance keeps the grid it started on (the
    shared one with the 3P and 6P points) and says so in its message; it is still a result (a
    warning, not a failure)."""
    import model.load_case as load_case
    from model.environment import rotational_sampling_frequencies

    monkeypatch.setattr(load_case, "MAX_GRID_REFINEMENTS", 0)
    case = solve_wind_speed(deep, _cases(5.0)[:1]).cases[0]
    rotor = linear_model(deep, 5.0)[1].rotor_speed
    rotor_points = rotational_sampling_frequencies(response_frequency_grid(), 5.0, rotor)
    assert case.converged and case.added_frequencies == rotor_points.size
    assert "a resonance is still narrower than the grid after 0 refinements" in case.message


def test_controller_is_retuned_on_every_sea_state_s_drag(optimum, monkeypatch):
    """After the first pass (one model, the initial drag) each tuning gets one linear model per
    sea state, each with that case's own fixed-point drag (tuning on their weighted mean left
    cases below the pitch-damping margin, review of 2026-12-16); every final case meets it."""
    import model.load_case as load_case
    from model.control import margin_violations

    seen = []
    real = load_case.tune_controller

    def recording(models, *args, **kwargs):
        seen.append(models)
        return real(models, *args, **kwargs)

    monkeypatch.setattr(load_case, "tune_controller", recording)
    cases = _cases(17.9)
    result = solve_wind_speed(optimum, cases)
    assert len(seen) == result.outer_iterations >= 2
    assert len(seen[0]) == 1 and all(len(m) == len(cases) for m in seen[1:])
    drags = [m.a for m in seen[-1]]
    assert not np.allclose(drags[0], drags[-1])  # the sea states' drags differ
    for res in result.cases:
        assert margin_violations(with_linear_damping(linear_model(optimum, 17.9)[0], res.platform_damping), res.gains) == ""
        assert "controller margin" not in res.message


def test_a_pitch_response_past_the_fine_pitch_limit_is_flagged():
    """Just above rated wind dQ/dtheta tends to zero, the tuned gains grow and the linear model's
    blade-pitch STD exceeds the mean pitch's distance from the fine-pitch limit: the case says so
    (a warning: it stays converged). Well above rated (13.9 m/s) it does not."""
    onshore = onshore_design_model()
    near = solve_wind_speed(onshore, [LoadCase(11.43, 2.2, 8.0, 1.0)]).cases[0]
    k = near.output_names.index("blade_pitch")
    assert near.std[k] > near.mean[k] > 0 and near.converged
    assert "outside the linearisation's range" in near.message
    far = solve_wind_speed(onshore, _cases(13.9)[:1]).cases[0]
    assert far.std[k] < far.mean[k] and "linearisation" not in far.message


def test_a_calm_sea_s_slow_controller_is_flagged_by_its_rotor_speed_std(optimum):
    """In a calm sea the plates' drag no longer damps the platform-pitch mode, the sensitivity
    margin holds only for a slow PI (K_p = 0) and the rotor-speed STD passes the 10 % overspeed
    margin: the case says so (a warning: it stays converged); in the Table 6 sea (Hs 3 m) the
    PI is three times faster and the STD under 5 % (review 2026-12-25)."""
    from model.load_case import ROTOR_SPEED_STD_LIMIT

    calm = solve_wind_speed(optimum, [LoadCase(13.9, 0.05, 9.5, 1.0)])
    table6 = solve_wind_speed(optimum, [LoadCase(13.9, 3.0, 9.5, 1.0)])
    k = calm.cases[0].output_names.index("rotor_speed")
    ratio = lambda r: r.cases[0].std[k] / r.cases[0].mean[k]
    assert calm.gains.kp == 0.0 and calm.gains.bandwidth < table6.gains.bandwidth / 2
    assert ratio(calm) > ROTOR_SPEED_STD_LIMIT and calm.cases[0].converged
    assert "exceeds the 10 % overspeed margin" in calm.cases[0].message and "limited by sensitivity" in calm.cases[0].message
    assert ratio(table6) < 0.05 and "overspeed" not in table6.cases[0].message


def test_drag_iterations_count_every_pass(optimum, monkeypatch):
    """A case's ``drag_iterations`` are its drag fixed-point iterations over every drag <->
    controller pass: the sum of what each of its fixed-point solves took (until 2026-12-25 only
    the last, warm-started pass's, 1 for every case of the paper study; review)."""
    import model.load_case as load_case

    taken = []
    real = load_case.solve_drag_fixed_point

    def recording(*args, **kwargs):
        sol = real(*args, **kwargs)
        taken.append(sol.iterations)
        return sol

    monkeypatch.setattr(load_case, "solve_drag_fixed_point", recording)
    result = solve_wind_speed(optimum, _cases(17.9)[:1])
    assert result.outer_iterations >= 2 and len(taken) >= result.outer_iterations
    assert result.cases[0].drag_iterations == sum(taken) > taken[-1]


def test_a_case_whose_drag_misses_a_margin_says_so(optimum, monkeypatch):
    """Gains tuned without the margins (the grid's fastest, 0.8 rad/s, on heavy drag) are kept
    but every case whose own drag violates a margin carries the message; the result is not
    marked failed for it."""
    import model.load_case as load_case
    from model.control import TuningMargins

    real = load_case.tune_controller
    fast = TuningMargins(max_sensitivity=1e9, min_pitch_damping=-1.0, min_damping=-1.0, bandwidth_grid=(0.8,))
    monkeypatch.setattr(load_case, "tune_controller", lambda models, *a, **k: real(models, *a[:4], fast))
    result = solve_wind_speed(optimum, _cases(17.9))
    flagged = [r for r in result.cases if "controller margin not met with this case's drag" in r.message]
    assert flagged, [r.message for r in result.cases]
    assert all(r.converged for r in flagged if "unstable" not in r.message)


def test_a_two_cycle_of_the_tuning_keeps_the_slower_gains(optimum, monkeypatch):
    """When the drag of one tuning admits the other's bandwidth and back, the iteration stops at
    the slower of the two with a message, instead of failing every case after max_outer passes."""
    import model.load_case as load_case
    from model.control import TuningMargins

    real = load_case.tune_controller
    calls = []

    def alternating(models, *args):
        calls.append(1)
        grid = (0.12,) if len(calls) % 2 else (0.15,)
        return real(models, *args[:4], TuningMargins(max_sensitivity=1e9, min_pitch_damping=-1.0, bandwidth_grid=grid))

    monkeypatch.setattr(load_case, "tune_controller", alternating)
    result = solve_wind_speed(optimum, _cases(17.9))
    assert result.converged and result.outer_iterations == 3
    assert result.gains.bandwidth == pytest.approx(0.12)
    assert all(r.gains.bandwidth == pytest.approx(0.12) for r in result.cases)
    assert all("alternated between omega_c 0.15 and 0.12" in r.message for r in result.cases)


def test_reference_controller_is_used_as_given_and_its_instability_fails_the_cases(deep):
    """controller="reference": the DTU gains at the operating pitch, no retuning (one pass); on
    d = 15 m, h_hp = 4.5 m at 13.9 m/s they leave the loop unstable with every sea state's
    fixed-point drag, so every case is flagged, never returned as converged."""
    from model.control import reference_gains

    cases = [c for c in paper_load_cases() if c.wind_speed == 13.9]
    result = solve_wind_speed(deep, cases, controller="reference")
    lin, op = linear_model(deep, 13.9)
    expected = reference_gains(lin, op.pitch, "above")
    assert (result.gains.kp, result.gains.ki) == (expected.kp, expected.ki)
    assert result.gains.limited_by == "reference" and result.outer_iterations == 1
    for c in result.cases:
        assert not c.converged and "closed loop unstable" in c.message
        assert (c.gains.kp, c.gains.ki) == (expected.kp, expected.ki)
    onshore = solve_wind_speed(onshore_design_model(), cases, controller="reference")
    assert onshore.gains.limited_by == "reference" and all(c.converged for c in onshore.cases)
    with pytest.raises(InputError, match="controller"):
        solve_wind_speed(onshore_design_model(), cases, controller="dtu")
