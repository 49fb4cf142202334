"""Design indicators: minimum control action and centre of rotation against hand values."""

from __future__ import annotations

import numpy as np
import pytest

from model.control import ClosedLoop, ControllerGains
from model.indicators import centre_line_response, minimum_control_action


def test_minimum_control_action_of_a_known_2x2_system():
    g = np.array([[[2.0, 0.0], [0.0, 4.0]], [[1.0, 1.0], [0.0, 1.0]]], complex)
    g_d = np.array([[2.0, 4.0], [3.0, 1.0]], complex)
    # u = -G^-1 g_d: first [-1, -1] (norm sqrt 2); second G^-1 = [[1, -1], [0, 1]] -> [-2, -1].
    assert minimum_control_action(g, g_d) == pytest.approx([np.sqrt(2.0), np.sqrt(5.0)], rel=1e-12)


def test_centre_of_rotation_of_a_pure_pitch_rotation():
    """Surge = -z0 * pitch, no tower bending: the amplitude vanishes at z0 and surge/pitch are in
    counter-phase for z0 > 0 (rotation about a point above the origin, the optimum's behaviour)."""
    z0 = 87.5
    names = ("surge", "pitch", "tower")
    a = -np.eye(3)
    bd = np.array([[-z0], [1.0], [0.0]])
    cl = ClosedLoop(a, bd, np.eye(3), np.zeros((3, 1)), names, ("d",), names, ControllerGains("below", 0, 0, 0))
    z = np.linspace(-20.0, 120.0, 1401)
    resp = centre_line_response(cl, np.ones((3, 1)), np.array([0.3, 0.6, 1.2]), z, np.zeros_like(z))
    assert resp.centre_of_rotation_z == pytest.approx([z0] * 3, abs=0.05)
    assert not resp.in_phase.any()
    assert np.allclose(np.abs(resp.surge_pitch_phase_deg), 180.0)
