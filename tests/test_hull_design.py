"""Hull design routines against the paper's optimum, its grid and independent hydrostatics."""

from __future__ import annotations

import dataclasses
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from model import calibration
from model.hull import (
    Cylinder,
    HullGeometry,
    column_stack_moments,
    design_platform,
    geometry_of,
    hydrostatics,
    paper_grid,
    pitch_restoring,
    tripod_design,
)
from model.parameters import SOURCES, HullParameters, ORIGINS, describe
from model.validation import InfeasibleDesignError, InputError

P = HullParameters()


@pytest.fixture(scope="module")
def optimum():
    return design_platform(24.0, 4.5)


@pytest.fixture(scope="module")
def grid():
    out = {}
    for d, h in paper_grid():
        try:
            out[(d, h)] = design_platform(d, h)
        except InfeasibleDesignError as err:
            out[(d, h)] = err
    return out


def test_optimum_matches_paper(optimum):
    # Paper Section 6, "Parameters of optimum design", with the acceptance's tolerances. The
    # draft and the platform mass are the calibration's targets (model/calibration.py: freeboard
    # and the mooring's vertical pull fitted to them), so they hold by construction; the radii follow the paper's
    # geometry rules, C55 is the draft solve's target, and the CoG is the one value not fitted.
    assert optimum.column_radius == pytest.approx(10.81, abs=0.01)
    assert optimum.heave_plate_radius == pytest.approx(17.4, abs=0.1)
    assert optimum.draft == pytest.approx(21.94, abs=0.5)
    assert optimum.platform_mass == pytest.approx(3.115e7, rel=0.03)
    assert optimum.platform_cog_z == pytest.approx(-13.36, abs=0.7)
    assert optimum.c55 == pytest.approx(2.255e9, rel=1e-3)


def test_calibrated_defaults_are_the_calibration():
    """freeboard and mooring_vertical_load are fitted once to the optimum's draft and platform
    mass; the committed defaults must be that fit (re-run here), and the platform CoG is the check."""
    freeboard, mooring_load = calibration.calibrate_freeboard_and_mooring_load(P)
    assert P.freeboard == pytest.approx(freeboard, rel=1e-3)
    assert P.mooring_vertical_load == pytest.approx(mooring_load, rel=1e-3)
    assert SOURCES["freeboard"].origin == "calibrated"
    assert SOURCES["mooring_vertical_load"].origin == "calibrated"


def test_hull_tower_is_the_tower_model():
    from model.tower import floating_tower_mode

    tower = floating_tower_mode()
    assert P.tower_mass == pytest.approx(tower.tower_mass, rel=2e-3)
    assert P.tower_cog_height_above_base == pytest.approx(tower.tower_cog_height, abs=0.05)
    assert P.tower_pitch_inertia == pytest.approx(tower.tower_pitch_inertia, rel=2e-3)
    assert P.tower_base_z + tower.length == pytest.approx(115.63, abs=0.01)


def test_hull_rna_inertia_is_the_turbine_s():
    from model.turbine import DTU10MW

    turbine = DTU10MW()
    above_top = P.rna_cog_z - 115.63
    assert P.rna_mass == pytest.approx(turbine.rna_mass, rel=1e-3)
    assert P.rna_pitch_inertia == pytest.approx(turbine.rna_pitch_inertia_tower_top - turbine.rna_mass * above_top**2,
                                                rel=2e-3)


def test_every_parameter_has_a_source():
    rows = describe(P)
    assert {r["name"] for r in rows} == set(SOURCES)
    assert all(r["origin"] in ORIGINS and r["source"] and r["unit"] for r in rows)


def test_tripod_reproduces_table_3_end_points():
    assert tripod_design(10.0).mass == pytest.approx(447e3, rel=2e-3)
    assert tripod_design(35.0).mass == pytest.approx(1716e3, rel=2e-3)
    masses = [tripod_design(d).mass for d in (15, 20, 24)]
    assert masses == sorted(masses)


