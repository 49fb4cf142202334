"""Parametric design of the 3-column concrete semi-submersible (paper Sections 2-3.2).

Every design follows from two free variables, the column spacing ``d`` (distance of the column
axes from the platform centreline) and the heave-plate height ``h_hp``. The dependent
variables (paper Table 1) are computed here: column and heave-plate radius, the draft solved
so that the pitch restoring C55 meets its target, the steel tripod, the ballast that closes the
vertical force balance, the mass distribution and the material cost.

Geometry conventions: z is up with z = 0 at still water, x points downwind (along wind and
waves); the three columns stand at azimuths 0, 120 and 240 deg (one downwind, two upwind, like
the fairleads). Each column is a stack of coaxial vertical cylinders: the heave plate (radius
r_hp, height h_hp, flush with the keel) and the column above it (radius r, up to the freeboard).
The heave plate is a concrete ring box (0.4 m lids, 0.6 m outer wall) whose cavity is open to the
column's; ballast fills the cavities from the keel up. Numbers that are not free variables come
from :mod:`model.parameters`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from .parameters import HullParameters
from .validation import InfeasibleDesignError, InputError, check_range

COLUMN_AZIMUTHS_DEG = (0.0, 120.0, 240.0)
N_COLUMNS = len(COLUMN_AZIMUTHS_DEG)
# Sum over the columns of (x_i / d)^2 for azimuths 0/120/240 deg: 1 + 1/4 + 1/4.
_SUM_X2_PER_D2 = float(sum(math.cos(math.radians(a)) ** 2 for a in COLUMN_AZIMUTHS_DEG))

SPACING_RANGE = (10.0, 35.0)  # [m] where the tripod model of paper Table 3 is defined
HEAVE_PLATE_HEIGHT_MAX = 12.0  # [m]


@dataclass(frozen=True)
class Cylinder:
    """A solid vertical circular cylinder on a column axis, z_bottom..z_top [m], radius [m]."""

    z_bottom: float
    z_top: float
    radius: float

    @property
    def height(self) -> float:
        return self.z_top - self.z_bottom

    @property
    def volume(self) -> float:
        return math.pi * self.radius**2 * self.height

    @property
    def centroid_z(self) -> float:
        return 0.5 * (self.z_bottom + self.z_top)

    def clipped(self, z_low: float, z_high: float) -> "Cylinder | None":
        """The part of the cylinder between z_low and z_high, or None if empty."""
        low, high = max(self.z_bottom, z_low), min(self.z_top, z_high)
        return Cylinder(low, high, self.radius) if high > low else None


@dataclass(frozen=True)
class MassMoments:
    """Mass [kg], first moment sum(m z) [kg m] and pitch second moment about the SWL origin
    sum(m (x^2 + z^2)) [kg m^2] of a body made of the three columns' copies."""

    mass: float = 0.0
    moment_z: float = 0.0
    inertia_yy_origin: float = 0.0

    def __add__(self, other: "MassMoments") -> "MassMoments":
        return MassMoments(
            self.mass + other.mass,
            self.moment_z + other.moment_z,
            self.inertia_yy_origin + other.inertia_yy_origin,
        )

    def scaled(self, factor: float) -> "MassMoments":
        return MassMoments(self.mass * factor, self.moment_z * factor, self.inertia_yy_origin * factor)

    @property
    def cog_z(self) -> float:
        return self.moment_z / self.mass if self.mass else 0.0

    @property
    def inertia_yy_cog(self) -> float:
        """Pitch inertia about the body's own centre of mass [kg m^2] (x_G = 0 by symmetry)."""
        return self.inertia_yy_origin - self.mass * self.cog_z**2


def point_mass(mass: float, z: float, inertia_yy_own: float = 0.0) -> MassMoments:
    """A mass on the centreline at height z [m] with its own pitch inertia [kg m^2]."""
    return MassMoments(mass, mass * z, inertia_yy_own + mass * z * z)


