"""Panel meshes of the 3-column hull (and of single cylinders for validation) for Capytaine 3.0.

The wetted surface of one column is a surface of revolution about the column axis with the
profile (radial distance rho, height z), from the keel centre outwards and upwards:

1. keel disk ``z = -T``, ``0 <= rho <= r_hp`` (normal down);
2. heave-plate wall ``rho = r_hp``, ``-T <= z <= -T + h_hp``;
3. annular step on top of the heave plate ``z = -T + h_hp``, ``r <= rho <= r_hp`` (normal up);
4. column wall ``rho = r``, ``-T + h_hp <= z <= 0``.

The lid is the inner waterplane disk ``z = 0``, ``rho <= r`` of each column; it removes the
irregular frequencies of the interior problem (Capytaine's extended boundary integral equation).

Symmetry (hull; the validation bodies are described with their functions): only the half
``y >= 0`` of the column on the x axis (azimuth 0) is panelled; the hull is
``RotationSymmetricMesh(ReflectionSymmetricMesh(half, "xOz"), n=3)`` (the dihedral group of the
hull: 3-fold about z and the mirror about the x-z plane), which Capytaine's engine exploits with
block-circulant matrices. The lid carries the same structure (otherwise Capytaine drops the
symmetry).

Panel grading (hull only): the spacing along the profile grows with the distance ``s`` from the
waterline circle (``rho = r``, ``z = 0``) as ``h(s) = mesh_size * min(1, WATERLINE_PANEL_FRACTION
+ s / WATERLINE_GRADING_LENGTH)``. The wave potential varies fastest there (decay length g/omega^2
= 4.4 m at 1.5 rad/s): with uniform 2.5 m panels the optimum's A11 and |X1| were 3.4 % / 5.2 % off a
mesh twice as fine at 1.2 / 1.5 rad/s; graded, the comparison is within 3 % at 0.3-1.5 rad/s.
Waterline panels of 0.10 of the mesh size (0.15 until 2026-12-25) also resolve A11 in the
columns' surge resonance trough near 1.35 rad/s: +2.2 % there against +3.2 % with 0.15, at most
+2.6 % over 1.2-1.5 rad/s, for 3.7 % more panels on the optimum (docs/hydrodynamics.md, "Mesh
convergence"). ``h`` scales with ``mesh_size`` everywhere, so half the mesh size halves every
panel. The lid keeps uniform panels: a lid graded towards its rim too was slower (d = 21 m,
h_hp = 1 m: 102 s against 68 s per design) and moved A11 in that trough further (5.0 % against
3.2 % at 1.35 rad/s). The
validation cylinders keep uniform panels (their convergence is documented against closed forms).

Polygon correction: a circle of radius ``rho`` discretised by ``n`` straight panels has the area
``(n / 2 pi) sin(2 pi / n) pi rho^2`` (-0.5 % for n = 36). Vertex rings are placed at
``rho sqrt(dtheta / sin dtheta)`` so that every polygon has the circle's area; the mesh then has
the hull's exact displaced volume and waterplane area (to 1e-15). The waterplane's second moment,
summed at the face centroids, is 0.12-0.21 % low (optimum / d = 15 m), which moves the buoyancy
part of C55 by +0.6 % on the optimum (docs/hydrodynamics.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..hull import HullGeometry
from ..validation import InputError, check_range

DEFAULT_MESH_SIZE = 2.5  # [m] target panel size along the profile and around the heave plate
MIN_PANELS_AROUND = 24  # panels around each column (full circle) at least
# [m] finest accepted: the dense influence matrices grow with the panel count n squared. Panel
# counts of the grid's largest hull (d = 21 m, h_hp = 1 m; 2026-12-24) and the estimated size of
# one (n/6)^2 complex block of the six-fold symmetric (3 rotations x reflection) matrices:
# 1.0 m 23,040 panels, 0.24 GB; 0.75 m 40,704, 0.74 GB; 0.5 m 90,432, 3.6 GB (some 40 GB for
# the matrices); 0.3 m (the bound until 2026-12-24) 234,000, 24 GB. 1.25 m already takes ~25 s
# per frequency (the slow convergence tests' fine mesh).
MESH_SIZE_MIN = 1.0
STEPPED_COLUMN_MESH_SIZE_MIN = 0.05  # [m] the rotation-symmetric validation column (stepped_column_body)
WATERLINE_PANEL_FRACTION = 0.10  # [-] panel size at the waterline / mesh_size (hull, see docstring; 0.15 until 2026-12-25)
WATERLINE_GRADING_LENGTH = 6.0  # [m] distance from the waterline over which panels grow by mesh_size
MESH_SCHEME = "waterline-graded-3"  # part of the hydrodynamics cache key: change with the hull mesh rule

RIGID_BODY_DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


@dataclass(frozen=True)
class MeshInfo:
    """Resolution of a generated mesh."""

    mesh_size: float  # [m] requested target panel size
    panels_around: int  # panels around each column (full circle)
    nb_hull_faces: int  # panels on the wetted hull (all columns)
    nb_lid_faces: int  # panels on the waterplane lids (all columns)


def _polyline(corners: list[tuple[float, float]], size: float) -> np.ndarray:
    """Points along the corners with uniform spacing <= size [m] on every segment."""
    return _graded_polyline(corners, lambda rho, z: np.full(np.shape(rho), float(size)))


def _graded_segment(p0, p1, spacing) -> np.ndarray:
    """Points from p0 to p1 (both included) with local spacing about ``spacing(rho, z)`` [m]: the
    number of panels is the integral of 1/spacing along the segment (rounded up) and the points are
    equally spaced in that integral, so no panel is longer than the largest spacing over it."""
    length = math.hypot(p1[0] - p0[0], p1[1] - p0[1])
    t = np.linspace(0.0, 1.0, 2001)
    rho, z = p0[0] + (p1[0] - p0[0]) * t, p0[1] + (p1[1] - p0[1]) * t
    inverse = 1.0 / spacing(rho, z)
    count = np.concatenate([[0.0], np.cumsum(0.5 * (inverse[1:] + inverse[:-1]) * np.diff(t) * length)])
    n = max(1, int(math.ceil(count[-1] - 1e-9)))
    s = np.interp(np.linspace(0.0, count[-1], n + 1), count, t)
    return np.column_stack([p0[0] + (p1[0] - p0[0]) * s, p0[1] + (p1[1] - p0[1]) * s])


def _graded_polyline(corners: list[tuple[float, float]], spacing) -> np.ndarray:
    points = [np.asarray([corners[0]])]
    for a, b in zip(corners[:-1], corners[1:]):
        points.append(_graded_segment(a, b, spacing)[1:])
    return np.concatenate(points)


def waterline_spacing(column_radius: float, mesh_size: float):
    """Target panel size [m] at (rho, z) of a column profile: ``mesh_size`` times
    ``min(1, WATERLINE_PANEL_FRACTION + s / WATERLINE_GRADING_LENGTH)``, with ``s`` the distance
    from the waterline circle (rho = column_radius, z = 0)."""
    def spacing(rho, z):
        distance = np.hypot(np.asarray(rho) - column_radius, np.asarray(z))
        return mesh_size * np.minimum(1.0, WATERLINE_PANEL_FRACTION + distance / WATERLINE_GRADING_LENGTH)
    return spacing


def _revolved_half(profile: np.ndarray, n_half: int, x_axis: float):
    """Vertices and faces of the half (theta in [0, pi], i.e. y >= 0) surface of revolution of
    ``profile`` (rho, z) about the vertical axis through (x_axis, 0), ``n_half`` panels around."""
    return _revolved(profile, n_half, x_axis, math.pi)


def _revolved(profile: np.ndarray, n_panels: int, x_axis: float, angle: float):
    """Vertices and faces of the surface of revolution of ``profile`` (rho, z) over theta in
    [0, angle] about the vertical axis through (x_axis, 0), ``n_panels`` panels around.

    Faces are ordered (a, d, c, b) so that the normal points away from the body for a profile
    that runs outwards along the keel and upwards along the walls (see module docstring);
    panels touching the axis are triangles.
    """
    dtheta = angle / n_panels
    scale = math.sqrt(dtheta / math.sin(dtheta))  # area-preserving polygon radius
    theta = np.linspace(0.0, angle, n_panels + 1)
    rho, z = profile[:, 0], profile[:, 1]
    n_t = n_panels + 1
    vx = x_axis + scale * rho[:, None] * np.cos(theta)[None, :]
    vy = scale * rho[:, None] * np.sin(theta)[None, :]
    vz = np.broadcast_to(z[:, None], vx.shape)
    vertices = np.column_stack([vx.ravel(), vy.ravel(), vz.ravel()])
    faces = []
    for i in range(len(profile) - 1):
        for j in range(n_panels):
            a, b = i * n_t + j, (i + 1) * n_t + j
            c, d = (i + 1) * n_t + j + 1, i * n_t + j + 1
            if rho[i] == 0.0:
                faces.append([a, c, b])
            elif rho[i + 1] == 0.0:
                faces.append([a, d, b])
            else:
                faces.append([a, d, c, b])
    return vertices, faces


def panels_around(radius: float, mesh_size: float) -> int:
    """Panels around a circle of ``radius`` [m] for the target ``mesh_size`` [m]: even (mirror
    symmetry), at least :data:`MIN_PANELS_AROUND`."""
    n_half = max(MIN_PANELS_AROUND // 2, int(math.ceil(math.pi * radius / mesh_size - 1e-9)))
    return 2 * n_half


def wave_resolution(body, g: float) -> tuple[float, float]:
    """(r [m], omega [rad/s]): the largest panel radius of ``body``'s mesh and the highest wave
    frequency it resolves by Capytaine's rule, a deep-water wavelength 2 pi g / omega^2 of at least
    8 r (the solver switches Capytaine's own warning off, docs/hydrodynamics.md)."""
    radius = float(np.max(body.mesh.faces_radiuses))
    return radius, math.sqrt(2 * math.pi * g / (8 * radius))


def check_mesh_size(geometry: HullGeometry, mesh_size: float) -> float:
    """Validate the target panel size [m] for this hull and return it.

    Allowed: ``MESH_SIZE_MIN <= mesh_size <= r_hp - r``. A panel larger than the heave-plate
    overhang ``r_hp - r`` cannot represent the annular step that carries the plate's heave
    Froude-Krylov force and added mass (the heave-plate wall always gets at least one panel
    row, so the plate height itself does not limit the size).
    """
    overhang = geometry.heave_plate_radius - geometry.column_radius
    return check_range(
        "mesh_size", mesh_size, MESH_SIZE_MIN, overhang,
        unit=f"m (at most the heave-plate overhang r_hp - r = {overhang:.2f} m of this hull)",
    )


def _body(half, half_lid, n_rotation: int | None, name: str):
    import capytaine as cpt

    mesh = cpt.ReflectionSymmetricMesh(cpt.Mesh(*half, name=f"{name}_half"), plane="xOz")
    lid = None
    if half_lid is not None:
        lid = cpt.ReflectionSymmetricMesh(cpt.Mesh(*half_lid, name=f"{name}_lid_half"), plane="xOz")
    if n_rotation is not None:
        mesh = cpt.RotationSymmetricMesh(mesh, n=n_rotation)
        lid = cpt.RotationSymmetricMesh(lid, n=n_rotation) if lid is not None else None
    dofs = cpt.rigid_body_dofs(rotation_center=np.zeros(3))
    return cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=dofs, name=name)