def test_grid_designs_solve_with_decreasing_draft(grid):
    solved = {k: v for k, v in grid.items() if not isinstance(v, Exception)}
    # 29 of the 30 designs solve; d = 15 m, h_hp = 1.0 m is the documented exception below.
    assert set(grid) - set(solved) == {(15.0, 1.0)}
    for design in solved.values():
        assert 0 < design.draft <= 80.0
        assert design.c55 == pytest.approx(P.target_c55, rel=1e-6)
        assert design.ballast_mass >= 0
    for h in (1.0, 4.5, 8.0):
        drafts = [solved[(d, h)].draft for d in range(15, 25) if (d, h) in solved]
        assert all(a > b for a, b in zip(drafts, drafts[1:]))
    assert solved[(15.0, 4.5)].ballast_stabilised
    assert solved[(15.0, 8.0)].ballast_stabilised
    assert not solved[(24.0, 4.5)].ballast_stabilised


def test_deep_draft_corner_sits_at_the_80m_bound():
    """Finding (docs/hull.md): with the paper's Table 2 walls and lids, d = 15 m with the thinnest
    heave plate needs 81.67 m of draft, 2.1 % beyond the paper's 80 m bound. The paper chose
    its d range so that the deepest designs just meet the bound; this test pins the size of the
    deviation to 5 cm so a change in the structural model that moves it is noticed (a 0.5 m band
    missed the floating-tower change of 2026-12-13, which moved it from 80.83 to 81.15 m; the C55
    convention of 2026-12-22 moved it to 81.67 m)."""
    with pytest.raises(InfeasibleDesignError, match="max_draft"):
        design_platform(15.0, 1.0)
    p80 = dataclasses.replace(P, max_draft=85.0)
    assert design_platform(15.0, 1.0, p80).draft == pytest.approx(81.67, abs=0.05)


def test_too_wide_spacing_is_refused_with_the_least_reachable_c55():
    """C55(draft) dips to a minimum near 9 m of draft and rises beyond. Up to d = 24.88 m
    (h_hp = 4.5 m) the dip reaches below the target and the draft is the upward root, continuing
    the grid's family (the draft keeps falling with d); from d = 24.9 m the waterplane is stiffer
    than the target at every draft, and the error names the least C55 the drafts reach, checked
    against the hull's own C55 at that draft."""
    from model.hull import _evaluate

    drafts = [design_platform(d, 4.5).draft for d in (24.0, 24.5, 24.8, 24.88)]
    assert all(a > b for a, b in zip(drafts, drafts[1:])) and drafts[-1] > 9.0
    assert _evaluate(24.88, 4.5, 4.55, P, strict=False)[-1] > P.target_c55  # above at the shallowest draft too
    with pytest.raises(InfeasibleDesignError, match=r"d=25 m.*exceeds the target C55 .* at every draft from 4.55 to 80 m") as err:
        design_platform(25.0, 4.5)
    least, at = re.search(r"\(least ([0-9.e+]+) N m/rad at ([0-9.]+) m\)", str(err.value)).groups()
    assert float(least) > P.target_c55
    assert _evaluate(25.0, 4.5, float(at), P, strict=False)[-1] == pytest.approx(float(least), rel=1e-3)


def test_system_pitch_inertia_is_the_sum_of_its_parts(grid):
    """About the system CoG: platform (about its own CoG) + tower and RNA with their own pitch
    inertias, each moved by the parallel-axis theorem."""
    for design in grid.values():
        if isinstance(design, Exception):
            continue
        parts = [(design.platform_mass, design.platform_cog_z, design.platform_pitch_inertia),
                 (P.tower_mass, P.tower_cog_z, P.tower_pitch_inertia), (P.rna_mass, P.rna_cog_z, P.rna_pitch_inertia)]
        mass = sum(m for m, _, _ in parts)
        cog = sum(m * z for m, z, _ in parts) / mass
        inertia = sum(own + m * (z - cog) ** 2 for m, z, own in parts)
        assert design.system_mass == pytest.approx(mass, rel=1e-12)
        assert design.system_pitch_inertia == pytest.approx(inertia, rel=1e-9)


def test_vertical_force_balance_closes(grid):
    """Buoyancy of the actual geometry (volume integrated column by column, not the hull module's
    displaced_volume) against the sum of the mass items and the mooring pull."""
    for design in grid.values():
        if isinstance(design, Exception):
            continue
        geom = geometry_of(design)
        parts = [((float(x), float(y)), c) for x, y in geom.column_centres() for c in geom.outer]
        volume, _ = _tilted_buoyancy_moment(parts, 0.0)
        buoyancy = P.water_density * P.gravity * volume
        mass = design.concrete_mass + design.tripod_mass + design.ballast_mass + P.tower_mass + P.rna_mass
        weight = mass * P.gravity + design.mooring_vertical_load
        assert abs(buoyancy - weight) <= 1e-6 * buoyancy, (design.spacing, design.heave_plate_height)