def column_stack_moments(cylinders: list[Cylinder], density: float, spacing: float) -> MassMoments:
    """Mass moments of ``cylinders`` replicated on the three column axes at radius ``spacing``.

    Solid cylinder of radius a and height h: int x^2 dm = m (a^2/4 + x_i^2),
    int z^2 dm = m (h^2/12 + z_c^2); summed over the columns sum x_i^2 = 1.5 d^2.
    """
    total = MassMoments()
    for cyl in cylinders:
        m = density * cyl.volume  # one column
        inertia = N_COLUMNS * m * (cyl.radius**2 / 4 + cyl.height**2 / 12 + cyl.centroid_z**2)
        inertia += m * _SUM_X2_PER_D2 * spacing**2
        total += MassMoments(N_COLUMNS * m, N_COLUMNS * m * cyl.centroid_z, inertia)
    return total


def stack_volume(cylinders: list[Cylinder]) -> float:
    """Volume of one column's stack [m^3]."""
    return sum(c.volume for c in cylinders)


def fill_from_bottom(cylinders: list[Cylinder], volume: float) -> list[Cylinder]:
    """The cylinders a liquid/granular fill of ``volume`` [m^3] occupies from the lowest one up."""
    filled, remaining = [], volume
    for cyl in sorted(cylinders, key=lambda c: c.z_bottom):
        if remaining <= 0:
            break
        area = math.pi * cyl.radius**2
        height = min(cyl.height, remaining / area)
        filled.append(Cylinder(cyl.z_bottom, cyl.z_bottom + height, cyl.radius))
        remaining -= area * height
    if remaining > 1e-9 * max(volume, 1.0):
        raise InfeasibleDesignError(f"ballast volume {volume:.1f} m^3 exceeds the hull cavities")
    return filled


def column_radius(spacing: float, params: HullParameters = HullParameters()) -> float:
    """Column radius r = 0.52 d sqrt(3)/2 [m] (paper Section 2)."""
    return params.column_radius_fraction * spacing * math.sqrt(3.0) / 2.0


def heave_plate_radius(spacing: float, params: HullParameters = HullParameters()) -> float:
    """Heave-plate radius r_hp = r̂_hp r [m] (paper Eq. 1, reading of facts.md)."""
    return params.heave_plate_radius_ratio * column_radius(spacing, params)


@dataclass(frozen=True)
class TripodDesign:
    """Steel tripod of three box struts (paper Table 3 end points, facts.md box-strut model).

    Strut width/height b and wall t are linear in d between Table 3's end points (5 m / 50 mm
    at d = 10 m, 7 m / 60 mm at d = 35 m); strut length L = 0.988 d + 9.34 m; thin-walled square
    section mass 3 rho_s 4 b t L. Reproduces 447 t and 1716 t at the end points; linear
    interpolation of the masses would give about 10 % more in between.
    """

    strut_width: float
    wall_thickness: float
    strut_length: float
    mass: float
    cog_z: float
    inertia_yy_origin: float


def tripod_design(spacing: float, params: HullParameters = HullParameters()) -> TripodDesign:
    """Tripod dimensions and mass for column spacing ``spacing`` [m]."""
    frac = (spacing - params.tripod_spacing_min) / (params.tripod_spacing_max - params.tripod_spacing_min)
    width = params.tripod_strut_width_min + frac * (params.tripod_strut_width_max - params.tripod_strut_width_min)
    wall = params.tripod_wall_min + frac * (params.tripod_wall_max - params.tripod_wall_min)
    length = params.tripod_strut_length_slope * spacing + params.tripod_strut_length_offset
    mass = N_COLUMNS * params.steel_density * 4.0 * width * wall * length
    # The struts sit on the column tops; centroid at half the strut height above the freeboard.
    cog_z = params.freeboard + 0.5 * width
    # Radial rods from the centreline to radius d: sum over struts of int x^2 dm = M d^2 * 1.5 / 9.
    # The rods carry the mass of struts L = 0.988 d + 9.34 m long spread over radius d: with rods
    # of length L the pitch inertia would be 0.6 % (optimum; d = 15 m: 0.1 %) of the platform's
    # higher, 0.3 % of the system's (review 2026-12-22; left as is, the strut layout is not published).
    inertia = mass * spacing**2 * _SUM_X2_PER_D2 / (3 * N_COLUMNS) + mass * (cog_z**2 + width**2 / 6)
    return TripodDesign(width, wall, length, mass, cog_z, inertia)


