"""Validation of the panel model against independent references (coarse meshes, few frequencies).

References: MacCamy-Fuchs surge excitation and the exact mean drift of a bottom-mounted cylinder,
the eigenfunction solution of its infinite-frequency surge added mass, the eigenfunction solution
of a truncated cylinder's heave and surge radiation in finite depth (Yeung 1981), the Haskind-Newman
relation, the radiated-energy balance of the Kochin functions, the low-frequency heave
excitation limit rho g A_wp = C33.
"""

import math

import numpy as np
import pytest
from scipy import special

from model.hull import design_platform, geometry_of
from model.validation import InputError
from model.hydrodynamics import (
    capytaine_cache_size, cylinder_body, drift_quadratic_form, hull_body, mesh_hydrostatics, solve_body,
)
from model.hydrodynamics.drift import damping_from_kochin, drift_from_quadratic_form
from model.hydrodynamics.references import (
    cylinder_mean_drift, group_velocity, haskind_damping_axisymmetric, haskind_excitation_axisymmetric,
    maccamy_fuchs_surge, stepped_cylinder_heave_radiation, stepped_cylinder_surge_radiation,
    truncated_cylinder_heave_radiation,
    truncated_cylinder_surge_radiation, wavenumber,
)

RHO, G = 1025.0, 9.81


def _omega_for_kh(kh, depth):
    return math.sqrt(G * kh / depth * math.tanh(kh))


# ---------------------------------------------------------------- bottom-mounted cylinder
A_BM, H_BM = 5.0, 20.0
KH_BM = (0.5, 1.0, 2.0)


@pytest.fixture(scope="module")
def bottom_mounted():
    """Solutions on 2 m / 20-around and 1 m / 40-around meshes. The panel error is first order in
    the panel size here (11.5 %, 5.6 %, 3.7 % drift error at 2, 1, 0.7 m), so the Richardson
    extrapolation 2 F(1 m) - F(2 m) is the converged panel result."""
    full = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]
    omegas = [_omega_for_kh(kh, H_BM) for kh in KH_BM]
    out = {}
    for size, n_around in ((2.0, 20), (1.0, 40)):
        body, _ = cylinder_body(A_BM, H_BM, size, n_around=n_around, bottom_mounted=True)
        ds = solve_body(body.with_only_dofs(["Surge"]), omegas, water_depth=H_BM, rho=RHO, g=G, kochin=True)
        # only the Surge DoF exists on this fixed body: the missing radiation rows do not enter
        out[size] = ds.reindex(radiating_dof=full, fill_value=0.0)
    return out


