"""Planning: anchors toward the goal -> optimal paths through them -> Hausdorff clusters ->
3 to 6 candidates, numbered left to right; plus retrieval of the candidate nearest an
earlier choice. Importing the package registers the built-in planners in ``PLANNERS``."""

from __future__ import annotations

from navcore.planning.base import PLANNERS, Planner
from navcore.planning.multipath import MultiPathOptions, MultiPathPlanner, MultiPathResult
from navcore.planning.retrieval import retrieve

__all__ = [
    "PLANNERS",
    "MultiPathOptions",
    "MultiPathPlanner",
    "MultiPathResult",
    "Planner",
    "retrieve",
]
