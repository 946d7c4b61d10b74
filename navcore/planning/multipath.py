"""The multi-path candidate planner (Fang, Xiao, Hsu, Lee: anchors -> paths -> clusters).

1. Anchors: a Poisson-disk set in a rectangle from the robot toward the goal
   (``anchors.sample_anchors``).
2. Raw paths: for each anchor the optimal path start -> anchor plus the optimal path
   anchor -> goal over the costmap, and the plain optimal path start -> goal. With
   ``search="fields"`` (default) all of them come from two Dijkstra cost-to-go fields, one
   from the start and one from the goal (``grid_graph``); ``search="astar"`` runs the
   textbook A* twice per anchor instead (the slow reference; same costs).
   The search covers the paths no longer than ``max_detour`` times the longest straight
   route start -> anchor -> goal; an anchor whose optimal route costs more is dropped, and
   when the plain path costs more the whole grid is searched (exact either way).
3. Shortcut smoothing (``smoothing``) where the straight segment stays collision-free and
   no costlier, then resampling at ``resample_spacing``.
4. Hausdorff clustering of the first ``cluster_horizon`` metres (``clustering``), keeping
   ``min_candidates`` to ``max_candidates`` representatives.
5. Left-to-right order: by the lateral offset, in the start pose's frame, of each path's
   mean point over its first ``cluster_horizon`` metres.

Candidates start at the start pose's position. When that lies in a lethal cell, the first
segment is the escape to the nearest free cell (within ``start_radius``) and crosses
lethal cells by necessity. Candidates end at the goal, at the nearest free cell within
``goal_radius`` when the goal is lethal, and, when the goal lies outside the costmap
window, at the free edge cell nearest the point where the line start -> goal leaves it
(``endpoints``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.errors import NoValidPath
from navcore.geometry import polyline_length, resample_polyline
from navcore.planning.anchors import sample_anchors
from navcore.planning.astar import GridSearch
from navcore.planning.base import PLANNERS
from navcore.planning.clustering import (
    HausdorffColumns,
    path_prefixes,
    select_representatives,
)
from navcore.planning.endpoints import Endpoint, resolve_goal, resolve_start
from navcore.planning.grid_graph import cost_fields
from navcore.planning.smoothing import SegmentChecker, shortcut_paths
from navcore.types import Candidate, Costmap, Pose2D

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.integer[Any]]

_PREFIX_SPACING = 0.25  # [m] point spacing of the compared path prefixes


@dataclass(frozen=True)
class MultiPathOptions:
    """Parameters of the multi-path planner (defaults: the paper's settings where given)."""

    width: float = 4.5
    """anchor rectangle width across the start -> goal line [m]"""
    start_fraction: float = 0.15
    """anchor rectangle start, as a fraction of the start -> goal distance"""
    end_fraction: float = 1.0
    """anchor rectangle end, as a fraction of the start -> goal distance"""
    max_anchors: int = 40
    spacing: float = 0.8
    """minimum distance between anchors (Poisson-disk radius) [m]"""
    clearance: float = 0.3
    """minimum distance from an anchor to any lethal cell [m]"""
    seed: int = 0
    """seed of the anchors' fixed visiting order"""
    cost_weight: float = 3.0
    """step cost = length * (1 + cost_weight * cell cost)"""
    max_detour: float = 1.3
    """search paths up to this many times the longest straight start -> anchor -> goal
    route; anchors whose optimal route costs more are dropped"""
    cluster_horizon: float = 4.0
    """length of the compared (and ordered) first part of each path [m]"""
    cluster_threshold: float = 1.2
    """Hausdorff distance below which two paths share a cluster [m]"""
    min_candidates: int = 3
    max_candidates: int = 6
    distinct: float = 0.3
    """paths added to reach min_candidates must differ from the others by more [m]"""
    resample_spacing: float = 0.15
    """spacing of the returned candidate points [m]"""
    start_radius: float = 0.5
    """how far a lethal start may be moved to a free cell [m]"""
    goal_radius: float = 1.0
    """how far a lethal goal may be moved to a free cell [m]"""
    edge_radius: float = 2.0
    """for goals outside the costmap: search radius along the window edge [m]"""
    search: str = "fields"
    """fields (two Dijkstra fields) | astar (textbook A* per anchor; reference)"""

    def __post_init__(self) -> None:
        if self.width <= 0 or self.spacing <= 0 or self.resample_spacing <= 0:
            raise ValueError("width, spacing and resample_spacing must be positive")
        if not 0.0 <= self.start_fraction <= self.end_fraction:
            raise ValueError("need 0 <= start_fraction <= end_fraction")
        if not 1 <= self.min_candidates <= self.max_candidates:
            raise ValueError("need 1 <= min_candidates <= max_candidates")
        if self.max_anchors < 0 or self.clearance < 0 or self.cost_weight < 0:
            raise ValueError("max_anchors, clearance and cost_weight must be >= 0")
        if self.max_detour < 1.0:
            raise ValueError("max_detour must be >= 1")
        if self.cluster_horizon <= 0 or self.cluster_threshold < 0:
            raise ValueError("cluster_horizon must be > 0 and cluster_threshold >= 0")
        if self.search not in ("fields", "astar"):
            raise ValueError(f"search must be 'fields' or 'astar', not {self.search!r}")


@dataclass(frozen=True)
class RawPaths:
    """The optimal grid paths before smoothing; index 0 is the plain start -> goal path."""

    cells: tuple[IntArray, ...]
    """per path, (L, 2) (row, col) cells from the start cell to the goal cell"""
    costs: FloatArray
    """(P,) optimal grid cost of each path [m]"""
    anchor: IntArray
    """(P,) index into the anchor set, -1 for the plain path"""
    via: IntArray
    """(P,) position of the anchor cell in ``cells``, -1 for the plain path"""
    radius: float
    """search bound used [m]; inf when the whole grid was searched"""


@dataclass(frozen=True)
class MultiPathResult:
    """Everything one planning call produced (for tests, benchmarks and display)."""

    candidates: tuple[Candidate, ...]
    start: Endpoint
    goal: Endpoint
    anchors: FloatArray
    """(K, 2) all sampled anchors, map frame [m]"""
    raw: RawPaths
    paths: tuple[FloatArray, ...]
    """per raw path, its smoothed (V, 2) polyline [m]"""
    chosen: tuple[int, ...]
    """raw path index of each candidate, in candidate order"""


class MultiPathPlanner:
    """Anchors -> optimal paths through them -> smoothed -> clustered -> left to right."""

    def __init__(self, options: MultiPathOptions | None = None) -> None:
        self.options = options or MultiPathOptions()

    def plan(self, costmap: Costmap, start: Pose2D, goal: FloatArray) -> tuple[Candidate, ...]:
        return self.plan_detailed(costmap, start, goal).candidates

    def plan_detailed(self, costmap: Costmap, start: Pose2D, goal: FloatArray) -> MultiPathResult:
        o = self.options
        s_ep = resolve_start(costmap, start.xy, o.start_radius)
        g_ep = resolve_goal(
            costmap, start.xy, goal, radius=o.goal_radius, edge_radius=o.edge_radius
        )
        anchors = sample_anchors(
            costmap,
            start.xy,
            g_ep.point,
            width=o.width,
            start_fraction=o.start_fraction,
            end_fraction=o.end_fraction,
            max_anchors=o.max_anchors,
            spacing=o.spacing,
            clearance=o.clearance,
            seed=o.seed,
        )
        raw = self.raw_paths(costmap, s_ep.cell, g_ep.cell, anchors.cells)
        checker = SegmentChecker.from_costmap(costmap, o.cost_weight)
        world = _world_paths(costmap, raw.cells, s_ep, g_ep)
        # Keep the escape vertex of a moved start and each path's anchor.
        shift = 1 if s_ep.moved else 0
        fixed = [[shift] + ([shift + int(v)] if v >= 0 else []) for v in raw.via]
        paths = shortcut_paths(world, checker, fixed)
        costs = _polyline_costs(paths, checker)
        prefixes = path_prefixes(paths, o.cluster_horizon, _PREFIX_SPACING)
        chosen = select_representatives(
            HausdorffColumns(prefixes),
            costs,
            threshold=o.cluster_threshold,
            min_count=o.min_candidates,
            max_count=o.max_candidates,
            distinct=o.distinct,
        )
        lateral = start.inverse_transform_points(prefixes[chosen].mean(axis=1))[:, 1]
        order = sorted(range(len(chosen)), key=lambda i: (-lateral[i], costs[chosen[i]]))
        chosen = [chosen[i] for i in order]
        candidates = []
        for index, i in enumerate(chosen):
            pts = resample_polyline(paths[i], o.resample_spacing)
            a = int(raw.anchor[i])
            candidates.append(
                Candidate(
                    index=index,
                    points=pts,
                    length=polyline_length(pts),
                    anchor=anchors.points[a].copy() if a >= 0 else None,
                    cost=float(costs[i]),
                )
            )
        return MultiPathResult(
            candidates=tuple(candidates),
            start=s_ep,
            goal=g_ep,
            anchors=anchors.points,
            raw=raw,
            paths=tuple(paths),
            chosen=tuple(chosen),
        )

    def search_radius(
        self, costmap: Costmap, start: IntArray, goal: IntArray, anchors: IntArray
    ) -> float:
        """The search bound R [m]: max_detour x the longest straight route via an anchor."""
        s = np.asarray(start, dtype=np.float64)
        g = np.asarray(goal, dtype=np.float64)
        a = np.asarray(anchors, dtype=np.float64).reshape(-1, 2)
        via = np.hypot(*(a - s).T) + np.hypot(*(g - a).T)
        longest = max(float(np.hypot(*(g - s))), float(via.max(initial=0.0)))
        return self.options.max_detour * longest * costmap.resolution + 2 * costmap.resolution

    def raw_paths(
        self, costmap: Costmap, start: tuple[int, int], goal: tuple[int, int], anchors: IntArray
    ) -> RawPaths:
        """Optimal grid paths: plain start -> goal first, then start -> anchor -> goal for
        each anchor whose optimal route costs at most the search bound."""
        o = self.options
        s, g = np.array(start), np.array(goal)
        radius = self.search_radius(costmap, s, g, anchors)
        if o.search == "astar":
            return self._raw_paths_astar(costmap, start, goal, anchors, radius)
        fields = cost_fields(
            costmap.cost,
            costmap.lethal,
            s,
            g,
            resolution=costmap.resolution,
            weight=o.cost_weight,
            radius=radius,
        )
        plain = float(fields.cost(g[None, :])[0, 0])
        if not plain <= radius:  # not certified (or not reached): search the whole grid
            radius = math.inf
            fields = cost_fields(
                costmap.cost,
                costmap.lethal,
                s,
                g,
                resolution=costmap.resolution,
                weight=o.cost_weight,
            )
            plain = float(fields.cost(g[None, :])[0, 0])
            if not math.isfinite(plain):
                raise NoValidPath(f"no collision-free path from cell {start} to cell {goal}")
        via = fields.cost(anchors).sum(axis=0) if len(anchors) else np.zeros(0)
        keep = np.flatnonzero(via <= radius)
        targets = np.vstack([g[None, :], anchors[keep]])
        to_start = fields.trace(0, targets)
        to_goal = fields.trace(1, anchors[keep])
        flat = [to_start[0][::-1]]
        flat += [
            np.concatenate([a[::-1], b[1:]]) for a, b in zip(to_start[1:], to_goal, strict=True)
        ]
        sizes = np.cumsum([len(f) for f in flat])[:-1]
        cells = np.split(fields.window.to_global(np.concatenate(flat)), sizes)
        return RawPaths(
            cells=tuple(cells),
            costs=np.concatenate([[plain], via[keep]]),
            anchor=np.concatenate([[-1], keep]).astype(np.int64),
            via=np.array([-1] + [len(a) - 1 for a in to_start[1:]], dtype=np.int64),
            radius=radius,
        )

    def _raw_paths_astar(
        self,
        costmap: Costmap,
        start: tuple[int, int],
        goal: tuple[int, int],
        anchors: IntArray,
        radius: float,
    ) -> RawPaths:
        grid = GridSearch.from_arrays(
            costmap.cost, costmap.lethal, costmap.resolution, self.options.cost_weight
        )
        plain, plain_cells = grid.search(start, goal)
        if plain > radius:
            radius = math.inf
        cells, costs, owner, via = [plain_cells], [plain], [-1], [-1]
        for k, a in enumerate(np.asarray(anchors).reshape(-1, 2)):
            a_rc = (int(a[0]), int(a[1]))
            try:
                c1, p1 = grid.search(start, a_rc)
                c2, p2 = grid.search(a_rc, goal)
            except NoValidPath:
                continue
            if c1 + c2 <= radius:
                cells.append(np.vstack([p1, p2[1:]]))
                costs.append(c1 + c2)
                owner.append(k)
                via.append(len(p1) - 1)
        return RawPaths(
            tuple(cells), np.array(costs), np.array(owner, np.int64), np.array(via), radius
        )


def _world_paths(
    costmap: Costmap, cells: tuple[IntArray, ...], start: Endpoint, goal: Endpoint
) -> list[FloatArray]:
    """Cell paths -> map-frame polylines through the cell centres, from the start point
    (with the escape segment when the start was moved) to the goal point."""
    sizes = np.array([len(c) for c in cells])
    centres = costmap.cell_to_world(np.concatenate(cells))
    out = []
    for pts in np.split(centres, np.cumsum(sizes)[:-1]):
        if len(pts) == 1:
            pts = np.vstack([pts, pts])
        pts[-1] = goal.point
        if start.moved:  # escape segment from the occupied start, kept as it is
            pts = np.vstack([start.point, pts])
        else:
            pts[0] = start.point
        out.append(pts)
    return out


def _polyline_costs(paths: list[FloatArray], checker: SegmentChecker) -> FloatArray:
    """(P,) sampled cost of each polyline [m]."""
    p = np.concatenate([q[:-1] for q in paths])
    q = np.concatenate([q[1:] for q in paths])
    n = np.array([len(q) - 1 for q in paths])
    _, c = checker.check(p, q)
    out = np.zeros(len(paths))
    np.add.at(out, np.repeat(np.arange(len(paths)), n), c)
    return out


@PLANNERS.register("multipath", options=MultiPathOptions)
def _build_multipath(options: MultiPathOptions) -> MultiPathPlanner:
    return MultiPathPlanner(options)