def _x1(ds):
    return np.abs(ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Surge").values)


def test_maccamy_fuchs_surge_excitation(bottom_mounted):
    omegas = bottom_mounted[1.0].omega.values
    exact = np.array([maccamy_fuchs_surge(w, A_BM, H_BM, RHO, G) for w in omegas])
    np.testing.assert_allclose(_x1(bottom_mounted[1.0]), exact, rtol=0.02)
    np.testing.assert_allclose(2 * _x1(bottom_mounted[1.0]) - _x1(bottom_mounted[2.0]), exact, rtol=0.01)


def test_finite_depth_drift_against_exact_cylinder_drift(bottom_mounted):
    """Corrected finite-depth factors against the exact drift at kh = 0.5, 1, 2 (Capytaine 3.0.0's
    own factors are far too small at low kh, docs/hydrodynamics.md): the extrapolated panel
    result within 2 %; the 1 m mesh within 6 % (first-order mesh error, always above)."""
    drift = {}
    for size, ds in bottom_mounted.items():
        drift[size] = drift_from_quadratic_form(drift_quadratic_form(ds).values, np.zeros((ds.sizes["omega"], 6)))
    exact = np.array([cylinder_mean_drift(w, A_BM, H_BM, RHO, G) for w in bottom_mounted[1.0].omega.values])
    np.testing.assert_allclose(2 * drift[1.0] - drift[2.0], exact, rtol=0.02)
    np.testing.assert_allclose(drift[1.0], exact, rtol=0.06)
    assert np.all(drift[2.0] > drift[1.0]) and np.all(drift[1.0] > exact)  # monotone convergence


def test_infinite_frequency_surge_added_mass_against_eigenfunction_solution():
    """phi = 0 on z = 0, dphi/dz = 0 on the bed: A11 = -(2 pi rho a / h) sum K1(mu a) / (mu^3 K1'(mu a)),
    mu_n = (n + 1/2) pi / h. Panel results converge at first order; their Richardson extrapolation
    from 2 m and 1 m panels must be within 1 % and the 1 m mesh within 4 %."""
    import capytaine as cpt

    n = np.arange(400)
    mu = (n + 0.5) * np.pi / H_BM
    exact = -(2 * RHO * np.pi * A_BM / H_BM) * np.sum(special.kv(1, mu * A_BM) / (mu**3 * special.kvp(1, mu * A_BM)))
    values = {}
    for size, n_around in ((2.0, 20), (1.0, 40)):
        body, _ = cylinder_body(A_BM, H_BM, size, n_around=n_around, bottom_mounted=True)
        pb = cpt.RadiationProblem(body=body, radiating_dof="Surge", omega=np.inf, water_depth=H_BM, rho=RHO, g=G)
        values[size] = cpt.BEMSolver().solve(pb).added_mass["Surge"]
    assert values[1.0] == pytest.approx(exact, rel=0.04)
    assert 2 * values[1.0] - values[2.0] == pytest.approx(exact, rel=0.01)


# ---------------------------------------------------------------- floating truncated cylinder
A_TC, T_TC = 5.0, 10.0


@pytest.fixture(scope="module")
def truncated():
    body, _ = cylinder_body(A_TC, T_TC, 1.0, n_around=32)
    return solve_body(body, [0.05, 0.8, 1.3], water_depth=math.inf, rho=RHO, g=G, kochin=True)


def test_truncated_cylinder_haskind(truncated):
    for w in (0.8, 1.3):
        for dof in ("Heave", "Surge"):
            x = truncated.excitation_force.sel(omega=w, wave_direction=0.0, influenced_dof=dof).item()
            b = truncated.radiation_damping.sel(omega=w, influenced_dof=dof, radiating_dof=dof).item()
            assert haskind_damping_axisymmetric(w, x, dof, math.inf, RHO, G) == pytest.approx(b, rel=0.03), (w, dof)


def test_truncated_cylinder_kochin_energy_balance(truncated):
    """Damping from the pressure integral = radiated energy flux of the Kochin function."""
    for w in (0.8, 1.3):
        k = wavenumber(w, math.inf, G)
        for dof in ("Heave", "Surge"):
            h = truncated.kochin_radiation.sel(omega=w, radiating_dof=dof).values
            b = truncated.radiation_damping.sel(omega=w, influenced_dof=dof, radiating_dof=dof).item()
            assert damping_from_kochin(h, w, k, math.inf, RHO) == pytest.approx(b, rel=0.03), (w, dof)


def test_truncated_cylinder_kochin_energy_balance_in_finite_depth():
    """The finite-depth energy-flux factors of the Kochin functions (damping, and the optical
    theorem behind the drift factors) on a truncated cylinder in 20 m of water at kh = 0.4-1.5,
    with the finite-depth Green function. Capytaine's own finite-depth factor is low by
    tanh^2(kh) (86 % at kh = 0.4); a kh-dependent error shows as a ratio that varies with kh,
    so the ratios must agree with each other to 1 % besides being near 1 (coarse 24-panel mesh;
    review 2026-12-16: Kochin/pressure 0.985-1.04, optical theorem 0.987)."""
    from model.hydrodynamics.drift import drift_factors

    depth = 20.0
    omegas = [math.sqrt(G * kh / depth * math.tanh(kh)) for kh in (0.4, 0.8, 1.5)]
    body, _ = cylinder_body(5.0, 8.0, 1.0, n_around=24)
    ds = solve_body(body, omegas, water_depth=depth, rho=RHO, g=G, kochin=True)
    assert np.all(ds.green_function_depth.values == depth)
    for dof in ("Surge", "Heave", "Pitch"):
        ratios = []
        for w, k in zip(omegas, ds.wavenumber.values):
            h = ds.kochin_radiation.sel(omega=w, radiating_dof=dof).values
            b = ds.radiation_damping.sel(omega=w, influenced_dof=dof, radiating_dof=dof).item()
            ratios.append(damping_from_kochin(h, w, k, depth, RHO) / b)
        assert np.ptp(ratios) < 0.01 and abs(np.mean(ratios) - 1) < 0.05, (dof, ratios)
    optical = []
    for i, (w, k) in enumerate(zip(omegas, ds.wavenumber.values)):
        h = ds.kochin_diffraction.isel(omega=i, wave_direction=0).values
        interference, quadratic = drift_factors(w, k, depth)
        optical.append(quadratic / k * np.mean(np.abs(h) ** 2) * 2 * np.pi / (-interference / k * np.real(h[0])))
    assert np.ptp(optical) < 0.01 and abs(np.mean(optical) - 1) < 0.03, optical


def test_truncated_cylinder_low_frequency_limits(truncated):
    x3 = abs(truncated.excitation_force.sel(omega=0.05, wave_direction=0.0, influenced_dof="Heave").item())
    assert x3 == pytest.approx(RHO * G * math.pi * A_TC**2, rel=0.01)
    # surge: the long-wave limit of the inertia force is (rho V + A11) times the particle acceleration
    # at mid-draft, i.e. X1 -> omega^2 (rho V + A11) exp(-k T / 2) for unit amplitude (G.I. Taylor)
    a11 = truncated.added_mass.sel(omega=0.05, influenced_dof="Surge", radiating_dof="Surge").item()
    x1 = abs(truncated.excitation_force.sel(omega=0.05, wave_direction=0.0, influenced_dof="Surge").item())
    k = wavenumber(0.05, math.inf, G)
    assert x1 == pytest.approx(0.05**2 * (RHO * math.pi * A_TC**2 * T_TC + a11) * math.exp(-k * T_TC / 2), rel=0.02)



# ------------------------------------------- truncated cylinder in finite depth: eigenfunction solution
H_FD = 30.0
OMEGA_FD = (0.4, 0.8, 1.3)


def test_eigenfunction_references_converge_and_meet_their_limits():
    """The matched-eigenfunction references themselves (no panel result): converged in the number of
    modes, pressure damping = far-field flux (an identity of the method for any truncation: it
    checks the force weights, the particular solution and the Hankel factors, not the overlaps),
    heave added mass tending to the
    squeeze-film value rho pi a^4 / (8 b) as the gap b under the body closes, heave excitation
    (Haskind from the damping) tending to rho g pi a^2 at low frequency, and the surge excitation
    tending to MacCamy-Fuchs as the cylinder reaches the bed. Measured 2026-12-24: 200 -> 400 modes
    A 0.04 %, B 0.04 %; gap 0.5 / 0.25 / 0.1 m: 1.87 / 1.51 / 1.25 x squeeze film; X3 -0.3 % at
    0.05 rad/s; X1 vs MacCamy-Fuchs -0.87 % (b = 0.1 m), -0.09 % (0.01 m)."""
    for solve in (truncated_cylinder_heave_radiation, truncated_cylinder_surge_radiation):
        for w in OMEGA_FD:
            coarse, fine = solve(w, A_TC, T_TC, H_FD, n_modes=200), solve(w, A_TC, T_TC, H_FD, n_modes=400)
            assert coarse.added_mass == pytest.approx(fine.added_mass, rel=1e-3), (solve.__name__, w)
            assert coarse.damping == pytest.approx(fine.damping, rel=1e-3), (solve.__name__, w)
            assert fine.added_mass > 0 and fine.damping > 0
            assert fine.far_field_damping == pytest.approx(fine.damping, rel=1e-9), (solve.__name__, w)
    squeeze = []
    for gap in (0.5, 0.25, 0.1):
        a33 = truncated_cylinder_heave_radiation(0.5, A_TC, H_FD - gap, H_FD).added_mass
        squeeze.append(a33 / (RHO * math.pi * A_TC**4 / (8 * gap)))
    assert squeeze[0] > squeeze[1] > squeeze[2] > 1.0 and squeeze[2] < 1.3, squeeze
    b33 = truncated_cylinder_heave_radiation(0.05, A_TC, T_TC, H_FD).damping
    x3 = haskind_excitation_axisymmetric(0.05, b33, "Heave", H_FD, RHO, G)
    assert x3 == pytest.approx(RHO * G * math.pi * A_TC**2, rel=0.01)
    for gap, tolerance in ((0.1, 0.01), (0.01, 0.001)):
        for w in (0.5, 1.0):
            b11 = truncated_cylinder_surge_radiation(w, A_TC, 20.0 - gap, 20.0).damping
            x1 = haskind_excitation_axisymmetric(w, b11, "Surge", 20.0, RHO, G)
            assert x1 == pytest.approx(maccamy_fuchs_surge(w, A_TC, 20.0, RHO, G), rel=tolerance), (gap, w)


@pytest.fixture(scope="module")
def truncated_finite_depth():
    """The a = 5 m, T = 10 m cylinder in 30 m of water on 1 m / 32-around and 0.5 m / 64-around meshes."""
    out = {}
    for size, n_around in ((1.0, 32), (0.5, 64)):
        body, _ = cylinder_body(A_TC, T_TC, size, n_around=n_around)
        out[size] = solve_body(body, list(OMEGA_FD), water_depth=H_FD, rho=RHO, g=G)
    return out


def _panel_errors(ds, dof, reference):
    """Relative errors of A, B and |X| (heading 0) against the eigenfunction solution, per omega."""
    errors = []
    for w in OMEGA_FD:
        ref = reference(w, A_TC, T_TC, H_FD, RHO, G)
        a = ds.added_mass.sel(omega=w, influenced_dof=dof, radiating_dof=dof).item()
        b = ds.radiation_damping.sel(omega=w, influenced_dof=dof, radiating_dof=dof).item()
        x = abs(ds.excitation_force.sel(omega=w, wave_direction=0.0, influenced_dof=dof).item())
        x_ref = haskind_excitation_axisymmetric(w, ref.damping, dof, H_FD, RHO, G)
        errors.append((a / ref.added_mass - 1, b / ref.damping - 1, x / x_ref - 1))
    return np.array(errors)  # (omega, [A, B, X])


def test_truncated_cylinder_heave_against_eigenfunction_solution(truncated_finite_depth):
    """Heave added mass, damping and excitation of the panel model against Yeung's eigenfunction
    solution (excitation: Haskind from its damping). Measured 2026-12-24 at 0.4 / 0.8 / 1.3 rad/s,
    0.5 m mesh: A33 +0.4 / +0.7 / -0.1 %, B33 -0.5 / -1.1 / -2.4 %, |X3| -0.0 / -0.2 / -1.4 %
    (1 m mesh: A33 +1.3 / +1.8 / +1.1 %). At 1.3 rad/s B33 converges slowly (-3.0 / -2.4 / -2.0 % on
    1 / 0.5 / 0.25 m panels) together with |X3| (the panel model's own Haskind relation holds to
    0.4 % there), unlike a heave plate, whose pressure B33 alone is far off (below)."""
    coarse = _panel_errors(truncated_finite_depth[1.0], "Heave", truncated_cylinder_heave_radiation)
    fine = _panel_errors(truncated_finite_depth[0.5], "Heave", truncated_cylinder_heave_radiation)
    assert np.all(np.abs(fine[:, 0]) < 0.01), fine
    assert np.all(np.abs(fine[:, 1]) < 0.03), fine
    assert np.all(np.abs(fine[:, 2]) < 0.02), fine
    # converging towards the reference: the largest error of each quantity falls with the panels
    # (point by point B33 at 0.4 rad/s is -0.3 % / -0.5 %, within the panel code's noise)
    assert np.all(np.abs(fine).max(axis=0) < np.abs(coarse).max(axis=0)), (coarse, fine)


def test_truncated_cylinder_surge_against_eigenfunction_solution(truncated_finite_depth):
    """Surge added mass, damping and excitation against the eigenfunction solution. The panel error
    is first order in the panel size here (measured 2026-12-24, 1 m -> 0.5 m: A11 +4.6 -> +2.2 %,
    B11 +6.4 -> +3.1 %, |X1| +2.0 -> +0.9 % at 0.4 rad/s), so the error halves with the panels and
    the Richardson extrapolation 2 F(0.5 m) - F(1 m) is within 1 % (measured -0.24 to -0.05 %)."""
    coarse = _panel_errors(truncated_finite_depth[1.0], "Surge", truncated_cylinder_surge_radiation)
    fine = _panel_errors(truncated_finite_depth[0.5], "Surge", truncated_cylinder_surge_radiation)
    assert np.all(np.abs(fine) < 0.6 * np.abs(coarse)), (coarse, fine)
    assert np.all(np.abs(2 * (1 + fine) - (1 + coarse) - 1) < 0.01), (coarse, fine)



# ------------------------------------------- one column of the optimum with its plate: eigenfunction solution
def _column_args(geometry):
    return geometry.column_radius, geometry.heave_plate_radius, geometry.draft, geometry.heave_plate_height, 130.0


@pytest.fixture(scope="module")
def optimum_column():
    """The optimum's column with its plate: the exact heave and surge solutions at 0.6 and 1.2 rad/s
    and the default mesh's panel solution (1012 panels), 130 m."""
    from model.hydrodynamics.mesh import stepped_column_body

    geometry = geometry_of(design_platform(24.0, 4.5))
    omegas = (0.6, 1.2)
    exact = {w: stepped_cylinder_heave_radiation(w, *_column_args(geometry), RHO, G) for w in omegas}
    exact_surge = {w: stepped_cylinder_surge_radiation(w, *_column_args(geometry), RHO, G) for w in omegas}
    body, _ = stepped_column_body(geometry)
    panel = solve_body(body, list(omegas), water_depth=130.0, rho=RHO, g=G)
    return geometry, exact, exact_surge, panel


def test_stepped_cylinder_reference_converges_and_meets_its_limits(optimum_column):
    """The three-region eigenfunction solutions themselves: 100 -> 200 modes moves A by < 0.1 % and B
    by < 0.5 % (measured heave 0.05 % / 0.1 %, surge 0.02 % / 0.03 %); pressure damping = far-field
    flux; an annulus 1 mm wide reproduces the plain cylinder (measured heave A 0.03 %, B 0.11 %;
    surge 0.02 %, 0.05 %)."""
    geometry, exact, exact_surge, _ = optimum_column
    for solve, solutions in ((stepped_cylinder_heave_radiation, exact), (stepped_cylinder_surge_radiation, exact_surge)):
        for w, fine in solutions.items():
            coarse = solve(w, *_column_args(geometry), RHO, G, n_modes=100)
            assert coarse.added_mass == pytest.approx(fine.added_mass, rel=1e-3), (solve.__name__, w)
            assert coarse.damping == pytest.approx(fine.damping, rel=5e-3), (solve.__name__, w)
            assert fine.far_field_damping == pytest.approx(fine.damping, rel=1e-8)
    for stepped, plain in ((stepped_cylinder_heave_radiation, truncated_cylinder_heave_radiation),
                           (stepped_cylinder_surge_radiation, truncated_cylinder_surge_radiation)):
        thin = stepped(0.8, A_TC - 1e-3, A_TC, T_TC, 2.0, H_FD, RHO, G)
        plain = plain(0.8, A_TC, T_TC, H_FD, RHO, G)
        assert thin.added_mass == pytest.approx(plain.added_mass, rel=2e-3), stepped.__name__
        assert thin.damping == pytest.approx(plain.damping, rel=2e-3), stepped.__name__


def test_stepped_column_heave_damping_against_the_eigenfunction_solution(optimum_column):
    """The optimum's column with its plate on the default mesh (1012 panels), 130 m, against the exact
    solution: A33 within 2 % (measured -1.1 / -0.6 % at 0.6 / 1.2 rad/s); the pressure-integrated
    B33 is -47 % / -7 %, while Haskind's relation on the default mesh's |X3| gives B33 within
    -5.4 % / +0.01 %. So for a heave plate the pressure B33 is the under-resolved estimate and
    Haskind's the better one, as docs/hydrodynamics.md concludes for the hull."""
    _, exact, _, ds = optimum_column
    for w, ref in exact.items():
        a33 = ds.added_mass.sel(omega=w, influenced_dof="Heave", radiating_dof="Heave").item()
        b33 = ds.radiation_damping.sel(omega=w, influenced_dof="Heave", radiating_dof="Heave").item()
        x3 = complex(ds.excitation_force.sel(omega=w, wave_direction=0.0, influenced_dof="Heave").item())
        pressure_error = b33 / ref.damping - 1
        haskind_error = haskind_damping_axisymmetric(w, x3, "Heave", 130.0, RHO, G) / ref.damping - 1
        assert a33 == pytest.approx(ref.added_mass, rel=0.02), w
        assert abs(haskind_error) < 0.07, (w, haskind_error)
        assert abs(haskind_error) < 0.2 * abs(pressure_error), (w, haskind_error, pressure_error)
    b06 = ds.radiation_damping.sel(omega=0.6, influenced_dof="Heave", radiating_dof="Heave").item()
    assert b06 / exact[0.6].damping - 1 < -0.3  # the finding: the pressure B33 far too low at 0.6 rad/s


def test_stepped_column_surge_against_the_eigenfunction_solution(optimum_column):
    """The same column's surge on the default mesh against the exact solution: A11, B11 and |X1|
    (Haskind from the exact B11) within the acceptance's 3 % (measured +1.5 / +1.4 %, +2.6 / +0.4 %,
    +0.3 / -0.7 % at 0.6 / 1.2 rad/s; the edge-refined 39,600-panel mesh +0.4 / +0.2 %, +0.8 / +0.3 %,
    +0.2 / -0.0 %)."""
    _, _, exact, ds = optimum_column
    for w, ref in exact.items():
        sel = dict(omega=w, influenced_dof="Surge", radiating_dof="Surge")
        x1 = abs(ds.excitation_force.sel(omega=w, wave_direction=0.0, influenced_dof="Surge").item())
        assert ds.added_mass.sel(**sel).item() == pytest.approx(ref.added_mass, rel=0.03), w
        assert ds.radiation_damping.sel(**sel).item() == pytest.approx(ref.damping, rel=0.03), w
        assert x1 == pytest.approx(haskind_excitation_axisymmetric(w, ref.damping, "Surge", 130.0, RHO, G), rel=0.03), w


def test_deep_draft_keeps_the_finite_depth_green_function_while_the_bottom_matters():
    """The deep-water Green function is used only where the bottom no longer matters: k0 h >= 4
    and k0 (h - T) >= 3 under the keel. The d = 15 m, h_hp = 4.5 m column (keel 78.5 m deep,
    51.5 m above the 130 m bottom) at 0.56 rad/s has k0 h = 4.16 but k0 (h - T) = 1.65: there the
    finite-depth solution's heave B33 (Haskind, from |X3|) is within 10 % of the exact solution
    (measured -4.8 %), the deep-water one -63 % (the criterion on k0 h alone used it until
    2026-12-24). At 1.0 rad/s (k0 (h - T) = 5.3) the deep-water one is used and within 5 %
    (measured +2.1 %; the finite-depth one +54 %: its numerical error exceeds the bottom's effect)."""
    from model.hydrodynamics.mesh import stepped_column_body
    from model.hydrodynamics.solve import green_function_depth

    geometry = geometry_of(design_platform(15.0, 4.5))
    keel = geometry.draft
    assert green_function_depth(0.56, 130.0, keel, G) == 130.0
    assert green_function_depth(0.56, 130.0, 20.0, G) == math.inf  # a shallow draft switches at k0 h = 4
    assert green_function_depth(1.0, 130.0, keel, G) == math.inf
    assert green_function_depth(0.3, math.inf, keel, G) == math.inf
    body, _ = stepped_column_body(geometry)
    solved = solve_body(body, [0.56, 1.0], water_depth=130.0, rho=RHO, g=G, kochin=False)
    deep = solve_body(body, [0.56], water_depth=math.inf, rho=RHO, g=G, kochin=False)
    np.testing.assert_array_equal(solved.green_function_depth.values, [130.0, math.inf])

    def haskind_error(ds, w):
        exact = stepped_cylinder_heave_radiation(w, *_column_args(geometry), RHO, G)
        x3 = complex(ds.excitation_force.sel(omega=w, wave_direction=0.0, influenced_dof="Heave").item())
        return haskind_damping_axisymmetric(w, x3, "Heave", 130.0, RHO, G) / exact.damping - 1

    assert abs(haskind_error(solved, 0.56)) < 0.10
    assert abs(haskind_error(deep, 0.56)) > 0.3
    assert abs(haskind_error(solved, 1.0)) < 0.05


def test_single_precision_solve_matches_double_precision():
    """The default single-precision Green function and solve (GREEN_FUNCTION_PRECISION) against
    double precision on the deep-draft hull (coarse 4 m mesh), at a finite-depth frequency near the
    heave resonance (0.35 rad/s), a low one (0.1) and a deep-water one (1.2): each coefficient
    (each DoF pair, Kochin direction) within 1e-4 of its own largest value over the frequencies,
    for those above 1e-3 of the variable's largest (measured on the default mesh and full grid:
    at most 1.6e-5 of the variable's largest, 2.2e-4 of an entry's own; the mesh's
    discretisation error is ~1e-2)."""
    from model.hydrodynamics import solve_hydrodynamics
    from model.hydrodynamics.solve import GREEN_FUNCTION_PRECISION, green_function

    assert GREEN_FUNCTION_PRECISION == "float32"
    assert green_function().floating_point_precision == "float32"
    assert green_function("float64").floating_point_precision == "float64"
    body, _ = hull_body(geometry_of(design_platform(15.0, 4.5)), 4.0)
    omegas = [0.1, 0.35, 1.2]
    single = solve_body(body, omegas, water_depth=130.0, rho=RHO, g=G)
    double = solve_body(body, omegas, water_depth=130.0, rho=RHO, g=G, precision="float64")
    assert single.attrs["green_function_precision"] == "float32"
    assert double.attrs["green_function_precision"] == "float64"
    np.testing.assert_array_equal(single.green_function_depth.values, [130.0, 130.0, math.inf])
    for name in ("added_mass", "radiation_damping", "excitation_force", "kochin_diffraction"):
        a, b = single[name].values, double[name].values  # omega first
        entry_max = np.max(np.abs(b), axis=0)
        significant = entry_max > 1e-3 * entry_max.max()
        error = np.max(np.abs(a - b), axis=0)
        assert np.all(error[significant] < 1e-4 * entry_max[significant]), name
        # the two precisions really differ (float32 round-off is ~1e-7, never below 1e-9)
        assert error.max() > 1e-9 * entry_max.max(), name
    with pytest.raises(InputError, match="precision"):
        solve_body(body, [0.35], water_depth=130.0, rho=RHO, g=G, precision="float16")
    one = solve_hydrodynamics(design_platform(24.0, 4.5), [1.2], math.inf, 4.0, precision="float64")
    assert one.attrs["green_function_precision"] == "float64"  # passed through to the solve


def test_batched_kochin_functions_equal_capytaines():
    """solve_body builds the far-field kernel once per frequency for all its problems
    (kochin_functions); each problem's Kochin function must equal Capytaine's compute_kochin,
    in finite depth and in deep water, on the hull with its lid (coarse mesh)."""
    import capytaine as cpt
    from capytaine.post_pro.kochin import compute_kochin

    from model.hydrodynamics.drift import kochin_directions
    from model.hydrodynamics.solve import green_function, kochin_functions

    body, _ = hull_body(geometry_of(design_platform(15.0, 4.5)), 4.0)
    theta = kochin_directions()
    solver = cpt.BEMSolver(green_function=green_function())
    for omega, depth in ((0.35, 130.0), (1.2, math.inf)):
        common = dict(body=body, omega=omega, water_depth=depth, rho=RHO, g=G)
        results = [solver.solve(cpt.RadiationProblem(radiating_dof=dof, **common), keep_details=True)
                   for dof in ("Surge", "Heave", "Pitch")]
        results.append(solver.solve(cpt.DiffractionProblem(wave_direction=0.0, **common), keep_details=True))
        batched = kochin_functions(results, theta)
        for res, h in zip(results, batched):
            reference = compute_kochin(res, theta)
            np.testing.assert_allclose(h, reference, rtol=0, atol=1e-12 * np.max(np.abs(reference)))
    with pytest.raises(ValueError, match="share one body"):
        kochin_functions([results[0], solver.solve(cpt.RadiationProblem(radiating_dof="Heave", body=body, omega=0.5,
                                                                          water_depth=math.inf, rho=RHO, g=G),
                                                     keep_details=True)], theta)


# ---------------------------------------------------------------- the hull (coarse mesh)
@pytest.fixture(scope="module")
def hull_case():
    design = design_platform(24.0, 4.5)
    body, _ = hull_body(geometry_of(design))  # default mesh
    betas = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    ds = solve_body(body, [0.05, 0.1, 0.7], water_depth=130.0, rho=RHO, g=G, wave_directions=betas, kochin=True)
    return design, body, ds


def test_hull_memory_workaround_in_place(hull_case):
    """Capytaine 3.0.0 keeps every frequency's block matrices in a class-level lru_cache; the
    solver clears it after each frequency."""
    assert capytaine_cache_size() == 0


def test_hull_low_frequency_heave_excitation_tends_to_c33(hull_case):
    design, body, ds = hull_case
    c33 = mesh_hydrostatics(body, RHO, G).stiffness[2, 2]
    x3 = np.abs(ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values)
    dev = np.abs(x3[:2] / c33 - 1.0)
    assert dev[0] < 0.02
    assert dev[0] < 0.4 * dev[1]  # approaches the limit like omega^2


def test_hull_haskind_relation(hull_case):
    """B_jj = k / (8 pi rho g c_g) int |X_j(beta)|^2 dbeta over 12 headings (36 give the same).

    Surge and pitch only: the hull's heave damping is a near-cancellation of the columns' and
    plates' radiated waves (B33 ~ 1 % of critical), and Haskind's B33 differs from the pressure
    B33 by ~20 % at the default mesh (docs/hydrodynamics.md). The pressure-integrated B33 is the wrong one: on the
    optimum's column alone against a converged mesh it is -45 % at 0.6 rad/s while Haskind's
    relation on the default mesh's |X3| is within 0.5 % of the converged mesh's B33 (measured; the slow test
    test_stepped_column_default_mesh_against_a_converged_reference asserts 5 %) and -5.5 % from
    the exact solution (test_stepped_column_heave_damping_against_the_eigenfunction_solution); the
    heave relation itself is checked on the single cylinder."""
    _, _, ds = hull_case
    for w in (0.7,):
        k, cg = wavenumber(w, 130.0, G), group_velocity(w, 130.0, G)
        for dof in ("Surge", "Pitch"):
            x = ds.excitation_force.sel(omega=w, influenced_dof=dof).values
            haskind = k / (8 * np.pi * RHO * G * cg) * np.mean(np.abs(x) ** 2) * 2 * np.pi
            b = ds.radiation_damping.sel(omega=w, influenced_dof=dof, radiating_dof=dof).item()
            assert haskind == pytest.approx(b, rel=0.05), (w, dof)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="known disagreement, docs/hydrodynamics.md 'Disagreement: Haskind for "
                   "the hull's heave': the pressure-integrated B33 is under-resolved at the plate edges "
                   "(Haskind +19 % at 0.7 rad/s on the default mesh)")
