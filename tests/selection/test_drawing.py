"""The visual prompt: projection, clipping, curves, numbered labels, depth view."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from navcore.perception.camera import FisheyeCamera, camera_mount
from navcore.selection import (
    decode_data_url,
    decode_jpeg,
    depth_overlay,
    draw_candidates,
    encode_jpeg,
    image_data_url,
    layout_candidates,
    project_path,
)
from navcore.types import Pose2D

from .scenes import candidate, candidates, level_camera

GREY = 128
T_ORIGIN = Pose2D(0.0, 0.0, 0.0).matrix4()


def blank(h: int = 480, w: int = 640) -> np.ndarray:
    return np.full((h, w, 3), GREY, dtype=np.uint8)


def straight(x0: float, x1: float, y: float = 0.0, n: int = 41) -> np.ndarray:
    xs = np.linspace(x0, x1, n)
    return np.column_stack([xs, np.full(n, y)])


def is_red(px: np.ndarray) -> bool:
    return bool(px[0] > 200 and px[1] < 80 and px[2] < 80)


def test_a_known_path_lands_on_known_pixels() -> None:
    # Level camera 1 m up, 0.3 m ahead of the robot: a floor point x metres ahead of the
    # robot on its centre line is at u = 320, v = 240 + 320 * 1.0 / (x - 0.3).
    cam = level_camera()
    image = blank()
    out, uv = draw_candidates(image, [candidate(0, straight(2.0, 10.0))], cam, T_ORIGIN)
    assert is_red(out[400, 320])  # x = 2.3 m
    assert is_red(out[300, 320])  # x = 5.63 m (the label covers the far end)
    assert not is_red(out[400, 200]) and not is_red(out[200, 320])
    assert np.allclose(uv[0][:, 0], 320.0, atol=1e-6)
    assert uv[0][:, 1].max() == pytest.approx(240 + 320 / 1.7)
    assert uv[0][:, 1].min() == pytest.approx(240 + 320 / 9.7)
    assert np.array_equal(image, blank())  # drawn on a copy


def test_robot_pose_moves_the_projection() -> None:
    cam = level_camera()
    # The robot 2 m ahead: the same map path is now 2 m closer; x = 4.3 map = 2.3 robot.
    T = Pose2D(2.0, 0.0, 0.0).matrix4()
    out, uv = draw_candidates(blank(), [candidate(0, straight(4.0, 12.0))], cam, T)
    assert is_red(out[400, 320])
    # Turned left by 90 deg, a path along +x lies to the robot's right: all of it at u > 320.
    T = Pose2D(0.0, -3.0, np.pi / 2).matrix4()
    _, uv = draw_candidates(blank(), [candidate(0, straight(0.5, 6.0))], cam, T)
    assert len(uv[0]) and np.all(uv[0][:, 0] > 320)


def test_a_path_behind_the_camera_draws_nothing() -> None:
    cam = level_camera()
    image = blank()
    out, uv = draw_candidates(image, [candidate(0, straight(-6.0, 0.25))], cam, T_ORIGIN)
    assert np.array_equal(out, image)
    assert uv[0].shape == (0, 2)
    overlay = layout_candidates([candidate(0, straight(-6.0, 0.25))], cam, T_ORIGIN)[0]
    assert overlay.runs == () and overlay.label_center is None


def test_a_segment_crossing_the_near_plane_is_cut_not_dropped() -> None:
    # Two points only: one behind the camera, one 5 m ahead. The visible part runs from
    # the bottom edge of the image up to the far point.
    cam = level_camera()
    pts = np.array([[-3.0, 0.0], [5.0, 0.0]])
    runs = project_path(pts, cam, T_ORIGIN)
    assert len(runs) == 1
    assert runs[0][0] == pytest.approx([320.0, 479.0])
    assert runs[0][-1] == pytest.approx([320.0, 240 + 320 / 4.7])


def test_a_path_leaving_the_view_and_coming_back_is_split_into_runs() -> None:
    cam = level_camera()
    pts = np.array([[3.0, 0.0], [3.0, 6.0], [6.0, 6.0], [6.0, 0.0]])  # far out to the left
    runs = project_path(pts, cam, T_ORIGIN)
    assert len(runs) == 2
    assert runs[0][-1][0] == pytest.approx(0.0)  # leaves through the left edge
    assert runs[1][0][0] == pytest.approx(0.0)  # comes back through it
    for run in runs:
        assert np.all((run >= 0) & (run <= [639, 479]))


def test_labels_are_numbered_left_to_right_and_sit_on_white_discs() -> None:
    cam = level_camera()
    cands = candidates(2.5, 0.0, -2.5)
    out, _ = draw_candidates(blank(), cands, cam, T_ORIGIN)
    overlays = layout_candidates(cands, cam, T_ORIGIN)
    us = [o.label_center[0] for o in overlays]
    assert us == sorted(us) and us[0] < 320 < us[2]
    r = 15  # 480 / 32
    for o in overlays:
        cx, cy = np.round(o.label_center).astype(int)
        assert np.all(out[cy - int(0.8 * r), cx] > 230)  # white inside the circle
        assert np.all(out[cy, cx - r] < 110)  # dark outline


def test_labels_never_overlap_even_where_paths_converge() -> None:
    cam = level_camera()
    cands = candidates(3.0, 2.0, 1.0, 0.0, -1.0, -2.0)  # all meet at the goal
    overlays = layout_candidates(cands, cam, T_ORIGIN)
    centres = [o.label_center for o in overlays]
    assert all(c is not None for c in centres)
    for a, b in itertools.combinations(centres, 2):
        assert np.linalg.norm(a - b) >= 2 * 15
    for o in overlays:  # each label lies on its own curve
        d = np.linalg.norm(o.uv - o.label_center, axis=1).min()
        assert d < 16


def test_uv_is_scaled_to_the_image_size() -> None:
    cam = level_camera()
    _, uv = draw_candidates(blank(240, 320), [candidate(0, straight(2.0, 10.0))], cam, T_ORIGIN)
    assert np.allclose(uv[0][:, 0], 160.0)
    assert uv[0][:, 1].max() == pytest.approx((240 + 320 / 1.7) / 2)


def test_fisheye_paths_follow_the_centre_line() -> None:
    cam = FisheyeCamera(T_robot_camera=camera_mount(height=1.0, forward=0.3, pitch=0.3))
    out, uv = draw_candidates(blank(), [candidate(0, straight(1.0, 10.0))], cam, T_ORIGIN)
    assert len(uv[0]) > 10
    assert np.allclose(uv[0][:, 0], cam.cx, atol=1e-6)
    assert np.all(np.diff(uv[0][:, 1]) <= 1e-9)  # further -> higher in the image
    assert is_red(out[int(uv[0][len(uv[0]) // 4, 1]), 320])


def test_depth_overlay_maps_near_to_high_values() -> None:
    image = blank(4, 4)
    depth = np.array([[1.0, 5.0, np.inf, np.nan]] * 4, dtype=np.float32)
    side = depth_overlay(image, depth, mode="side", colormap="gray", max_depth=10.0)
    assert side.shape == (4, 8, 3)
    assert np.array_equal(side[:, :4], image)
    assert list(side[0, 4:, 0]) == [230, 128, 0, 0]  # low = further; nothing hit = 0
    blend = depth_overlay(image, depth, mode="blend", alpha=0.5, colormap="gray")
    assert blend.shape == image.shape and blend[0, 0, 0] == pytest.approx((128 + 230) / 2, abs=1)
    coloured = depth_overlay(image, depth, mode="side")
    assert coloured.shape == (4, 8, 3)
    with pytest.raises(ValueError):
        depth_overlay(image, depth, mode="stacked")


def test_jpeg_and_data_url_round_trip() -> None:
    rng = np.random.default_rng(0)
    image = np.clip(rng.normal(128, 20, (48, 64, 3)), 0, 255).astype(np.uint8)
    image[:, :32] = (255, 0, 0)  # RGB red stays red (no BGR mix-up)
    jpeg = encode_jpeg(image, quality=95)
    assert jpeg[:2] == b"\xff\xd8"
    back = decode_jpeg(jpeg)
    assert back.shape == image.shape
    assert back[24, 10, 0] > 240 and back[24, 10, 2] < 20
    url = image_data_url(image, quality=95)
    assert url.startswith("data:image/jpeg;base64,")
    assert decode_data_url(url) == jpeg
    with pytest.raises(ValueError):
        encode_jpeg(np.zeros((4, 4), dtype=np.uint8))
