"""Inflation layer: where the robot centre may not be, and a decaying cost around it.

Navigation2's inflation layer, computed with one Euclidean distance transform
(``cv2.distanceTransform``, exact L2 mask) instead of a wavefront:

- ``d <= lethal_radius``  ->  ``LETHAL`` (1.0): the robot centre may not be here.
- ``lethal_radius < d <= inflation_radius`` -> ``peak * exp(-cost_scaling * (d - lethal_radius))``
- beyond -> 0.

``d`` is the distance between cell centres [m]. The default lethal radius, 0.35 m, is the
footprint's inscribed radius (half of Spot's 0.5 m width) plus one 0.1 m cell for the
discretisation of the obstacle points: a cell centre is up to 0.07 m from the point that
made it occupied, so a non-lethal cell is at least 0.28 m from any obstacle point, more
than the 0.25 m half-width. The circumscribed radius (0.60 m) would close a 1.2 m gap
between a person and a wall; with 0.35 m about 0.5 m of such a gap stays free, and the
robot passes it heading along the gap (the planner and the controller check the full
0.5 m x 1.1 m footprint).
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt

from navcore.types import LETHAL, FloatArray

BoolArray = npt.NDArray[np.bool_]


def distance_to_obstacles(occupied: BoolArray, resolution: float) -> FloatArray:
    """(H, W) float32 distance from each cell centre to the nearest occupied one [m].

    ``inf`` everywhere when nothing is occupied.
    """
    if not occupied.any():
        return np.full(occupied.shape, np.inf, dtype=np.float32)
    # Any non-zero pixel is "free" to OpenCV: the bool mask's bytes serve without a copy.
    free = np.logical_not(occupied).view(np.uint8)
    d = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    # OpenCV's result can be off by a few float32 ulps, differently from call to call (seen
    # with one CPU), which made the inflation cost vary between runs on the same cloud.
    # A distance between cell centres is the root of a whole number of cells squared:
    # rounding the square restores the exact, repeatable value.
    d = np.sqrt(np.rint(d * d))
    return d * np.float32(resolution)


def inflation_cost(
    distance: FloatArray,
    *,
    lethal_radius: float = 0.35,
    inflation_radius: float = 1.0,
    cost_scaling: float = 3.0,
    peak: float = 0.9,
) -> FloatArray:
    """(H, W) float32 cost from the distance [m] to the nearest obstacle.

    Args:
        distance: (H, W) distance to the nearest occupied cell [m] (inf = none).
        lethal_radius: cells this close are ``LETHAL`` [m].
        inflation_radius: no cost beyond this distance [m].
        cost_scaling: exponential decay rate of the cost [1/m].
        peak: cost just outside the lethal radius, < 1.
    """
    if not 0.0 <= lethal_radius <= inflation_radius:
        raise ValueError(
            f"need 0 <= lethal_radius <= inflation_radius, got {lethal_radius}, {inflation_radius}"
        )
    if not 0.0 <= peak < LETHAL:
        raise ValueError(f"inflation peak must be in [0, 1), got {peak}")
    if not (cost_scaling >= 0.0 and math.isfinite(cost_scaling)):
        raise ValueError(f"cost_scaling must be >= 0, got {cost_scaling}")
    cost = np.zeros(distance.shape, dtype=np.float32)
    # A tiny slack so cells exactly at the radius (e.g. 3 cells of 0.1 m) count as inside.
    eps = 1e-4
    near = distance <= inflation_radius + eps
    if near.any():
        d = distance[near]
        c = np.float32(peak) * np.exp(np.float32(-cost_scaling) * (d - np.float32(lethal_radius)))
        c[d <= lethal_radius + eps] = LETHAL
        cost[near] = c
    return cost