def test_hull_heave_haskind_relation_within_a_few_per_cent(hull_case):
    """The acceptance's Haskind check for the hull's heave, at the 5 % of surge and pitch above."""
    _, _, ds = hull_case
    w = 0.7
    k, cg = wavenumber(w, 130.0, G), group_velocity(w, 130.0, G)
    x = ds.excitation_force.sel(omega=w, influenced_dof="Heave").values
    haskind = k / (8 * np.pi * RHO * G * cg) * np.mean(np.abs(x) ** 2) * 2 * np.pi
    b = ds.radiation_damping.sel(omega=w, influenced_dof="Heave", radiating_dof="Heave").item()
    assert haskind == pytest.approx(b, rel=0.05)


def test_hull_fixed_body_drift_energy_balance(hull_case):
    """Lossless fixed body: the interference term of the drift removes exactly the scattered energy
    (optical theorem), so int |H_D|^2 from the Kochin functions and Im H_D(0) must agree."""
    _, _, ds = hull_case
    from model.hydrodynamics.drift import drift_factors

    for w in (0.7,):
        h = ds.kochin_diffraction.sel(omega=w, wave_direction=0.0).values
        k = ds.wavenumber.sel(omega=w).item()
        depth = ds.green_function_depth.sel(omega=w).item()
        interference, quadratic = drift_factors(w, k, depth)
        scattered = quadratic / k * np.mean(np.abs(h) ** 2) * 2 * np.pi  # P / (rho c) form
        removed = -interference / k * np.real(h[0])  # -coef1 Im(i H(0)) / k
        assert scattered == pytest.approx(removed, rel=0.05), w


