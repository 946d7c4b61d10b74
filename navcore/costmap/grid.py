"""Grid geometry: where a costmap lies in the map frame and which cell a point falls in.

Two extents, as in Navigation2: a robot-centred rolling window whose origin snaps to
multiples of the resolution (so cells do not shift by fractions as the robot moves), and a
fixed window given by map bounds (used with the simulator's known area).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from navcore.types import FloatArray

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class GridSpec:
    """Placement of an (H, W) grid; cell (r, c) covers x in [ox + c*res, ox + (c+1)*res)."""

    origin: tuple[float, float]
    """map-frame (x, y) of the outer corner of cell (0, 0) [m]"""
    resolution: float
    """cell size [m]"""
    shape: tuple[int, int]
    """(H rows along +y, W cols along +x)"""

    def __post_init__(self) -> None:
        if not (self.resolution > 0.0 and math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be positive, got {self.resolution}")
        if self.shape[0] < 1 or self.shape[1] < 1:
            raise ValueError(f"grid shape must be at least 1 x 1, got {self.shape}")

    @staticmethod
    def rolling(center: FloatArray, size: float, resolution: float) -> GridSpec:
        """A square window of side ``size`` [m] around ``center`` (2,) [m].

        The origin is a multiple of ``resolution`` and the cell holding ``center`` is cell
        (n // 2, n // 2) with n = round(size / resolution).
        """
        if not size > 0.0:
            raise ValueError(f"rolling window size must be positive, got {size}")
        n = max(1, round(size / resolution))
        # The slack keeps e.g. 0.3 / 0.1 = 2.9999... in cell 3, where it belongs.
        cx = math.floor(float(center[0]) / resolution + 1e-9)
        cy = math.floor(float(center[1]) / resolution + 1e-9)
        origin = ((cx - n // 2) * resolution, (cy - n // 2) * resolution)
        return GridSpec(origin=origin, resolution=resolution, shape=(n, n))

    @staticmethod
    def fixed(bounds: tuple[float, float, float, float], resolution: float) -> GridSpec:
        """The window ``(x_min, x_max, y_min, y_max)`` [m]; the far edges round up."""
        x_min, x_max, y_min, y_max = (float(b) for b in bounds)
        if not (x_max > x_min and y_max > y_min):
            raise ValueError(f"bounds must be (x_min, x_max, y_min, y_max), got {bounds}")
        w = math.ceil((x_max - x_min) / resolution - 1e-9)
        h = math.ceil((y_max - y_min) / resolution - 1e-9)
        return GridSpec(origin=(x_min, y_min), resolution=resolution, shape=(h, w))

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m]."""
        h, w = self.shape
        ox, oy = self.origin
        return (ox, ox + w * self.resolution, oy, oy + h * self.resolution)

    def flat_indices(self, x: FloatArray, y: FloatArray) -> IntArray:
        """Row-major cell indices of the points (x, y) [m] that fall inside the grid.

        Non-finite coordinates and points outside are dropped; the result has at most
        ``len(x)`` entries in no particular relation to the input order.
        """
        inv = 1.0 / self.resolution
        fc = (np.asarray(x) - self.origin[0]) * inv
        fr = (np.asarray(y) - self.origin[1]) * inv
        h, w = self.shape
        # NaN compares False, so it is dropped here along with out-of-bounds points.
        keep = (fc >= 0.0) & (fc < w) & (fr >= 0.0) & (fr < h)
        col = fc[keep].astype(np.int64)
        row = fr[keep].astype(np.int64)
        return row * w + col
