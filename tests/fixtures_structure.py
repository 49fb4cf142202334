"""Shared fixtures: a simple, fully specified floating turbine for structural-dynamics tests."""

from __future__ import annotations

import numpy as np


from model.coupled import p_delta_stiffness
from model.hull import design_platform
from model.parameters import GRAVITY, WATER_DENSITY
from model.structure import FloatingTurbine


def uniform_tower_model(aero=None, mooring="default", drag_nodes=None, damping=None) -> FloatingTurbine:
    """Optimum hull with a uniform cantilever tower (EI, mu constant, static-deflection shape
    phi = (3 s^2 L - s^3) / (2 L^3)) and constant added mass; independent of the turbine data."""
    from model.mooring import MooringDesign

    design = design_platform(24.0, 4.5)
    base, top = 10.0, 115.63
    length = top - base
    s = np.linspace(0.0, length, 21)
    phi = (3 * s**2 * length - s**3) / (2 * length**3)
    slope = (6 * s * length - 3 * s**2) / (2 * length**3)
    mu = np.full_like(s, 721.2e3 / length)
    nodes = np.zeros_like(s)  # uniform mu: half of each element's mass on each of its nodes
    nodes[:-1] += 0.5 * mu[:-1] * np.diff(s)
    nodes[1:] += 0.5 * mu[1:] * np.diff(s)
    ei = 5.0e11
    k_modal = 3 * ei / length**3
    rho_g = WATER_DENSITY * GRAVITY
    added = np.diag([1.5e7, 2.5e7, 1.0e10])
    return FloatingTurbine(
        platform_mass=design.platform_mass,
        platform_cog_z=design.platform_cog_z,
        platform_pitch_inertia=design.platform_pitch_inertia,
        buoyancy=rho_g * design.displaced_volume,
        heave_stiffness=design.c33,
        pitch_buoyancy_stiffness=rho_g * (design.waterplane_inertia + design.displaced_volume * design.buoyancy_centre_z),
        added_mass=added,
        linear_damping=np.zeros((3, 3)) if damping is None else damping,
        tower_node_z=base + s,
        tower_node_mass=nodes,
        tower_node_phi=phi,
        tower_modal_stiffness=k_modal,
        tower_geometric_stiffness=p_delta_stiffness(s, nodes, slope, 676.7e3, GRAVITY),
        tower_modal_damping=0.0,
        tower_top_slope=float(slope[-1]),
        tower_top_z=top,
        tower_base_z=base,
        rna_mass=676.7e3,
        rna_offset_x=-0.65,
        rna_offset_z=2.76,
        rna_pitch_inertia=5.0e7,
        hub_offset_x=-7.1,
        hub_z=119.0,
        drivetrain_inertia=1.6066e8,
        actuator_frequency=2 * np.pi * 1.0,
        actuator_damping=0.7,
        aero_loads=aero if aero is not None else (lambda v, w, th: (0.0, 0.0)),
        drag_nodes=drag_nodes,
        mooring=MooringDesign() if mooring == "default" else mooring,
    )