def test_finite_depth_limits_are_checked_before_solving():
    """A finite water depth must exceed the draft, and the lowest frequency must have k h at or
    above Capytaine's practical finite-depth limit; both are InputErrors before any panel is
    solved (a depth of 10 m gave panels below the sea bottom and a NotImplementedError traceback;
    walkthrough review 2026-12-16). At the limit Capytaine solves; 4 % below it (k h = 0.135)
    Capytaine itself fails: the check is Capytaine's limit, not a guess."""
    from model.hydrodynamics import check_depth_for, solve_hydrodynamics
    from model.hydrodynamics.solve import FINITE_DEPTH_MIN_KH

    with pytest.raises(InputError, match="water_depth.*deeper than the hull's draft 21.94 m"):
        solve_hydrodynamics(design_platform(24.0, 4.5), [0.5], water_depth=20.0)
    depth = 20.0

    def omega(kh):
        return math.sqrt(G * kh / depth * math.tanh(kh))

    limit = omega(FINITE_DEPTH_MIN_KH)
    with pytest.raises(InputError, match=r"omegas.*k h >= 0.14"):
        check_depth_for(8.0, depth, [0.99 * limit, 1.0], G)
    check_depth_for(8.0, math.inf, [1e-3], G)  # deep water has no such limit
    check_depth_for(8.0, depth, [limit], G)
    body, _ = cylinder_body(5.0, 8.0, 2.0, n_around=16)
    ds = solve_body(body, [limit], water_depth=depth, rho=RHO, g=G, kochin=False)
    assert np.isfinite(ds.added_mass.values).all()
    with pytest.raises(Exception, match="cannot evaluate finite depth Green function"):
        solve_body(body, [omega(0.135)], water_depth=depth, rho=RHO, g=G, kochin=False)