@dataclass(frozen=True)
class HullGeometry:
    """Outer shape and cavities of one column for a given draft (all columns identical)."""

    spacing: float
    heave_plate_height: float
    draft: float
    column_radius: float
    heave_plate_radius: float
    freeboard: float
    outer: tuple[Cylinder, ...]  # heave plate, column (bottom to top), outer surface
    cavities: tuple[Cylinder, ...]  # ballast/void space inside, bottom to top

    @property
    def keel_z(self) -> float:
        return -self.draft

    def column_centres(self) -> np.ndarray:
        """(3, 2) array of column axis positions (x, y) [m]."""
        az = np.radians(COLUMN_AZIMUTHS_DEG)
        return self.spacing * np.column_stack([np.cos(az), np.sin(az)])

    def submerged(self) -> list[Cylinder]:
        """The outer stack below still water (one column)."""
        return [c for c in (cyl.clipped(-math.inf, 0.0) for cyl in self.outer) if c is not None]


def hull_geometry(
    spacing: float, heave_plate_height: float, draft: float, params: HullParameters = HullParameters()
) -> HullGeometry:
    """Geometry of the hull for free variables (d, h_hp) and a given draft [m]."""
    r = column_radius(spacing, params)
    r_hp = heave_plate_radius(spacing, params)
    keel, top = -draft, params.freeboard
    plate_top = keel + heave_plate_height
    lid, wall = params.heave_plate_lid_thickness, params.heave_plate_wall_thickness
    outer = (Cylinder(keel, plate_top, r_hp), Cylinder(plate_top, top, r))
    cavities = (
        Cylinder(keel + lid, plate_top - lid, r_hp - wall),
        Cylinder(plate_top - lid, top - params.column_top_lid_thickness, r - params.column_wall_thickness),
    )
    return HullGeometry(spacing, heave_plate_height, draft, r, r_hp, top, outer, cavities)


@dataclass(frozen=True)
class Hydrostatics:
    """Hydrostatic properties of the submerged hull (no mooring) [SI]."""

    displaced_volume: float  # [m^3]
    buoyancy_centre_z: float  # [m]
    waterplane_area: float  # [m^2]
    waterplane_inertia: float  # pitch second moment of area about the y axis [m^4]
    c33: float  # rho g A_wp [N/m]


def hydrostatics(geometry: HullGeometry, params: HullParameters = HullParameters()) -> Hydrostatics:
    """Displaced volume, centre of buoyancy and waterplane of the three columns."""
    sub = geometry.submerged()
    volume = N_COLUMNS * stack_volume(sub)
    moment = N_COLUMNS * sum(c.volume * c.centroid_z for c in sub)
    r = geometry.column_radius
    area = N_COLUMNS * math.pi * r**2
    inertia = N_COLUMNS * math.pi * r**4 / 4 + math.pi * r**2 * _SUM_X2_PER_D2 * geometry.spacing**2
    rho_g = params.water_density * params.gravity
    return Hydrostatics(volume, moment / volume, area, inertia, rho_g * area)


