"""Shortcut smoothing of grid paths, batched over many paths at once.

A grid path's vertex is removed when the straight segment joining its neighbours is
collision-free and costs no more than the two segments it replaces (iterated vertex
removal, the parallel form of the classic shortcut / string-pulling pass; cf. Geraerts &
Overmars 2007 on path shortcutting). Removals alternate between even and odd vertices so
that all paths' candidate shortcuts are tested in one vectorised call per pass; passes
repeat until nothing changes, which leaves every path locally taut.

Segments are tested by sampling at most ``0.9 * resolution`` apart. A sample counts as
in collision when any of the 2 x 2 cells around its nearest grid corner is lethal; since
every point of the segment is within half a cell (L-inf) of a sample, no segment that
passes through a lethal cell, even across a corner, is accepted (the test is
conservative by up to one cell). The cost of a segment is the sampled integral of
``1 + weight * cost`` [m], which equals the grid step cost on single grid steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.types import Costmap

FloatArray = npt.NDArray[np.floating[Any]]
BoolArray = npt.NDArray[np.bool_]

_SAMPLE = 0.9  # sample spacing as a fraction of the cell size


@dataclass(frozen=True)
class SegmentChecker:
    """Vectorised collision and cost test of straight segments on a costmap."""

    cost: FloatArray
    """(H * W,) float64 costmap costs, row-major"""
    guard: BoolArray
    """((H + 1) * (W + 1),) row-major: True where a lethal (or outside) cell touches grid
    corner (i, j)"""
    shape: tuple[int, int]
    origin: tuple[float, float]
    resolution: float
    weight: float

    @staticmethod
    def from_costmap(costmap: Costmap, weight: float) -> SegmentChecker:
        lp = np.pad(costmap.lethal, 1, constant_values=True)
        guard = lp[:-1, :-1] | lp[1:, :-1] | lp[:-1, 1:] | lp[1:, 1:]
        return SegmentChecker(
            cost=costmap.cost.astype(np.float64).ravel(),
            guard=guard.ravel(),
            shape=costmap.shape,
            origin=(float(costmap.origin[0]), float(costmap.origin[1])),
            resolution=float(costmap.resolution),
            weight=float(weight),
        )

    def to_grid(self, xy: FloatArray) -> FloatArray:
        """(N, 2) map points [m] -> (N, 2) grid coordinates (x, y) in cells."""
        return (np.asarray(xy, dtype=np.float64) - self.origin) / self.resolution

    def check(self, p: FloatArray, q: FloatArray) -> tuple[BoolArray, FloatArray]:
        """Segments (S, 2) p -> (S, 2) q in map coordinates [m]: (S,) in collision,
        (S,) cost [m]."""
        blocked, cost = self.check_grid(self.to_grid(p), self.to_grid(q))
        return blocked, cost * self.resolution

    def check_grid(self, p: FloatArray, q: FloatArray) -> tuple[BoolArray, FloatArray]:
        """As ``check`` with p, q in grid coordinates; the cost is in cells."""
        H, W = self.shape
        seg = q - p
        length = np.hypot(seg[:, 0], seg[:, 1])
        n = np.ceil(length * (1.0 / _SAMPLE)).astype(np.int64)
        np.maximum(n, 1, out=n)
        first = np.cumsum(n) - n
        owner = np.repeat(np.arange(len(n)), n)
        t = (np.arange(first[-1] + n[-1]) - first[owner] + 0.5) / n[owner]
        x = p[owner, 0] + t * seg[owner, 0]
        y = p[owner, 1] + t * seg[owner, 1]
        # Samples outside the grid hit the padded (lethal) border of ``guard``.
        np.clip(x, 0.0, W, out=x)
        np.clip(y, 0.0, H, out=y)
        corner = np.rint(y).astype(np.int64) * (W + 1) + np.rint(x).astype(np.int64)
        cell = np.minimum(y.astype(np.int64), H - 1) * W + np.minimum(x.astype(np.int64), W - 1)
        blocked = np.logical_or.reduceat(self.guard[corner], first)
        csum = np.add.reduceat(self.cost[cell], first)
        return blocked, length / n * (n + self.weight * csum)


def _turns(V: FloatArray, ends: BoolArray) -> BoolArray:
    """(N,) vertices of concatenated polylines that are path ends or where a path turns."""
    d_in = np.diff(V, axis=0, prepend=V[:1])
    d_out = np.diff(V, axis=0, append=V[-1:])
    cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    dot = np.sum(d_in * d_out, axis=1)
    scale = np.hypot(d_in[:, 0], d_in[:, 1]) * np.hypot(d_out[:, 0], d_out[:, 1])
    return ends | (np.abs(cross) > 1e-9 * scale) | (dot <= 0)


def compress(points: FloatArray) -> FloatArray:
    """Drop the vertices of an (M, 2) polyline where it goes straight on."""
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 3:
        return p
    ends = np.zeros(len(p), dtype=bool)
    ends[[0, -1]] = True
    return p[_turns(p, ends)]


def shortcut_paths(
    paths: list[FloatArray],
    checker: SegmentChecker,
    fixed: list[list[int]] | None = None,
) -> list[FloatArray]:
    """Shortcut-smooth each (M_i, 2) polyline [m], keeping its first and last vertex and
    the vertices listed in ``fixed[i]`` (e.g. the anchor a path was planned through).
    The input segments are taken as collision-free."""
    if not paths:
        return []
    sizes = np.array([len(p) for p in paths])
    starts = np.cumsum(sizes) - sizes
    V = checker.to_grid(np.concatenate(paths))
    N = len(V)
    keep_fixed = np.zeros(N, dtype=bool)
    keep_fixed[starts] = True
    keep_fixed[starts + sizes - 1] = True
    if fixed is not None:
        extra = [s0 + i for s0, f in zip(starts.tolist(), fixed, strict=True) for i in f]
        keep_fixed[np.array(extra, dtype=np.int64)] = True
    alive = _turns(V, keep_fixed)
    # seg_cost[i]: cost from alive vertex i to the next alive vertex of its path.
    seg_cost = np.full(N, np.nan)
    A = np.flatnonzero(alive)
    inner = A[:-1][~np.isin(A[:-1], starts + sizes - 1)]
    nxt_of = A[np.searchsorted(A, inner) + 1]
    if len(inner):
        _, seg_cost[inner] = checker.check_grid(V[inner], V[nxt_of])
    # A vertex is tested again only when one of its neighbours changed.
    tested = np.full((N, 2), -1, dtype=np.int64)
    idle, parity = 0, 0
    for _ in range(200):
        A = np.flatnonzero(alive)
        j = np.arange(1 + parity, len(A) - 1, 2)
        parity ^= 1
        k = A[j]
        j = j[~keep_fixed[k] & ((tested[k, 0] != A[j - 1]) | (tested[k, 1] != A[j + 1]))]
        if len(j) == 0:
            idle += 1
            if idle >= 2:
                break
            continue
        idle = 0
        k, prev, nxt = A[j], A[j - 1], A[j + 1]
        tested[k, 0], tested[k, 1] = prev, nxt
        blocked, c = checker.check_grid(V[prev], V[nxt])
        ok = ~blocked & (c <= seg_cost[prev] + seg_cost[k] + 1e-9)
        alive[k[ok]] = False
        seg_cost[prev[ok]] = c[ok]
    out = np.concatenate(paths)
    return [out[s0 : s0 + m][alive[s0 : s0 + m]] for s0, m in zip(starts, sizes, strict=True)]
