"""The planning stage's interface: a planner turns a costmap into candidate paths.

Every planner returns its candidates ordered LEFT TO RIGHT as seen from the start pose
(most to the robot's left first) with ``Candidate.index`` equal to the position, so the
visual prompt can number them left to right; it raises ``StartOccupied``,
``GoalOccupied``, ``GoalOutOfBounds`` or ``NoValidPath`` instead of returning nothing.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from navcore.registry import Registry
from navcore.types import Candidate, Costmap, Pose2D

FloatArray = npt.NDArray[np.floating[Any]]


class Planner(Protocol):
    def plan(self, costmap: Costmap, start: Pose2D, goal: FloatArray) -> tuple[Candidate, ...]:
        """Candidates from ``start`` to ``goal`` (2,) [m, map frame], left to right."""
        ...


PLANNERS: Registry[Planner] = Registry("planner")
