"""Scenario data model: the validated, frozen form of a scenario YAML file.

A scenario is pure data (walls, props, people and their behaviours, social zones, the
robot's start and goal, a time limit); ``navcore.world.loader`` reads and validates the
YAML into these classes and the simulator turns them into geometry. All positions are in
the map frame [m]; headings in the YAML are in degrees and stored here in radians.

Example (a trimmed ``walking-talk``)::

    name: walking-talk
    description: Two people walk side by side while talking; one more walks alone.
    time_limit: 90                       # [s]
    robot: {start: [0.0, 0.0, 0.0], goal: [12.0, 0.0]}   # start: x, y [m], heading [deg]
    walls:
      - {from: [-3, -4], to: [17, -4], height: 3.0}      # glass: true for a glass wall
    props:
      - {id: bench, kind: bench, center: [4, -3.5], size: [0.5, 1.6, 0.45], yaw_deg: 0}
    groups:
      - {id: talkers, waypoints: [[15, 0], [-2, 0]], speed: 0.7, spacing: 1.2, react: slow}
    people:
      - {id: 1, activity: talking, group: talkers}
      - {id: 2, activity: talking, group: talkers}
      - {id: 3, activity: walking, position: [14, -2.5], waypoints: [[-2, -2.5]],
         speed: 1.0, at_end: loop, react: sidestep}
    zones:
      - {id: conversation, kind: conversation, between: [1, 2], width: 1.05}

Zones come in three shapes: ``polygon`` (fixed, map frame), ``attach: {person, polygon}``
(a polygon in the person's body frame, x forward, moving and turning with them) and
``between: [anchor, ...]`` with ``width`` (a band of that width along the polyline through
the anchors, each a person id or a fixed [x, y] point; ``extend`` lengthens both ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from navcore.types import FloatArray, Pose2D

ACTIVITIES = (
    "standing",
    "posing",
    "photographing",
    "phoning",
    "wiping",
    "queuing",
    "walking",
    "talking",
)
"""what a person is doing; drives their pose in the camera image"""

PROP_KINDS = (
    "ladder",
    "vending-machine",
    "tripod",
    "bucket",
    "bench",
    "table",
    "plant",
    "box",
    "pillar",
)
"""props are boxes with a kind; the kind decides how the camera draws them"""

REACTIONS = ("none", "slow", "sidestep")
"""how a person reacts when the robot is about to hit them"""

AT_END = ("stop", "loop")
"""what a walker does at the last waypoint: stay there, or walk back to the first one"""


@dataclass(frozen=True)
class WallSpec:
    """A vertical wall: the segment a -> b on the floor, extruded to ``height``."""

    a: tuple[float, float]
    b: tuple[float, float]
    height: float = 3.0
    """[m]"""
    glass: bool = False
    """a glass wall: seen by the LiDAR, drawn translucent by the camera"""

    @property
    def length(self) -> float:
        return math.hypot(self.b[0] - self.a[0], self.b[1] - self.a[1])


@dataclass(frozen=True)
class PropSpec:
    """A box-shaped prop: centre, size along its own axes, yaw of its front (+x local)."""

    id: str
    kind: str
    center: tuple[float, float]
    size: tuple[float, float, float]
    """(depth along the front direction, width, height) [m]"""
    yaw: float = 0.0
    """direction the prop's front faces [rad]"""
    elevation: float = 0.0
    """height of the box bottom above the floor [m]"""
    color: tuple[int, int, int] | None = None
    """RGB override for the camera"""

    def polygon(self) -> FloatArray:
        """(4, 2) counter-clockwise footprint corners in the map frame [m]."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hx, hy = self.size[0] / 2.0, self.size[1] / 2.0
        local = np.array([[hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])
        return np.stack(
            [
                self.center[0] + c * local[:, 0] - s * local[:, 1],
                self.center[1] + s * local[:, 0] + c * local[:, 1],
            ],
            axis=1,
        )


@dataclass(frozen=True)
class GroupSpec:
    """People walking side by side: the group centre follows the waypoints and the
    members keep ``spacing`` apart across the walking direction, in the order they are
    listed in ``people``, from the right of the walking direction to the left."""

    id: str
    waypoints: tuple[tuple[float, float], ...]
    """the first waypoint is where the group centre starts [m]"""
    speed: float
    """[m/s]"""
    spacing: float = 1.0
    """centre-to-centre distance between neighbours [m]"""
    at_end: str = "stop"
    react: str = "none"


@dataclass(frozen=True)
class PersonSpec:
    id: int
    activity: str
    position: tuple[float, float] | None = None
    """start position [m]; None for group members (the group places them)"""
    heading: float | None = None
    """body facing [rad]; walkers face where they walk, None = toward the first waypoint"""
    waypoints: tuple[tuple[float, float], ...] = ()
    speed: float = 0.0
    """walking speed [m/s]"""
    at_end: str = "stop"
    group: str | None = None
    react: str = "none"
    elevation: float = 0.0
    """height of the feet above the floor, e.g. up a ladder [m]"""
    height: float = 1.7
    """[m]"""
    radius: float = 0.2
    """[m]"""
    shirt: tuple[int, int, int] | None = None
    """RGB shirt colour; None picks one from the id"""
    jitter: float = 0.0
    """standard deviation of a random offset of the start position, per episode [m]"""


@dataclass(frozen=True)
class ZoneSpec:
    """A social zone: exactly one of ``polygon``, ``attach_person`` or ``anchors``."""

    id: str
    kind: str
    polygon: FloatArray | None = None
    """fixed zone: (K, 2) counter-clockwise, map frame [m]; or, with ``attach_person``,
    in that person's body frame (x forward, y left)"""
    attach_person: int | None = None
    anchors: tuple[int | tuple[float, float], ...] = ()
    """band zone: person ids and fixed points along its centre line"""
    width: float = 0.0
    """band width [m]"""
    extend: float = 0.0
    """band: extra length beyond the first and last anchor [m]"""


@dataclass(frozen=True)
class RobotSpec:
    start: Pose2D
    goal: tuple[float, float]


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    robot: RobotSpec
    walls: tuple[WallSpec, ...] = ()
    props: tuple[PropSpec, ...] = ()
    people: tuple[PersonSpec, ...] = ()
    groups: tuple[GroupSpec, ...] = ()
    zones: tuple[ZoneSpec, ...] = ()
    time_limit: float = 90.0
    """[s]"""
    bounds: tuple[float, float, float, float] | None = None
    """(x_min, x_max, y_min, y_max) [m]; None = around everything in the scenario"""
    source: str = "<memory>"
    """the file it was read from"""
    extra: dict[str, object] = field(default_factory=dict)
    """``notes`` and other free-form keys (not interpreted)"""

    def person(self, pid: int) -> PersonSpec:
        for p in self.people:
            if p.id == pid:
                return p
        raise KeyError(pid)

    def group(self, gid: str) -> GroupSpec:
        for g in self.groups:
            if g.id == gid:
                return g
        raise KeyError(gid)

    def members(self, gid: str) -> tuple[PersonSpec, ...]:
        return tuple(p for p in self.people if p.group == gid)
