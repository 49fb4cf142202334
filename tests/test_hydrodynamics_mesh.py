"""Hull mesh, mesh hydrostatics and input checks of model.hydrodynamics (no BEM solves)."""

import math

import numpy as np
import pytest

from model.hull import design_platform, geometry_of
from model.hydrodynamics import (
    DEFAULT_MESH_SIZE, check_frequencies, check_water_depth, default_frequency_grid, hull_body, mesh_hydrostatics,
    solve_hydrodynamics,
)
from model.parameters import GRAVITY, WATER_DENSITY
from model.validation import InfeasibleDesignError, InputError

RHO_G = WATER_DENSITY * GRAVITY
DESIGNS = [(24.0, 4.5), (15.0, 4.5), (20.0, 1.0)]


@pytest.fixture(scope="module", params=DESIGNS, ids=lambda p: f"d{p[0]:g}_h{p[1]:g}")
def design(request):
    return design_platform(*request.param)


def test_default_grid_covers_wave_band():
    w = default_frequency_grid()
    assert w.size >= 30 and w[0] == pytest.approx(0.05) and w[-1] == pytest.approx(2.5)
    assert np.all(np.diff(w) > 0)


def test_mesh_symmetry_structure(design):
    import capytaine as cpt

    body, info = hull_body(geometry_of(design))
    for mesh in (body.mesh, body.lid_mesh):
        assert isinstance(mesh, cpt.RotationSymmetricMesh) and mesh.n == 3
        assert isinstance(mesh.wedge, cpt.ReflectionSymmetricMesh) and mesh.wedge.plane == "xOz"
    # the lid kept the symmetry, so the joined mesh is still dihedral (else Capytaine drops it)
    assert isinstance(body.mesh_including_lid, cpt.RotationSymmetricMesh)
    assert info.nb_hull_faces == body.mesh.nb_faces and info.panels_around % 2 == 0


def test_mesh_covers_the_four_surfaces_with_outward_normals(design):
    geom = geometry_of(design)
    body, _ = hull_body(geom)
    mesh = body.mesh.merged()
    c, n = mesh.faces_centers, mesh.faces_normals
    keel = np.isclose(c[:, 2], -geom.draft)
    step = np.isclose(c[:, 2], -geom.draft + geom.heave_plate_height)
    assert np.all(n[keel, 2] < -0.99) and np.all(n[step, 2] > 0.99)
    axes = geom.column_centres()
    nearest = np.argmin(((c[:, None, :2] - axes[None]) ** 2).sum(-1), axis=1)
    radial = c[:, :2] - axes[nearest]
    walls = ~(keel | step)
    assert np.all(np.sum(radial[walls] * n[walls, :2], axis=1) > 0)  # walls point away from their axis
    assert c[:, 2].max() < 0 and c[:, 2].min() > -geom.draft - 1e-9
    # the annular step spans r..r_hp around each axis
    rad = np.linalg.norm(radial[step], axis=1)
    assert rad.min() > geom.column_radius * 0.99 and rad.max() < geom.heave_plate_radius * 1.01


def test_mesh_hydrostatics_match_hull_module(design):
    """Acceptance: hydrostatic stiffness from the mesh equal to the hull module's within 1 %.

    Measured tighter, and held there: the mesh's polygons keep the circles' areas, so V, z_B and
    C33 agree to rounding; the waterplane inertia's face-centroid rule leaves C55's buoyancy part
    0.01-0.6 % off, the total C55 0.05-0.19 % (docs/hydrodynamics.md)."""
    body, _ = hull_body(geometry_of(design))
    hs = mesh_hydrostatics(body, WATER_DENSITY, GRAVITY)
    assert hs.displaced_volume == pytest.approx(design.displaced_volume, rel=1e-9)
    assert hs.buoyancy_centre[2] == pytest.approx(design.buoyancy_centre_z, rel=1e-9)
    assert hs.stiffness[2, 2] == pytest.approx(design.c33, rel=1e-9)
    c55_buoyancy = RHO_G * (design.waterplane_inertia + design.displaced_volume * design.buoyancy_centre_z)
    assert hs.stiffness[4, 4] == pytest.approx(c55_buoyancy, rel=0.01)
    # with the weight term counted as in the hull module (m g z_G, mooring left out) the target
    # C55 is recovered
    c55 = hs.stiffness[4, 4] - design.system_mass * GRAVITY * design.system_cog_z
    assert c55 == pytest.approx(design.c55, rel=3e-3)
    assert hs.stiffness[3, 3] == pytest.approx(hs.stiffness[4, 4], rel=1e-9)  # 3-fold symmetry
    off = hs.stiffness.copy()
    np.fill_diagonal(off, 0.0)
    assert np.abs(off).max() < 1e-6 * hs.stiffness[2, 2] * geometry_of(design).spacing


def test_mesh_size_too_coarse_for_heave_plate_is_rejected():
    geom = geometry_of(design_platform(15.0, 4.5))
    overhang = geom.heave_plate_radius - geom.column_radius
    with pytest.raises(InputError, match="mesh_size"):
        hull_body(geom, overhang * 1.05)
    with pytest.raises(InputError, match="mesh_size"):
        hull_body(geom, 0.0)
    hull_body(geom, overhang)  # the limit itself is allowed


