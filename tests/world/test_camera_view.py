"""The camera view's map -> camera transform (one OpenCV pass) agrees with R p + t for
points in any leading shape, none included."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.types import Pose2D
from navcore.world import Simulator
from navcore.world.view import View


@pytest.mark.parametrize("shape", [(3,), (1, 3), (7, 3), (5, 4, 3), (0, 3), (0, 4, 3)])
def test_to_cam_is_the_rigid_transform_of_the_points(shape: tuple[int, ...]) -> None:
    renderer = Simulator("queuing", seed=0).renderer
    view = View(renderer.camera, Pose2D(1.5, -0.7, 2.2).matrix4(), 40.0)
    p = np.random.default_rng(len(shape)).uniform(-20.0, 20.0, shape)
    got = view.to_cam(p)
    assert got.shape == p.shape
    assert got.dtype == np.float64
    np.testing.assert_allclose(got, p @ view.R.T + view.t, rtol=0.0, atol=1e-12)
