from __future__ import annotations

import numpy as np
import pytest

from navcore.perception import kalman_box
from navcore.perception.boxes import xyah_to_xyxy, xyxy_to_xyah
from navcore.perception.bytetrack import ByteTracker, ByteTrackOptions, TrackState


def box_at(u: float, v: float = 100.0, w: float = 30.0, h: float = 90.0) -> list[float]:
    return [u - w / 2, v - h / 2, u + w / 2, v + h / 2]


def ids_by_box(outs):
    return {o.det_index: o.track_id for o in outs}


def test_kalman_predicts_constant_velocity_box():
    mean, cov = kalman_box.initiate(xyxy_to_xyah(np.array([box_at(100.0)])))
    for k in range(1, 8):
        mean, cov = kalman_box.predict(mean, cov)
        mean, cov = kalman_box.update(mean, cov, xyxy_to_xyah(np.array([box_at(100.0 + 5 * k)])))
    pred, _ = kalman_box.predict(mean, cov)
    assert abs(xyah_to_xyxy(pred[:, :4])[0, 0] - (100 + 5 * 8 - 15)) < 1.5
    assert np.all(np.linalg.eigvalsh(cov[0]) > 0)


def test_track_keeps_its_id_through_a_five_frame_occlusion():
    tracker = ByteTracker()
    ids = []
    for f in range(20):
        u = 100.0 + 4.0 * f  # walking across the image, 4 px per frame
        boxes = [box_at(u), box_at(400.0)]
        if 8 <= f < 13:  # occluded for 5 frames: no box at all
            boxes = [box_at(400.0)]
        outs = tracker.update(np.array(boxes), np.full(len(boxes), 0.9))
        m = {o.det_index: o for o in outs}
        if f not in range(8, 13) and f > 0:
            ids.append(m[0].track_id)
        if 8 <= f < 13:
            assert any(t.state == TrackState.LOST for t in tracker.tracks)
    assert len(set(ids)) == 1
    assert len(tracker.tracks) == 2


def test_low_score_boxes_continue_tracks_but_start_none():
    tracker = ByteTracker()
    for f in range(3):
        tracker.update(np.array([box_at(100.0 + f)]), np.array([0.9]))
    tid = tracker.tracks[0].track_id
    # partly occluded: score drops to 0.3, still the same person
    outs = tracker.update(np.array([box_at(103.0), box_at(400.0)]), np.array([0.3, 0.3]))
    assert [(o.track_id, o.det_index) for o in outs] == [(tid, 0)]
    assert len(tracker.tracks) == 1  # the lone low box started nothing


def test_new_tracks_need_confirmation_and_lost_ones_expire_after_the_buffer():
    tracker = ByteTracker(ByteTrackOptions(track_buffer=40))
    tracker.update(np.zeros((0, 4)), np.zeros(0))  # frame 1 empty
    outs = tracker.update(np.array([box_at(200.0)]), np.array([0.9]))
    assert len(outs) == 1 and not outs[0].confirmed
    outs = tracker.update(np.array([box_at(201.0)]), np.array([0.9]))
    assert outs[0].confirmed
    tid = outs[0].track_id
    for _ in range(40):
        tracker.update(np.zeros((0, 4)), np.zeros(0))
    assert tid in tracker.live_ids  # 40 frames lost: still kept
    tracker.update(np.zeros((0, 4)), np.zeros(0))
    assert tid not in tracker.live_ids


def test_unconfirmed_track_seen_once_is_dropped():
    tracker = ByteTracker()
    tracker.update(np.zeros((0, 4)), np.zeros(0))
    tracker.update(np.array([box_at(300.0)]), np.array([0.95]))  # a false positive
    tracker.update(np.zeros((0, 4)), np.zeros(0))
    assert tracker.tracks == []


