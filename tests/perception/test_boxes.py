from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from navcore.perception.boxes import (
    clip_boxes,
    iou_matrix,
    nms,
    shrink_boxes,
    xyah_to_xyxy,
    xyxy_to_xyah,
)


def test_iou_of_known_boxes():
    a = np.array([[0, 0, 10, 10], [0, 0, 10, 10]])
    b = np.array([[5, 0, 15, 10], [20, 20, 30, 30], [0, 0, 10, 10]])
    iou = iou_matrix(a, b)
    assert iou.shape == (2, 3)
    assert np.allclose(iou[0], [50 / 150, 0.0, 1.0])
    assert iou_matrix(np.zeros((0, 4)), b).shape == (0, 3)


def test_nms_keeps_best_of_overlapping_and_all_separate():
    boxes = np.array(
        [[0, 0, 10, 20], [1, 1, 11, 21], [50, 0, 60, 20], [0.5, 0, 10.5, 20], [100, 0, 110, 20]]
    )
    scores = np.array([0.6, 0.9, 0.5, 0.7, 0.2])
    keep = nms(boxes, scores, 0.5)
    assert keep.tolist() == [1, 2, 4]  # best first; the two overlapping 1 are gone
    assert nms(np.zeros((0, 4)), np.zeros(0)).tolist() == []


@given(st.lists(st.tuples(*[st.floats(0, 100)] * 4, st.floats(0, 1)), max_size=30))
def test_nms_result_has_no_overlapping_pair(rows):
    b = np.array(
        [[min(r[0], r[2]), min(r[1], r[3]), max(r[0], r[2]), max(r[1], r[3])] for r in rows]
    ).reshape(-1, 4)
    s = np.array([r[4] for r in rows])
    keep = nms(b, s, 0.4)
    iou = iou_matrix(b[keep], b[keep])
    np.fill_diagonal(iou, 0.0)
    assert (iou <= 0.4).all()
    # every dropped box overlaps a kept one with a score at least as high
    for i in set(range(len(b))) - set(keep.tolist()):
        over = iou_matrix(b[i : i + 1], b[keep])[0] > 0.4
        assert over.any() and (s[keep][over] >= s[i]).any()


def test_box_conversions_round_trip_and_clip_shrink():
    b = np.array([[10.0, 20.0, 30.0, 80.0]])
    assert np.allclose(xyah_to_xyxy(xyxy_to_xyah(b)), b)
    assert np.allclose(shrink_boxes(b, 0.5, 1.0), [[15, 20, 25, 80]])
    assert np.allclose(clip_boxes(np.array([[-5, -5, 700, 100]]), 640, 480), [[0, 0, 640, 100]])
