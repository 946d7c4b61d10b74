"""The scenario simulator, with a Gymnasium-style interface.

``reset(*, seed=None, options=None) -> (frame, info)`` and ``step(command) -> (frame,
reward, terminated, truncated, info)``. One step (``dt``, 0.1 s by default) moves the
robot under its limits (a move into a wall, a prop or deeper into a person is refused and
counted as a contact), then the people (who see the robot's new pose), then senses: a
LiDAR scan every step, a camera frame at ``camera_rate``, odometry, and the ground truth.
All randomness (sensor noise, odometry noise, start jitter of people) comes from one
``np.random.Generator`` seeded at reset, so one seed gives one episode.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.errors import ConfigError
from navcore.metrics.episode import EpisodeHeader, EpisodeSample
from navcore.perception.camera import PinholeCamera
from navcore.registry import make_options
from navcore.types import FloatArray, GroundTruth, Pose2D, SensorFrame, VelocityCommand
from navcore.world.lidar import Columns, Lidar, LidarOptions
from navcore.world.loader import load_scenario
from navcore.world.people import BehaviourOptions, People
from navcore.world.render import CameraOptions, Renderer
from navcore.world.robot import Odometry, OdometryOptions, RobotBase, RobotOptions
from navcore.world.scene import ContactKey, Scene, footprint_point_distance
from navcore.world.schema import Scenario
from navcore.world.zones import zones_at

CONTACT = 0.002  # [m] closer than this counts as touching (the robot stops against things)

_NESTED = {
    "lidar": LidarOptions,
    "camera": CameraOptions,
    "robot": RobotOptions,
    "odometry": OdometryOptions,
    "people": BehaviourOptions,
}


@dataclass(frozen=True)
class SimConfig:
    dt: float = 0.1
    """simulation step [s]"""
    camera_rate: float = 5.0
    """camera frames per second [Hz]; 0 = no camera"""
    goal_tolerance: float = 0.5
    """the goal is reached within this distance of the robot centre [m]"""
    time_limit: float = 0.0
    """episode length [s]; 0 = the scenario's (90 s)"""
    lidar: LidarOptions = field(default_factory=LidarOptions)
    camera: CameraOptions = field(default_factory=CameraOptions)
    robot: RobotOptions = field(default_factory=RobotOptions)
    odometry: OdometryOptions = field(default_factory=OdometryOptions)
    people: BehaviourOptions = field(default_factory=BehaviourOptions)

    @staticmethod
    def from_mapping(params: Mapping[str, Any], *, where: str = "sim") -> SimConfig:
        """Build from a config mapping such as ``{"dt": 0.1, "robot": {"holonomic": true}}``."""
        flat: dict[str, Any] = {}
        nested: dict[str, Any] = {}
        known = {f.name for f in fields(SimConfig)}
        for key, value in params.items():
            if key not in known:
                raise ConfigError(f"unknown parameter '{key}'; known: {sorted(known)}", field=where)
            if key in _NESTED:
                if not isinstance(value, Mapping):
                    raise ConfigError("expected a mapping", field=f"{where}.{key}")
                nested[key] = make_options(_NESTED[key], value, where=f"{where}.{key}")
            else:
                flat[key] = value
        base = make_options(SimConfig, flat, where=where)
        return SimConfig(**{**{f.name: getattr(base, f.name) for f in fields(SimConfig)}, **nested})


