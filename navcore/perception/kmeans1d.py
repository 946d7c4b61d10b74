"""Lloyd's k-means on one-dimensional data, exact and fast.

In 1-D the clusters of a k-means solution are contiguous runs of the sorted values, so one
Lloyd iteration is ``k - 1`` binary searches for the mid-points between centres plus
cumulative-sum look-ups: O(k log n) per iteration after one O(n log n) sort. Two
deterministic starts (quantiles, widest gaps) guard against Lloyd's local minima. Used to split the
LiDAR depths inside a person box into person / background / foreground (the paper's
KMeans with 3 clusters).
"""

from __future__ import annotations

import itertools
import math
from bisect import bisect_left
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.int64]

_FEW = 3
"""``kmeans_1d_many`` sets up this many arrays or fewer one by one (the padded set-up's
array calls cost more than it saves for a few boxes)"""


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
    v: list[float], csum: list[float], csq: list[float], centers: list[float], max_iter: int
) -> tuple[list[float], list[int], float, int]:
    """Lloyd iterations on sorted ``v`` until the assignment stops changing.

    Returns centres, run edges (k + 1), the within-cluster sum of squares and the number
    of iterations. Scalar Python on the k centres and Python lists (``bisect`` is
    ``searchsorted(side="left")``, the float arithmetic the same IEEE operations): for
    k = 3 this beats array calls several times over.
    """
    n, k = len(v), len(centers)
    edges: list[int] = []
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        new_edges = [0]
        for i in range(k - 1):
            new_edges.append(bisect_left(v, (centers[i] + centers[i + 1]) / 2.0))
        new_edges.append(n)
        if new_edges == edges:
            break
        edges = new_edges
        new = []
        for i in range(k):
            a, b = edges[i], edges[i + 1]
            new.append((csum[b] - csum[a]) / (b - a) if b > a else centers[i])
        for i in range(1, k):  # Lloyd keeps 1-D centres ordered; guard against rounding
            new[i] = max(new[i], new[i - 1])
        centers = new
    sse = 0.0
    for i in range(k):
        a, b = edges[i], edges[i + 1]
        if b > a:
            s1 = csum[b] - csum[a]
            sse += (csq[b] - csq[a]) - s1 * s1 / (b - a)
    return centers, edges, sse, it


def _lloyd3(
    v: list[float], csum: list[float], csq: list[float], centers: list[float], max_iter: int
) -> tuple[list[float], list[int], float, int]:
    """``_lloyd`` for k = 3 (the registration's), unrolled on local floats: the same
    operations in the same order, about three times faster."""
    n = len(v)
    c0, c1, c2 = centers
    e1 = e2 = -1
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        n1 = bisect_left(v, (c0 + c1) / 2.0)
        n2 = bisect_left(v, (c1 + c2) / 2.0)
        if n1 == e1 and n2 == e2:
            break
        e1, e2 = n1, n2
        if e1 > 0:
            c0 = (csum[e1] - csum[0]) / e1
        if e2 > e1:
            c1 = (csum[e2] - csum[e1]) / (e2 - e1)
        if n > e2:
            c2 = (csum[n] - csum[e2]) / (n - e2)
        if c0 > c1:  # max(c1, c0), as _lloyd's ordering guard
            c1 = c0
        if c1 > c2:
            c2 = c1
    edges = [0, e1, e2, n]
    sse = 0.0
    for a, b in ((0, e1), (e1, e2), (e2, n)):
        if b > a:
            s1 = csum[b] - csum[a]
            sse += (csq[b] - csq[a]) - s1 * s1 / (b - a)
    return [c0, c1, c2], edges, sse, it


def _runs(
    v: list[float], csum: list[float], csq: list[float], inits: list[list[float]], max_iter: int
) -> KMeans1D:
    """Lloyd from each start; the lowest within-cluster sum of squares wins (the first on
    ties)."""
    lloyd = _lloyd3 if len(inits[0]) == 3 and max_iter >= 1 else _lloyd
    return _result(min((lloyd(v, csum, csq, c, max_iter) for c in inits), key=lambda r: r[2]))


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
    if not (math.isfinite(v[0]) and math.isfinite(v[-1])):  # sorted: NaN goes last
        raise ValueError("kmeans_1d got non-finite values")
    k = max(1, min(int(k), n))
    vl = v.tolist()
    # The running sums np.cumsum gives (sequential), as Python floats.
    csum = [0.0, *np.cumsum(v).tolist()]
    csq = [0.0, *np.cumsum(v * v).tolist()]
    inits = [[vl[int((i + 0.5) / k * n)] for i in range(k)]]
    if k > 1:
        cuts = np.sort(np.argsort(-np.diff(v), kind="stable")[: k - 1] + 1).tolist()
        edges = [0, *cuts, n]
        inits.append([(csum[b] - csum[a]) / (b - a) for a, b in itertools.pairwise(edges)])
    return _runs(vl, csum, csq, inits, max_iter)