def _column_corners(geometry: HullGeometry) -> list[tuple[float, float]]:
    """Corners (rho, z) of one column's wetted profile: keel centre, plate edge, plate top, column
    foot, waterline (module docstring)."""
    t, r, r_hp, h_hp = geometry.draft, geometry.column_radius, geometry.heave_plate_radius, geometry.heave_plate_height
    return [(0.0, -t), (r_hp, -t), (r_hp, -t + h_hp), (r, -t + h_hp), (r, 0.0)]


def hull_body(geometry: HullGeometry, mesh_size: float = DEFAULT_MESH_SIZE, *, lid: bool = True):
    """Capytaine ``FloatingBody`` of the wetted 3-column hull with heave plates.

    Parameters
    ----------
    geometry : HullGeometry
        From :func:`model.hull.geometry_of` (draft, radii, spacing d [m]).
    mesh_size : float
        Target panel size [m] along the profile away from the waterline (finer towards it, see
        the module docstring); panels around each column follow from the heave-plate
        circumference (:func:`panels_around`), the same count on every ring.
    lid : bool
        Add the inner-waterplane lids (irregular-frequency removal).

    Returns
    -------
    (capytaine.FloatingBody, MeshInfo)
        Rigid-body DoFs Surge..Yaw about the rotation centre (0, 0, 0) (still water, centreline).
    """
    size = check_mesh_size(geometry, mesh_size)
    r, r_hp, h_hp = geometry.column_radius, geometry.heave_plate_radius, geometry.heave_plate_height
    corners = _column_corners(geometry)
    n_around = panels_around(r_hp, size)
    spacing = waterline_spacing(r, size)
    half = _revolved_half(_graded_polyline(corners, spacing), n_around // 2, geometry.spacing)
    half_lid = None
    if lid:
        half_lid = _revolved_half(_polyline([(0.0, 0.0), (r, 0.0)], size), n_around // 2, geometry.spacing)
    body = _body(half, half_lid, 3, f"hull_d{geometry.spacing:g}_h{h_hp:g}")
    info = MeshInfo(size, n_around, body.mesh.nb_faces, body.lid_mesh.nb_faces if body.lid_mesh is not None else 0)
    return body, info


def stepped_column_body(geometry: HullGeometry, mesh_size: float = DEFAULT_MESH_SIZE, *, spacing=None,
                        n_around: int | None = None):
    """One column of the hull with its heave plate, alone, on the z axis (validation).

    The profile is the hull's (keel, plate wall, step, column wall) with the hull's grading
    (:func:`waterline_spacing`) unless ``spacing(rho, z)`` [m] is given; ``n_around`` defaults to
    the hull's :func:`panels_around`. The mesh is rotation-symmetric with one block per azimuthal
    strip, so Capytaine's cost grows like n_around times the square (matrices) or cube (solves) of
    the profile's panel count, not with the total squared: fine reference meshes (0.5 m, 220
    around: 40,000 panels) solve in seconds per frequency. No lid (the checks stay below the
    column's first irregular frequency, 1.48 rad/s for the optimum's 10.8 m column radius).
    Returns (FloatingBody, MeshInfo).
    """
    import capytaine as cpt

    # not the hull's MESH_SIZE_MIN: one block per strip makes far finer meshes affordable here
    overhang = geometry.heave_plate_radius - geometry.column_radius
    size = check_range("mesh_size", mesh_size, STEPPED_COLUMN_MESH_SIZE_MIN, overhang,
                       unit=f"m (at most the heave-plate overhang r_hp - r = {overhang:.2f} m of this hull)")
    r, r_hp, h_hp = geometry.column_radius, geometry.heave_plate_radius, geometry.heave_plate_height
    corners = _column_corners(geometry)
    n = panels_around(r_hp, size) if n_around is None else int(n_around)
    if n < 4:
        raise InputError("n_around", n, "an integer >= 4")
    profile = _graded_polyline(corners, waterline_spacing(r, size) if spacing is None else spacing)
    mesh = cpt.RotationSymmetricMesh(cpt.Mesh(*_revolved(profile, 1, 0.0, 2 * math.pi / n), name="column_strip"), n=n)
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=np.zeros(3)),
                            name=f"column_d{geometry.spacing:g}_h{h_hp:g}")
    return body, MeshInfo(size, n, body.mesh.nb_faces, 0)


