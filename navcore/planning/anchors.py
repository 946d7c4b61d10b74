"""Anchor points for the multi-path planner (the paper's anchor sampling).

Anchors lie in a rectangle from the robot toward the goal (``width`` wide, from
``start_fraction`` to ``end_fraction`` of the way). Candidates are the points of a lattice
aligned with the costmap grid (every ``stride``-th cell centre, counted in global map
cells so the lattice stays put while the rolling window moves), kept when no lethal cell
lies within ``clearance``. A Poisson-disk subset (dart throwing, Bridson-style minimum
spacing) is drawn from them: candidates are visited in the order of a fixed hash of their
global lattice index and the seed, and accepted when no accepted anchor is nearer than
``spacing``. The order, hence the result, is deterministic and changes little from one
replan to the next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.types import Costmap

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.integer[Any]]

_M1 = np.uint64(0x9E3779B97F4A7C15)
_M2 = np.uint64(0xBF58476D1CE4E5B9)
_M3 = np.uint64(0x94D049BB133111EB)


def lattice_hash(i: IntArray, j: IntArray, seed: int) -> npt.NDArray[np.uint64]:
    """A fixed pseudo-random uint64 per integer pair (splitmix64 finaliser)."""
    with np.errstate(over="ignore"):
        z = (
            np.asarray(i, dtype=np.int64).astype(np.uint64) * _M1
            + np.asarray(j, dtype=np.int64).astype(np.uint64) * _M3
            + np.uint64(seed & 0xFFFFFFFFFFFFFFFF) * _M2
        )
        z = (z ^ (z >> np.uint64(30))) * _M2
        z = (z ^ (z >> np.uint64(27))) * _M3
        return z ^ (z >> np.uint64(31))


@dataclass(frozen=True)
class AnchorSet:
    cells: IntArray
    """(K, 2) (row, col) costmap cells of the anchors"""
    points: FloatArray
    """(K, 2) anchor positions (cell centres), map frame [m]"""


def sample_anchors(
    costmap: Costmap,
    start: FloatArray,
    goal: FloatArray,
    *,
    width: float,
    start_fraction: float,
    end_fraction: float,
    max_anchors: int,
    spacing: float,
    clearance: float,
    seed: int = 0,
) -> AnchorSet:
    """Up to ``max_anchors`` anchors between ``start`` (2,) and ``goal`` (2,) [m]."""
    res = costmap.resolution
    s = np.asarray(start, dtype=np.float64)
    d = np.asarray(goal, dtype=np.float64) - s
    dist = float(np.hypot(d[0], d[1]))
    empty = AnchorSet(np.zeros((0, 2), np.int64), np.zeros((0, 2)))
    if dist < 1e-9 or max_anchors <= 0:
        return empty
    u = d / dist
    v = np.array([-u[1], u[0]])
    # Rectangle corners -> bounding box of lattice cells.
    a0, a1 = start_fraction * dist, end_fraction * dist
    hw = width / 2.0
    corners = np.array([s + a * u + b * v for a in (a0, a1) for b in (-hw, hw)])
    H, W = costmap.shape
    stride = max(1, round(spacing / 2.0 / res))
    # Global lattice: cells whose global index (from the map origin) is a multiple of stride.
    g_r0 = round(costmap.origin[1] / res)
    g_c0 = round(costmap.origin[0] / res)
    rc_lo = costmap.world_to_cell(corners.min(axis=0))
    rc_hi = costmap.world_to_cell(corners.max(axis=0))
    rows = np.arange(max(rc_lo[0], 0), min(rc_hi[0] + 1, H))
    cols = np.arange(max(rc_lo[1], 0), min(rc_hi[1] + 1, W))
    rows = rows[(rows + g_r0) % stride == 0]
    cols = cols[(cols + g_c0) % stride == 0]
    if len(rows) == 0 or len(cols) == 0:
        return empty
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    cells = np.stack([rr.ravel(), cc.ravel()], axis=1)
    pts = costmap.cell_to_world(cells)
    rel = pts - s
    along, across = rel @ u, rel @ v
    keep = (along >= a0) & (along <= a1) & (np.abs(across) <= hw)
    cells, pts = cells[keep], pts[keep]
    cells, pts = _with_clearance(costmap, cells, pts, clearance)
    if len(cells) == 0:
        return empty
    order = np.argsort(lattice_hash(cells[:, 0] + g_r0, cells[:, 1] + g_c0, seed), kind="stable")
    cells, pts = cells[order], pts[order]
    # Dart throwing on the lattice: an accepted anchor blocks the lattice nodes nearer
    # than ``spacing`` (a fixed stencil), so each candidate costs one lookup.
    li = (cells[:, 0] - rows[0]) // stride + stride_pad(spacing, stride * res)
    lj = (cells[:, 1] - cols[0]) // stride + stride_pad(spacing, stride * res)
    k = stride_pad(spacing, stride * res)
    di, dj = np.mgrid[-k : k + 1, -k : k + 1]
    stencil = np.hypot(di, dj) * stride * res < spacing - 1e-9
    blocked = np.zeros((len(rows) + 2 * k, len(cols) + 2 * k), dtype=bool)
    chosen: list[int] = []
    for i, (a, b) in enumerate(zip(li.tolist(), lj.tolist(), strict=True)):
        if blocked[a, b]:
            continue
        chosen.append(i)
        if len(chosen) >= max_anchors:
            break
        blocked[a - k : a + k + 1, b - k : b + k + 1] |= stencil
    return AnchorSet(cells[chosen], pts[chosen])


def stride_pad(spacing: float, step: float) -> int:
    """Lattice steps of size ``step`` covered by a disc of radius ``spacing``."""
    return math.ceil(spacing / step)


def _with_clearance(
    costmap: Costmap, cells: IntArray, pts: FloatArray, clearance: float
) -> tuple[IntArray, FloatArray]:
    """Keep the cells with no lethal cell (or the grid's outside) within ``clearance`` [m]."""
    res = costmap.resolution
    k = math.ceil(clearance / res)
    dr, dc = np.mgrid[-k : k + 1, -k : k + 1]
    disc = np.hypot(dr, dc) * res <= clearance + 1e-9
    offs = np.stack([dr[disc], dc[disc]], axis=1)
    lethal_pad = np.pad(costmap.lethal, k, constant_values=True)
    nb = cells[:, None, :] + offs[None, :, :] + k
    hit = lethal_pad[nb[..., 0], nb[..., 1]].any(axis=1)
    return cells[~hit], pts[~hit]
