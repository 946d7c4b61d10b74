from __future__ import annotations

import numpy as np

from navcore.perception.camera import PinholeCamera, camera_mount
from navcore.perception.synthetic import MovingCrowd, SyntheticScene, Wall, person
from navcore.types import Pose2D


def test_raycast_hits_cylinder_wall_and_floor_at_the_right_distance():
    scene = SyntheticScene((person(1, 3.0, 0.0),), (Wall((5.0, -1.0), (5.0, 1.0), 2.0),))
    o = np.array([0.0, 0.0, 1.0])
    dirs = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0, 0, -1.0], [1.0, 0.15, 0.0]])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    t = scene.raycast(o, dirs)
    assert np.isclose(t[0], 2.8)  # the body's near surface
    assert np.isinf(t[1])  # nothing to the left at this height
    assert np.isclose(t[2], 1.0)  # the floor
    assert np.isclose(t[3], 5.0 / dirs[3, 0])  # the wall, past the person


def test_depth_image_and_lidar_agree_on_the_person():
    scene = SyntheticScene((person(1, 4.0, 0.0),))
    cam = PinholeCamera(160, 120, 80.0, 80.0, 80.0, 60.0, camera_mount(height=1.0, forward=0.0))
    depth = scene.depth_image(cam, Pose2D(0, 0, 0))
    assert np.isclose(depth[60, 80], 3.8, atol=0.01)  # the image centre looks at the body
    assert np.isinf(depth[0, 80])  # the sky
    pts = scene.lidar(Pose2D(0, 0, 0), noise_std=0.0)
    ahead = pts[(np.abs(pts[:, 1]) < 0.05) & (pts[:, 0] > 0) & (np.abs(pts[:, 2]) < 0.1)]
    assert np.allclose(ahead[:, 0], 3.8, atol=0.01)


def test_moving_crowd_moves_and_hides_people():
    crowd = MovingCrowd((person(1, 0.0, 0.0, vx=1.0),), hidden={1: (1.0, 2.0)})
    assert np.allclose(crowd.at(0.5).people[0].position, [0.5, 0.0])
    assert crowd.at(1.5).people == ()
