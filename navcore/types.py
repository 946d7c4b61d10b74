"""Frozen value types shared by every stage of the navigation loop.

Conventions used throughout navcore:

- The map frame is right-handed, x forward at the robot's start, y to the left, z up;
  angles are counter-clockwise from +x [rad].
- The robot frame has x forward, y left, z up, origin on the floor under the robot centre.
- Camera frames follow OpenCV: z forward (optical axis), x right, y down.
- ``T_a_b`` is a (4, 4) homogeneous transform that maps points expressed in frame ``b``
  into frame ``a``: ``p_a = T_a_b @ p_b``.
- Grids are indexed ``[row, col]`` with ``row`` along +y and ``col`` along +x; cell
  ``(r, c)`` covers ``[origin_x + c * res, origin_x + (c + 1) * res)`` in x.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from navcore.perception.camera import CameraModel

FloatArray = npt.NDArray[np.floating[Any]]
UInt8Array = npt.NDArray[np.uint8]

SelectionSource = Literal["model", "builtin", "operator", "fallback"]


def wrap_angle(theta: float) -> float:
    """Wrap an angle to [-pi, pi) [rad]."""
    return (theta + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position [m] and heading [rad] in some parent frame."""

    x: float
    y: float
    theta: float

    @property
    def xy(self) -> FloatArray:
        """(2,) float64 position [m]."""
        return np.array([self.x, self.y], dtype=np.float64)

    def matrix(self) -> FloatArray:
        """(3, 3) homogeneous transform parent <- this pose's frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return np.array([[c, -s, self.x], [s, c, self.y], [0.0, 0.0, 1.0]])

    def matrix4(self) -> FloatArray:
        """(4, 4) homogeneous transform parent <- this pose's frame (planar, z = 0)."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        T = np.eye(4)
        T[:2, :2] = [[c, -s], [s, c]]
        T[0, 3], T[1, 3] = self.x, self.y
        return T

    def transform_points(self, p_local: FloatArray) -> FloatArray:
        """Map (N, 2) points from this pose's frame into the parent frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        p = np.asarray(p_local, dtype=np.float64)
        return np.stack(
            [self.x + c * p[..., 0] - s * p[..., 1], self.y + s * p[..., 0] + c * p[..., 1]],
            axis=-1,
        )

    def inverse_transform_points(self, p_parent: FloatArray) -> FloatArray:
        """Map (N, 2) points from the parent frame into this pose's frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        d = np.asarray(p_parent, dtype=np.float64) - np.array([self.x, self.y])
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def compose(self, other: Pose2D) -> Pose2D:
        """This pose followed by ``other`` expressed in this pose's frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            wrap_angle(self.theta + other.theta),
        )

    def distance_to(self, xy: FloatArray) -> float:
        """Euclidean distance from this pose's position to a point [m]."""
        return float(math.hypot(float(xy[0]) - self.x, float(xy[1]) - self.y))