def test_mass_items_add_up(optimum):
    assert optimum.platform_mass == pytest.approx(
        optimum.concrete_mass + optimum.tripod_mass + optimum.ballast_mass, rel=1e-12
    )
    assert optimum.system_mass == pytest.approx(optimum.platform_mass + P.tower_mass + P.rna_mass, rel=1e-12)
    cost = 399 * optimum.concrete_mass / 1e3 + 4500 * optimum.tripod_mass / 1e3
    assert optimum.material_cost == pytest.approx(cost, rel=1e-12)


# --- independent hydrostatics: tilt the real geometry and integrate the submerged volume ----

def _tilted_buoyancy_moment(cylinders_xy, beta, n_r=24, n_phi=96):
    """Integral of x' dV over the part of the body below still water after a pitch rotation
    R_y(beta) about the origin (x' = x cos b + z sin b, z' = -x sin b + z cos b), by Gauss-Legendre
    quadrature over each cylinder's disc and exact integration along its axis; also returns V."""
    nodes, weights = np.polynomial.legendre.leggauss(n_r)
    phi = (np.arange(n_phi) + 0.5) * 2 * np.pi / n_phi
    volume = moment = 0.0
    for (xc, yc), cyl in cylinders_xy:
        s = 0.5 * (nodes + 1) * cyl.radius
        w_r = 0.5 * weights * cyl.radius * s
        x = xc + s[:, None] * np.cos(phi)[None, :]
        weight = w_r[:, None] * (2 * np.pi / n_phi)
        z_surface = x * math.tan(beta)
        z_top = np.clip(z_surface, cyl.z_bottom, cyl.z_top)
        length = z_top - cyl.z_bottom
        volume += float(np.sum(weight * length))
        moment += float(
            np.sum(weight * (x * math.cos(beta) * length + math.sin(beta) * (z_top**2 - cyl.z_bottom**2) / 2))
        )
    return volume, moment


def _fd_c55(cylinders_xy, cog_z, beta=1e-3, weight=None):
    """C55 = -dM_y/dbeta from the restoring moment M_y = -rho g int x' dV + W z_G sin(beta) with the
    weight W at the CoG (default rho g V0: a freely floating body; the hull passes its structural
    weight m g, the mooring's pull acting at the fairleads and not part of C55)."""
    rho_g = P.water_density * P.gravity
    v0, _ = _tilted_buoyancy_moment(cylinders_xy, 0.0)
    weight = rho_g * v0 if weight is None else weight

    def moment(b):
        _, m = _tilted_buoyancy_moment(cylinders_xy, b)
        return -rho_g * m + weight * cog_z * math.sin(b)

    return -(moment(beta) - moment(-beta)) / (2 * beta), v0


def test_single_cylinder_hydrostatics_closed_form():
    radius, draft = 7.0, 30.0
    cyl = Cylinder(-draft, 10.0, radius)
    c55, volume = _fd_c55([((0.0, 0.0), cyl)], cog_z=-20.0)
    v_exact = math.pi * radius**2 * draft
    c55_exact = P.water_density * P.gravity * (math.pi * radius**4 / 4 + v_exact * (-draft / 2) - v_exact * (-20.0))
    assert volume == pytest.approx(v_exact, rel=1e-9)
    assert c55 == pytest.approx(c55_exact, rel=1e-4)
    # the hull module's own hydrostatics on plain cylinders (plate radius = column radius, a
    # freely floating body m = rho V): three coincident columns are three times the closed form,
    # and spaced at d from the centre the waterplane adds pi r^2 sum(x^2) = 1.5 pi r^2 d^2
    rho = P.water_density
    for spacing in (0.0, 20.0):
        outer = (Cylinder(-draft, -draft + 2.0, radius), Cylinder(-draft + 2.0, 10.0, radius))
        geom = HullGeometry(spacing, 2.0, draft, radius, radius, 10.0, outer, ())
        hs = hydrostatics(geom)
        assert hs.displaced_volume == pytest.approx(3 * v_exact, rel=1e-12)
        assert hs.buoyancy_centre_z == pytest.approx(-draft / 2, rel=1e-12)
        assert hs.waterplane_area == pytest.approx(3 * math.pi * radius**2, rel=1e-12)
        inertia = 3 * math.pi * radius**4 / 4 + 1.5 * math.pi * radius**2 * spacing**2
        assert hs.waterplane_inertia == pytest.approx(inertia, rel=1e-12)
        c55_spaced = 3 * c55_exact + rho * P.gravity * 1.5 * math.pi * radius**2 * spacing**2
        assert pitch_restoring(hs, rho * 3 * v_exact, -20.0) == pytest.approx(c55_spaced, rel=1e-12)


