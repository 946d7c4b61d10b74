"""Sub-goal look-ahead and the preferred velocity."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.control import lookahead_point, preferred_velocity, project_onto_path

L_PATH = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]])


def test_projection_onto_a_polyline():
    proj = project_onto_path(L_PATH, np.array([1.0, 0.4]))
    np.testing.assert_allclose(proj.point, [1.0, 0.0])
    assert proj.arclength == pytest.approx(1.0)
    assert proj.distance == pytest.approx(0.4)
    assert proj.remaining == pytest.approx(4.0)


def test_lookahead_goes_round_the_corner():
    sub, _ = lookahead_point(L_PATH, np.array([1.0, -0.3]), 1.5)
    np.testing.assert_allclose(sub, [2.0, 0.5])  # 1 m to the corner, 0.5 m up
    sub, _ = lookahead_point(L_PATH, np.array([2.1, 2.5]), 1.5)
    np.testing.assert_allclose(sub, [2.0, 3.0])  # less than 1.5 m left: the end


def test_single_point_path_and_empty_path():
    sub, proj = lookahead_point(np.array([[3.0, 4.0]]), np.zeros(2))
    np.testing.assert_allclose(sub, [3.0, 4.0])
    assert proj.distance == pytest.approx(5.0)
    with pytest.raises(ValueError, match="no points"):
        lookahead_point(np.zeros((0, 2)), np.zeros(2))


def test_preferred_velocity_full_speed_then_slowing_then_zero():
    kw = dict(max_speed=0.8, slow_radius=1.0, goal_tolerance=0.2)
    far = preferred_velocity(np.zeros(2), np.array([1.5, 0.0]), np.array([10.0, 0]), **kw)
    np.testing.assert_allclose(far, [0.8, 0.0])
    near = preferred_velocity(np.zeros(2), np.array([0.5, 0.0]), np.array([0.5, 0.0]), **kw)
    np.testing.assert_allclose(near, [0.4, 0.0])  # half the slow radius: half speed
    there = preferred_velocity(np.zeros(2), np.array([0.1, 0.0]), np.array([0.1, 0.0]), **kw)
    np.testing.assert_array_equal(there, [0.0, 0.0])
