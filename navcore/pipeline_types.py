"""The value one ``NavStack.tick()`` returns: every stage's output, for display and logs."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from navcore.types import (
    Candidate,
    Costmap,
    FloatArray,
    HumanState,
    Pose2D,
    Predictions,
    Selection,
    SelectionRequest,
    UInt8Array,
    VelocityCommand,
)

# NavStack.status values
IDLE = "idle"  # no goal
NAVIGATING = "navigating"
RECOVERING = "recovering"  # ControlOutput.recovery says which behaviour
GOAL_REACHED = "goal_reached"
NO_PATH = "no_path"  # the planner failed this tick; the robot holds still
PAUSED = "paused"
ESTOP = "estop"
MANUAL = "manual"


@dataclass(frozen=True)
class TickResult:
    stamp: float
    """sensor time of the frame [s]"""
    robot: Pose2D
    """odometry pose used this tick"""
    status: str
    goal: FloatArray | None
    """(2,) current goal in the map frame [m]"""
    command: VelocityCommand
    people: tuple[HumanState, ...] = ()
    predictions: Predictions | None = None
    costmap: Costmap | None = None
    costmap_changed: bool = False
    """True when ``costmap`` was rebuilt this tick"""
    candidates: tuple[Candidate, ...] = ()
    plan_stamp: float | None = None
    """when ``candidates`` were planned [s] (names the set in an override)"""
    replanned: bool = False
    """True when ``candidates`` were planned this tick"""
    reference: FloatArray | None = None
    """(M, 2) the reference path: the latest choice"""
    followed: Candidate | None = None
    """the current candidate closest to the reference, which the controller follows"""
    selection: Selection | None = None
    """the selection the reference came from"""
    new_selection: Selection | None = None
    """a selection that arrived (was applied) this tick"""
    request: SelectionRequest | None = None
    """a selection request sent this tick"""
    annotated_image: UInt8Array | None = None
    """the latest camera image with candidates drawn (from the last request)"""
    subgoal: FloatArray | None = None
    recovery: str | None = None
    error: str | None = None
    """why planning failed, when status is no_path"""
    timings: dict[str, float] = field(default_factory=dict)
    """per-stage wall time [ms]"""

    @property
    def followed_points(self) -> FloatArray:
        return self.followed.points if self.followed is not None else np.zeros((0, 2))