def _free_floating_rao(ds, radius, draft, cog_z):
    """Motion RAO of the truncated cylinder floating freely (m = rho V, no mooring, no viscous
    damping; CoG at ``cog_z`` so that it is stable in pitch) from its panel coefficients."""
    from model.hydrodynamics.drift import motion_rao

    dofs = list(ds.radiating_dof.values)
    volume = math.pi * radius**2 * draft
    m = RHO * volume
    mass = np.diag([m, m, m, 0.0, 0.0, m * radius**2 / 2])
    own = m * (radius**2 / 4 + draft**2 / 12)
    mass[3, 3] = mass[4, 4] = own + m * cog_z**2
    mass[0, 4] = mass[4, 0] = m * cog_z
    mass[1, 3] = mass[3, 1] = -m * cog_z
    stiffness = np.zeros((6, 6))
    stiffness[2, 2] = RHO * G * math.pi * radius**2
    stiffness[3, 3] = stiffness[4, 4] = RHO * G * (math.pi * radius**4 / 4 - volume * draft / 2) - m * G * cog_z
    a = ds.added_mass.sel(influenced_dof=dofs, radiating_dof=dofs).values
    b = ds.radiation_damping.sel(influenced_dof=dofs, radiating_dof=dofs).values
    x = ds.excitation_force.sel(wave_direction=0.0, influenced_dof=dofs).values
    return dofs, motion_rao(ds.omega.values, mass, a, b, stiffness, x)


