"""OpenCV's HOG people detector (Dalal and Triggs, "Histograms of Oriented Gradients for
Human Detection", CVPR 2005), with the linear SVM that ships with OpenCV 4: no download.

The sliding window is 64 x 128 px, so people shorter than about 128 px in the image are
missed unless ``upscale`` enlarges the image first. OpenCV's own grouping is switched off;
raw windows go through our non-maximum suppression, and each SVM margin becomes a score in
(0, 1) by a logistic ``1 / (1 + exp(-gain * (margin - offset)))``. HOG gives no facing.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from navcore.perception.base import DETECTORS
from navcore.perception.boxes import clip_boxes, nms
from navcore.types import PersonDetection, SensorFrame, UInt8Array


@dataclass(frozen=True)
class HogDetectorOptions:
    win_stride: int = 8
    """window step [px]; a multiple of the 8 px block stride"""
    padding: int = 8
    """padding around the image [px]"""
    scale: float = 1.05
    """pyramid scale step"""
    hit_threshold: float = 0.0
    """least SVM margin of a window"""
    upscale: float = 1.0
    """resize the image by this factor before detection (finds smaller people)"""
    nms_iou: float = 0.45
    """boxes overlapping a better one by more than this IoU are suppressed"""
    score_gain: float = 2.0
    score_offset: float = 0.0
    min_score: float = 0.1
    """boxes scoring less are dropped"""

    def __post_init__(self) -> None:
        if self.win_stride <= 0 or self.win_stride % 8:
            raise ValueError("win_stride must be a positive multiple of 8")
        if self.scale <= 1.0 or self.upscale <= 0.0:
            raise ValueError("scale must be > 1 and upscale > 0")


@DETECTORS.register("hog", options=HogDetectorOptions)
class HogDetector:
    """HOG + linear SVM person detector on the frame's RGB image."""

    def __init__(self, options: HogDetectorOptions | None = None) -> None:
        self.options = options or HogDetectorOptions()
        self._hog = cv2.HOGDescriptor()
        self._hog.setSVMDetector(np.asarray(cv2.HOGDescriptor.getDefaultPeopleDetector()))

    def detect(self, frame: SensorFrame) -> list[PersonDetection]:
        if frame.image is None:
            return []
        return self.detect_image(frame.image)

    def detect_image(self, image: UInt8Array) -> list[PersonDetection]:
        """Person boxes in an (H, W, 3) RGB or (H, W) grey uint8 image."""
        o = self.options
        img = np.asarray(image)
        if img.dtype != np.uint8 or img.ndim not in (2, 3):
            raise ValueError(f"expected an (H, W[, 3]) uint8 image, got {img.dtype} {img.shape}")
        h, w = img.shape[:2]
        gray = img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
        if o.upscale != 1.0:
            size = (round(w * o.upscale), round(h * o.upscale))
            gray = cv2.resize(gray, size, interpolation=cv2.INTER_LINEAR)
        if gray.shape[0] < 128 or gray.shape[1] < 64:
            return []
        rects, weights = self._hog.detectMultiScale(
            gray,
            hitThreshold=o.hit_threshold,
            winStride=(o.win_stride, o.win_stride),
            padding=(o.padding, o.padding),
            scale=o.scale,
            groupThreshold=0,
        )
        if len(rects) == 0:
            return []
        r = np.asarray(rects, dtype=np.float64).reshape(-1, 4) / o.upscale
        boxes = np.stack([r[:, 0], r[:, 1], r[:, 0] + r[:, 2], r[:, 1] + r[:, 3]], axis=1)
        margin = np.asarray(weights, dtype=np.float64).reshape(-1)
        scores = 1.0 / (1.0 + np.exp(-o.score_gain * (margin - o.score_offset)))
        keep = nms(boxes, scores, o.nms_iou)
        kept = clip_boxes(boxes[keep], w, h)
        return [
            PersonDetection(kept[i], float(scores[k]))
            for i, k in enumerate(keep)
            if scores[k] >= o.min_score
        ]
