"""Perception interfaces: person detectors and people estimators, and their registries.

A ``Detector`` turns the camera image of a ``SensorFrame`` into person boxes. A
``PeopleEstimator`` turns a stream of frames into tracked ``HumanState`` s in the map frame:
"sensors" runs a detector, ByteTrack and LiDAR depth registration (the paper's perception
module); "ground_truth" reads the simulator's truth, for ablations. Both return states at
the tick rate, also on ticks without a camera image.

Facing convention: a ``PersonDetection.facing`` is in the camera's ground plane (0 = facing
along the optical axis, away from the camera, positive = turned to the camera's left);
``HumanState.facing`` is in the map frame. ``optical_axis_yaw`` converts one to the other.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from navcore.registry import Registry
from navcore.types import HumanState, PersonDetection, SensorFrame


@runtime_checkable
class Detector(Protocol):
    """Person boxes in the frame's camera image (an empty list when there is no image)."""

    def detect(self, frame: SensorFrame) -> list[PersonDetection]: ...


@runtime_checkable
class PeopleEstimator(Protocol):
    """Tracked people in the map frame, one call per tick."""

    def update(self, frame: SensorFrame) -> tuple[HumanState, ...]: ...

    def reset(self) -> None:
        """Forget every track (a new episode)."""
        ...


DETECTORS: Registry[Detector] = Registry("detector")
PERCEPTION: Registry[PeopleEstimator] = Registry("perception")