@pytest.mark.parametrize("spacing,height", [(24.0, 4.5), (18.0, 8.0), (15.0, 4.5)])
def test_c55_equals_finite_difference_of_restoring_moment(spacing, height):
    design = design_platform(spacing, height)
    geom = geometry_of(design)
    parts = [((float(x), float(y)), c) for x, y in geom.column_centres() for c in geom.outer]
    c55_fd, volume = _fd_c55(parts, design.system_cog_z, weight=design.system_mass * P.gravity)
    assert volume == pytest.approx(design.displaced_volume, rel=1e-9)
    # the acceptance asks 1 %; measured <= 6e-7, so 1e-4 (as the single cylinder) also catches a
    # 1 % waterplane-inertia error (test audit 2026-12-16)
    assert c55_fd == pytest.approx(design.c55, rel=1e-4)


def test_concrete_mass_of_one_cylinder_shell():
    outer = [Cylinder(-10.0, 0.0, 5.0)]
    inner = [Cylinder(-10.0, 0.0, 4.4)]
    shell = column_stack_moments(outer, 2750.0, 20.0) + column_stack_moments(inner, -2750.0, 20.0)
    assert shell.mass == pytest.approx(3 * 2750.0 * math.pi * (25 - 4.4**2) * 10, rel=1e-12)
    assert shell.cog_z == pytest.approx(-5.0)


def test_column_stack_pitch_inertia_by_quadrature():
    """Pitch inertia about the origin, int (x^2 + z^2) dm, of a cylinder replicated on the three
    column axes, against a midpoint quadrature over each column's volume in polar coordinates
    (independent of the closed form a^2/4 + h^2/12 + z_c^2 + x_i^2; test audit 2026-12-16: a disc
    term a^2/2 raised the platform's pitch inertia 15 % and only a range check noticed)."""
    from model.hull import COLUMN_AZIMUTHS_DEG

    cyl, density, spacing = Cylinder(-18.0, -4.0, 6.5), 2500.0, 21.0
    moments = column_stack_moments([cyl], density, spacing)
    n_r, n_phi, n_z = 200, 256, 50
    rho = (np.arange(n_r) + 0.5) / n_r * cyl.radius
    phi = (np.arange(n_phi) + 0.5) / n_phi * 2 * math.pi
    z = cyl.z_bottom + (np.arange(n_z) + 0.5) / n_z * cyl.height
    r, p, zz = np.meshgrid(rho, phi, z, indexing="ij")
    dm = density * r * (cyl.radius / n_r) * (2 * math.pi / n_phi) * (cyl.height / n_z)
    mass = inertia = first = 0.0
    for azimuth in COLUMN_AZIMUTHS_DEG:
        x = spacing * math.cos(math.radians(azimuth)) + r * np.cos(p)
        mass += dm.sum()
        first += (dm * zz).sum()
        inertia += (dm * (x**2 + zz**2)).sum()
    assert moments.mass == pytest.approx(mass, rel=1e-9)
    assert moments.moment_z == pytest.approx(first, rel=1e-9)
    assert moments.inertia_yy_origin == pytest.approx(inertia, rel=1e-4)  # midpoint rule in r: O(1/n_r^2)


# --- bad input -------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "spacing,height,field",
    [(40.0, 4.5, "spacing"), (5.0, 4.5, "spacing"), (20.0, -1.0, "heave_plate_height"), (20.0, float("nan"), "heave_plate_height")],
)
def test_bad_free_variables_name_the_field(spacing, height, field):
    with pytest.raises(InputError, match=field):
        design_platform(spacing, height)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, timeout=300)