def test_two_people_crossing_keep_their_ids():
    tracker = ByteTracker()
    first: dict[int, int] = {}
    for f in range(30):
        a, b = 100.0 + 10 * f, 400.0 - 10 * f
        # a is nearer (bigger, lower); while they overlap the far one is half hidden
        boxes = np.array([box_at(a, 120, 40, 120), box_at(b, 100, 30, 90)])
        overlap = abs(a - b) < 35
        scores = np.array([0.9, 0.35 if overlap else 0.85])
        outs = tracker.update(boxes, scores)
        for o in outs:
            if f >= 1:
                first.setdefault(o.det_index, o.track_id)
                assert first[o.det_index] == o.track_id


def test_options_are_validated():
    with pytest.raises(ValueError):
        ByteTrackOptions(low_threshold=0.7, high_threshold=0.5)


def test_map_distance_stage_keeps_a_box_that_jumped_past_any_overlap():
    """5 Hz camera, a person crossing close by: the box moves 60 px per frame."""

    def run(with_xy: bool) -> set[int]:
        tracker = ByteTracker()
        ids = set()
        for f in range(6):
            u = 100.0 + 60.0 * f
            xy = np.array([[2.0, 1.0 - 0.3 * f]])  # its registered map position [m]
            kw = {}
            if with_xy:
                kw = {
                    "det_xy": xy,
                    "track_xy": {
                        t.track_id: np.array([2.0, 1.0 - 0.3 * f]) for t in tracker.tracks
                    },
                }
            outs = tracker.update(np.array([box_at(u)]), np.array([0.9]), **kw)
            ids |= {o.track_id for o in outs}
        return ids

    assert len(run(True)) == 1
    assert len(run(False)) > 1  # IoU alone loses it


def test_map_distance_stage_respects_the_gate():
    tracker = ByteTracker(ByteTrackOptions(xy_gate=0.5))
    tracker.update(np.array([box_at(100.0)]), np.array([0.9]))
    tid = tracker.tracks[0].track_id
    outs = tracker.update(
        np.array([box_at(400.0)]),
        np.array([0.9]),
        det_xy=np.array([[3.0, 0.0]]),
        track_xy={tid: np.array([2.0, 0.0])},
    )
    assert all(o.track_id != tid for o in outs)


def test_camera_motion_compensation_keeps_ids_while_the_robot_turns():
    """Five people side by side, 40 px apart; the robot turns, so every box slides 30 px
    per frame, more than half the spacing: without compensation IoU hands them on."""

    def run(compensate: bool) -> list[list[int]]:
        tracker = ByteTracker()
        rows = []
        for f in range(10):
            shift = 30.0 * f
            boxes = np.array([box_at(100.0 + 40.0 * i + shift, w=22.0) for i in range(5)])
            motion = (
                {t.track_id: (30.0, 0.0, 1.0) for t in tracker.tracks} if compensate and f else None
            )
            outs = tracker.update(boxes, np.full(5, 0.9), camera_motion=motion)
            rows.append([o.track_id for o in sorted(outs, key=lambda o: o.det_index)])
        return rows

    rows = run(True)
    assert all(r == rows[0] for r in rows) and len(rows[0]) == 5
    assert any(r != run(False)[0] for r in run(False))


@pytest.mark.parametrize("n", [1, 3, 8])
def test_kalman_predict_equals_the_matrix_products(n: int) -> None:
    # predict's noise set-up (weights x heights in one product) and F x, F P F^T give the
    # values of the textbook expressions to the bit.
    rng = np.random.default_rng(n)
    mean = rng.normal(0.0, 50.0, (n, 8))
    a = rng.normal(size=(n, 8, 8))
    cov = a @ np.swapaxes(a, 1, 2)
    got_mean, got_cov = kalman_box.predict(mean, cov)
    h = mean[:, 3]
    wp, wv = kalman_box.STD_WEIGHT_POSITION, kalman_box.STD_WEIGHT_VELOCITY
    one = np.ones_like(h)
    std = np.stack([wp * h, wp * h, 1e-2 * one, wp * h, wv * h, wv * h, 1e-5 * one, wv * h], 1)
    F = np.eye(8)
    F[:4, 4:] = np.eye(4)
    want_cov = F @ cov @ F.T
    want_cov[:, np.arange(8), np.arange(8)] += std**2
    np.testing.assert_array_equal(got_mean, mean @ F.T)
    np.testing.assert_array_equal(got_cov, want_cov)
