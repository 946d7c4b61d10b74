"""Static obstacles for ORCA from the costmap: the outline of the occupied cells nearby.

Takes the square window of half-side ``radius`` around ``center``, marks the occupied
cells (the costmap's raw ``obstacles`` layer when it has one: ORCA adds the robot's own
radius, so the inflated lethal cells would count the robot twice; else the lethal cells),
clears the cells near the given ``exclude`` points (people, who are ORCA agents, not
walls), and returns the cell edges between occupied and free cells, merged into maximal
straight runs along the grid rows and columns. Cells on the window's border are closed by
its edge, so an obstacle that leaves the window keeps an outline. A straight wall thus
becomes a few long segments, and the whole extraction is a handful of numpy operations.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from navcore.types import Costmap, FloatArray

BoolArray = npt.NDArray[np.bool_]


def _runs(mask: BoolArray) -> tuple[npt.NDArray[np.int64], ...]:
    """Maximal runs of True along axis 1 of a 2-D mask: (row, first, last + 1)."""
    m = np.zeros((mask.shape[0], mask.shape[1] + 2), dtype=np.int8)
    m[:, 1:-1] = mask
    d = np.diff(m, axis=1)
    rows_s, start = np.nonzero(d == 1)
    _, stop = np.nonzero(d == -1)
    return rows_s, start, stop  # nonzero is row-major, so starts and stops pair up


def _edges(occ: BoolArray) -> tuple[tuple[npt.NDArray[np.int64], ...], ...]:
    """Boundary runs: horizontal edges on grid lines y = row, vertical on x = col."""
    padded = np.pad(occ, 1)
    horiz = padded[1:, 1:-1] != padded[:-1, 1:-1]  # (H + 1, W): line r between rows r-1, r
    vert = padded[1:-1, 1:] != padded[1:-1, :-1]  # (H, W + 1): line c between cols c-1, c
    return _runs(horiz), _runs(vert.T)


def obstacle_segments_from_costmap(
    costmap: Costmap,
    center: FloatArray,
    radius: float,
    *,
    exclude: Sequence[FloatArray] | FloatArray | None = None,
    exclude_radius: float = 0.5,
    layer: str = "obstacles",
    threshold: float = 0.5,
) -> FloatArray:
    """(K, 2, 2) map-frame segments [m] outlining the occupied cells within ``radius`` [m]
    (square window) of ``center`` (2,), people within ``exclude_radius`` of ``exclude``
    (P, 2) left out. ``layer`` cells >= ``threshold`` are occupied (lethal cost if the
    costmap has no such layer)."""
    res = costmap.resolution
    h, w = costmap.shape
    c = np.asarray(center, dtype=np.float64)
    ox, oy = costmap.origin
    c0 = max(int(np.floor((c[0] - radius - ox) / res)), 0)
    c1 = min(int(np.ceil((c[0] + radius - ox) / res)), w)
    r0 = max(int(np.floor((c[1] - radius - oy) / res)), 0)
    r1 = min(int(np.ceil((c[1] + radius - oy) / res)), h)
    if c0 >= c1 or r0 >= r1:
        return np.zeros((0, 2, 2))
    grid = costmap.layers.get(layer)
    occ = (
        np.asarray(grid)[r0:r1, c0:c1] >= threshold
        if grid is not None
        else costmap.lethal[r0:r1, c0:c1]
    )
    if exclude is not None and len(exclude) and occ.any():
        people = np.asarray(exclude, dtype=np.float64).reshape(-1, 2)
        ys = oy + (np.arange(r0, r1) + 0.5) * res
        xs = ox + (np.arange(c0, c1) + 0.5) * res
        near = np.zeros_like(occ)
        for px, py in people:
            near |= ((xs[None, :] - px) ** 2 + (ys[:, None] - py) ** 2) <= exclude_radius**2
        occ = occ & ~near
    if not occ.any():
        return np.zeros((0, 2, 2))
    (hr, hs, he), (vc, vs, ve) = _edges(occ)
    x0, y0 = ox + c0 * res, oy + r0 * res
    # Horizontal runs first, then vertical ones, written straight into the output.
    nh = len(hr)
    out = np.empty((nh + len(vc), 2, 2))
    hy = y0 + hr * res
    out[:nh, 0, 0] = x0 + hs * res
    out[:nh, 0, 1] = hy
    out[:nh, 1, 0] = x0 + he * res
    out[:nh, 1, 1] = hy
    vx = x0 + vc * res
    out[nh:, 0, 0] = vx
    out[nh:, 0, 1] = y0 + vs * res
    out[nh:, 1, 0] = vx
    out[nh:, 1, 1] = y0 + ve * res
    return out