def pitch_restoring(hydro: Hydrostatics, system_mass: float, system_cog_z: float,
                    params: HullParameters = HullParameters()) -> float:
    """Hydrostatic and gravitational pitch restoring of the floating system about the still-water
    origin [N m/rad]: C55 = rho g (I_wp + V z_B) - m g z_G, with m and z_G those of the structure
    (platform, tower, RNA) and the mooring excluded (the convention of facts.md and the issue; paper
    Eq. 2 writes it rho g V GM, which equals this for a freely floating body, rho V = m).

    The mooring's vertical pull F_z acts at the fairleads, where the coupled model applies it
    (MoorPy's stiffness holds its -F_z z_fairlead), so this C55 is exactly the buoyancy-and-gravity
    restoring of the coupled model and the same for every design. Until 2026-12-22 the weight term
    was rho g V z_G (the pull counted at the system CoG), which made the coupled model's restoring
    F_z |z_G| lower than the target: 2.173-2.243e9 N m/rad over the grid, the deep drafts the
    lowest (review 2026-12-22; docs/hull.md).
    """
    rho_g = params.water_density * params.gravity
    return (rho_g * (hydro.waterplane_inertia + hydro.displaced_volume * hydro.buoyancy_centre_z)
            - system_mass * params.gravity * system_cog_z)


@dataclass(frozen=True)
class PlatformDesign:
    """A complete hull design: free variables, dependent variables, masses and hydrostatics.

    Masses [kg], lengths [m] (z up from still water), inertias about the stated point [kg m^2],
    C55 [N m/rad], cost [EUR]. ``platform_*`` covers hull concrete + tripod + ballast (no
    tower/RNA); ``system_*`` adds the tower and the RNA.
    """

    spacing: float
    heave_plate_height: float
    column_radius: float
    heave_plate_radius: float
    draft: float
    freeboard: float
    displaced_volume: float
    buoyancy_centre_z: float
    waterplane_area: float
    waterplane_inertia: float
    c33: float
    c55: float
    concrete_mass: float
    concrete_cog_z: float
    tripod_mass: float
    tripod_strut_width: float
    tripod_wall_thickness: float
    ballast_mass: float
    ballast_top_z: float
    platform_mass: float
    platform_cog_z: float
    platform_pitch_inertia: float  # about the platform CoG
    system_mass: float
    system_cog_z: float
    system_pitch_inertia: float  # about the system CoG, tower and RNA as in params
    mooring_vertical_load: float
    material_cost: float

    def to_dict(self) -> dict[str, float]:
        return asdict(self)

    @property
    def ballast_stabilised(self) -> bool:
        """True when the system CoG lies below the centre of buoyancy."""
        return self.system_cog_z < self.buoyancy_centre_z


def _turbine_moments(params: HullParameters) -> MassMoments:
    """Tower and RNA on the centreline (the RNA's small upwind offset is neglected here: the paper
    ballasts to zero trim, which :func:`model.coupled.build_floating_turbine` applies as a
    centimetre shift of the platform's CoG), each with its own pitch inertia about its centre-of-mass height
    (the floating tower's mass distribution, the DTU report's RNA inertia)."""
    tower = point_mass(params.tower_mass, params.tower_cog_z, params.tower_pitch_inertia)
    return tower + point_mass(params.rna_mass, params.rna_cog_z, params.rna_pitch_inertia)


