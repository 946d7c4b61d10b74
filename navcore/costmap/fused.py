"""The "fused" costmap: obstacles, inflation and people's predicted motion in one grid.

The paper's costmap (Fang et al., "From Obstacles to Etiquette"): the LiDAR obstacle grid
(``obstacles``), inflated for the robot's footprint (``inflation``, Navigation2 style), with
the time-weighted, binned and smoothed prediction layer (``predictions``) laid over it:
``fused = max(inflation, prediction_weight * predictions)``. Since the prediction layer is
below 1, lethal cells are exactly the inflated obstacles; people's future positions add
cost but never forbid a cell (their current bodies are in the point cloud already).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navcore.costmap.base import COSTMAPS
from navcore.costmap.grid import GridSpec
from navcore.costmap.inflation import distance_to_obstacles, inflation_cost
from navcore.costmap.obstacles import obstacle_grid
from navcore.costmap.prediction_layer import prediction_layer
from navcore.types import LETHAL, Costmap, FloatArray, Pose2D, Predictions


@dataclass(frozen=True)
class FusedCostmapOptions:
    """Parameters of the fused costmap (config: ``costmap: {plugin: fused, ...}``)."""

    resolution: float = 0.1
    """cell size [m]"""
    mode: str = "rolling"
    """"rolling" (a square window centred on the robot) or "fixed" (``bounds``)"""
    size: float = 20.0
    """side of the rolling window [m]"""
    bounds: tuple[float, ...] = ()
    """fixed window (x_min, x_max, y_min, y_max) in the map frame [m]"""
    z_min: float = 0.1
    """lowest point height above the floor that is an obstacle [m]"""
    z_max: float = 1.8
    """highest point height above the floor that is an obstacle [m]"""
    floor_z: float = 0.0
    """floor height in the map frame [m]"""
    lethal_radius: float = 0.35
    """robot centre forbidden this close to an obstacle cell [m] (inscribed 0.25 + a cell)"""
    inflation_radius: float = 1.0
    """no obstacle cost beyond this distance [m]"""
    cost_scaling: float = 3.0
    """decay rate of the inflation cost [1/m]"""
    inflation_peak: float = 0.9
    """inflation cost just outside the lethal radius, < 1"""
    prediction_weight: float = 0.9
    """scale of the prediction layer in the fused grid, in [0, 1]"""
    horizon: float = 2.4
    """prediction time used [s], 0 = current positions only"""
    sigma: float = 0.3
    """Gaussian smoothing of the prediction layer [m]"""
    weight_first: float = 0.8
    """temporal weight of the first prediction step"""
    weight_last: float = 0.1
    """temporal weight of the last prediction step used"""
    prediction_gain: float = 1.0
    """saturation gain of the prediction layer (see prediction_layer)"""
    frame: str = "map"

    def __post_init__(self) -> None:
        if self.mode not in ("rolling", "fixed"):
            raise ValueError(f"mode must be 'rolling' or 'fixed', got {self.mode!r}")
        if self.mode == "fixed" and len(self.bounds) != 4:
            raise ValueError("mode 'fixed' needs bounds (x_min, x_max, y_min, y_max)")
        if self.mode == "fixed":
            GridSpec.fixed(self.fixed_bounds, self.resolution)
        if not (self.resolution > 0.0 and self.size > 0.0):
            raise ValueError("resolution and size must be positive")
        if not self.z_max > self.z_min:
            raise ValueError(f"need z_max > z_min, got [{self.z_min}, {self.z_max}]")
        if not 0.0 <= self.lethal_radius <= self.inflation_radius:
            raise ValueError("need 0 <= lethal_radius <= inflation_radius")
        if not 0.0 <= self.inflation_peak < LETHAL:
            raise ValueError("inflation_peak must be in [0, 1)")
        if not 0.0 <= self.prediction_weight <= 1.0:
            raise ValueError("prediction_weight must be in [0, 1]")
        if not (self.horizon >= 0.0 and math.isfinite(self.horizon)):
            raise ValueError(f"horizon must be >= 0 [s], got {self.horizon}")
        if self.sigma < 0.0 or self.prediction_gain <= 0.0 or self.cost_scaling < 0.0:
            raise ValueError("need sigma >= 0, prediction_gain > 0, cost_scaling >= 0")

    @property
    def fixed_bounds(self) -> tuple[float, float, float, float]:
        x0, x1, y0, y1 = (float(b) for b in self.bounds)
        return (x0, x1, y0, y1)


class FusedCostmap:
    """Builds the fused costmap; stateless between calls apart from its options."""

    def __init__(self, options: FusedCostmapOptions | None = None) -> None:
        self.options = options or FusedCostmapOptions()
        o = self.options
        self._fixed = GridSpec.fixed(o.fixed_bounds, o.resolution) if o.mode == "fixed" else None

    def grid_spec(self, robot: Pose2D) -> GridSpec:
        """Where the grid lies for a robot at ``robot``."""
        if self._fixed is not None:
            return self._fixed
        return GridSpec.rolling(robot.xy, self.options.size, self.options.resolution)

    def obstacle_map(
        self,
        points: FloatArray,
        T_map_sensor: FloatArray,
        *,
        robot: Pose2D,
        stamp: float = 0.0,
        near: float | None = None,
    ) -> Costmap:
        """The obstacle layer alone, exactly as ``build`` makes it (no inflation, no
        people): ``cost`` and ``layers["obstacles"]`` are 1 in occupied cells. What the
        controller reads on ticks where the full costmap is not rebuilt.

        ``near`` [m]: only the cells within this distance of the robot (a square window,
        half-side ``near``, widened by two cells) need be right; the points that cannot
        fall there are left out (cells beyond the window may then be missing). The
        controller reads the obstacles within a few metres only."""
        o = self.options
        spec = self.grid_spec(robot)
        max_range = None
        if near is not None:
            sensor = np.asarray(T_map_sensor, dtype=np.float64)[:2, 3]
            offset = float(np.hypot(*(sensor - robot.xy)))
            max_range = (float(near) + 2.0 * spec.resolution) * math.sqrt(2.0) + offset + 0.1
        occupied = obstacle_grid(
            points,
            T_map_sensor,
            spec,
            z_min=o.z_min,
            z_max=o.z_max,
            floor_z=o.floor_z,
            max_range=max_range,
        ).astype(np.float32)
        return Costmap(
            cost=occupied,
            origin=spec.origin,
            resolution=spec.resolution,
            frame=o.frame,
            stamp=stamp,
            layers={"obstacles": occupied},
        )

    def build(
        self,
        points: FloatArray,
        T_map_sensor: FloatArray,
        *,
        robot: Pose2D,
        predictions: Predictions | None = None,
        stamp: float = 0.0,
    ) -> Costmap:
        """See ``CostmapBuilder.build``; layers: obstacles, inflation, predictions, fused."""
        o = self.options
        spec = self.grid_spec(robot)
        occupied = obstacle_grid(
            points, T_map_sensor, spec, z_min=o.z_min, z_max=o.z_max, floor_z=o.floor_z
        )
        inflation = inflation_cost(
            distance_to_obstacles(occupied, spec.resolution),
            lethal_radius=o.lethal_radius,
            inflation_radius=o.inflation_radius,
            cost_scaling=o.cost_scaling,
            peak=o.inflation_peak,
        )
        if predictions is None or len(predictions.ids) == 0:
            people = np.zeros(spec.shape, dtype=np.float32)
            fused = inflation
        else:
            people = prediction_layer(
                predictions,
                spec,
                horizon=o.horizon,
                sigma=o.sigma,
                weight_first=o.weight_first,
                weight_last=o.weight_last,
                gain=o.prediction_gain,
            )
            fused = np.maximum(inflation, people * np.float32(o.prediction_weight))
        return Costmap(
            cost=fused,
            origin=spec.origin,
            resolution=spec.resolution,
            frame=o.frame,
            stamp=stamp,
            layers={
                "obstacles": occupied.astype(np.float32),
                "inflation": inflation,
                "predictions": people,
                "fused": fused,
            },
        )


@COSTMAPS.register("fused", options=FusedCostmapOptions)
def _build_fused(options: FusedCostmapOptions) -> FusedCostmap:
    return FusedCostmap(options)