def _result(best: tuple[list[float], list[int], float, int]) -> KMeans1D:
    c, e = best[0], best[1]
    # On Python floats and ints: the same values as the array expressions
    # np.diff(edges) and (centers[:-1] + centers[1:]) / 2.0, in fewer array calls.
    return KMeans1D(
        centers=np.array(c, dtype=np.float64),
        counts=np.array([b - a for a, b in itertools.pairwise(e)], dtype=np.int64),
        bounds=np.array([(a + b) / 2.0 for a, b in itertools.pairwise(c)], dtype=np.float64),
        iterations=best[3],
    )


def kmeans_1d_many(xs: Sequence[FloatArray], k: int = 3, *, max_iter: int = 100) -> list[KMeans1D]:
    """``[kmeans_1d(x, k, max_iter=max_iter) for x in xs]``, the same results to the bit,
    with the set-up (sort, running sums, widest gaps) done for all the arrays at once in
    one padded (B, n_max) array: the depths of all the person boxes of a frame. Arrays with
    fewer than ``k`` values (or k < 2), and up to ``_FEW`` arrays, go through ``kmeans_1d``.
    """
    k = int(k)
    vals = [np.asarray(x, dtype=np.float64).reshape(-1) for x in xs]
    if len(vals) <= _FEW:
        return [kmeans_1d(v, k, max_iter=max_iter) for v in vals]
    out: list[KMeans1D | None] = [None] * len(vals)
    batch = [i for i, v in enumerate(vals) if len(v) >= k] if k >= 2 else []
    if len(batch) < len(vals):
        for i in sorted(set(range(len(vals))) - set(batch)):
            out[i] = kmeans_1d(vals[i], k, max_iter=max_iter)
    if batch:
        n = np.array([len(vals[i]) for i in batch], dtype=np.int64)
        nb, width = len(batch), int(n.max())
        pad = np.arange(width)[None, :] >= n[:, None]
        flat = np.concatenate([vals[i] for i in batch])
        if not np.isfinite(flat).all():
            raise ValueError("kmeans_1d got non-finite values")
        v = np.full((nb, width), np.inf)
        v[~pad] = flat
        v.sort(axis=1)  # each row as np.sort of its values, the padding (+inf) last
        v0 = np.where(pad, 0.0, v)
        # Row-wise running sums: the same sequential additions as the 1-D np.cumsum.
        csum = np.cumsum(v0, axis=1)
        csq = np.cumsum(v0 * v0, axis=1)
        # The k - 1 widest gaps, ties to the first (as a stable argsort of -gap).
        with np.errstate(invalid="ignore"):
            gap = np.diff(v, axis=1)
        gap[pad[:, 1:]] = -np.inf
        rows = np.arange(nb)
        cuts = np.empty((nb, k - 1), dtype=np.int64)
        for j in range(k - 1):
            cuts[:, j] = gap.argmax(axis=1)
            gap[rows, cuts[:, j]] = -np.inf
        cuts.sort(axis=1)
        cuts += 1
        for j, i in enumerate(batch):
            m = int(n[j])
            vl = v[j, :m].tolist()
            cs = [0.0, *csum[j, :m].tolist()]
            cq = [0.0, *csq[j, :m].tolist()]
            edges = [0, *cuts[j].tolist(), m]
            inits = [
                [vl[int((q + 0.5) / k * m)] for q in range(k)],
                [(cs[b] - cs[a]) / (b - a) for a, b in itertools.pairwise(edges)],
            ]
            out[i] = _runs(vl, cs, cq, inits, max_iter)
    return [r for r in out if r is not None]


def merge_close(result: KMeans1D, min_gap: float) -> tuple[IntArray, FloatArray, IntArray]:
    """Merge consecutive clusters whose centres are closer than ``min_gap``.

    k-means with a fixed k splits one surface into two when only two surfaces are in the
    box; merging them back keeps a person from losing the vote to the wall behind.
    Returns (k,) the merged group of each original cluster, (m,) merged centres
    (count-weighted) and (m,) merged counts.
    """
    group, out_c, out_n = merge_close_lists(result, min_gap)
    return (
        np.asarray(group, dtype=np.int64),
        np.asarray(out_c),
        np.asarray(out_n, dtype=np.int64),
    )


def merge_close_lists(result: KMeans1D, min_gap: float) -> tuple[list[int], list[float], list[int]]:
    """``merge_close`` as Python lists (the same values), for callers that go on with
    scalar code."""
    group: list[int] = []
    out_c: list[float] = []
    out_n: list[int] = []
    # Python floats and ints (the same values as the array elements, faster to loop on).
    centers, counts = np.asarray(result.centers).tolist(), np.asarray(result.counts).tolist()
    for c, m in zip(centers, counts, strict=True):
        if out_c and (m == 0 or c - out_c[-1] < min_gap):
            total = out_n[-1] + int(m)
            if total:
                out_c[-1] = (out_c[-1] * out_n[-1] + float(c) * int(m)) / total
            out_n[-1] = total
        else:
            out_c.append(float(c))
            out_n.append(int(m))
        group.append(len(out_c) - 1)
    return group, out_c, out_n
