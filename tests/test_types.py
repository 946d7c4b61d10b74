from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from navcore.types import Costmap, Pose2D, wrap_angle

finite = st.floats(-50, 50, allow_nan=False)


@given(finite, finite, st.floats(-10, 10), finite, finite)
def test_pose_transform_round_trip(x, y, theta, px, py):
    pose = Pose2D(x, y, theta)
    p = np.array([[px, py]])
    back = pose.inverse_transform_points(pose.transform_points(p))
    assert np.allclose(back, p, atol=1e-9)


@given(st.floats(-100, 100))
def test_wrap_angle_range(theta):
    w = wrap_angle(theta)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(theta), abs_tol=1e-9)


def test_compose_matches_matrices():
    a, b = Pose2D(1.0, 2.0, 0.5), Pose2D(-0.3, 0.7, -1.2)
    c = a.compose(b)
    assert np.allclose(c.matrix(), a.matrix() @ b.matrix())


def test_costmap_cell_indexing():
    cm = Costmap(cost=np.zeros((20, 30), np.float32), origin=(-1.0, -2.0), resolution=0.1)
    rc = cm.world_to_cell(np.array([[-0.95, -1.95], [1.95, -0.05]]))
    assert rc.tolist() == [[0, 0], [19, 29]]
    assert np.allclose(cm.cell_to_world(rc), [[-0.95, -1.95], [1.95, -0.05]])
    assert cm.cost_at(np.array([[100.0, 0.0]]))[0] == 1.0  # out of bounds is lethal
    assert cm.extent == (-1.0, 2.0, -2.0, 0.0)
