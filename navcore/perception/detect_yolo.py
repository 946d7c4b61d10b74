"""YOLO-family person detector through the ``ultralytics`` package (the paper's detector
class), used only when the package and a local weights file are both present.

Nothing is downloaded: a missing package or weights file raises ``MissingDependency``
naming what is missing and how to provide it. Only COCO class 0 (person) is kept; the
confidence floor is low on purpose so that ByteTrack sees the low-score boxes it
associates in its second pass.
"""

from __future__ import annotations

import importlib
import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from navcore.errors import MissingDependency
from navcore.perception.base import DETECTORS
from navcore.types import PersonDetection, SensorFrame, UInt8Array

PERSON_CLASS = 0


@dataclass(frozen=True)
class YoloDetectorOptions:
    weights: str = "models/yolov8n.pt"
    """local weights file (relative paths are taken from the working directory)"""
    confidence: float = 0.1
    """least box confidence kept"""
    iou: float = 0.7
    """NMS IoU threshold inside the model"""
    image_size: int = 640
    """network input size [px]"""
    device: str = "cpu"


def _to_numpy(value: Any) -> np.ndarray:
    """A torch tensor (or anything array-like) as a numpy array."""
    if hasattr(value, "detach"):
        value = value.detach()
    if hasattr(value, "cpu"):
        value = value.cpu()
    if hasattr(value, "numpy"):
        value = value.numpy()
    return np.asarray(value)


@DETECTORS.register("yolo", options=YoloDetectorOptions)
class YoloDetector:
    """Ultralytics YOLO person boxes; raises MissingDependency at construction if unusable."""

    def __init__(self, options: YoloDetectorOptions | None = None) -> None:
        self.options = options or YoloDetectorOptions()
        weights = Path(self.options.weights).expanduser()
        missing = []
        if importlib.util.find_spec("ultralytics") is None:
            missing.append("the Python package 'ultralytics' (pip install ultralytics)")
        if not weights.is_file():
            missing.append(f"the weights file '{weights.resolve()}' (set detector.weights)")
        if missing:
            raise MissingDependency("the 'yolo' detector needs " + " and ".join(missing))
        ultralytics = importlib.import_module("ultralytics")
        self._model = ultralytics.YOLO(str(weights))

    def detect(self, frame: SensorFrame) -> list[PersonDetection]:
        if frame.image is None:
            return []
        return self.detect_image(frame.image)

    def detect_image(self, image: UInt8Array) -> list[PersonDetection]:
        """Person boxes in an (H, W, 3) RGB uint8 image."""
        o = self.options
        bgr = np.ascontiguousarray(np.asarray(image)[..., ::-1])  # ultralytics wants BGR
        results = self._model.predict(
            bgr,
            classes=[PERSON_CLASS],
            conf=o.confidence,
            iou=o.iou,
            imgsz=o.image_size,
            device=o.device,
            verbose=False,
        )
        dets: list[PersonDetection] = []
        for res in results:
            boxes = _to_numpy(res.boxes.xyxy).reshape(-1, 4).astype(np.float64)
            conf = _to_numpy(res.boxes.conf).reshape(-1).astype(np.float64)
            cls = _to_numpy(res.boxes.cls).reshape(-1) if hasattr(res.boxes, "cls") else None
            for i in range(len(boxes)):
                if cls is not None and int(cls[i]) != PERSON_CLASS:
                    continue
                dets.append(PersonDetection(boxes[i], float(conf[i])))
        return dets
