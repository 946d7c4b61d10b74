"""The camera: depth from the scene geometry at known pixels, people and glass in the image."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from navcore.world import Simulator, parse_scenario
from navcore.world.render import CameraOptions
from tests.world.conftest import corridor


def render(**extra: Any) -> tuple[np.ndarray, np.ndarray, Simulator]:
    sim = Simulator(parse_scenario(corridor(**extra)), {"camera_rate": 5.0}, seed=0)
    frame, _ = sim.reset(seed=0)
    assert frame.image is not None and frame.depth is not None
    return frame.image, frame.depth, sim


FRONT = {"from": [5.0, -3.0], "to": [5.0, 3.0], "height": 3.0}


def test_depth_of_a_wall_ahead_the_side_wall_the_floor_and_the_sky() -> None:
    _, depth, sim = render(walls=[*corridor()["walls"], FRONT])
    cam = sim.camera
    assert (cam.width, cam.height) == (640, 480) and cam.fx == pytest.approx(320.0)
    assert depth.dtype == np.float32 and depth.shape == (480, 640)
    # A wall square to the optical axis: the same depth at every pixel on it (camera 0.3 m
    # ahead of the robot centre, wall at x = 5 m).
    assert depth[240, 320] == pytest.approx(4.7, abs=1e-4)
    assert depth[200, 400] == pytest.approx(4.7, abs=1e-4)
    # The left wall (y = 4 m), seen through pixel column 10: z = 4 / |x'|.
    x_n = (10 - cam.cx) / cam.fx
    assert depth[240, 10] == pytest.approx(4.0 / -x_n, rel=1e-4)
    # The floor 1 m below the camera, pixel row 400 (y' = 0.5): z = 2 m.
    assert depth[400, 320] == pytest.approx(2.0, rel=1e-4)
    # Above every wall: nothing.
    assert np.isinf(depth[5, 320])


def test_person_is_drawn_at_their_distance_in_their_shirt() -> None:
    person = {"id": 1, "activity": "standing", "position": [3.0, 0.0], "heading_deg": 180,
              "shirt": [200, 40, 40]}  # fmt: skip
    img, depth, _ = render(people=[person])
    # The chest (1.15 m up) is 0.15 m above the camera axis at 2.7 m: row 240 - 17.8.
    v = round(240 - 0.15 / 2.7 * 320)
    assert depth[v, 320] == pytest.approx(2.7, abs=0.15)
    r, g, b = (int(c) for c in img[v, 320])
    assert r > 150 and g < 80 and b < 80
    empty, _, _ = render()
    assert not np.array_equal(img, empty)


def test_glass_is_translucent_and_has_depth() -> None:
    glass = {**FRONT, "glass": True}
    behind = {"id": 1, "activity": "standing", "position": [7.0, 0.0], "heading_deg": 180,
              "shirt": [200, 40, 40]}  # fmt: skip
    img, depth, _ = render(walls=[*corridor()["walls"], glass], people=[behind])
    clear, _, _ = render(walls=[*corridor()["walls"], glass])
    v, u = round(240 - 0.15 / 6.7 * 320), 312  # the chest, beside the mullion at u = 320
    assert depth[v, u] == pytest.approx(4.7, abs=1e-4)  # the pane itself
    # The red shirt shows through the pane (tinted), unlike the empty pane.
    seen, pane = img[v, u].astype(int), clear[v, u].astype(int)
    assert seen[0] > pane[0] + 20 and seen[1] < pane[1] - 40
    assert seen[1] > 40 + 30  # but tinted by the glass, not the bare shirt


def test_camera_mount_is_configurable() -> None:
    doc = parse_scenario(corridor(walls=[*corridor()["walls"], FRONT]))
    sim = Simulator(doc, {"camera": {"mount_height": 1.5, "forward": 0.0, "hfov": 60.0}})
    _, depth = sim.render_camera()
    assert depth[240, 320] == pytest.approx(5.0, abs=1e-4)
    assert sim.camera.fx == pytest.approx(320 / np.tan(np.radians(30)))
    assert CameraOptions().camera().T_robot_camera[2, 3] == pytest.approx(1.0)


@pytest.mark.parametrize("name", ["wiping-glass-wall", "walking-talk", "photography", "queuing"])
def test_scenario_frames_show_people_and_repeat_exactly(name: str) -> None:
    sim = Simulator(name, seed=3)
    a, da = sim.render_camera()
    b, db = sim.render_camera()
    assert a.dtype == np.uint8 and a.shape == (480, 640, 3)
    assert np.array_equal(a, b) and np.array_equal(da, db)
    # Every scenario's social situation is in view from the start, about 7 m ahead.
    near = np.isfinite(da) & (da > 4.0) & (da < 10.0)
    assert near[150:330, 100:540].mean() > 0.02


def test_a_person_is_one_depth_and_a_wall_in_front_hides_them() -> None:
    person = {"id": 1, "activity": "standing", "position": [4.0, 0.0], "heading_deg": 180,
              "shirt": [200, 40, 40]}  # fmt: skip
    _, depth, _ = render(people=[person])
    _, empty, _ = render()
    # The person's pixels (where the depth differs from the empty hall) all hold one depth,
    # the billboard's at the chest, and cover a figure-sized patch.
    mask = depth != empty
    assert mask.sum() > 1000
    assert np.unique(depth[mask]).size == 1
    assert float(depth[mask][0]) == pytest.approx(3.7, abs=0.15)
    # A short wall between the camera and the person, 2 m ahead: wherever the person was
    # seen, the wall (or something nearer) is now, at the wall's depth.
    screen = {"from": [2.0, -1.0], "to": [2.0, 1.0], "height": 3.0}
    _, hidden, _ = render(walls=[*corridor()["walls"], screen], people=[person])
    assert np.allclose(hidden[mask], 1.7, atol=1e-4)


def test_paint_order_merges_a_walls_panels_only_past_what_does_not_overlap_them() -> None:
    from navcore.world.walls import paint_order

    # Far to near: panel 0 of wall 0, a person (kind 2) beside it, panel 1 of wall 0, a
    # person overlapping panel 2's box, panel 2 of wall 0.
    entries = [
        (0, 0, (0.0, 0.0, 10.0, 10.0), 0),
        (2, 7, (50.0, 0.0, 60.0, 10.0), -1),
        (0, 1, (10.0, 0.0, 20.0, 10.0), 0),
        (2, 8, (22.0, 0.0, 30.0, 10.0), -1),
        (0, 2, (20.0, 0.0, 30.0, 10.0), 0),
    ]
    slots = paint_order(entries)
    # Panel 1 joins panel 0 (only the person far to the right came between); panel 2 must
    # stay in front of person 8, so it starts a group of its own after them.
    assert slots == [(0, [0, 1]), (2, 7), (2, 8), (0, [2])]


def test_merged_wall_runs_give_every_wall_pixel_its_planes_depth() -> None:
    # A long side wall seen at a slant, cut into many panels and merged into runs: each
    # pixel's depth is that of the plane y = 4 m through its ray (z = 4 / y-slope).
    _, depth, sim = render()
    cam = sim.camera
    rows, cols = np.mgrid[0 : cam.height, 0 : cam.width]
    xn = (cols - cam.cx) / cam.fx
    yn = (rows - cam.cy) / cam.fy
    # Left wall pixels: rays going left (xn < 0) hit y = 4 before anything else when they
    # come down to the floor or up to the top beyond it; test where the hit point is on
    # the wall (height between 0 and 3 m, camera at 1 m) and ahead of the end wall.
    z = 4.0 / np.maximum(-xn, 1e-9)
    height = 1.0 - yn * z
    on_wall = (xn < -0.05) & (height > 0.05) & (height < 2.95) & (z < 16.0)
    assert on_wall.sum() > 10000
    assert np.allclose(depth[on_wall], z[on_wall], rtol=1e-3)


def test_people_behind_the_camera_or_beside_it_leave_the_frame_unchanged() -> None:
    ahead = {"id": 1, "activity": "standing", "position": [4.0, 0.0], "heading_deg": 180}
    behind = {"id": 2, "activity": "wiping", "position": [-1.5, 0.3], "heading_deg": 0}
    beside = {"id": 3, "activity": "phoning", "position": [0.3, 3.0], "heading_deg": 90}
    img, depth, _ = render(people=[ahead])
    img3, depth3, _ = render(people=[behind, ahead, beside])
    assert np.array_equal(img, img3) and np.array_equal(depth, depth3)
    # ... while the one ahead is drawn (the frame differs from the empty hall).
    empty, _, _ = render()
    assert not np.array_equal(img, empty)


def test_a_tilted_camera_sees_the_wall_ahead_at_each_rays_depth() -> None:
    # Tilted down, the walls are no longer vertical in the camera frame: every pixel of the
    # wall ahead (x = 5 m) has the depth at which its own ray meets that plane.
    sim = Simulator(
        parse_scenario(corridor(walls=[*corridor()["walls"], FRONT])),
        {"camera_rate": 5.0, "camera": {"pitch": 12.0}},
        seed=0,
    )
    frame, _ = sim.reset(seed=0)
    depth, cam = frame.depth, sim.camera
    assert depth is not None
    T = sim.robot_pose.matrix4() @ cam.T_robot_camera
    rows, cols = np.mgrid[0 : cam.height, 0 : cam.width]
    rays = np.stack([(cols - cam.cx) / cam.fx, (rows - cam.cy) / cam.fy, np.ones(rows.shape)], -1)
    d = rays @ T[:3, :3].T  # map-frame ray per unit optical depth
    with np.errstate(divide="ignore"):
        z = (5.0 - T[0, 3]) / d[..., 0]
    hit = T[:3, 3] + z[..., None] * d
    on_wall = (z > 0) & (hit[..., 2] > 0.05) & (hit[..., 2] < 2.95) & (np.abs(hit[..., 1]) < 2.9)
    assert on_wall.sum() > 20000
    assert np.allclose(depth[on_wall], z[on_wall], rtol=1e-4)
    assert len(np.unique(np.round(depth[on_wall][:, None], 3))) > 50  # not one per column


def test_frames_after_frames_match_a_fresh_renderer_across_the_id_wrap() -> None:
    # The id buffer is not cleared between frames (each frame takes ids after the last's):
    # what earlier frames left in it never shows in a later frame's depth, also when the
    # ids run out and the buffer is cleared.
    from navcore.types import Pose2D

    doc = parse_scenario(corridor(walls=[*corridor()["walls"], FRONT]))
    person = {"id": 1, "activity": "standing", "position": [3.0, 0.5], "heading_deg": 180}
    with_person = parse_scenario(corridor(walls=[*corridor()["walls"], FRONT], people=[person]))
    a = Simulator(with_person, seed=0)
    people = a.truth().people
    poses = [Pose2D(0.0, 0.0, 0.0), Pose2D(1.0, -1.0, 0.6), Pose2D(2.0, 1.0, -0.8)]
    fresh = [Simulator(doc, seed=0).renderer.render(p, people) for p in poses]
    r = Simulator(doc, seed=0).renderer
    for start in (None, 65535 - 8192 - 3, 65535 - 8192 + 5):
        if start is not None:
            r._next_id = start
        for pose, (rgb, depth) in zip(poses, fresh, strict=True):
            rgb2, depth2 = r.render(pose, people)
            assert np.array_equal(rgb, rgb2) and np.array_equal(depth, depth2)
    assert r._next_id < 100  # the buffer was cleared when the ids ran out
