"""The costmap stage's interface: a point cloud (+ predictions) in, one ``Costmap`` out.

Follows Navigation2's layered costmap: an obstacle layer from the range sensor, an
inflation layer for the robot's footprint, and (here) a layer for the predicted motion of
people, combined into one grid the planner reads.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from navcore.registry import Registry
from navcore.types import Costmap, FloatArray, Pose2D, Predictions


@runtime_checkable
class CostmapBuilder(Protocol):
    """Turns one sensing step into a cost grid in the map frame."""

    def build(
        self,
        points: FloatArray,
        T_map_sensor: FloatArray,
        *,
        robot: Pose2D,
        predictions: Predictions | None = None,
        stamp: float = 0.0,
    ) -> Costmap:
        """Build the costmap.

        Args:
            points: (N, 3) points in the sensor frame [m]; NaN/inf rows are dropped.
            T_map_sensor: (4, 4) transform sensor -> map.
            robot: robot pose in the map frame (centre of a rolling window).
            predictions: sampled future positions of people, map frame; None = no people.
            stamp: time of the data [s].
        """
        ...


COSTMAPS: Registry[CostmapBuilder] = Registry("costmap")
"""config name -> costmap builder ("fused")"""