class Simulator:
    """One scenario, simulated. See the module docstring for the step order."""

    def __init__(
        self,
        scenario: Scenario | str,
        config: SimConfig | Mapping[str, Any] | None = None,
        *,
        seed: int | None = None,
    ) -> None:
        self.scenario = load_scenario(scenario) if isinstance(scenario, str) else scenario
        if config is None:
            config = SimConfig()
        elif isinstance(config, Mapping):
            config = SimConfig.from_mapping(config)
        if config.dt <= 0:
            raise ConfigError("dt must be > 0", field="sim.dt")
        self.config = config
        self.scene = Scene(self.scenario)
        self.lidar = Lidar(config.lidar)
        self.camera: PinholeCamera = config.camera.camera()
        self.renderer = Renderer(self.scene, self.camera, config.camera)
        self._static = self._static_columns()
        self._seed = seed
        self.seed: int | None = seed
        self.rng = np.random.default_rng(seed)
        self.time_limit = config.time_limit or self.scenario.time_limit
        rate = config.camera_rate
        self._camera_every = max(round(1.0 / (rate * config.dt)), 1) if rate > 0 else 0
        # A usable state before the first reset, drawn from its own generator so that the
        # first reset() continues from a fresh stream: Simulator(seed=s).reset() is the same
        # episode as reset(seed=s).
        goal = np.array(self.scenario.robot.goal, dtype=np.float64)
        self._init_state(self.scenario.robot.start, goal, np.random.default_rng(seed))

    # -- setup -----------------------------------------------------------------------------
    def _static_columns(self) -> Columns:
        s = self.scene
        props = s.props
        return Columns(
            segments=s.walls.copy(),
            segment_z=np.stack([np.zeros(len(s.walls)), s.wall_heights], axis=1).reshape(-1, 2),
            box_center=np.array([p.center for p in props], dtype=np.float64).reshape(-1, 2),
            box_half=np.array([[p.size[0] / 2, p.size[1] / 2] for p in props]).reshape(-1, 2),
            box_yaw=np.array([p.yaw for p in props], dtype=np.float64),
            box_z=np.array([[p.elevation, p.elevation + p.size[2]] for p in props]).reshape(-1, 2),
        )

    def _init_state(self, start: Pose2D, goal: FloatArray, rng: np.random.Generator) -> None:
        self.robot = RobotBase(self.config.robot, start)
        self.odometry = Odometry(self.config.odometry, start, rng)
        self.people = People(self.scenario, self.config.people, rng=rng)
        self._goal = np.asarray(goal, dtype=np.float64).reshape(2)
        self.time = 0.0
        self.steps = 0
        self.collisions = 0
        self._contacts: set[ContactKey] = set()
        self._collision_now = False
        self._truth: GroundTruth | None = None

    # -- Gymnasium-style interface ---------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[SensorFrame, dict[str, Any]]:
        """Start a new episode; ``options`` may give ``start`` (x, y, theta [rad]) and
        ``goal`` (x, y)."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
            self.seed = seed
        opts = dict(options or {})
        unknown = sorted(set(opts) - {"start", "goal"})
        if unknown:
            raise ConfigError(f"unknown reset option(s) {unknown}", field="reset.options")
        start = self.scenario.robot.start
        if "start" in opts:
            x, y, th = (float(v) for v in opts["start"])
            start = Pose2D(x, y, th)
        goal = np.asarray(opts.get("goal", self.scenario.robot.goal), dtype=np.float64)
        self._init_state(start, goal, self.rng)
        frame = self._sense(camera=self._camera_every > 0)
        return frame, self._info(frame)

    def step(
        self, command: VelocityCommand
    ) -> tuple[SensorFrame, float, bool, bool, dict[str, Any]]:
        dt = self.config.dt
        before = self.distance_to_goal()
        pose, v, vy, w = self.robot.propose(command, dt)
        # Nothing within contact distance of the proposed pose: nothing blocks the move
        # either (the footprint lies inside the grown one).
        static_near = self._static_touching(pose)
        blocked = (
            self._blocking_contacts(pose) if static_near or self._people_touching(pose) else []
        )
        if blocked:
            # Move as far as the obstacle lets it, then stand still against it.
            lo, hi = 0.0, 1.0
            for _ in range(10):
                mid = 0.5 * (lo + hi)
                if self._blocking_contacts(self.robot.along(v, vy, w, dt, mid)):
                    hi = mid
                else:
                    lo = mid
            self.robot.accept(self.robot.along(v, vy, w, dt, lo), 0.0, 0.0, 0.0)
            v = vy = w = 0.0
        else:
            self.robot.accept(pose, v, vy, w)
        self.people.step(dt, self.robot.pose, v, w)
        self._truth = None
        if blocked:
            touching = set(blocked) | set(self._touching(self.robot.pose))
        else:  # the walls and props touched where the robot now is were found above
            touching = set(static_near) | set(self._people_touching(self.robot.pose))
        self.collisions += len(touching - self._contacts)
        self._contacts = touching
        self._collision_now = bool(touching)
        self.odometry.update(v, vy, w, dt)
        self.steps += 1
        self.time = self.steps * dt
        cam = self._camera_every > 0 and self.steps % self._camera_every == 0
        frame = self._sense(camera=cam)
        info = self._info(frame)
        terminated = bool(info["reached"])
        truncated = (not terminated) and self.time >= self.time_limit - 1e-9
        reward = (before - self.distance_to_goal()) - (1.0 if self._collision_now else 0.0)
        return frame, float(reward), terminated, truncated, info

    # -- contacts --------------------------------------------------------------------------
    def _person_gaps(self, pose: Pose2D) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
        """Footprint-to-body gaps (N,) [m] and which people the robot can touch (N,)."""
        o = self.config.robot
        specs = self.people.specs
        if not specs:
            return np.zeros(0), np.zeros(0, dtype=bool)
        d = footprint_point_distance(
            pose.x, pose.y, pose.theta, self.people.positions, o.length, o.width
        )
        radii = np.array([p.radius for p in specs])
        reachable = np.array([p.elevation < o.height for p in specs])
        return d - radii, reachable

    def _static_touching(self, pose: Pose2D) -> list[ContactKey]:
        """The walls and props the robot is in contact with (within ``CONTACT`` [m])."""
        o = self.config.robot
        e = 2.0 * CONTACT
        return self.scene.static_contacts(
            pose.x, pose.y, pose.theta, o.length + e, o.width + e, o.height
        )

    def _people_touching(self, pose: Pose2D) -> list[ContactKey]:
        """The people the robot is in contact with (within ``CONTACT`` [m])."""
        gaps, reach = self._person_gaps(pose)
        return [
            ("person", str(self.people.ids[i])) for i in np.flatnonzero((gaps <= CONTACT) & reach)
        ]

    def _touching(self, pose: Pose2D) -> list[ContactKey]:
        """What the robot is in contact with (within ``CONTACT`` [m]) at a pose."""
        return self._static_touching(pose) + self._people_touching(pose)

    def _blocking_contacts(self, pose: Pose2D) -> list[ContactKey]:
        o = self.config.robot
        out = self.scene.static_contacts(pose.x, pose.y, pose.theta, o.length, o.width, o.height)
        new, reach = self._person_gaps(pose)
        if len(new):
            old, _ = self._person_gaps(self.robot.pose)
            deeper = (new <= 0) & (new < old - 1e-9) & reach
            out += [("person", str(self.people.ids[i])) for i in np.flatnonzero(deeper)]
        return out

    # -- sensing ---------------------------------------------------------------------------
    def _people_columns(self) -> Columns:
        cols = Columns(
            **{
                k: getattr(self._static, k)
                for k in ("segments", "segment_z", "box_center", "box_half", "box_yaw", "box_z")
            }
        )
        specs = self.people.specs
        if specs:
            cols.cyl_center = self.people.positions.copy()
            cols.cyl_radius = np.array([p.radius for p in specs])
            cols.cyl_z = np.array([[p.elevation, p.elevation + p.height] for p in specs])
        return cols

    def lidar_pose(self) -> tuple[float, float, float]:
        p = self.robot.pose
        f = self.config.lidar.forward
        return (p.x + f * math.cos(p.theta), p.y + f * math.sin(p.theta), p.theta)

    def scan(self, *, noise: bool = True) -> FloatArray:
        """(N, 3) float32 LiDAR points in the LiDAR frame at the current state."""
        x, y, th = self.lidar_pose()
        return self.lidar.scan(self._people_columns(), x, y, th, self.rng if noise else None)

    def render_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """(H, W, 3) uint8 RGB and (H, W) float32 depth [m] at the current state."""
        phases = self.people.phases.tolist()
        return self.renderer.render(self.robot.pose, self.truth().people, phases)

    def _sense(self, *, camera: bool) -> SensorFrame:
        points = self.scan()
        image = depth = None
        if camera:
            image, depth = self.render_camera()
        return SensorFrame(
            stamp=self.time,
            odom=self.odometry.pose,
            odom_velocity=self.odometry.measured,
            points=points,
            T_robot_lidar=self.lidar.T_robot_lidar,
            image=image,
            depth=depth,
            camera=self.camera if camera else None,
            image_stamp=self.time if camera else None,
            truth=self.truth(),
        )

    def _info(self, frame: SensorFrame) -> dict[str, Any]:
        return {
            "time": self.time,
            "collision": self._collision_now,
            "collisions": self.collisions,
            "reached": self.distance_to_goal() <= self.config.goal_tolerance,
            "truth": frame.truth,
        }

    # -- state and helpers -----------------------------------------------------------------
    @property
    def robot_pose(self) -> Pose2D:
        return self.robot.pose

    @property
    def robot_velocity(self) -> tuple[float, float, float]:
        """True (v [m/s], vy [m/s], w [rad/s]) in the robot frame."""
        return (self.robot.v, self.robot.vy, self.robot.w)

    @property
    def goal(self) -> FloatArray:
        return self._goal.copy()

    def set_goal(self, xy: FloatArray) -> None:
        self._goal = np.asarray(xy, dtype=np.float64).reshape(2).copy()

    def distance_to_goal(self) -> float:
        return self.robot.pose.distance_to(self._goal)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.scene.bounds

    def is_free(self, xy: FloatArray, clearance: float) -> bool:
        """No wall or prop within ``clearance`` [m] of the point."""
        return self.scene.is_free(xy, clearance)

    def static_segments(self) -> FloatArray:
        return self.scene.static_segments()

    def truth(self) -> GroundTruth:
        """Robot pose, people and social zones now (computed once per step)."""
        if self._truth is None:
            pos, head = self.people.position_map(), self.people.heading_map()
            zones = zones_at(self.scenario.zones, pos, head)
            self._truth = GroundTruth(
                robot=self.robot.pose, people=self.people.truth(), zones=zones
            )
        return self._truth

    def episode_header(self, method: str = "") -> EpisodeHeader:
        c = self.config
        return EpisodeHeader(
            scenario=self.scenario.name,
            goal=(float(self._goal[0]), float(self._goal[1])),
            dt=c.dt,
            method=method,
            seed=self.seed,
            goal_tolerance=c.goal_tolerance,
            time_limit=self.time_limit,
            footprint_length=c.robot.length,
            footprint_width=c.robot.width,
            person_radius=float(np.mean([p.radius for p in self.scenario.people]))
            if self.scenario.people
            else 0.2,
            settings={
                "camera_rate": c.camera_rate,
                "holonomic": c.robot.holonomic,
                "max_speed": c.robot.max_speed,
                "max_yaw_rate": c.robot.max_yaw_rate,
            },
        )

    def episode_sample(self) -> EpisodeSample:
        p = self.robot.pose
        truth = self.truth()
        return EpisodeSample(
            t=self.time,
            robot=(p.x, p.y, p.theta),
            velocity=(self.robot.v, self.robot.w),
            people_ids=self.people.ids,
            people=self.people.positions.copy(),
            people_velocity=self.people.velocities.copy(),
            zones=truth.zones,
            collision=self._collision_now,
        )