def _evaluate(spacing: float, heave_plate_height: float, draft: float, params: HullParameters, strict: bool):
    """Masses and C55 at a trial draft. Off the feasible range (``strict`` False) the ballast is
    extended linearly as a layer at the cavity floor, so the draft root finder sees a C55 that is
    continuous through zero ballast; past full cavities it jumps (the filled ballast's centre moves
    to the floor), which no grid design reaches and the final strict evaluation rejects."""
    geom = hull_geometry(spacing, heave_plate_height, draft, params)
    hydro = hydrostatics(geom, params)
    concrete = column_stack_moments(list(geom.outer), params.concrete_density, spacing) + column_stack_moments(
        list(geom.cavities), -params.concrete_density, spacing
    )
    tripod = tripod_design(spacing, params)
    tripod_mm = MassMoments(tripod.mass, tripod.mass * tripod.cog_z, tripod.inertia_yy_origin)
    turbine = _turbine_moments(params)
    required = params.water_density * hydro.displaced_volume - params.mooring_vertical_load / params.gravity
    ballast_mass = required - (concrete + tripod_mm + turbine).mass
    ballast_volume_each = ballast_mass / params.ballast_density / N_COLUMNS
    capacity = stack_volume(list(geom.cavities))
    if 0.0 <= ballast_volume_each <= capacity:
        filled = fill_from_bottom(list(geom.cavities), ballast_volume_each)
        ballast = column_stack_moments(filled, params.ballast_density, spacing)
        ballast_top = filled[-1].z_top if filled else geom.cavities[0].z_bottom
    elif strict:
        if ballast_volume_each < 0:
            raise InfeasibleDesignError(
                f"design d={spacing:g} m, h_hp={heave_plate_height:g} m is too heavy: it would need "
                f"{-ballast_mass / 1e3:.0f} t of negative ballast at draft {draft:.2f} m"
            )
        raise InfeasibleDesignError(
            f"design d={spacing:g} m, h_hp={heave_plate_height:g} m needs {ballast_volume_each:.0f} m^3 "
            f"of ballast per column but the cavities hold {capacity:.0f} m^3"
        )
    else:
        floor = geom.cavities[0]
        ballast = column_stack_moments([floor], 0.0, spacing) + point_mass(ballast_mass, floor.z_bottom)
        ballast_top = floor.z_bottom
    platform = concrete + tripod_mm + ballast
    system = platform + turbine
    c55 = pitch_restoring(hydro, system.mass, system.cog_z, params)
    return geom, hydro, concrete, tripod, ballast, ballast_top, platform, system, c55


def check_free_variables(spacing: float, heave_plate_height: float, params: HullParameters = HullParameters()):
    """Validate (d, h_hp); returns them as floats or raises :class:`InputError`."""
    d = check_range("spacing", spacing, *SPACING_RANGE, unit="m")
    try:
        h = check_range(
            "heave_plate_height",
            heave_plate_height,
            2 * params.heave_plate_lid_thickness,
            HEAVE_PLATE_HEIGHT_MAX,
            low_inclusive=False,
            unit="m",
        )
    except InputError as err:
        low = 2 * params.heave_plate_lid_thickness
        if params.heave_plate_lid_thickness == HullParameters().heave_plate_lid_thickness or not (
                isinstance(heave_plate_height, (int, float)) and heave_plate_height <= low):
            raise  # the default bound, or a value beyond the upper one
        # a bound the user moved says so (CLI review 2026-12-25: "(6, 12] m" without why)
        raise InputError(err.field, err.value, f"{err.allowed} (its lower bound is twice heave_plate_lid_thickness = "
                                               f"{params.heave_plate_lid_thickness:g} m)") from None
    return d, h


