"""The 8-connected grid graph of a costmap and the planner's two cost-to-go fields.

Step cost between 8-neighbour cells ``u``, ``v`` [m]::

    |uv| * (1 + weight * (c_u + c_v) / 2)

with ``c`` the costmap cost in [0, 1). Lethal cells have no edges, and a diagonal step is
allowed only when both cells it cuts past are free (no corner cutting), so the polyline
through the cell centres of any path never touches a lethal cell. The cost is symmetric,
so one undirected graph serves both fields: Dijkstra's algorithm (Dijkstra 1959, here
``scipy.sparse.csgraph.dijkstra``) from the start and from the goal. Every anchor's
optimal path start -> anchor -> goal then follows from the two predecessor trees, with no
search per anchor.

Restriction to an ellipse (exact). Every step costs at least its length, so a path of
cost <= R has length <= R and all its cell centres ``p`` satisfy
``|p - start| + |p - goal| <= R``. Searching only the cells inside that ellipse (and only
up to cost R) therefore returns the true optimum for every node whose restricted cost is
<= R; larger restricted costs are not certified and the caller drops them. The planner
picks R from the anchors' straight routes (see ``MultiPathOptions.max_detour``) and
falls back to the whole grid when the plain start -> goal path is not certified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.integer[Any]]
BoolArray = npt.NDArray[np.bool_]

# The four "forward" neighbour offsets (row, col); with their opposites they make the
# 8-neighbourhood. The undirected graph stores each edge once.
FORWARD = np.array([(0, 1), (1, -1), (1, 0), (1, 1)], dtype=np.int64)
NEIGHBOURS = np.array(
    [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)], dtype=np.int64
)
_UNREACHED = -9999  # scipy's predecessor value for the source and unreached nodes


def step_cost(c_u: float, c_v: float, length: float, weight: float) -> float:
    """Cost of one step of ``length`` [m] between cells of costs ``c_u``, ``c_v`` [m]."""
    return length * (1.0 + weight * 0.5 * (c_u + c_v))


@dataclass(frozen=True)
class Window:
    """A rectangle of costmap cells: rows ``r0 .. r0 + h - 1``, cols ``c0 .. c0 + w - 1``."""

    r0: int
    c0: int
    h: int
    w: int

    def to_local(self, rc: IntArray) -> IntArray:
        """(..., 2) costmap (row, col) -> (...,) flat index inside the window."""
        a = np.asarray(rc, dtype=np.int64)
        return (a[..., 0] - self.r0) * self.w + (a[..., 1] - self.c0)

    def to_global(self, flat: IntArray) -> IntArray:
        """(...,) flat window index -> (..., 2) costmap (row, col)."""
        f = np.asarray(flat, dtype=np.int64)
        return np.stack([f // self.w + self.r0, f % self.w + self.c0], axis=-1)

    def contains(self, rc: IntArray) -> BoolArray:
        a = np.asarray(rc)
        return (
            (a[..., 0] >= self.r0)
            & (a[..., 0] < self.r0 + self.h)
            & (a[..., 1] >= self.c0)
            & (a[..., 1] < self.c0 + self.w)
        )


def ellipse_window(
    shape: tuple[int, int], start: IntArray, goal: IntArray, radius_cells: float
) -> tuple[Window, BoolArray]:
    """The bounding window and (h, w) mask of cells whose centres lie in the ellipse
    ``|p - start| + |p - goal| <= radius_cells`` (cell units; inf = the whole grid)."""
    H, W = shape
    if not math.isfinite(radius_cells):
        return Window(0, 0, H, W), np.ones((H, W), dtype=bool)
    s = np.asarray(start, dtype=np.float64)
    g = np.asarray(goal, dtype=np.float64)
    centre = (s + g) / 2.0
    # Axis-aligned half extents of the ellipse: sqrt(a^2 u_i^2 + b^2 (1 - u_i^2)).
    a = radius_cells / 2.0
    focal = float(np.hypot(*(g - s))) / 2.0
    b2 = max(a * a - focal * focal, 0.0)
    u = (g - s) / focal / 2.0 if focal > 0 else np.array([1.0, 0.0])
    half = np.sqrt(a * a * u * u + b2 * (1.0 - u * u)) + 1.0
    r0 = max(math.floor(centre[0] - half[0]), 0)
    r1 = min(math.ceil(centre[0] + half[0]) + 1, H)
    c0 = max(math.floor(centre[1] - half[1]), 0)
    c1 = min(math.ceil(centre[1] + half[1]) + 1, W)
    rr = np.arange(r0, r1, dtype=np.float64)[:, None]
    cc = np.arange(c0, c1, dtype=np.float64)[None, :]
    d = np.hypot(rr - s[0], cc - s[1]) + np.hypot(rr - g[0], cc - g[1])
    return Window(r0, c0, r1 - r0, c1 - c0), d <= radius_cells + 1e-9


def build_graph(
    cost: FloatArray, lethal: BoolArray, allowed: BoolArray, resolution: float, weight: float
) -> sp.csr_matrix:
    """Undirected 8-connected graph over an (h, w) window, each edge stored once.

    cost: (h, w) costs in [0, 1]; lethal: (h, w) cells without edges; allowed: (h, w)
    cells the search may use (lethal ones excluded anyway). Node ``r * w + c``.
    """
    h, w = cost.shape
    ok = allowed & ~lethal
    ok_pad = np.pad(ok, 1)
    lethal_pad = np.pad(lethal, 1, constant_values=True)
    valid = np.empty((h, w, 4), dtype=bool)
    for d, (dr, dc) in enumerate(FORWARD):
        v = valid[..., d]
        np.logical_and(ok, ok_pad[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w], out=v)
        if dr and dc:  # no corner cutting past a lethal cell
            v &= ~lethal_pad[1 + dr : 1 + dr + h, 1 : 1 + w]
            v &= ~lethal_pad[1 : 1 + h, 1 + dc : 1 + dc + w]
    pos = np.flatnonzero(valid)
    src, k = pos >> 2, pos & 3
    dst = src + (FORWARD[:, 0] * w + FORWARD[:, 1])[k]
    half = (0.5 * weight) * cost.astype(np.float64).ravel()
    length = resolution * np.hypot(FORWARD[:, 0], FORWARD[:, 1]).astype(np.float64)
    data = (1.0 + half[src] + half[dst]) * length[k]
    # Edges per node: the 4 flags of a cell are 4 bytes; their sum lands in the top byte.
    per_node = (valid.view(np.uint32)[..., 0] * np.uint32(0x01010101)) >> np.uint32(24)
    indptr = np.zeros(h * w + 1, dtype=np.int32)
    np.cumsum(per_node.ravel(), out=indptr[1:])
    return sp.csr_matrix((data, dst.astype(np.int32), indptr), shape=(h * w, h * w))


@dataclass(frozen=True)
class CostFields:
    """Cost-to-go from the start (row 0) and from the goal (row 1) over a window."""

    window: Window
    dist: FloatArray
    """(2, h * w) float64 optimal cost from the start / goal [m]; inf where not searched"""
    pred: IntArray
    """(2, h * w) int32 predecessor toward the start / goal; negative at the root"""
    radius: float
    """the search bound R [m]; inf for the whole grid"""

    def cost(self, rc: IntArray) -> FloatArray:
        """(2, K) costs from start and goal at (K, 2) costmap cells; inf outside."""
        a = np.asarray(rc, dtype=np.int64).reshape(-1, 2)
        out = np.full((2, len(a)), np.inf)
        inside = self.window.contains(a)
        out[:, inside] = self.dist[:, self.window.to_local(a[inside])]
        return out

    def trace(self, which: int, rc: IntArray) -> list[IntArray]:
        """Chains of window-flat node indices from each of (K, 2) reached costmap cells
        back to the root of field ``which`` (0: start, 1: goal), target first."""
        targets = self.window.to_local(np.asarray(rc, dtype=np.int64).reshape(-1, 2))
        n = self.dist.shape[1]
        parent = np.append(self.pred[which].astype(np.int64), n)
        parent[parent < 0] = n  # roots and unreached nodes point at the sink n
        cur = targets.copy()
        rows = [cur]
        # Follow all chains at once: one gather per step instead of one loop per path.
        while True:
            for _ in range(32):
                cur = parent[cur]
                rows.append(cur)
            if np.all(cur == n):
                break
        chains = np.stack(rows, axis=1)  # (K, steps)
        lengths = np.argmax(chains == n, axis=1).tolist()
        return [chains[j, : lengths[j]] for j in range(len(targets))]


def cost_fields(
    cost: FloatArray,
    lethal: BoolArray,
    start: IntArray,
    goal: IntArray,
    *,
    resolution: float,
    weight: float,
    radius: float = math.inf,
) -> CostFields:
    """Dijkstra from the start and the goal cell, restricted to the ellipse of paths no
    longer than ``radius`` [m] (see the module docstring); inf searches the whole grid.

    cost: (H, W) costmap costs; lethal: (H, W) impassable cells; start, goal: (2,)
    (row, col) free cells.
    """
    window, allowed = ellipse_window(cost.shape, start, goal, radius / resolution)
    sl = (slice(window.r0, window.r0 + window.h), slice(window.c0, window.c0 + window.w))
    graph = build_graph(cost[sl], lethal[sl], allowed, resolution, weight)
    roots = window.to_local(np.stack([np.asarray(start), np.asarray(goal)]))
    dist, pred = dijkstra(
        graph, directed=False, indices=roots, return_predecessors=True, limit=radius
    )
    return CostFields(window=window, dist=dist, pred=pred, radius=radius)
