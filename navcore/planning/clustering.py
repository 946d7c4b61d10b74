"""Choosing a few diverse candidates among many paths (the paper's Hausdorff clustering).

Paths are compared by the symmetric Hausdorff distance between their first ``horizon``
metres (what the robot will do next, and what the camera shows). Leader clustering in
order of increasing cost puts each path into the cluster of the nearest cheaper leader
within ``threshold``, so every cluster's representative is its least-cost path. When
there are more than ``max_count`` clusters, farthest-point selection keeps the most
different ones (starting from the cheapest); when there are fewer than ``min_count``, the
remaining paths most different from those kept are added while they differ by more than
``distinct``.

Only the distances to leaders and to chosen paths are ever read, so the planner passes a
``HausdorffColumns``, which computes a column (one path against all) when it is first
read: the same numbers as ``pairwise_hausdorff``, for the few columns needed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.spatial.distance import cdist

FloatArray = npt.NDArray[np.floating[Any]]


def path_prefix(points: FloatArray, horizon: float, spacing: float) -> FloatArray:
    """(n, 2) points at arc lengths 0, spacing, ... up to ``horizon`` [m] along an (M, 2)
    polyline; a shorter path repeats its last point, so every prefix has the same n."""
    p = np.asarray(points, dtype=np.float64)
    n = int(np.floor(horizon / spacing + 1e-9)) + 1
    if len(p) < 2:
        return np.repeat(p[:1], n, axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    q = np.minimum(np.arange(n) * spacing, s[-1])
    return np.stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])], axis=1)


def path_prefixes(paths: list[FloatArray], horizon: float, spacing: float) -> FloatArray:
    """(P, n, 2) ``path_prefix`` of every path, in one interpolation."""
    n = int(np.floor(horizon / spacing + 1e-9)) + 1
    if not paths:
        return np.zeros((0, n, 2))
    pts = np.concatenate([np.asarray(p, dtype=np.float64) for p in paths])
    sizes = np.array([len(p) for p in paths])
    last = np.cumsum(sizes) - 1
    step = np.hypot(*np.diff(pts, axis=0).T)
    step[last[:-1]] = 0.0  # no length across path boundaries
    s = np.concatenate([[0.0], np.cumsum(step)])
    s0, s1 = s[last - sizes + 1], s[last]
    # One monotone key over all paths: path i's arc lengths shifted by i * gap.
    gap = float(s[-1]) + 1.0
    key = s + np.repeat(np.arange(len(paths)) * gap - s0, sizes)
    q = np.minimum(np.arange(n)[None, :] * spacing, (s1 - s0)[:, None])
    q = q + (np.arange(len(paths)) * gap)[:, None]
    x = np.interp(q, key, pts[:, 0])
    y = np.interp(q, key, pts[:, 1])
    return np.stack([x, y], axis=-1)


def pairwise_hausdorff(sets: FloatArray) -> FloatArray:
    """(P, P) symmetric Hausdorff distances between P point sets given as (P, n, 2) [m]."""
    P, n, _ = sets.shape
    a = sets.reshape(P * n, 2)  # rows (i, a)
    b = sets.transpose(1, 0, 2).reshape(n * P, 2)  # columns (b, j): reduce over a middle axis
    d2 = cdist(a, b, "sqeuclidean").reshape(P, n, n, P)
    directed = d2.min(axis=2).max(axis=1)  # (P, P): farthest point of i from set j
    return np.sqrt(np.maximum(directed, directed.T))


class HausdorffColumns:
    """The (P, P) ``pairwise_hausdorff`` matrix of (P, n, 2) point sets, computed a column
    at a time on first use (``select_representatives`` reads only a few columns).

    ``self[rows, j]`` and ``self[np.ix_(rows, cols)]`` index it like the array; a column
    holds exactly the values of ``pairwise_hausdorff``'s (same squared distances, same
    reductions)."""

    def __init__(self, sets: FloatArray) -> None:
        self.sets = np.asarray(sets, dtype=np.float64)
        P, n, _ = self.sets.shape
        self._rows = self.sets.reshape(P * n, 2)  # rows (i, a)
        self._cols: dict[int, FloatArray] = {}

    def column(self, j: int) -> FloatArray:
        """(P,) distances of every set to set ``j``."""
        col = self._cols.get(j)
        if col is None:
            P, n, _ = self.sets.shape
            d2 = cdist(self._rows, self.sets[j], "sqeuclidean").reshape(P, n, n)  # [i, a, b]
            to_j = d2.min(axis=2).max(axis=1)  # farthest point of i from set j
            from_j = d2.min(axis=1).max(axis=1)  # farthest point of j from set i
            col = self._cols[j] = np.sqrt(np.maximum(to_j, from_j))
        return col

    def __getitem__(self, key: Any) -> FloatArray:
        rows, cols = key
        if isinstance(cols, np.ndarray) and cols.ndim == 2:  # np.ix_(rows, cols)
            r = np.asarray(rows).reshape(-1)
            return np.stack([self.column(int(j))[r] for j in cols.reshape(-1)], axis=1)
        if np.ndim(cols) == 0:
            return self.column(int(cols))[rows]
        return np.stack([self.column(int(j))[rows] for j in cols], axis=-1)


def select_representatives(
    dist: FloatArray | HausdorffColumns,
    costs: FloatArray,
    *,
    threshold: float,
    min_count: int,
    max_count: int,
    distinct: float,
) -> list[int]:
    """Indices of the kept paths, the most different first.

    dist: (P, P) pairwise distances [m] (or ``HausdorffColumns``); costs: (P,) path
    costs (the cheapest leads).
    """
    P = len(costs)
    if P == 0:
        return []
    order = np.argsort(costs, kind="stable")
    leaders: list[int] = []
    # Each path's distance to its nearest leader so far: one column per new leader.
    nearest = np.full(P, np.inf)
    for i in order.tolist():
        if not leaders or nearest[i] > threshold:
            leaders.append(i)
            np.minimum(nearest, _column(dist, i), out=nearest)
    chosen = _farthest_first(dist, leaders, [leaders[0]], max_count, 0.0)
    if len(chosen) < min_count:
        rest = [int(i) for i in order if int(i) not in chosen]
        chosen = _farthest_first(dist, rest, chosen, min_count, distinct)
    return chosen


def _column(dist: FloatArray | HausdorffColumns, j: int) -> FloatArray:
    """(P,) distances of every path to path ``j``."""
    if isinstance(dist, HausdorffColumns):
        return dist.column(j)
    return np.asarray(dist)[:, j]


def _farthest_first(
    dist: FloatArray | HausdorffColumns,
    pool: list[int],
    chosen: list[int],
    count: int,
    distinct: float,
) -> list[int]:
    """Grow ``chosen`` from ``pool`` (in priority order) by farthest-point selection up to
    ``count``, taking only members farther than ``distinct`` from everything chosen."""
    chosen = list(chosen)
    pool = [i for i in pool if i not in chosen]
    if len(chosen) >= count or not pool:
        return chosen
    # Each path's distance to the nearest chosen one, updated as paths are chosen.
    gap_all = _column(dist, chosen[0]).copy()
    for c in chosen[1:]:
        np.minimum(gap_all, _column(dist, c), out=gap_all)
    while len(chosen) < count and pool:
        gap = gap_all[pool]
        k = int(np.argmax(gap))  # first maximum: the cheaper on ties
        if gap[k] <= distinct:
            break
        chosen.append(pool.pop(k))
        np.minimum(gap_all, _column(dist, chosen[-1]), out=gap_all)
    return chosen
