"""Nonlinear equations of motion: energy conservation, static offsets, linearisation accuracy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from model.coupled import linearize, static_equilibrium
from model.mooring import mooring_stiffness
from model.structure import N_Q, mass_matrix_and_convective, mass_points, state_derivative

from fixtures_structure import uniform_tower_model


def _energy(model, x):
    q, qd = x[:N_Q], x[N_Q : 2 * N_Q]
    mass, _ = mass_matrix_and_convective(model, q, qd)
    kinetic = 0.5 * qd @ mass @ qd + 0.5 * model.drivetrain_inertia * x[8] ** 2
    pts = mass_points(model, q[3])
    c, s = math.cos(q[2]), math.sin(q[2])
    z = q[1] - pts.xi * s + pts.zeta * c
    gravity = model.gravity * float(pts.mass @ z)
    hydro = -model.buoyancy * q[1] + 0.5 * model.heave_stiffness * q[1] ** 2 + model.pitch_buoyancy_stiffness * (1 - c)
    tower = 0.5 * (model.tower_modal_stiffness + model.tower_geometric_stiffness) * q[3] ** 2
    return kinetic + gravity + hydro + tower


def test_free_decay_conserves_energy():
    """Aerodynamics, drag, mooring and control off: the free motion after a large initial pitch,
    heave and tower deflection keeps its total energy (tests the convective terms)."""
    model = uniform_tower_model(mooring=None)
    x0 = np.zeros(11)
    x0[:4] = [2.0, 0.5, math.radians(8.0), 0.4]
    x0[4:8] = [0.3, 0.2, 0.02, 0.5]
    u = np.zeros(2)
    d = np.zeros(4)
    sol = solve_ivp(lambda t, x: state_derivative(model, x, u, d), (0, 120), x0, method="DOP853", rtol=1e-10, atol=1e-10, dense_output=False, t_eval=np.linspace(0, 120, 61))
    energies = np.array([_energy(model, x) for x in sol.y.T])
    swing = float(_energy(model, x0) - _energy(model, np.concatenate([np.zeros(8), [0, 0, 0]])))
    assert np.max(np.abs(energies - energies[0])) < 1e-6 * abs(swing)


def test_static_offset_under_horizontal_force_matches_mooring_stiffness():
    """A small constant horizontal force at the still-water origin displaces the platform so that
    the mooring's linear stiffness balances it: K11 dx + K13 dbeta = F (the hydrostatics carry
    no surge force)."""
    from scipy.optimize import fsolve

    model = uniform_tower_model(mooring="default")

    def rest(force):
        def residual(q):
            x = np.concatenate([q, np.zeros(7)])
            return state_derivative(model, x, [0.0, 0.0], [0.0, force, 0.0, 0.0])[N_Q : 2 * N_Q]

        return fsolve(residual, np.zeros(4), xtol=1e-13)

    force = 1.0e3
    q0, q1 = rest(0.0), rest(force)
    k = mooring_stiffness(q0[0], q0[1], q0[2])
    delta = q1 - q0
    assert delta[0] == pytest.approx(force / k[0, 0], rel=0.2)  # mostly surge
    assert k[0, 0] * delta[0] + k[0, 1] * delta[1] + k[0, 2] * delta[2] == pytest.approx(force, rel=2e-3)


def _pitch_step_models():
    aero = lambda v, w, th: (1.0e5 * v, 0.0)
    model = uniform_tower_model(aero=aero, mooring="default", damping=np.diag([2e5, 5e5, 2e8]))
    op = static_equilibrium(model, wind_speed=5.0, rotor_speed=0.0, blade_pitch=0.0, generator_torque=0.0)
    return model, op


def test_linear_and_nonlinear_step_responses_agree():
    """A small wind step: linear and nonlinear responses agree to 1 % of the peak over several
    platform periods."""
    model, op = _pitch_step_models()
    lin = linearize(model, op)
    dv = 0.2
    t = np.linspace(0, 150, 601)
    d_step = op.disturbances + np.array([dv, 0, 0, 0])
    nl = solve_ivp(lambda _t, x: state_derivative(model, x, op.inputs, d_step), (0, 150), op.state, t_eval=t, rtol=1e-9, atol=1e-12, method="DOP853")
    ln = solve_ivp(lambda _t, x: lin.a @ x + lin.bd @ np.array([dv, 0, 0, 0]), (0, 150), np.zeros(11), t_eval=t, rtol=1e-9, atol=1e-12, method="DOP853")
    for i in (0, 2, 3):  # surge, pitch, tower
        nonlinear = nl.y[i] - op.state[i]
        linear = ln.y[i]
        peak = np.max(np.abs(nonlinear))
        assert peak > 0
        assert np.max(np.abs(nonlinear - linear)) < 0.01 * peak


def test_onshore_tower_mode_of_the_coupled_model_equals_the_tower_fe_mode():
    """The coupled model's tower mode (generalised coordinate, point masses, the RNA offset
    turning with the top slope, P-delta) against model.tower's clamped finite-element eigenpair
    with the same RNA (0.249 Hz): to 0.5 %. Before the RNA and hub turned with the top slope the
    coupled mode was 0.259 Hz (modal mass 9 % low)."""
    from model.control import ControllerGains, closed_loop
    from model.system import default_onshore_tower, linear_model, onshore_design_model

    dm = onshore_design_model()
    lin, op = linear_model(dm, 5.0)  # below rated: small aerodynamic damping of the fore-aft mode
    cl = closed_loop(lin, ControllerGains("below", 0.0, 0.0, 2 * op.generator_torque / op.rotor_speed))
    (tower,) = [m for m in cl.modes() if m.name == "tower"]
    assert tower.frequency_hz == pytest.approx(default_onshore_tower().frequency, rel=5e-3)
    # the ground carries the RNA's offset: no ballast trim of the inert 1 kg foundation (it was
    # put 433 km downwind, harmless only while the platform stays locked; review 2026-12-17)
    assert dm.turbine.platform_cog_x == 0.0


def test_thrust_acts_along_the_tilted_shaft():
    """Upright, at rest: the thrust's generalised forces are T (cos chi, -sin chi) on surge and
    heave, and on pitch the moment of that force at the hub; the rotor sees the wind unchanged."""
    from dataclasses import replace

    from model.structure import generalised_forces, hub_kinematics

    seen = []

    def aero(v, w, th):
        seen.append(v)
        return 1.0e6, 0.0

    tilt = math.radians(5.0)
    model = replace(uniform_tower_model(aero=aero), shaft_tilt=tilt, mooring=None)
    q = np.zeros(N_Q)
    base, _, _ = generalised_forces(replace(model, aero_loads=lambda v, w, th: (0.0, 0.0)), q, np.zeros(N_Q), 1.0, 0.0, 11.0, np.zeros(3))
    force, _, thrust = generalised_forces(model, q, np.zeros(N_Q), 1.0, 0.0, 11.0, np.zeros(3))
    fx, fz = 1.0e6 * math.cos(tilt), -1.0e6 * math.sin(tilt)
    hub = hub_kinematics(model, q, np.zeros(N_Q))
    assert seen[-1] == pytest.approx(11.0 / math.cos(tilt) * math.cos(tilt), rel=1e-12)
    np.testing.assert_allclose((force - base)[:3], [fx, fz, model.hub_z * fx - hub.x * fz], rtol=1e-12)
    # Pitched by 4 deg the shaft is at 9 deg: less horizontal thrust, and a lower inflow.
    q[2] = math.radians(4.0)
    generalised_forces(model, q, np.zeros(N_Q), 1.0, 0.0, 11.0, np.zeros(3))
    assert seen[-1] == pytest.approx(11.0 * math.cos(math.radians(9.0)) / math.cos(tilt), rel=1e-12)


def test_tower_structural_damping_is_one_percent_of_the_tower_mode():
    """The tower's modal damping is sized on the structure's own M44 (RNA offset and rotary
    inertia included) and on the mode's whole stiffness, elastic plus P-delta, so the damping
    ratio realised by the equations of motion (stiffness and damping read off the generalised
    force by central differences, aerodynamics off, platform held) is the stated 1 %. Sized on
    the elastic stiffness alone it was 1.022 % onshore (found in review 2026-12-16)."""
    from dataclasses import replace

    from hydro_fixtures import coarse_design_model
    from model.structure import generalised_forces
    from model.system import onshore_design_model

    for turbine in (onshore_design_model().turbine, coarse_design_model(24.0, 4.5).turbine):
        quiet = replace(turbine, aero_loads=lambda v, w, th: (0.0, 0.0), mooring=None, drag_nodes=None)
        zero, step = np.zeros(N_Q), 1e-4 * np.eye(N_Q)[3]

        def q4(q, qd):
            return generalised_forces(quiet, q, qd, 1.0, 0.0, 10.0, np.zeros(3))[0][3]

        stiffness = -(q4(step, zero) - q4(-step, zero)) / 2e-4
        damping = -(q4(zero, step) - q4(zero, -step)) / 2e-4
        mass, _ = mass_matrix_and_convective(turbine, zero, zero)
        assert stiffness < turbine.tower_modal_stiffness  # the P-delta softening is in it
        assert damping / (2 * math.sqrt(stiffness * mass[3, 3])) == pytest.approx(0.01, rel=1e-6)


def test_coupled_tower_carries_the_tower_model_s_mass():
    """The coupled model's tower node masses add up to the tower model's mass and centre of
    mass: the onshore DTU 10 MW tower is 628.4 t (its st data; facts.md), the floating tower the
    hull's 853.1 t. Lumping mu sampled at the nodes lost the lower can's end value at every can
    joint: 623.7 t and 846.8 t (found in review 2026-12-16)."""
    from hydro_fixtures import coarse_design_model
    from model.parameters import HullParameters
    from model.system import onshore_design_model

    for dm, mass, base in ((onshore_design_model(), 628.4e3, 0.0),
                           (coarse_design_model(24.0, 4.5), HullParameters().tower_mass, HullParameters().tower_base_z)):
        nodes, z = dm.turbine.tower_node_mass, dm.turbine.tower_node_z
        assert nodes.sum() == pytest.approx(mass, rel=1e-4)
        assert nodes.sum() == pytest.approx(dm.tower.tower_mass, rel=1e-12)
        # to 1 mm: the st data's cans join with 1 mm steps, and a joint's node is the upper can's
        assert float(nodes @ (z - base)) / nodes.sum() == pytest.approx(dm.tower.tower_cog_height, abs=1e-3)


def _moving_uniform_tower_run():
    """A 20 s free motion of the uniform-tower model under a constant 1 MN thrust, started away
    from equilibrium in every DoF, sampled every 1 ms (tight tolerances)."""
    model = uniform_tower_model(aero=lambda v, w, th: (1.0e6, 0.0), damping=np.diag([2e5, 5e5, 2e8]))
    x0 = np.zeros(11)
    x0[:4] = [1.0, 0.3, math.radians(3.0), 0.3]
    x0[4:8] = [0.2, 0.1, 0.02, 0.8]
    u, d = np.zeros(2), np.array([10.0, 0.0, 0.0, 0.0])
    t = np.arange(0.0, 20.0, 1e-3)
    sol = solve_ivp(lambda _, x: state_derivative(model, x, u, d), (0.0, t[-1]), x0, t_eval=t,
                    rtol=1e-11, atol=1e-12, method="DOP853")
    return model, sol, u, d


def test_tower_top_acceleration_is_the_second_derivative_of_its_position():
    """The output tower_top_acceleration (absolute, from q'') against the second central
    difference of the simulated tower-top position x_p + x_t cos(beta) + z_top sin(beta)."""
    from model.coupled import OUTPUT_NAMES, outputs

    model, sol, u, d = _moving_uniform_tower_run()
    x_p, beta, x_t = sol.y[0], sol.y[2], sol.y[3]
    position = x_p + x_t * np.cos(beta) + model.tower_top_z * np.sin(beta)
    dt = sol.t[1] - sol.t[0]
    second_difference = (position[2:] - 2 * position[1:-1] + position[:-2]) / dt**2
    k = OUTPUT_NAMES.index("tower_top_acceleration")
    sampled = range(1, sol.t.size - 1, 50)
    output = np.array([outputs(model, sol.y[:, i], u, d)[k] for i in sampled])
    reference = second_difference[[i - 1 for i in sampled]]
    assert np.max(np.abs(output - reference)) < 1e-5 * np.max(np.abs(reference))


def test_tower_base_moment_balances_the_platform_side():
    """The tower-base moment is computed from everything above the base; the same moment from
    the loads on everything below it (buoyancy, hydrostatics, damping, mooring, added-mass and
    platform inertia, platform weight) must be equal and opposite, during a dynamic run."""
    from model.mooring import mooring_loads
    from model.structure import tower_base_moment

    model, sol, u, d = _moving_uniform_tower_run()
    g = model.gravity
    for x in sol.y.T[::2000]:
        q, qd = x[:N_Q], x[N_Q:2 * N_Q]
        qdd = state_derivative(model, x, u, d)[N_Q:2 * N_Q]
        c, s = math.cos(q[2]), math.sin(q[2])
        force = np.array([0.0, model.buoyancy - model.heave_stiffness * q[1], -model.pitch_buoyancy_stiffness * s])
        force += mooring_loads(q[0], q[1], q[2], model.mooring) - model.linear_damping @ qd[:3] + d[1:4]
        force -= model.added_mass @ qdd[:3]
        force[2] -= model.platform_pitch_inertia * qdd[2]
        # the platform's CoG at z_c on the body axis: position and acceleration by hand
        z_c = model.platform_cog_z
        cog_x, cog_z = q[0] + z_c * s, q[1] + z_c * c
        acc_x = qdd[0] + z_c * (qdd[2] * c - qd[2] ** 2 * s)
        acc_z = qdd[1] - z_c * (qdd[2] * s + qd[2] ** 2 * c)
        weight_x, weight_z = -model.platform_mass * acc_x, -model.platform_mass * (acc_z + g)
        base_x, base_z = q[0] + model.tower_base_z * s, q[1] + model.tower_base_z * c
        below = (force[2] + (q[1] - base_z) * force[0] - (q[0] - base_x) * force[1]
                 + (cog_z - base_z) * weight_x - (cog_x - base_x) * weight_z)
        above = tower_base_moment(model, x, u, d)
        assert above > 1e7  # the thrust bends the tower downwind: positive
        assert above == pytest.approx(-below, rel=1e-9)


def _assembled(spacing, heave_plate_height, params=None, mooring=None):
    from model.coupled import build_floating_turbine
    from model.hull import design_platform
    from model.system import default_floating_tower, tower_input

    design = design_platform(spacing, heave_plate_height) if params is None else design_platform(spacing, heave_plate_height, params)
    return design, build_floating_turbine(design, np.zeros((3, 3)), tower_input(default_floating_tower()),
                                          lambda v, w, th: (0.0, 0.0), params=params, mooring=mooring)


@pytest.mark.parametrize("spacing, heave_plate_height", [(24.0, 4.5), (15.0, 4.5), (18.0, 8.0)])
def test_design_c55_is_the_assembled_model_s_restoring_without_mooring(spacing, heave_plate_height):
    """The hull routines size the draft for C55 = 2.255e9 N m/rad (paper: the same restoring for
    every design). The assembled nonlinear model, with its mooring removed and the tower mode held,
    must have exactly that pitch stiffness: buoyancy, waterplane and the weight of every mass point
    of the rigid structure, by central differences of its pitch moment. (Until 2026-12-22 the
    design's weight term was rho g V z_G, and the model's restoring was 0.7 % (d = 24 m) to 3.5 %
    (d = 15 m) below the target.)"""
    import dataclasses

    design, model = _assembled(spacing, heave_plate_height)
    model = dataclasses.replace(model, mooring=None)

    def pitch_moment(beta):
        x = np.zeros(11)
        x[2] = beta
        qdd = state_derivative(model, x, [0.0, 0.0], [0.0, 0.0, 0.0, 0.0])[N_Q : 2 * N_Q]
        mass, _ = mass_matrix_and_convective(model, x[:N_Q], np.zeros(N_Q))
        return float((mass @ qdd)[2])

    h = 1e-4
    stiffness = -(pitch_moment(h) - pitch_moment(-h)) / (2 * h)
    assert design.c55 == pytest.approx(2.255e9, rel=1e-6)
    assert stiffness == pytest.approx(design.c55, rel=1e-4)


def test_mooring_that_does_not_carry_the_hull_s_pull_is_refused():
    """The ballast closes the vertical balance with the hull parameters' mooring pull; lines that
    pull otherwise (or hang from other fairleads) would start the model out of balance."""
    import dataclasses

    from model.mooring import MooringDesign
    from model.parameters import HullParameters
    from model.validation import InputError

    heavier = dataclasses.replace(HullParameters(), mooring_vertical_load=3.0e6)
    with pytest.raises(InputError, match="mooring_vertical_load"):
        _assembled(24.0, 4.5, params=heavier)
    with pytest.raises(InputError, match="fairlead_radius"):
        _assembled(24.0, 4.5, mooring=MooringDesign(fairlead_radius=30.0))
    _assembled(24.0, 4.5)  # the defaults agree
