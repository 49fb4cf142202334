"""Mesh convergence (slow): default mesh against a mesh twice as fine, optimum and deep-draft hull.

Acceptance: A11, A33, A55, |X1|, |X3|, |X5| within 3 % of the 2x finer mesh. Where a quantity is
in a cancellation notch (|X3| of the optimum near 0.5 rad/s nearly vanishes), a pointwise relative
error is meaningless; the error is then measured against the quantity's maximum over the checked
band (documented in docs/hydrodynamics.md). Deep water: the mesh error does not depend on depth
and the deep-water Green function is 2.5x cheaper.
"""

import json
import math

import numpy as np
import pytest

from model.hull import design_platform, geometry_of
from model.hydrodynamics import DEFAULT_MESH_SIZE, hull_body, solve_body

OMEGAS = np.array([0.3, 0.6, 0.9, 1.2, 1.5])
QUANTITIES = [("A11", "added_mass", "Surge"), ("A33", "added_mass", "Heave"), ("A55", "added_mass", "Pitch"),
              ("X1", "excitation_force", "Surge"), ("X3", "excitation_force", "Heave"), ("X5", "excitation_force", "Pitch")]
NOTCH_FRACTION = 0.1  # below 10 % of its band maximum a value is in a notch


def _values(ds, var, dof):
    if var == "added_mass":
        return ds[var].sel(influenced_dof=dof, radiating_dof=dof).values
    return np.abs(ds[var].sel(wave_direction=0.0, influenced_dof=dof).values)


def convergence_errors(spacing, heave_plate_height):
    geom = geometry_of(design_platform(spacing, heave_plate_height))
    out = {}
    for label, size in (("default", DEFAULT_MESH_SIZE), ("fine", DEFAULT_MESH_SIZE / 2)):
        body, info = hull_body(geom, size)
        out[label] = (solve_body(body, OMEGAS, water_depth=math.inf, rho=1025.0, g=9.81, kochin=False), info)
    errors = {}
    for name, var, dof in QUANTITIES:
        coarse, fine = _values(out["default"][0], var, dof), _values(out["fine"][0], var, dof)
        scale = np.where(np.abs(fine) >= NOTCH_FRACTION * np.abs(fine).max(), np.abs(fine), np.abs(fine).max())
        errors[name] = (np.abs(coarse - fine) / scale).tolist()
    return errors, out["default"][1], out["fine"][1]


@pytest.mark.slow
@pytest.mark.parametrize("spacing,heave_plate_height", [(24.0, 4.5), (15.0, 4.5)])
def test_default_mesh_within_3_percent_of_twice_finer(spacing, heave_plate_height):
    errors, coarse, fine = convergence_errors(spacing, heave_plate_height)
    print(json.dumps({"design": [spacing, heave_plate_height], "omegas": OMEGAS.tolist(),
                      "panels": [coarse.nb_hull_faces + coarse.nb_lid_faces, fine.nb_hull_faces + fine.nb_lid_faces],
                      "max_error": {k: max(v) for k, v in errors.items()}, "errors": errors}))
    for name, errs in errors.items():
        assert max(errs) < 0.03, (name, errs)


@pytest.mark.slow
def test_hull_heave_haskind_gap_closes_with_the_mesh():
    """The hull's heave damping from the pressure and from Haskind's relation (12 headings, 130 m)
    differ by +22 % at the default mesh (docs/hydrodynamics.md); both are estimates of the same
    B33, so the gap must shrink as the mesh is refined (uniform panels: +32/+22/+18/+13 % at
    4/2.5/1.75/1.25 m; waterline-graded, since 2026-12-16: +33/+19/+13 % at 4/2.5/1.25 m)."""
    from model.hydrodynamics.references import group_velocity, wavenumber

    geom = geometry_of(design_platform(24.0, 4.5))
    betas = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    w, depth, rho, g = 0.7, 130.0, 1025.0, 9.81
    k, cg = wavenumber(w, depth, g), group_velocity(w, depth, g)
    gaps = []
    for size in (4.0, DEFAULT_MESH_SIZE, DEFAULT_MESH_SIZE / 2):
        body, _ = hull_body(geom, size)
        ds = solve_body(body, [w], water_depth=depth, rho=rho, g=g, wave_directions=betas, kochin=False)
        x = ds.excitation_force.sel(omega=w, influenced_dof="Heave").values
        haskind = k / (8 * np.pi * rho * g * cg) * np.mean(np.abs(x) ** 2) * 2 * np.pi
        pressure = ds.radiation_damping.sel(omega=w, influenced_dof="Heave", radiating_dof="Heave").item()
        gaps.append(haskind / pressure - 1.0)
    print(json.dumps({"mesh": [4.0, DEFAULT_MESH_SIZE, DEFAULT_MESH_SIZE / 2], "haskind_gap": gaps}))
    assert gaps[0] > gaps[1] > gaps[2] > 0.0
    assert gaps[2] < 0.75 * gaps[1]


