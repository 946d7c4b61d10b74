"""Typed failures that callers handle instead of None or magic values (nav2 style)."""

from __future__ import annotations


class NavError(Exception):
    """Base class of every navigation failure."""


class ConfigError(NavError, ValueError):
    """A configuration or data file is invalid; the message names the file and field."""

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        where = ", ".join(p for p in (source, f"field '{field}'" if field else None) if p)
        super().__init__(f"{where}: {message}" if where else message)


class ScenarioError(ConfigError):
    """A scenario file is malformed."""


class PlanningError(NavError):
    """The planner could not produce candidates."""


class StartOccupied(PlanningError):
    """The robot's start cell is lethal and no free cell is near enough."""


class GoalOccupied(PlanningError):
    """The goal cell is lethal and no free cell is near enough."""


class GoalOutOfBounds(PlanningError):
    """The goal lies outside the costmap or the map."""


class NoValidPath(PlanningError):
    """No collision-free path joins start and goal."""


class StaleCandidates(NavError, LookupError):
    """A choice names a candidate set that is no longer kept (replanned too long ago)."""


class FailedToMakeProgress(NavError):
    """The robot has not moved toward its goal for too long, recovery included."""


class SelectorError(NavError):
    """A selector failed to produce a choice."""


class SelectorUnavailable(SelectorError):
    """The selector could not be reached or did not answer in time."""


class InvalidAnswer(SelectorError):
    """The selector answered, but the answer names no valid candidate."""

    def __init__(self, message: str, *, raw: str = ""):
        self.raw = raw
        super().__init__(message)


class MissingDependency(NavError, ImportError):
    """An optional package or file that an implementation needs is not available."""


class BackendError(NavError):
    """A sensor/actuator backend failed (e.g. a bag file cannot be read)."""
