from __future__ import annotations

import importlib.util
import sys
import types

import numpy as np
import pytest

from navcore.errors import MissingDependency
from navcore.perception import DETECTORS
from navcore.perception.detect_yolo import YoloDetector, YoloDetectorOptions


def test_missing_weights_file_is_named(tmp_path):
    missing = tmp_path / "nope.pt"
    with pytest.raises(MissingDependency) as err:
        DETECTORS.build({"plugin": "yolo", "weights": str(missing)})
    assert str(missing) in str(err.value)
    assert isinstance(err.value, ImportError)


def test_missing_package_is_named(tmp_path, monkeypatch):
    weights = tmp_path / "w.pt"
    weights.write_bytes(b"x")
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "ultralytics" else real(name, *a),
    )
    with pytest.raises(MissingDependency) as err:
        YoloDetector(YoloDetectorOptions(weights=str(weights)))
    assert "ultralytics" in str(err.value) and str(weights) not in str(err.value)


class _Boxes:
    def __init__(self, xyxy, conf, cls):
        self.xyxy, self.conf, self.cls = np.array(xyxy), np.array(conf), np.array(cls)


class _FakeYOLO:
    seen: list = []

    def __init__(self, path):
        self.path = path

    def predict(self, image, **kw):
        _FakeYOLO.seen.append((image, kw))
        return [
            types.SimpleNamespace(boxes=_Boxes([[1, 2, 30, 80], [5, 5, 9, 9]], [0.8, 0.4], [0, 2]))
        ]


def test_with_package_and_weights_boxes_people_only(tmp_path, monkeypatch):
    weights = tmp_path / "w.pt"
    weights.write_bytes(b"x")
    fake = types.ModuleType("ultralytics")
    fake.YOLO = _FakeYOLO
    fake.__spec__ = importlib.machinery.ModuleSpec("ultralytics", None)
    monkeypatch.setitem(sys.modules, "ultralytics", fake)
    det = YoloDetector(YoloDetectorOptions(weights=str(weights), confidence=0.2))
    image = np.zeros((40, 60, 3), np.uint8)
    image[..., 0] = 255  # red in RGB
    dets = det.detect_image(image)
    assert len(dets) == 1 and np.allclose(dets[0].box, [1, 2, 30, 80]) and dets[0].score == 0.8
    sent, kw = _FakeYOLO.seen[-1]
    assert sent[0, 0, 2] == 255 and sent[0, 0, 0] == 0  # handed over as BGR
    assert kw["classes"] == [0] and kw["conf"] == 0.2