def _edge_graded_spacing(geometry, size):
    """Reference grading: the hull's waterline rule plus every edge of the heave plate (its two
    convex outer edges, where the potential flow is singular, and the concave junction with the
    column) refined to 0.05 * size, growing back to ``size`` over 3 m."""
    from model.hydrodynamics.mesh import WATERLINE_GRADING_LENGTH, WATERLINE_PANEL_FRACTION

    r, r_hp = geometry.column_radius, geometry.heave_plate_radius
    top = -geometry.draft + geometry.heave_plate_height
    lines = [(r, 0.0, WATERLINE_PANEL_FRACTION, WATERLINE_GRADING_LENGTH),
             (r, top, 0.05, 3.0), (r_hp, top, 0.05, 3.0), (r_hp, -geometry.draft, 0.05, 3.0)]

    def spacing(rho, z):
        factor = np.ones(np.shape(rho))
        for line_rho, line_z, fraction, length in lines:
            factor = np.minimum(factor, fraction + np.hypot(np.asarray(rho) - line_rho, np.asarray(z) - line_z) / length)
        return size * factor
    return spacing


@pytest.mark.slow
def test_stepped_column_default_mesh_against_a_converged_reference():
    """The optimum's column with its heave plate, alone (rotation-symmetric, so a converged mesh is
    affordable): the default mesh against a 0.5 m, 220-around mesh refined at every plate edge
    (which agrees with the same rule at 0.25 m / 440 around within 0.5 %, B33 1.3 %).

    A11, A33, A55, |X1|, |X3|, |X5| of the default mesh are within 3 % of the reference. Its
    pressure-integrated B33 is not: the plate's near-cancelling radiated wave is under-resolved
    at its edges (-45 % at 0.6 rad/s), while Haskind's relation applied to the default mesh's |X3|
    recovers the converged B33 within 5 %. This is why the hull's heave Haskind check misses
    (docs/hydrodynamics.md, "Haskind"). Against the exact solution (the next test) this panel
    reference's own pressure B33 is 5.5 % low at 0.6 rad/s, so the numbers here are relative to a
    reference that is converged in A, X and B at 1.2 rad/s but not quite in B33 at 0.6 rad/s."""
    from model.hydrodynamics.mesh import stepped_column_body
    from model.hydrodynamics.references import haskind_damping_axisymmetric

    geometry = geometry_of(design_platform(24.0, 4.5))
    omegas = [0.6, 1.2]
    solve = dict(water_depth=math.inf, rho=1025.0, g=9.81, kochin=False)
    default, _ = stepped_column_body(geometry)
    reference, info = stepped_column_body(geometry, 0.5, spacing=_edge_graded_spacing(geometry, 0.5), n_around=220)
    coarse, fine = solve_body(default, omegas, **solve), solve_body(reference, omegas, **solve)
    report = {"panels": [default.mesh.nb_faces, info.nb_hull_faces]}
    for name, var, dof in QUANTITIES:
        c, f = _values(coarse, var, dof), _values(fine, var, dof)
        report[name] = (c / f - 1).round(4).tolist()
    b_c, b_f = (d.radiation_damping.sel(influenced_dof="Heave", radiating_dof="Heave").values for d in (coarse, fine))
    haskind = {name: np.array([haskind_damping_axisymmetric(w, complex(d.excitation_force.sel(
        omega=w, wave_direction=0.0, influenced_dof="Heave").item()), "Heave", math.inf) for w in omegas])
        for name, d in (("default", coarse), ("reference", fine))}
    report.update(B33_pressure=(b_c / b_f - 1).round(4).tolist(), B33_haskind=(haskind["default"] / b_f - 1).round(4).tolist(),
                  reference_haskind_gap=(haskind["reference"] / b_f - 1).round(4).tolist())
    print(json.dumps(report))
    for name, _, _ in QUANTITIES:
        assert max(abs(e) for e in report[name]) < 0.03, (name, report[name])
    assert report["B33_pressure"][0] < -0.3  # the default mesh's pressure B33 at 0.6 rad/s
    assert max(abs(e) for e in report["B33_haskind"]) < 0.05
    # the reference is itself consistent: its Haskind gap is a tenth of the default mesh's or less
    gaps_default = np.abs(haskind["default"] / b_c - 1)
    assert np.all(np.abs(np.array(report["reference_haskind_gap"])) < 0.1 * gaps_default + 0.002)


