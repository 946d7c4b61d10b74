"""Textbook A* on the planner's 8-connected grid graph (Hart, Nilsson, Raphael 1968).

The plain reference the multi-path planner is measured against: one ``heapq`` search per
query, with the same step costs and neighbour rules as ``grid_graph`` (lethal cells
impassable, no corner cutting). The heuristic is the octile distance times the cell
size, admissible and consistent because every step costs at least its length, so the
returned cost is optimal.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.errors import NoValidPath
from navcore.planning.grid_graph import NEIGHBOURS

FloatArray = npt.NDArray[np.floating[Any]]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.integer[Any]]

_SQRT2 = math.sqrt(2.0)


@dataclass
class GridSearch:
    """A costmap prepared for repeated textbook A* queries (plain Python lists)."""

    cost: list[float]
    """row-major costs, H * W"""
    free: list[bool]
    """row-major, True where not lethal"""
    shape: tuple[int, int]
    resolution: float
    """cell size [m]"""
    weight: float
    """cost weight of the step cost"""

    @staticmethod
    def from_arrays(
        cost: FloatArray, lethal: BoolArray, resolution: float, weight: float
    ) -> GridSearch:
        return GridSearch(
            cost=np.asarray(cost, dtype=np.float64).ravel().tolist(),
            free=(~np.asarray(lethal)).ravel().tolist(),
            shape=(int(cost.shape[0]), int(cost.shape[1])),
            resolution=float(resolution),
            weight=float(weight),
        )

    def search(self, start: tuple[int, int], goal: tuple[int, int]) -> tuple[float, IntArray]:
        """Optimal (cost [m], (L, 2) cells start..goal); raises NoValidPath."""
        H, W = self.shape
        cost, free, res, half_w = self.cost, self.free, self.resolution, 0.5 * self.weight
        s = start[0] * W + start[1]
        g = goal[0] * W + goal[1]
        if not (free[s] and free[g]):
            raise NoValidPath(f"A*: start {start} or goal {goal} is lethal")
        gr, gc = goal
        moves = [(int(dr), int(dc), res * (_SQRT2 if dr and dc else 1.0)) for dr, dc in NEIGHBOURS]

        def h(r: int, c: int) -> float:
            dr, dc = abs(r - gr), abs(c - gc)
            return res * (max(dr, dc) + (_SQRT2 - 1.0) * min(dr, dc))

        best = {s: 0.0}
        parent = {s: -1}
        closed: set[int] = set()
        heap = [(h(*start), 0.0, s)]
        while heap:
            _, d, u = heapq.heappop(heap)
            if u in closed:
                continue
            if u == g:
                break
            closed.add(u)
            r, c = divmod(u, W)
            cu = cost[u]
            for dr, dc, length in moves:
                rr, cc = r + dr, c + dc
                if rr < 0 or rr >= H or cc < 0 or cc >= W:
                    continue
                v = rr * W + cc
                if not free[v] or v in closed:
                    continue
                if dr and dc and not (free[r * W + cc] and free[rr * W + c]):
                    continue
                nd = d + length * (1.0 + half_w * (cu + cost[v]))
                if nd < best.get(v, math.inf):
                    best[v] = nd
                    parent[v] = u
                    heapq.heappush(heap, (nd + h(rr, cc), nd, v))
        else:
            raise NoValidPath(f"A*: no path from {start} to {goal}")
        cells = []
        v = g
        while v != -1:
            cells.append(divmod(v, W))
            v = parent[v]
        return best[g], np.array(cells[::-1], dtype=np.int64)
