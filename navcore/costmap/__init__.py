"""Costmap stage: point cloud + predictions -> one cost grid (registry ``COSTMAPS``)."""

from __future__ import annotations

from navcore.costmap.base import COSTMAPS, CostmapBuilder
from navcore.costmap.fused import FusedCostmap, FusedCostmapOptions
from navcore.costmap.grid import GridSpec
from navcore.costmap.inflation import distance_to_obstacles, inflation_cost
from navcore.costmap.obstacles import obstacle_grid, points_to_map
from navcore.costmap.prediction_layer import prediction_layer, temporal_weights

__all__ = [
    "COSTMAPS",
    "CostmapBuilder",
    "FusedCostmap",
    "FusedCostmapOptions",
    "GridSpec",
    "distance_to_obstacles",
    "inflation_cost",
    "obstacle_grid",
    "points_to_map",
    "prediction_layer",
    "temporal_weights",
]