@pytest.mark.slow
def test_edge_refined_column_converges_to_the_eigenfunction_solution():
    """The edge-refined 39,600-panel mesh of the optimum's column (the reference above), 130 m,
    against the exact three-region eigenfunction solution: A33 within 0.5 % (measured -0.3 %), the
    pressure B33 -5.5 % / -0.6 % at 0.6 / 1.2 rad/s (default mesh -48 % / -7 %) and Haskind's B33 from
    its |X3| -1.2 % / -0.5 %: the panel B33 converges to the exact one, slowly at 0.6 rad/s."""
    from model.hydrodynamics.mesh import stepped_column_body
    from model.hydrodynamics.references import haskind_damping_axisymmetric, stepped_cylinder_heave_radiation

    geometry = geometry_of(design_platform(24.0, 4.5))
    omegas = [0.6, 1.2]
    body, _ = stepped_column_body(geometry, 0.5, spacing=_edge_graded_spacing(geometry, 0.5), n_around=220)
    default, _ = stepped_column_body(geometry)
    fine, coarse = (solve_body(b, omegas, water_depth=130.0, rho=1025.0, g=9.81, kochin=False) for b in (body, default))
    for w in omegas:
        exact = stepped_cylinder_heave_radiation(w, geometry.column_radius, geometry.heave_plate_radius,
                                                 geometry.draft, geometry.heave_plate_height, 130.0)
        sel = dict(omega=w, influenced_dof="Heave", radiating_dof="Heave")
        b_fine, b_coarse = (d.radiation_damping.sel(**sel).item() / exact.damping - 1 for d in (fine, coarse))
        x3 = complex(fine.excitation_force.sel(omega=w, wave_direction=0.0, influenced_dof="Heave").item())
        assert fine.added_mass.sel(**sel).item() == pytest.approx(exact.added_mass, rel=0.005), w
        assert abs(b_fine) < 0.1 and abs(b_fine) < 0.2 * abs(b_coarse), (w, b_fine, b_coarse)
        assert haskind_damping_axisymmetric(w, x3, "Heave", 130.0) == pytest.approx(exact.damping, rel=0.02), w


@pytest.mark.slow
def test_optimum_a11_within_3_percent_between_the_test_frequencies():
    """The acceptance's 3 % of a mesh twice as fine for the optimum's A11 between the five
    frequencies of the test above (deep water, as there), over the columns' surge resonance at
    1.2-1.5 rad/s, where A11 falls to a trough near 1.35-1.40 rad/s. With waterline panels of 0.15
    of the mesh size (until 2026-12-25) it was +3.2 % off at 1.35 rad/s; with 0.10 +2.2 % there
    and at most +2.6 % (1.40 rad/s) (docs/hydrodynamics.md, "The optimum's column-interaction
    resonance")."""
    geom = geometry_of(design_platform(24.0, 4.5))
    omegas = [1.2, 1.25, 1.3, 1.35, 1.4, 1.45, 1.5]
    a11 = []
    for size in (DEFAULT_MESH_SIZE, DEFAULT_MESH_SIZE / 2):
        body, _ = hull_body(geom, size)
        ds = solve_body(body, omegas, water_depth=math.inf, rho=1025.0, g=9.81, kochin=False)
        a11.append(ds.added_mass.sel(influenced_dof="Surge", radiating_dof="Surge").values)
    print(json.dumps({"omegas": omegas, "a11_error": (a11[0] / a11[1] - 1).round(4).tolist()}))
    np.testing.assert_allclose(a11[0], a11[1], rtol=0.03)
