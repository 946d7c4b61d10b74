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
    v: FloatArray, csum: FloatArray, csq: FloatArray, centers: list[float], max_iter: int
) -> tuple[list[float], list[int], float, int]:
    """Lloyd iterations on sorted ``v`` until the assignment stops changing.

    Returns centres, run edges (k + 1), the within-cluster sum of squares and the number
    of iterations. Scalar Python on the k centres: for k = 3 this beats array calls.
    """
    n, k = len(v), len(centers)
    edges: list[int] = []
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        bounds = [(centers[i] + centers[i + 1]) / 2.0 for i in range(k - 1)]
        new_edges = [0, *v.searchsorted(bounds, side="left").tolist(), n]
        if new_edges == edges:
            break
        edges = new_edges
        new = []
        for i in range(k):
            a, b = edges[i], edges[i + 1]
            new.append(float(csum[b] - csum[a]) / (b - a) if b > a else centers[i])
        for i in range(1, k):  # Lloyd keeps 1-D centres ordered; guard against rounding
            new[i] = max(new[i], new[i - 1])
        centers = new
    sse = 0.0
    for i in range(k):
        a, b = edges[i], edges[i + 1]
        if b > a:
            s1 = float(csum[b] - csum[a])
            sse += float(csq[b] - csq[a]) - s1 * s1 / (b - a)
    return centers, edges, sse, it


def kmeans_1d(x: FloatArray, k: int = 3, *, max_iter: int = 100) -> KMeans1D:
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
    inits = [v[((np.arange(k) + 0.5) / k * n).astype(np.int64)].tolist()]
    if k > 1:
        cuts = np.sort(np.argsort(-np.diff(v), kind="stable")[: k - 1] + 1)
        edges = np.concatenate([[0], cuts, [n]])
        inits.append(((csum[edges[1:]] - csum[edges[:-1]]) / np.diff(edges)).tolist())
    best = min((_lloyd(v, csum, csq, c, max_iter) for c in inits), key=lambda r: r[2])
    centers = np.asarray(best[0])
    return KMeans1D(
        centers=centers,
        counts=np.diff(best[1]).astype(np.int64),
        bounds=(centers[:-1] + centers[1:]) / 2.0,
        iterations=best[3],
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
