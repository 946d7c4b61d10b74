"""Lloyd's k-means on one-dimensional data, exact and fast.

In 1-D the clusters of a k-means solution are contiguous runs of the sorted values, so one
Lloyd iteration is ``k - 1`` binary searches for the mid-points between centres plus
cumulative-sum look-ups: O(k log n) per iteration after one O(n log n) sort. Two
deterministic starts (quantiles, widest gaps) guard against Lloyd's local minima. Used to split the
LiDAR depths inside a person box into person / background / foreground (the paper's
KMeans with 3 clusters).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class KMeans1D:
    """A 1-D k-means result; clusters are sorted by centre (nearest depth first)."""

    centers: FloatArray
    """(k,) cluster means, increasing"""
    counts: IntArray
    """(k,) members per cluster"""
    bounds: FloatArray
    """(k - 1,) decision boundaries between consecutive clusters (mid-points)"""
    iterations: int

    def labels(self, x: FloatArray) -> IntArray:
        """(n,) cluster index of each value."""
        return np.searchsorted(self.bounds, np.asarray(x, dtype=np.float64), side="right")


def _lloyd(
    v: FloatArray, csum: FloatArray, csq: FloatArray, centers: FloatArray, max_iter: int, tol: float
) -> tuple[FloatArray, IntArray, float, int]:
    """Lloyd iterations on sorted ``v``; returns centres, run edges, SSE and iterations."""
    n = len(v)
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        bounds = (centers[:-1] + centers[1:]) / 2.0
        edges = np.concatenate([[0], np.searchsorted(v, bounds, side="left"), [n]])
        counts = np.diff(edges)
        sums = csum[edges[1:]] - csum[edges[:-1]]
        new = np.where(counts > 0, sums / np.maximum(counts, 1), centers)
        # Lloyd keeps 1-D centres ordered; an empty cluster keeps its old centre.
        new = np.maximum.accumulate(new)
        done = np.max(np.abs(new - centers)) <= tol
        centers = new
        if done:
            break
    bounds = (centers[:-1] + centers[1:]) / 2.0
    edges = np.concatenate([[0], np.searchsorted(v, bounds, side="left"), [n]])
    counts = np.diff(edges)
    sums = csum[edges[1:]] - csum[edges[:-1]]
    sq = csq[edges[1:]] - csq[edges[:-1]]
    sse = float(np.sum(sq - sums * sums / np.maximum(counts, 1)))
    return centers, edges, sse, it


def kmeans_1d(x: FloatArray, k: int = 3, *, max_iter: int = 50, tol: float = 1e-9) -> KMeans1D:
    """Cluster (n,) values into ``min(k, n)`` groups. Raises ValueError on empty input.

    Lloyd runs twice, from the (i + 0.5) / k quantiles and from the split at the k - 1
    widest gaps of the sorted values (the natural breaks between surfaces); the run with
    the lower within-cluster sum of squares wins. Deterministic.
    """
    v = np.sort(np.asarray(x, dtype=np.float64).reshape(-1))
    n = len(v)
    if n == 0:
        raise ValueError("kmeans_1d needs at least one value")
    if not np.all(np.isfinite(v)):
        raise ValueError("kmeans_1d got non-finite values")
    k = max(1, min(int(k), n))
    csum = np.concatenate([[0.0], np.cumsum(v)])
    csq = np.concatenate([[0.0], np.cumsum(v * v)])
    inits = [v[((np.arange(k) + 0.5) / k * n).astype(np.int64)]]
    if k > 1:
        cuts = np.sort(np.argsort(-np.diff(v), kind="stable")[: k - 1] + 1)
        edges = np.concatenate([[0], cuts, [n]])
        inits.append((csum[edges[1:]] - csum[edges[:-1]]) / np.diff(edges))
    best = min((_lloyd(v, csum, csq, c, max_iter, tol) for c in inits), key=lambda r: r[2])
    centers, edges, _, it = best
    return KMeans1D(
        centers=centers,
        counts=np.diff(edges).astype(np.int64),
        bounds=(centers[:-1] + centers[1:]) / 2.0,
        iterations=it,
    )


def merge_close(result: KMeans1D, min_gap: float) -> tuple[IntArray, FloatArray, IntArray]:
    """Merge consecutive clusters whose centres are closer than ``min_gap``.

    k-means with a fixed k splits one surface into two when only two surfaces are in the
    box; merging them back keeps a person from losing the vote to the wall behind.
    Returns (k,) the merged group of each original cluster, (m,) merged centres
    (count-weighted) and (m,) merged counts.
    """
    group = np.zeros(len(result.centers), dtype=np.int64)
    out_c: list[float] = []
    out_n: list[int] = []
    for i, (c, m) in enumerate(zip(result.centers, result.counts, strict=True)):
        if out_c and (m == 0 or c - out_c[-1] < min_gap):
            total = out_n[-1] + int(m)
            if total:
                out_c[-1] = (out_c[-1] * out_n[-1] + float(c) * int(m)) / total
            out_n[-1] = total
        else:
            out_c.append(float(c))
            out_n.append(int(m))
        group[i] = len(out_c) - 1
    return group, np.asarray(out_c), np.asarray(out_n, dtype=np.int64)