def test_bad_frequency_grids_are_rejected():
    with pytest.raises(InputError, match="omegas"):
        check_frequencies([-0.1, 0.5, 1.0])
    with pytest.raises(InputError, match="omegas"):
        check_frequencies([0.0, 0.5])
    with pytest.raises(InputError, match="omegas"):
        check_frequencies([0.5, 0.4])
    with pytest.raises(InputError, match="omegas"):
        check_frequencies([])
    with pytest.raises(InputError, match="omegas"):
        solve_hydrodynamics(design_platform(24.0, 4.5), [-1.0, 0.5])


def test_water_depth_input():
    assert math.isinf(check_water_depth("inf")) and math.isinf(check_water_depth(math.inf))
    assert check_water_depth("130") == 130.0
    for bad in (-5.0, 0.0, "deepish", float("nan")):
        with pytest.raises(InputError, match="water_depth"):
            check_water_depth(bad)


def test_infeasible_hull_is_rejected():
    with pytest.raises(InfeasibleDesignError):
        design_platform(15.0, 1.0)
    with pytest.raises(InputError, match="design_or_geometry"):
        solve_hydrodynamics((24.0, 4.5), [0.5])


def test_default_mesh_size_is_valid_for_the_paper_grid():
    from model.hull import paper_grid

    for d, h in paper_grid():
        try:
            geom = geometry_of(design_platform(d, h))
        except InfeasibleDesignError:
            continue
        assert geom.heave_plate_radius - geom.column_radius >= DEFAULT_MESH_SIZE


def _column_wall_rows(body, geometry):
    """Sorted z of the vertex rings on the column wall (rho = r) of the column on the x axis."""
    v = body.mesh.merged().vertices
    rho = np.hypot(v[:, 0] - geometry.spacing, v[:, 1])
    on_wall = (np.abs(rho - geometry.column_radius) < 0.02 * geometry.column_radius) & (v[:, 2] > -geometry.draft + geometry.heave_plate_height + 1e-6)
    return np.unique(np.round(v[on_wall, 2], 9))


def test_panels_are_graded_towards_the_waterline():
    """Column-wall rows: about mesh_size * WATERLINE_PANEL_FRACTION at the waterline, growing with
    depth up to mesh_size, every row within the rule at its far end; half the mesh size gives twice
    the rows and a finer waterline row (so 'twice as fine' refines there too)."""
    from model.hydrodynamics.mesh import WATERLINE_GRADING_LENGTH, WATERLINE_PANEL_FRACTION

    geometry = geometry_of(design_platform(24.0, 4.5))
    rows = {}
    for size in (DEFAULT_MESH_SIZE, DEFAULT_MESH_SIZE / 2):
        z = _column_wall_rows(hull_body(geometry, size)[0], geometry)
        dz = np.diff(z)
        assert z[-1] == pytest.approx(0.0, abs=1e-9)
        assert dz[-1] < 2 * size * WATERLINE_PANEL_FRACTION  # the top row is fine (uniform panels: = size)
        # spacing shrinks towards the waterline; the rows are rounded to 1e-9 m above, so a
        # difference of two spacings carries up to 2e-9 m of that rounding
        assert np.all(np.diff(dz) <= 2e-9)
        assert dz.max() <= size * (1 + 1e-9)
        # every panel within the spacing rule at its depth (distance from the waterline circle)
        depth_mid = -0.5 * (z[1:] + z[:-1])
        bound = size * np.minimum(1.0, WATERLINE_PANEL_FRACTION + (depth_mid + 0.5 * dz) / WATERLINE_GRADING_LENGTH)
        assert np.all(dz <= bound * (1 + 1e-6))
        rows[size] = dz
    coarse, fine = rows[DEFAULT_MESH_SIZE], rows[DEFAULT_MESH_SIZE / 2]
    assert fine.size >= 2 * coarse.size - 1
    assert fine[-1] < 0.6 * coarse[-1]


def test_stepped_column_is_one_column_of_the_hull():
    """The validation body (one column with its plate, full rotation symmetry): a third of the
    hull's displaced volume and waterplane area, centre of buoyancy on its axis at the hull's depth."""
    from model.hydrodynamics.mesh import stepped_column_body

    geometry = geometry_of(design_platform(24.0, 4.5))
    column, info = stepped_column_body(geometry)
    hull_mesh, hull_info = hull_body(geometry)
    hull = mesh_hydrostatics(hull_mesh, 1025.0, 9.81)
    single = mesh_hydrostatics(column, 1025.0, 9.81)
    assert info.panels_around == 44 and info.nb_lid_faces == 0
    assert 3 * info.nb_hull_faces == hull_info.nb_hull_faces  # the hull's profile, grading included
    assert single.displaced_volume == pytest.approx(hull.displaced_volume / 3, rel=1e-3)
    assert single.waterplane_area == pytest.approx(hull.waterplane_area / 3, rel=1e-3)
    assert single.buoyancy_centre[2] == pytest.approx(hull.buoyancy_centre[2], rel=1e-3)
    assert abs(single.buoyancy_centre[0]) < 1e-6 and abs(single.buoyancy_centre[1]) < 1e-6