def test_cli_design_json_keys():
    out = _cli("design", "--spacing", "24", "--heave-plate-height", "4.5", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("column_radius", "heave_plate_radius", "draft", "displaced_volume", "platform_mass",
                "platform_cog_z", "system_mass", "system_cog_z", "c55", "tripod_mass", "concrete_mass",
                "ballast_mass", "material_cost"):
        assert math.isfinite(data[key])
    assert data["draft"] == pytest.approx(21.94, abs=0.5)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="known disagreement, docs/hull.md 'Finding: the deep-draft corner': "
                   "d = 15 m, h_hp = 1 m needs 81.67 m of draft, beyond the 80 m bound")
def test_all_30_grid_designs_solve(grid):
    """The acceptance: all 30 grid designs solve with a draft in (0, 80] m."""
    failed = [key for key, value in grid.items() if isinstance(value, InfeasibleDesignError)]
    assert not failed, failed
    assert all(0.0 < design.draft <= 80.0 for design in grid.values()), grid


def test_cli_design_grid_json():
    out = _cli("design", "--grid", "--json")
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)
    assert len(rows) == 30
    assert all("spacing" in r and "heave_plate_height" in r for r in rows)
    assert sum("error" in r for r in rows) == 1
    # in the grid's order, the infeasible design in its place
    assert [(r["spacing"], r["heave_plate_height"]) for r in rows] == [tuple(map(float, p)) for p in paper_grid()]


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--spacing", "50", "--heave-plate-height", "4.5"], "--spacing = 50.0"),  # the option, not the field
        (["--spacing", "20", "--heave-plate-height", "-2"], "--heave-plate-height = -2.0"),
        (["--spacing", "20", "--heave-plate-height", "nan"], "--heave-plate-height = nan"),
        (["--spacing", "15", "--heave-plate-height", "1.0"], "max_draft"),
    ],
)
def test_cli_bad_input_exits_nonzero_without_traceback(args, needle):
    out = _cli("design", *args)
    assert out.returncode != 0
    assert needle in out.stderr
    assert "Traceback" not in out.stderr


def test_geometry_of_refuses_a_design_of_other_parameters():
    """A design made with another column-radius fraction must not be meshed (or cached) with the
    default parameters' radii (found in review: it was, 4 % too large)."""
    other = dataclasses.replace(P, column_radius_fraction=0.50)
    design = design_platform(24.0, 4.5, other)
    assert geometry_of(design, other).column_radius == pytest.approx(design.column_radius, rel=1e-12)
    with pytest.raises(InputError, match="design.column_radius"):
        geometry_of(design)


def test_ballast_level_holds_the_ballast_mass(grid):
    """The ballast level a design reports (and ``design --plot`` draws) holds its ballast: the
    hull cavities filled from the keel up to ``ballast_top_z``, times three columns and the
    ballast density, give ``ballast_mass`` (independent of the solver's fill routine)."""
    for key, design in grid.items():
        if isinstance(design, InfeasibleDesignError):
            continue
        cavities = geometry_of(design).cavities
        filled = sum(c.volume for c in (cav.clipped(-math.inf, design.ballast_top_z) for cav in cavities) if c is not None)
        assert 3 * P.ballast_density * filled == pytest.approx(design.ballast_mass, rel=1e-9), key
        assert -design.draft < design.ballast_top_z < P.freeboard, key


def test_cli_design_plot_draws_the_design_and_the_grid(tmp_path):
    from matplotlib.image import imread

    one, shapes = tmp_path / "design.png", tmp_path / "grid.png"
    out = _cli("design", "--spacing", "24", "--heave-plate-height", "4.5", "--json", "--plot", str(one))
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["draft"] == pytest.approx(21.94, abs=0.5)  # stdout stays JSON
    out = _cli("design", "--grid", "--plot", str(shapes))
    assert out.returncode == 0, out.stderr
    assert "infeasible: d=15 m, h_hp=1 m" in out.stdout
    for path in (one, shapes):
        image = imread(path)
        assert image.shape[0] > 500 and image.shape[1] > 800 and image[..., :3].std() > 0.05, path  # drawn, not blank
    bad = _cli("design", "--spacing", "24", "--heave-plate-height", "4.5", "--plot", str(tmp_path / "design.xyz"))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "unknown figure format 'xyz'" in bad.stderr, bad.stderr
    assert not (tmp_path / "design.xyz").exists()