def cylinder_body(
    radius: float, draft: float, mesh_size: float, *, n_around: int | None = None,
    bottom_mounted: bool = False, lid: bool = True,
):
    """A single vertical circular cylinder on the z axis (validation cases).

    ``bottom_mounted`` omits the keel disk (a cylinder standing on the sea bed at ``z = -draft``,
    MacCamy-Fuchs case; no lid then). Returns (FloatingBody, MeshInfo).
    """
    check_range("radius", radius, 0.0, None, low_inclusive=False, unit="m")
    check_range("draft", draft, 0.0, None, low_inclusive=False, unit="m")
    size = check_range("mesh_size", mesh_size, 0.01 * radius, radius, unit="m (at most the radius)")
    n_around = panels_around(radius, size) if n_around is None else int(n_around)
    if n_around < 4 or n_around % 2:
        raise InputError("n_around", n_around, "an even integer >= 4")
    corners = [(radius, -draft), (radius, 0.0)] if bottom_mounted else [(0.0, -draft), (radius, -draft), (radius, 0.0)]
    half = _revolved_half(_polyline(corners, size), n_around // 2, 0.0)
    half_lid = None
    if lid and not bottom_mounted:
        half_lid = _revolved_half(_polyline([(0.0, 0.0), (radius, 0.0)], size), n_around // 2, 0.0)
    body = _body(half, half_lid, None, f"cylinder_a{radius:g}_T{draft:g}")
    info = MeshInfo(size, n_around, body.mesh.nb_faces, body.lid_mesh.nb_faces if body.lid_mesh is not None else 0)
    return body, info


@dataclass(frozen=True)
class MeshHydrostatics:
    """Hydrostatics integrated over the panels of the wetted hull (no lid) [SI].

    ``stiffness`` is the 6x6 buoyancy (surface) part of the rigid-body hydrostatic stiffness about
    the rotation centre (0, 0, 0), rows influenced / columns radiating DoF:
    C33 = rho g A_wp, C35 = C53 = -rho g int x dA, C34 = C43 = rho g int y dA,
    C44 = rho g (int y^2 dA + V z_B), C55 = rho g (int x^2 dA + V z_B), C45 = -rho g int x y dA
    (Capytaine's rigid-body formulas, e.g. Newman, *Marine Hydrodynamics*, Sec. 6.16, without the
    weight terms). The weight/mooring terms -m g z_G in C44, C55 are added by the coupled model.
    """

    displaced_volume: float  # [m^3]
    buoyancy_centre: tuple[float, float, float]  # [m]
    waterplane_area: float  # [m^2]
    waterplane_inertia_yy: float  # int x^2 dA [m^4]
    stiffness: np.ndarray  # (6, 6) [N/m, N, N m/rad]


def mesh_hydrostatics(body, rho: float, g: float) -> MeshHydrostatics:
    """Hydrostatics of ``body``'s hull mesh (merged, because Capytaine 3.0.0's own hydrostatics
    fail on rotation-symmetric meshes)."""
    mesh = body.mesh.merged()
    centres, normals, areas = mesh.faces_centers, mesh.faces_normals, mesh.faces_areas
    x, y, z = centres.T
    volume = float(np.sum(z * normals[:, 2] * areas))  # V = int z n_z dS (z = 0 on the waterplane)
    z_b = float(np.sum(0.5 * z**2 * normals[:, 2] * areas) / volume)
    x_b = float(np.sum(x * z * normals[:, 2] * areas) / volume)
    y_b = float(np.sum(y * z * normals[:, 2] * areas) / volume)
    # Waterplane integrals int f(x, y) dA = -int f n_z dS over the wetted surface (Gauss, f(x,y)).
    def wp(f):
        return float(-np.sum(f * normals[:, 2] * areas))
    a_wp, sx, sy, ixx, iyy, ixy = wp(1.0), wp(x), wp(y), wp(y**2), wp(x**2), wp(x * y)
    c = np.zeros((6, 6))
    c[2, 2] = a_wp
    c[2, 3] = c[3, 2] = sy
    c[2, 4] = c[4, 2] = -sx
    c[3, 3] = ixx + volume * z_b
    c[4, 4] = iyy + volume * z_b
    c[3, 4] = c[4, 3] = -ixy
    c[3, 5] = -volume * x_b
    c[4, 5] = -volume * y_b
    return MeshHydrostatics(volume, (x_b, y_b, z_b), a_wp, iyy, rho * g * c)
