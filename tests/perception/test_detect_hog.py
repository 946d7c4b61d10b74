from __future__ import annotations

import cv2
import numpy as np
import pytest

from navcore.perception import DETECTORS
from navcore.perception.boxes import iou_matrix
from navcore.perception.detect_hog import HogDetector, HogDetectorOptions
from navcore.perception.synthetic import SyntheticScene, person
from navcore.types import Pose2D


def silhouette(h: int = 240, w: int = 320) -> np.ndarray:
    """A dark standing figure (head, torso, arms, legs) about 200 px tall on a light wall."""
    img = np.full((h, w, 3), 200, np.uint8)
    cx, top, col = w // 2, 20, (40, 40, 60)
    cv2.circle(img, (cx, top + 15), 13, col, -1)
    cv2.ellipse(img, (cx, top + 75), (24, 48), 0, 0, 360, col, -1)
    for sx in (-1, 1):
        cv2.line(img, (cx + 10 * sx, top + 110), (cx + 18 * sx, top + 195), col, 13)
        cv2.line(img, (cx + 22 * sx, top + 40), (cx + 34 * sx, top + 110), col, 9)
    return img


def well_formed(dets, w, h):
    for d in dets:
        x0, y0, x1, y1 = d.box
        assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h
        assert 0.0 < d.score < 1.0 and d.facing is None


def test_hog_finds_a_person_shaped_figure():
    dets = HogDetector().detect_image(silhouette())
    well_formed(dets, 320, 240)
    assert any(d.box[0] < 160 < d.box[2] and d.box[1] < 120 < d.box[3] for d in dets)


def test_hog_finds_nothing_on_a_blank_wall():
    assert HogDetector().detect_image(np.full((240, 320, 3), 128, np.uint8)) == []


def test_hog_runs_on_a_rendered_frame_and_returns_well_formed_boxes():
    frame = SyntheticScene((person(1, 2.5, 0.0), person(2, 4.0, 1.0))).frame(Pose2D(0, 0, 0))
    dets = DETECTORS.build({"plugin": "hog", "upscale": 1.5}).detect(frame)
    well_formed(dets, 320, 240)
    assert HogDetector().detect(frame.__class__(**{**frame.__dict__, "image": None})) == []


def test_hog_output_has_no_overlapping_boxes_after_nms():
    img = np.concatenate([silhouette(), silhouette()], axis=1)
    dets = HogDetector(HogDetectorOptions(nms_iou=0.3)).detect_image(img)
    boxes = np.array([d.box for d in dets])
    iou = iou_matrix(boxes, boxes)
    np.fill_diagonal(iou, 0.0)
    assert (iou <= 0.3 + 1e-9).all()
    assert len(dets) >= 2  # one figure in each half


def test_hog_rejects_bad_input_and_options():
    with pytest.raises(ValueError):
        HogDetector().detect_image(np.zeros((10, 10, 3), np.float32))
    with pytest.raises(ValueError):
        HogDetectorOptions(win_stride=5)
    assert HogDetector().detect_image(np.zeros((50, 30), np.uint8)) == []