def test_drift_of_a_freely_floating_cylinder():
    """The drift of a moving body (the radiation rows of the quadratic form, with the RAO), on
    a truncated cylinder floating freely in deep water (test audit 2026-12-16: only fixed bodies
    and the short-wave limit were checked):

    - energy: with no damping but radiation the floating body absorbs no power, so its total
      Kochin function H_D + sum H_j xi_j obeys the optical theorem, within 6 % at 0.8 and
      1.3 rad/s on this mesh (the fixed body: 2-3 %). This holds for the displacement RAO; with
      the velocity RAO -i w xi it fails by 25-140 %, so the radiation Kochin functions are per
      unit displacement, as the drift uses them;
    - Capytaine 3.0's own far-field drift (capytaine.post_pro.mean_drift_force, deep water; its
      finite-depth factor is wrong, docs/hydrodynamics.md) with the same Kochin functions and
      RAO equals ours to 1e-8."""
    import xarray as xr
    from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force

    from model.hydrodynamics.drift import drift_factors, drift_from_quadratic_form, surge_drift_quadratic_form

    body, _ = cylinder_body(A_TC, T_TC, 1.0, n_around=32)
    omegas = [0.8, 1.3]
    ds = solve_body(body, omegas, water_depth=math.inf, rho=RHO, g=G, kochin=True)
    dofs, xi = _free_floating_rao(ds, A_TC, T_TC, cog_z=-6.0)
    assert np.abs(xi[:, 2]).max() > 0.05 and np.abs(xi[:, 4]).max() > 0.05  # it heaves and pitches
    theta = ds.theta.values
    ours = []
    for i, w in enumerate(omegas):
        k = float(ds.wavenumber.values[i])
        hd = ds.kochin_diffraction.isel(omega=i, wave_direction=0).values
        hr = ds.kochin_radiation.isel(omega=i).sel(radiating_dof=dofs).values
        interference, quadratic = drift_factors(w, k, math.inf)

        def optical(h):
            return quadratic * np.mean(np.abs(h) ** 2) * 2 * np.pi / (-interference * np.real(h[0]))

        assert optical(hd + xi[i] @ hr) == pytest.approx(1.0, abs=0.06), w
        assert abs(optical(hd + (-1j * w * xi[i]) @ hr) - 1.0) > 0.2, w
        q = surge_drift_quadratic_form(np.vstack([hd[None], hr]), theta, w, k, math.inf, RHO, 0.0)
        ours.append(drift_from_quadratic_form(q[None], xi[i][None])[0])
    # Capytaine wants theta over [0, 2 pi] with the heading strictly inside: extend periodically
    step = theta[1] - theta[0]

    def periodic(values):
        return np.concatenate([values[..., -1:], values, values[..., :2]], axis=-1)

    cds = xr.Dataset(
        {"kochin_diffraction": (("omega", "wave_direction", "theta"), periodic(ds.kochin_diffraction.values)),
         "kochin_radiation": (("omega", "radiating_dof", "theta"), periodic(ds.kochin_radiation.sel(radiating_dof=dofs).values))},
        coords={"omega": omegas, "wave_direction": [0.0], "radiating_dof": dofs,
                "theta": np.concatenate([[-step], theta, [2 * np.pi, 2 * np.pi + step]]),
                "wavenumber": ("omega", ds.wavenumber.values), "water_depth": np.inf, "rho": RHO, "g": G})
    rao = xr.DataArray(xi[:, None, :], dims=("omega", "wave_direction", "radiating_dof"),
                       coords={"omega": omegas, "wave_direction": [0.0], "radiating_dof": dofs})
    theirs = far_field_mean_drift_force(rao, cds).drift_force_surge.values[:, 0, 0]
    np.testing.assert_allclose(np.real(theirs), ours, rtol=1e-8)
    assert np.all(np.abs(np.imag(theirs)) < 1e-9 * np.abs(theirs))