def test_design_space_ends_just_beyond_the_paper_s_grid():
    """The upper edge of the design space (docs/hull.md): the draft falls steeply towards it; just
    beyond it the thick plates find no draft whose C55 is as low as the target (the waterplane is
    too stiff) and the thin plate runs out of ballast first (the hull alone is too heavy for the
    buoyancy at the draft that meets C55). Edges bisected 2026-12-24: 24.91 / 24.89 / 24.55 m for
    h_hp = 1 / 4.5 / 8 m."""
    for height, edge, reason in ((1.0, 24.91, "is too heavy"), (4.5, 24.89, "waterplane is too stiff"),
                                 (8.0, 24.55, "waterplane is too stiff")):
        drafts = [design_platform(d, height).draft for d in (24.0, 24.25, edge - 0.01)]
        assert drafts[0] > drafts[1] > drafts[2] > height + 1.0, (height, drafts)
        with pytest.raises(InfeasibleDesignError, match=reason):
            design_platform(edge + 0.01, height)


def test_cli_hull_option_sets_the_design_parameters():
    """``--hull KEY=VALUE`` (design, hydro, linearize, case, indicators) applies a study's [hull]
    override: the design's draft is the design routines' with it; a bad key or value exits 2 with
    one line naming --hull, before any solve."""
    soft = dataclasses.replace(P, target_c55=2.0e9, concrete_cost=450.0)
    out = _cli("design", "--spacing", "24", "--heave-plate-height", "4.5", "--hull", "target_c55=2.0e9",
               "--hull", "concrete_cost=450", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    expected = design_platform(24.0, 4.5, soft)
    assert data["draft"] == pytest.approx(expected.draft, rel=1e-12) and data["c55"] == pytest.approx(2.0e9, rel=1e-9)
    assert data["material_cost"] == pytest.approx(expected.material_cost, rel=1e-12)
    for command in (("design",), ("linearize", "--wind-speed", "13.9"), ("hydro", "--out", "/tmp/never.nc")):
        bad = _cli(*command, "--spacing", "24", "--heave-plate-height", "4.5", "--hull", "freeboard=12")
        assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and bad.stderr.startswith("error: --hull: hull.freeboard:"), (
            command, bad.stderr)


def test_single_design_commands_build_their_model_with_the_hull_option(monkeypatch):
    """linearize / case / indicators build their design and coupled model through
    pipeline.commands.linearize.model_for: with --hull, both get the parameters (the hydrodynamics
    stubbed: this checks the plumbing, not the solve); with --onshore a bad --hull is still refused."""
    import argparse

    import pipeline.hydro_cache as hydro_cache
    from pipeline.commands import linearize
    from pipeline.study import StudyError

    built = {}
    monkeypatch.setattr(hydro_cache, "is_cached", lambda *a, **k: True)
    monkeypatch.setattr(hydro_cache, "cached_hydrodynamics", lambda design, **k: "hydro")
    monkeypatch.setattr(linearize.HydroCoefficients, "from_dataset", staticmethod(lambda ds: ds))
    monkeypatch.setattr(linearize, "design_model",
                        lambda design, hydro, params, rotor: built.update(design=design, params=params, rotor=rotor))
    args = argparse.Namespace(spacing=24.0, heave_plate_height=4.5, hull=["target_c55=2.0e9"], cache_dir=None, onshore=False)
    linearize.model_for(args)
    soft = dataclasses.replace(P, target_c55=2.0e9)
    assert built["params"] == soft and built["design"] == design_platform(24.0, 4.5, soft)
    from model.rotor import rotor_aerodynamics

    assert built["rotor"] is rotor_aerodynamics()  # the default rotor without --induction / --tracking-tsr
    linearize.model_for(argparse.Namespace(**vars(args), induction="buhl", tracking_tsr=8.5))
    assert built["rotor"] is rotor_aerodynamics("buhl", 8.5)
    with pytest.raises(StudyError, match="hull.freeboard"):
        linearize.model_for(argparse.Namespace(spacing=None, heave_plate_height=None, hull=["freeboard=1"], cache_dir=None,
                                               onshore=True))


def test_draft_bound_below_the_plate_is_refused():
    """A max_draft not above the heave plate (the draft scan would run backwards) is an input error."""
    with pytest.raises(InputError, match=re.escape("max_draft = 8.0 is not allowed: expected a draft bound above h_hp + 0.05 m")):
        design_platform(24.0, 8.0, dataclasses.replace(P, max_draft=8.0))