def design_platform(
    spacing: float, heave_plate_height: float, params: HullParameters = HullParameters()
) -> PlatformDesign:
    """Run the design routines for column spacing ``spacing`` = d [m] and heave-plate height
    ``heave_plate_height`` = h_hp [m] (paper Section 3).

    The draft is the root of C55(draft) = target on (h_hp, max_draft] (brentq on the first upward
    crossing of a scan, C55 from below the target to above it); ballast closes
    rho g V = (m_platform + m_tower + m_RNA) g + F_mooring,z.
    Raises :class:`InputError` for free variables out of range and
    :class:`InfeasibleDesignError` when no draft up to 80 m meets the target.
    """
    d, h = check_free_variables(spacing, heave_plate_height, params)
    if not params.max_draft > h + 0.05:  # the draft scan starts 5 cm below the plate's top
        raise InputError("max_draft", params.max_draft, f"a draft bound above h_hp + 0.05 m = {h + 0.05:g} m")

    def residual(draft: float) -> float:
        return _evaluate(d, h, draft, params, strict=False)[-1] - params.target_c55

    drafts = np.linspace(h + 0.05, params.max_draft, 160)
    values = np.array([residual(t) for t in drafts])
    # The root is the first upward crossing: C55 falls with draft at the shallowest drafts (the
    # waterplane's share) and rises beyond ~9 m (ballast sinks the CoG faster than z_B falls), so
    # near d = 24.9 m (h_hp = 4.5 m) a dip below the target gives a second, downward root at a few
    # metres of draft; the upward one continues the family of drafts from the grid's designs.
    crossing = np.nonzero((values[:-1] < 0) & (values[1:] >= 0))[0]
    if crossing.size == 0 and values.min() >= 0:
        k = int(np.argmin(values))
        raise InfeasibleDesignError(
            f"design d={d:g} m, h_hp={h:g} m exceeds the target C55 = {params.target_c55:.4g} N m/rad at every "
            f"draft from {drafts[0]:.2f} to {params.max_draft:g} m (least {values[k] + params.target_c55:.4g} N m/rad "
            f"at {drafts[k]:.1f} m); its waterplane is too stiff, a smaller spacing gives a softer one"
        )
    if crossing.size == 0:
        raise InfeasibleDesignError(
            f"design d={d:g} m, h_hp={h:g} m cannot reach C55 = {params.target_c55:.4g} N m/rad with a "
            f"draft up to max_draft = {params.max_draft:g} m; a larger spacing gives a shallower draft"
        )
    i = crossing[0]
    draft = brentq(residual, drafts[i], drafts[i + 1], xtol=1e-10, rtol=1e-13)
    geom, hydro, concrete, tripod, ballast, ballast_top, platform, system, c55 = _evaluate(
        d, h, draft, params, strict=True
    )
    cost = params.concrete_cost * concrete.mass / 1e3 + params.steel_cost * tripod.mass / 1e3
    return PlatformDesign(
        spacing=d,
        heave_plate_height=h,
        column_radius=geom.column_radius,
        heave_plate_radius=geom.heave_plate_radius,
        draft=draft,
        freeboard=geom.freeboard,
        displaced_volume=hydro.displaced_volume,
        buoyancy_centre_z=hydro.buoyancy_centre_z,
        waterplane_area=hydro.waterplane_area,
        waterplane_inertia=hydro.waterplane_inertia,
        c33=hydro.c33,
        c55=c55,
        concrete_mass=concrete.mass,
        concrete_cog_z=concrete.cog_z,
        tripod_mass=tripod.mass,
        tripod_strut_width=tripod.strut_width,
        tripod_wall_thickness=tripod.wall_thickness,
        ballast_mass=ballast.mass,
        ballast_top_z=ballast_top,
        platform_mass=platform.mass,
        platform_cog_z=platform.cog_z,
        platform_pitch_inertia=platform.inertia_yy_cog,
        system_mass=system.mass,
        system_cog_z=system.cog_z,
        system_pitch_inertia=system.inertia_yy_cog,
        mooring_vertical_load=params.mooring_vertical_load,
        material_cost=cost,
    )


def geometry_of(design: PlatformDesign, params: HullParameters = HullParameters()) -> HullGeometry:
    """The hull geometry of a solved design (for meshing and drag nodes) with ``params``, which
    must be the parameters the design was made with: a design of other parameters (e.g. another
    column-radius fraction) is refused rather than meshed with the wrong radii."""
    geometry = hull_geometry(design.spacing, design.heave_plate_height, design.draft, params)
    for name in ("column_radius", "heave_plate_radius", "freeboard"):
        mine, theirs = getattr(geometry, name), getattr(design, name)
        if not math.isclose(mine, theirs, rel_tol=1e-12, abs_tol=1e-12):
            raise InputError(f"design.{name}", f"{theirs:.6g} m",
                             f"{mine:.6g} m, the value of the HullParameters given: the design was made with other "
                             "parameters (give geometry_of those, and the hydrodynamics its HullGeometry)")
    return geometry


PAPER_SPACINGS = tuple(float(d) for d in range(15, 25))
PAPER_HEAVE_PLATE_HEIGHTS = (1.0, 4.5, 8.0)


def paper_grid() -> list[tuple[float, float]]:
    """The paper's 30 designs (d = 15..24 m step 1, h_hp in {1.0, 4.5, 8.0} m)."""
    return [(d, h) for h in PAPER_HEAVE_PLATE_HEIGHTS for d in PAPER_SPACINGS]