@dataclass(frozen=True)
class VelocityCommand:
    """A velocity command in the robot frame."""

    v: float = 0.0
    """forward speed [m/s]"""
    w: float = 0.0
    """yaw rate, counter-clockwise [rad/s]"""
    vy: float = 0.0
    """lateral speed, only honoured by holonomic robots [m/s]"""

    @staticmethod
    def stop() -> VelocityCommand:
        return VelocityCommand(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TruePerson:
    """Simulator ground truth for one person (never read by perception-based stages)."""

    id: int
    position: FloatArray
    """(2,) map frame [m]"""
    velocity: FloatArray
    """(2,) map frame [m/s]"""
    heading: float
    """body facing [rad]"""
    activity: str
    """standing, posing, photographing, phoning, wiping, queuing, walking, talking"""
    group: str | None = None
    elevation: float = 0.0
    """height of the person's feet above the floor, e.g. standing on a ladder [m]"""
    height: float = 1.7
    """body height [m]"""
    radius: float = 0.2
    """body radius [m]"""


@dataclass(frozen=True)
class SocialZone:
    """A social zone at one instant: a simple polygon in the map frame."""

    id: str
    kind: str
    """e.g. fall-zone, conversation, line-of-sight, queue"""
    polygon: FloatArray
    """(K, 2) vertices, counter-clockwise, map frame [m]"""


@dataclass(frozen=True)
class GroundTruth:
    """What the simulator knows and a real robot would not; for the oracle and metrics."""

    robot: Pose2D
    people: tuple[TruePerson, ...]
    zones: tuple[SocialZone, ...]


@dataclass(frozen=True)
class SensorFrame:
    """Everything one sensing step produces."""

    stamp: float
    """time [s]"""
    odom: Pose2D
    """odometry estimate of the robot pose, T_map_robot"""
    odom_velocity: tuple[float, float]
    """measured (v [m/s], w [rad/s])"""
    points: FloatArray
    """(N, 3) float32 LiDAR points in the LiDAR frame [m]"""
    T_robot_lidar: FloatArray
    """(4, 4) LiDAR mounting"""
    image: UInt8Array | None = None
    """(H, W, 3) uint8 RGB camera image; None on ticks without a camera frame"""
    depth: FloatArray | None = None
    """(H, W) float32 depth along the optical axis [m]; inf where nothing was hit"""
    camera: CameraModel | None = None
    """the camera that produced ``image`` (intrinsics and T_robot_camera)"""
    image_stamp: float | None = None
    """time the image was taken [s]"""
    truth: GroundTruth | None = None
    """simulator ground truth; None on real data"""


@dataclass(frozen=True)
class PersonDetection:
    """One person box in an image."""

    box: FloatArray
    """(4,) x0, y0, x1, y1 [px]"""
    score: float
    facing: float | None = None
    """body facing in the camera frame's ground plane, if the detector estimates it [rad]
    (0 = facing along the optical axis, away from the camera; positive = turned to the
    camera's left)"""
    facing_std: float | None = None
    """standard deviation of ``facing`` [rad]"""


@dataclass(frozen=True)
class HumanState:
    """A tracked person as perceived, in the map frame."""

    id: int
    position: FloatArray
    """(2,) map frame [m]"""
    velocity: FloatArray
    """(2,) map frame [m/s]; zero for pseudo-static people"""
    stamp: float
    """time of the latest observation [s]"""
    dynamic: bool
    """True when the track has history; False for a new (pseudo-static) track"""
    history: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    """(K, 2) past positions, oldest first, map frame [m] (includes the current one)"""
    history_stamps: FloatArray = field(default_factory=lambda: np.zeros((0,)))
    """(K,) stamps of ``history`` [s]"""
    z: float = 1.0
    """height of the registered 3D position above the floor [m]; about 1 m for a person
    standing on the floor, more for someone up a ladder"""
    position_std: float = 0.1
    """1-sigma position uncertainty [m]"""
    facing: float | None = None
    """body facing in the map frame [rad], when estimated"""
    facing_std: float | None = None
    """1-sigma of ``facing`` [rad]"""

    @property
    def speed(self) -> float:
        return float(np.hypot(self.velocity[0], self.velocity[1]))


@dataclass(frozen=True)
class Predictions:
    """Sampled future positions of the perceived people."""

    ids: tuple[int, ...]
    """person ids, one per row of ``samples``"""
    samples: FloatArray
    """(N, S, T, 2) float32 future positions, map frame [m]; step k is at (k + 1) * dt"""
    dt: float
    """step [s]"""
    current: FloatArray
    """(N, 2) positions at the prediction time [m]"""
    stamp: float = 0.0

    @property
    def horizon(self) -> float:
        return float(self.samples.shape[2] * self.dt) if self.samples.ndim == 4 else 0.0

    @staticmethod
    def empty(num_samples: int = 20, num_steps: int = 6, dt: float = 0.4) -> Predictions:
        return Predictions(
            ids=(),
            samples=np.zeros((0, num_samples, num_steps, 2), dtype=np.float32),
            dt=dt,
            current=np.zeros((0, 2)),
        )


LETHAL = 1.0
"""cost value of a cell the robot centre may not enter"""


@dataclass(frozen=True)
class Costmap:
    """A 2D cost grid in the map frame; the only thing the planner sees."""

    cost: FloatArray
    """(H, W) float32 in [0, 1]; ``LETHAL`` (1.0) where the robot centre cannot be"""
    origin: tuple[float, float]
    """map-frame (x, y) of the outer corner of cell (0, 0) [m]"""
    resolution: float
    """cell size [m]"""
    frame: str = "map"
    stamp: float = 0.0
    layers: Mapping[str, FloatArray] = field(default_factory=dict)
    """named (H, W) layers for display, e.g. obstacles, inflation, predictions, fused"""

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.cost.shape[0]), int(self.cost.shape[1]))

    @property
    def lethal(self) -> npt.NDArray[np.bool_]:
        return self.cost >= LETHAL

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m]."""
        h, w = self.shape
        ox, oy = self.origin
        return (ox, ox + w * self.resolution, oy, oy + h * self.resolution)

    def world_to_cell(self, xy: FloatArray) -> npt.NDArray[np.int64]:
        """(..., 2) map points -> (..., 2) integer (row, col); may be out of bounds."""
        p = np.asarray(xy, dtype=np.float64)
        col = np.floor((p[..., 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((p[..., 1] - self.origin[1]) / self.resolution).astype(np.int64)
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, rc: npt.ArrayLike) -> FloatArray:
        """(..., 2) (row, col) -> (..., 2) map coordinates of the cell centres [m]."""
        a = np.asarray(rc, dtype=np.float64)
        x = self.origin[0] + (a[..., 1] + 0.5) * self.resolution
        y = self.origin[1] + (a[..., 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def in_bounds(self, rc: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        a = np.asarray(rc)
        h, w = self.shape
        return (a[..., 0] >= 0) & (a[..., 0] < h) & (a[..., 1] >= 0) & (a[..., 1] < w)

    def cost_at(self, xy: FloatArray) -> FloatArray:
        """Cost at map points; out-of-bounds points count as lethal."""
        rc = self.world_to_cell(xy)
        inside = self.in_bounds(rc)
        out = np.full(rc.shape[:-1], LETHAL, dtype=np.float32)
        r = np.clip(rc[..., 0], 0, self.shape[0] - 1)
        c = np.clip(rc[..., 1], 0, self.shape[1] - 1)
        out[inside] = self.cost[r[inside], c[inside]]
        return out


@dataclass(frozen=True)
class Candidate:
    """One candidate path. Candidates are numbered left to right as seen from the robot."""

    index: int
    """0-based position in its candidate set; shown to people and models as index + 1"""
    points: FloatArray
    """(M, 2) waypoints from start to goal, map frame [m], evenly spaced"""
    length: float
    """path length [m]"""
    anchor: FloatArray | None = None
    """(2,) the anchor this path was planned through, if any"""
    cost: float = 0.0
    """accumulated planning cost"""

    @property
    def label(self) -> int:
        return self.index + 1


@dataclass(frozen=True)
class Selection:
    """A choice of candidate, by a selector or an operator."""

    index: int
    """0-based index into the candidate set the choice was made on"""
    path: FloatArray
    """(M, 2) the chosen candidate's points: the new reference path, map frame [m]"""
    source: SelectionSource
    selector: str
    """name of the selector (or 'operator')"""
    rationale: str = ""
    descriptions: tuple[str, ...] = ()
    """one description per candidate, when the selector gives them"""
    latency: float = 0.0
    """time from request to answer [s]"""
    stamp: float = 0.0
    """time of the request [s]"""
    raw: str = ""
    """the selector's raw answer text"""
    num_candidates: int = 0
    fallback_reason: str = ""
    """with source 'fallback': why the primary selector gave no answer"""
    plan_stamp: float | None = None
    """when the candidate set ``index`` refers to was planned [s], where it is known"""


@dataclass(frozen=True)
class SelectionRequest:
    """What a selector is given to choose from."""

    stamp: float
    candidates: tuple[Candidate, ...]
    robot: Pose2D
    goal: FloatArray
    """(2,) map frame [m]"""
    people: tuple[HumanState, ...] = ()
    image: UInt8Array | None = None
    """(H, W, 3) RGB image with the candidates drawn and numbered"""
    raw_image: UInt8Array | None = None
    """(H, W, 3) RGB image as taken"""
    depth: FloatArray | None = None
    uv: tuple[FloatArray, ...] = ()
    """per candidate, (K, 2) pixel coordinates of its visible part [px]"""
    camera: CameraModel | None = None
    recent: tuple[Selection, ...] = ()
    truth: GroundTruth | None = None
    """simulator ground truth, only for the oracle"""
    plan_stamp: float | None = None
    """when ``candidates`` were planned [s] (the answer's Selection carries it)"""
