"""Perception: camera models, person detectors, ByteTrack, LiDAR depth registration and
the human states the rest of the stack reads. Importing the package registers the
detectors ("sim", "hog", "yolo") and the estimators ("sensors", "ground_truth")."""

from navcore.perception import detect_hog, detect_sim, detect_yolo, estimator
from navcore.perception.base import DETECTORS, PERCEPTION, Detector, PeopleEstimator
from navcore.perception.bytetrack import ByteTracker, ByteTrackOptions
from navcore.perception.camera import CameraModel, FisheyeCamera, PinholeCamera
from navcore.perception.detect_hog import HogDetector, HogDetectorOptions
from navcore.perception.detect_sim import SimDetector, SimDetectorOptions
from navcore.perception.detect_yolo import YoloDetector, YoloDetectorOptions
from navcore.perception.estimator import (
    GroundTruthEstimator,
    GroundTruthEstimatorOptions,
    SensorsEstimator,
    SensorsEstimatorOptions,
)
from navcore.perception.registration import DepthRegistrar, Registration, RegistrationOptions
from navcore.perception.states import HumanStateBuilder, StateOptions

__all__ = [
    "DETECTORS",
    "PERCEPTION",
    "ByteTrackOptions",
    "ByteTracker",
    "CameraModel",
    "DepthRegistrar",
    "Detector",
    "FisheyeCamera",
    "GroundTruthEstimator",
    "GroundTruthEstimatorOptions",
    "HogDetector",
    "HogDetectorOptions",
    "HumanStateBuilder",
    "PeopleEstimator",
    "PinholeCamera",
    "Registration",
    "RegistrationOptions",
    "SensorsEstimator",
    "SensorsEstimatorOptions",
    "SimDetector",
    "SimDetectorOptions",
    "StateOptions",
    "YoloDetector",
    "YoloDetectorOptions",
    "detect_hog",
    "detect_sim",
    "detect_yolo",
    "estimator",
]
