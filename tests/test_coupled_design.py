"""The coupled model of real designs: static equilibrium at rated wind, modes across the grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydro_fixtures import COARSE_MESH, coarse_design_model
from model.coupled import modal_analysis
from model.hull import design_platform, paper_grid
from model.validation import InfeasibleDesignError
from model.system import linear_model
from model.environment import paper_load_cases
from model.load_case import solve_wind_speed


def test_mean_pitch_at_rated_wind():
    """Finding (docs/response.md): the paper quotes ~3 deg at rated; with C55 = 2.255e9 N m/rad and
    the DTU 10 MW's rated thrust (1.59 MN at 11.4 m/s; 1.545 MN at the 11.29 m/s inflow the
    tilted rotor sees on the pitched platform) acting ~110 m above the fairleads, the static
    balance of the trimmed platform gives 4.04 deg on the default mesh (3 deg would need ~1.15 MN of thrust (the
    balance is linear in it), or a mooring pitch stiffness of ~8e8 N m/rad, 17x what the catenary
    lines give)."""
    dm = coarse_design_model(24.0, 4.5)
    lin, op = linear_model(dm, 11.4)
    beta = lin.operating.mean_pitch
    assert 3.8 < math.degrees(beta) < 4.5
    assert op.thrust == pytest.approx(1.545e6, rel=0.02)  # regression pin: this model's BEM at 11.29 m/s
    assert op.wind_speed == pytest.approx(11.4 * math.cos(math.radians(5.0) + beta) / math.cos(math.radians(5.0)), rel=2e-3)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="known disagreement, docs/response.md finding 1: the static balance "
                   "gives 4.04 deg (the rated thrust, 1.545 MN at the tilted rotor's inflow, HAWCStab2's at 11 m/s too)")
def test_mean_pitch_at_rated_wind_in_the_acceptance_band():
    """The acceptance: optimum at rated wind (11.4 m/s), mean platform pitch 2.5-3.5 deg."""
    lin, _ = linear_model(coarse_design_model(24.0, 4.5), 11.4)
    assert 2.5 <= math.degrees(lin.operating.mean_pitch) <= 3.5


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="known disagreement, docs/response.md finding 2: the d = 15 m hull's "
                   "pitch inertia puts its open-loop pitch mode at 0.027-0.031 Hz, below 0.03 Hz away from rated")
def test_deep_draft_pitch_frequency_in_the_acceptance_band():
    """The acceptance: platform-pitch natural frequency between 0.03 and 0.05 Hz for every grid
    design; tested on the design that misses it, the deep-draft d = 15 m, h_hp = 4.5 m, over the
    operating range (open loop; measured 0.0281 / 0.0315 / 0.0277 / 0.0268 Hz)."""
    dm = coarse_design_model(15.0, 4.5)
    for v in (4.0, 11.4, 13.9, 25.0):
        lin, _ = linear_model(dm, v)
        pitch = [m for m in modal_analysis(lin.a, lin.state_names, lin.mass_diagonal) if m.name == "pitch"]
        if not pitch:  # a precondition, not the acceptance's miss
            pytest.fail(f"no pitch mode at {v} m/s")
        assert 0.03 <= pitch[0].frequency_hz <= 0.05, (v, pitch[0].frequency_hz)


def test_platform_modes_of_the_optimum():
    dm = coarse_design_model(24.0, 4.5)
    lin, _ = linear_model(dm, 13.9)
    modes = {m.name: m for m in modal_analysis(lin.a, lin.state_names, lin.mass_diagonal)}
    assert 0.03 < modes["pitch"].frequency_hz < 0.05
    assert 0.004 < modes["surge"].frequency_hz < 0.01  # 100-250 s, a moored semi
    assert 0.04 < modes["heave"].frequency_hz < 0.08  # 12-25 s
    assert 0.5 < modes["tower"].frequency_hz < 0.8  # floating tower with the platform free


@pytest.mark.parametrize("wind,frequency", [(8.0, 0.03), (13.9, 0.03), (20.0, 0.05)])
def test_linear_and_nonlinear_sine_responses_of_the_optimum_agree(wind, frequency):
    """The acceptance's linearisation check on a real design (the optimum, open loop: torque and
    blade-pitch demand held): a 0.1 m/s wind sine over four periods, the nonlinear response (less
    its free drift from the equilibrium, at most 8e-5 m in surge) against the linear model's.
    Surge, pitch, tower and rotor speed agree to 1 % of their peak (measured 2026-12-24:
    0.10-0.90 %; at 0.2 m/s 0.2-1.8 %, so "small" matters); the difference is the nonlinearity,
    since it scales with the amplitude (10x less at 0.01 m/s, every state; a linearisation error
    would not shrink). Heave is in the scaling check only: its linear response to wind is small,
    so its quadratic part is 0.7-11 % of it at 0.1 m/s."""
    from scipy.integrate import solve_ivp

    from model.structure import state_derivative

    dm = coarse_design_model(24.0, 4.5)
    lin, _ = linear_model(dm, wind)
    eq = lin.operating
    end = 4.0 / frequency
    t = np.linspace(0.0, end, 801)
    tol = dict(t_eval=t, rtol=1e-10, atol=1e-13, method="DOP853")

    def gust(amplitude):
        return lambda tt: np.array([amplitude * math.sin(2 * math.pi * frequency * tt), 0.0, 0.0, 0.0])

    def nonlinear(dist):
        return solve_ivp(lambda tt, x: state_derivative(dm.turbine, x, eq.inputs, eq.disturbances + dist(tt)),
                         (0.0, end), eq.state, **tol).y

    states = [lin.state_names.index(n) for n in ("surge", "heave", "pitch", "tower", "rotor_speed")]
    free = nonlinear(gust(0.0))
    errors = {}
    for amplitude in (0.1, 0.01):
        nl = (nonlinear(gust(amplitude)) - free)[states]
        ln = solve_ivp(lambda tt, x: lin.a @ x + lin.bd @ gust(amplitude)(tt), (0.0, end), np.zeros(lin.a.shape[0]), **tol).y[states]
        errors[amplitude] = dict(zip(("surge", "heave", "pitch", "tower", "rotor_speed"),
                                     np.abs(nl - ln).max(axis=1) / np.abs(nl).max(axis=1)))
    for name in ("surge", "pitch", "tower", "rotor_speed"):
        assert errors[0.1][name] < 0.01, (name, errors[0.1])
    for name, error in errors[0.01].items():
        assert error < 0.15 * errors[0.1][name], (name, errors)


@pytest.mark.slow
def test_every_grid_design_is_stable_with_its_tuned_controller():
    """Every feasible grid design at every above-rated wind speed of Table 6: a tuned controller,
    a stable closed loop (drag fixed point included) and a pitch mode between 0.02 and 0.05 Hz
    (deep drafts sit at 0.023-0.03 Hz, below the paper's ~0.04 Hz: docs/response.md)."""
    cases = paper_load_cases()
    infeasible = []
    for d, h in paper_grid():
        try:
            design = design_platform(d, h)
        except InfeasibleDesignError:
            infeasible.append((d, h))
            continue
        # every feasible design is checked: the coarse mesh must resolve each plate's step
        assert COARSE_MESH <= 0.99 * (design.heave_plate_radius - design.column_radius), (d, h)
        dm = coarse_design_model(d, h)
        for v in (13.9, 17.9, 22.1, 25.0):
            result = solve_wind_speed(dm, [c for c in cases if c.wind_speed == v])
            assert result.converged and all(c.converged for c in result.cases), (d, h, v)
            lin, _ = linear_model(dm, v)
            pitch = [m for m in modal_analysis(lin.a, lin.state_names, lin.mass_diagonal) if m.name == "pitch"][0]
            assert 0.02 < pitch.frequency_hz < 0.05, (d, h, v, pitch)
    assert infeasible == [(15.0, 1.0)]  # the one design deeper than 80 m (docs/hull.md)


@pytest.mark.parametrize("wind", [4.0, 7.1, 13.9, 25.0])
def test_linearisation_point_is_a_torque_balance(wind):
    """The operating point of linear_model is the schedule at the inflow the tilted rotor sees at
    the mean platform pitch, so the rotor does not accelerate there (with the schedule of the
    horizontal wind the aerodynamic torque would fall short of the generator torque: the inflow
    is v cos(chi + beta + phi' x_t) / cos chi, 0.3-0.8 % below v)."""
    from hydro_fixtures import coarse_design_model
    from model.structure import state_derivative
    from model.system import linear_model

    dm = coarse_design_model(24.0, 4.5)
    lin, op = linear_model(dm, wind)
    eq = lin.operating
    rotor_acceleration = state_derivative(dm.turbine, eq.state, eq.inputs, eq.disturbances)[8]
    # generator torque / drivetrain inertia is ~0.06-0.1 rad/s^2: a 1 % imbalance is ~1e-3
    assert abs(rotor_acceleration) < 1e-6
    assert op.wind_speed < wind


def test_linear_model_at_the_ends_of_the_wind_range():
    """At cut-in (4 m/s) and cut-out (25 m/s), floating and onshore, the operating point is the
    schedule's at the tilted inflow and a torque balance. (Down to 3 m/s, as before 2026-12-16,
    the inflow 2.99 m/s had to be clipped to the schedule's 3 m/s, which left a 0.5 % torque
    imbalance; below cut-in the turbine does not operate.)"""
    from hydro_fixtures import coarse_design_model
    from model.structure import state_derivative
    from model.system import linear_model, onshore_design_model

    for dm in (coarse_design_model(24.0, 4.5), onshore_design_model()):
        for wind in (4.0, 25.0):
            lin, op = linear_model(dm, wind)
            eq = lin.operating
            assert 3.0 <= op.wind_speed <= wind
            assert abs(state_derivative(dm.turbine, eq.state, eq.inputs, eq.disturbances)[8]) < 1e-6


def test_optional_radiation_damping_is_the_reference_frequency_value():
    """Off by default (the paper neglects it); with the option the surge-heave-pitch block of
    B solved at the reference frequency 2 pi / 10 s, the frequency of the constant added mass
    (its symmetric part, made passive: here its surge-pitch block is a hair indefinite, an
    eigenvalue of -6.9e3 against 1.6e9, which the projection lifts to zero)."""
    import numpy as np

    from hydro_fixtures import coarse_hydro_dataset
    from model.system import HydroCoefficients, design_model, passive_damping

    ds = coarse_hydro_dataset(24.0, 4.5)
    hydro = HydroCoefficients.from_dataset(ds)
    design = design_platform(24.0, 4.5)
    dofs = ["Surge", "Heave", "Pitch"]
    raw = ds["reference_radiation_damping"].sel(influenced_dof=dofs, radiating_dof=dofs).values
    symmetric = 0.5 * (raw + raw.T)  # the symmetric part (test_the_model_takes_the_symmetric_part...)
    assert np.all(design_model(design, hydro).turbine.linear_damping == 0.0)
    damped = design_model(design, hydro, include_radiation_damping=True).turbine.linear_damping
    np.testing.assert_allclose(damped, passive_damping(symmetric), rtol=1e-12)
    assert np.abs(damped - symmetric).max() < 1e-5 * np.abs(symmetric).max()  # a round-off's correction
    values = np.linalg.eigvalsh(damped)
    assert values.min() >= -1e-9 * values.max()  # passive: the indefinite surge-pitch block lifted
    assert ds.attrs["reference_omega"] == pytest.approx(2 * math.pi / 10.0)
    assert not np.any(np.isclose(hydro.omega, ds.attrs["reference_omega"]))  # not a grid point: solved there


def test_optional_radiation_damping_is_made_passive_where_the_panel_b33_is_negative():
    """Near the heave cancellation the panel B33 can be slightly negative (d = 24 m, h_hp = 1 m:
    -8.4e4 N s/m at 2 pi / 10 s on the default mesh); the model takes the nearest positive
    semi-definite matrix: no negative eigenvalue, the passive directions' energy unchanged, and a
    matrix that is already passive taken as it is."""
    import dataclasses

    import numpy as np

    from hydro_fixtures import coarse_hydro_dataset
    from model.system import HydroCoefficients, design_model, passive_damping

    b = np.array([[7.6e6, 0.0, -2.0e7], [0.0, -8.4e4, 0.0], [-2.0e7, 0.0, 1.6e9]])  # the measured B33, a passive rest
    projected = passive_damping(b)
    values = np.linalg.eigvalsh(projected)
    assert values.min() >= -1e-9 * values.max()
    assert projected[1, 1] == pytest.approx(0.0, abs=1e-6) and projected[1, 0] == 0.0 and projected[1, 2] == 0.0
    np.testing.assert_allclose(projected[np.ix_([0, 2], [0, 2])], b[np.ix_([0, 2], [0, 2])], rtol=1e-12)
    passive = np.array([[2.0, 0.5, 0.0], [0.5, 1.0, 0.0], [0.0, 0.0, 3.0]])
    assert np.array_equal(passive_damping(passive), passive)
    # a coupled indefinite surge-pitch block (positive diagonal): the projection keeps the positive
    # eigen-direction only, lambda_1 v_1 v_1^T (clipping the diagonal would change nothing here)
    angle, positive, negative = 0.3, 5.0e6, -0.4e6
    v1, v2 = np.array([math.cos(angle), 0.0, math.sin(angle)]), np.array([-math.sin(angle), 0.0, math.cos(angle)])
    coupled = positive * np.outer(v1, v1) + negative * np.outer(v2, v2) + np.diag([0.0, 2.0e5, 0.0])
    assert np.all(np.diag(coupled) > 0)
    expected = positive * np.outer(v1, v1) + np.diag([0.0, 2.0e5, 0.0])
    np.testing.assert_allclose(passive_damping(coupled), expected, atol=1e-9 * positive)
    hydro = HydroCoefficients.from_dataset(coarse_hydro_dataset(24.0, 4.5))
    negative = dataclasses.replace(hydro, reference_radiation_damping=b)
    damped = design_model(design_platform(24.0, 4.5), negative, include_radiation_damping=True).turbine.linear_damping
    np.testing.assert_allclose(damped, projected, rtol=1e-12)


@pytest.mark.parametrize("wind", [3.5, 25.5, float("nan")])
def test_linear_model_outside_cut_in_to_cut_out_is_refused(wind):
    """Cut-in 4 m/s to cut-out 25 m/s: below cut-in the tilted rotor's inflow leaves the steady
    schedule's range, so no torque balance exists to linearise about."""
    from model.system import linear_model
    from model.validation import InputError

    with pytest.raises(InputError, match="wind_speed"):
        linear_model(coarse_design_model(24.0, 4.5), wind)


def test_static_equilibrium_is_judged_by_its_residual_not_by_fsolve_s_flag(monkeypatch):
    """Started within rounding of the root (the operating-point iteration of linear_model
    restarts from the last pass), fsolve can report "not making good progress" (ier = 5) at a
    residual of 1e-16; that used to be raised as a failure, which cost the paper study d = 16 m,
    h_hp = 4.5 m at 25 m/s (2026-12-16). fsolve is wrapped here to report that flag on a true root,
    and to report success on a point that is not one."""
    import model.coupled as coupled
    from model import rotor

    turbine = coarse_design_model(24.0, 4.5).turbine
    op = rotor.steady_operation(25.0)
    eq = coupled.static_equilibrium(turbine, 25.0, op.rotor_speed, op.pitch, op.generator_torque)
    real_fsolve = coupled.fsolve

    def no_progress(*args, **kwargs):
        q, info, _ier, _msg = real_fsolve(*args, **kwargs)
        return q, info, 5, "The iteration is not making good progress"

    monkeypatch.setattr(coupled, "fsolve", no_progress)
    again = coupled.static_equilibrium(turbine, 25.0, op.rotor_speed, op.pitch, op.generator_torque, eq.state[:4])
    np.testing.assert_allclose(again.state, eq.state, rtol=1e-9, atol=1e-12)

    def false_success(func, start, **kwargs):
        return np.asarray(start, float) + 0.5, {}, 1, "The solution converged."

    monkeypatch.setattr(coupled, "fsolve", false_success)
    with pytest.raises(RuntimeError, match="static equilibrium not found"):
        coupled.static_equilibrium(turbine, 25.0, op.rotor_speed, op.pitch, op.generator_torque, eq.state[:4])


def test_the_model_takes_the_symmetric_part_of_the_panel_added_mass():
    """The panel solution's A15 and A51 differ by discretisation error (coarse mesh: checked
    below to be non-zero); the low-order model uses (A + A^T) / 2, so its mass matrix is symmetric."""
    from hydro_fixtures import coarse_hydro_dataset
    from model.system import HydroCoefficients

    ds = coarse_hydro_dataset(24.0, 4.5)
    raw = ds["reference_added_mass"].sel(influenced_dof=["Surge", "Heave", "Pitch"], radiating_dof=["Surge", "Heave", "Pitch"]).values
    assert abs(raw[0, 2] - raw[2, 0]) > 1e-3 * abs(raw[0, 2])
    hc = HydroCoefficients.from_dataset(ds)
    for m in (hc.reference_added_mass, *hc.added_mass, *hc.radiation_damping):
        assert np.array_equal(m, m.T)
    assert hc.reference_added_mass[0, 2] == pytest.approx(0.5 * (raw[0, 2] + raw[2, 0]), rel=1e-12)
    assert hc.reference_added_mass[0, 0] == raw[0, 0]


def test_ballast_trims_the_platform_upright_without_wind():
    """Paper Sec. 3.1: "ballasting is such that zero trim is achieved". Without aerodynamic
    loads the optimum floats level: the platform CoG sits just downwind of the axis so that its
    moment cancels the RNA's upwind offset (without the trim: -0.11 deg)."""
    import dataclasses

    from model.coupled import static_equilibrium

    dm = coarse_design_model(24.0, 4.5)
    still = dataclasses.replace(dm.turbine, aero_loads=lambda v, omega, theta: (0.0, 0.0))
    op = static_equilibrium(still, wind_speed=0.0, rotor_speed=0.0, blade_pitch=0.0, generator_torque=0.0)
    # what is left (-3.8e-5 rad) is the tower's own bending under the offset RNA (x_t ~ -1 cm)
    assert abs(op.mean_pitch) < 1e-4
    mass_moment = still.platform_mass * still.platform_cog_x + still.rna_mass * still.rna_offset_x
    assert mass_moment == pytest.approx(0.0, abs=1e-6 * still.rna_mass)
    assert 0.005 < still.platform_cog_x < 0.03  # centimetres, downwind
    untrimmed = static_equilibrium(dataclasses.replace(still, platform_cog_x=0.0), 0.0, 0.0, 0.0, 0.0)
    assert math.degrees(untrimmed.mean_pitch) == pytest.approx(-0.11, abs=0.02)


def test_the_design_models_rotor_sets_its_operating_points():
    """The rotor (model.rotor.RotorAerodynamics) travels with the design model: with the
    reference's tracking TSR 8.5 (on the committed table, to keep the test fast; the HAWC2
    relation's surfaces take the same path) the linear model at 8 m/s runs at TSR 8.5, at its
    best pitch there (1.39 deg) with more thrust (Ct 0.809 against the default's 0.792 at its Cp
    optimum, TSR 7.30); the onshore model likewise; the nonlinear model's aerodynamic loads are the
    same rotor's; a rotor made for another turbine is refused."""
    from model.rotor import default_rotor_aerodynamics, rotor_aerodynamics
    from model.system import design_model, onshore_design_model
    from hydro_fixtures import coarse_hydro_dataset
    from model.system import HydroCoefficients

    tracking = rotor_aerodynamics("buhl", 8.5)
    hydro = HydroCoefficients.from_dataset(coarse_hydro_dataset(24.0, 4.5))
    plain = design_model(design_platform(24.0, 4.5), hydro)
    other = design_model(design_platform(24.0, 4.5), hydro, rotor=tracking)
    assert plain.rotor is default_rotor_aerodynamics() and other.rotor is tracking
    _, op_plain = linear_model(plain, 8.0)
    _, op_other = linear_model(other, 8.0)
    assert op_other.tsr == pytest.approx(8.5, rel=1e-9) and op_plain.tsr == pytest.approx(7.30, abs=0.01)
    assert op_other.ct == pytest.approx(0.809, abs=0.003) and op_plain.ct == pytest.approx(0.792, abs=0.003)
    assert other.turbine.aero_loads(8.0, op_other.rotor_speed, 0.0) == tracking.aero_loads(8.0, op_other.rotor_speed, 0.0)
    _, op_onshore = linear_model(onshore_design_model(rotor=tracking), 8.0)
    assert op_onshore.tsr == pytest.approx(8.5, rel=1e-9)
    import dataclasses

    from model.turbine import DTU10MW

    other_turbine = dataclasses.replace(DTU10MW(), min_rotor_speed=0.5)
    with pytest.raises(ValueError, match="another turbine"):
        design_model(design_platform(24.0, 4.5), hydro, rotor=tracking, turbine=other_turbine)
