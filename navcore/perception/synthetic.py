"""A tiny ray-cast scene (people as vertical cylinders, walls, a floor) that makes
``SensorFrame`` s for perception tests and benchmarks without the full simulator.

Rays are intersected analytically and vectorised over rays x objects: a person is a
cylinder of their radius from their elevation to elevation + height, a wall a vertical
rectangle over a segment, the floor the plane z = 0. The LiDAR is a spinning multi-ring
scanner; the depth image holds the distance along the optical axis (inf where nothing is
hit, as in ``SensorFrame.depth``); the RGB image is a grey shading of that depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.perception.camera import CameraModel, PinholeCamera
from navcore.types import GroundTruth, Pose2D, SensorFrame, TruePerson

FloatArray = npt.NDArray[np.floating[Any]]


def lidar_mount(height: float = 0.5, forward: float = 0.0) -> FloatArray:
    """(4, 4) T_robot_lidar of a level LiDAR ``height`` above the floor [m]."""
    T = np.eye(4)
    T[0, 3], T[2, 3] = forward, height
    return T


@dataclass(frozen=True)
class Wall:
    start: tuple[float, float]
    end: tuple[float, float]
    """map-frame endpoints [m]"""
    height: float = 2.5
    """[m]"""


@dataclass(frozen=True)
class SyntheticScene:
    people: tuple[TruePerson, ...] = ()
    walls: tuple[Wall, ...] = ()
    floor: bool = True

    def raycast(self, origin: FloatArray, dirs: FloatArray) -> FloatArray:
        """(N,) distance along each unit (N, 3) map-frame ray from ``origin`` (3,); inf = miss."""
        o = np.asarray(origin, dtype=np.float64)
        d = np.asarray(dirs, dtype=np.float64).reshape(-1, 3)
        best = np.full(len(d), np.inf)
        if self.people:
            c = np.array([p.position for p in self.people], dtype=np.float64)  # (K, 2)
            r = np.array([p.radius for p in self.people])
            z0 = np.array([p.elevation for p in self.people])
            z1 = z0 + np.array([p.height for p in self.people])
            a = (d[:, 0] ** 2 + d[:, 1] ** 2)[:, None]
            oc = o[:2] - c  # (K, 2)
            b = 2 * (d[:, :2] @ oc.T)  # (N, K)
            cc = (oc**2).sum(axis=1) - r**2
            disc = b * b - 4 * a * cc[None, :]
            with np.errstate(invalid="ignore", divide="ignore"):
                t = (-b - np.sqrt(disc)) / (2 * a)
                z = o[2] + t * d[:, 2:3]
            hit = (disc >= 0) & (t > 1e-6) & (z >= z0) & (z <= z1) & (a > 1e-12)
            best = np.minimum(best, np.where(hit, t, np.inf).min(axis=1))
        for w in self.walls:
            p0, p1 = np.asarray(w.start, float), np.asarray(w.end, float)
            e = p1 - p0
            den = d[:, 0] * e[1] - d[:, 1] * e[0]
            q = p0 - o[:2]
            with np.errstate(invalid="ignore", divide="ignore"):
                t = (q[0] * e[1] - q[1] * e[0]) / den
                s = (q[0] * d[:, 1] - q[1] * d[:, 0]) / den
                z = o[2] + t * d[:, 2]
            hit = (np.abs(den) > 1e-12) & (t > 1e-6) & (s >= 0) & (s <= 1) & (z >= 0)
            hit &= z <= w.height
            best = np.minimum(best, np.where(hit, t, np.inf))
        if self.floor:
            with np.errstate(invalid="ignore", divide="ignore"):
                t = -o[2] / d[:, 2]
            best = np.minimum(best, np.where((d[:, 2] < -1e-9) & (t > 0), t, np.inf))
        return best

    def lidar(
        self,
        robot: Pose2D,
        T_robot_lidar: FloatArray | None = None,
        *,
        rings: int = 16,
        vfov_deg: tuple[float, float] = (-15.0, 15.0),
        azimuth_steps: int = 1875,
        max_range: float = 30.0,
        noise_std: float = 0.01,
        rng: np.random.Generator | None = None,
    ) -> FloatArray:
        """(N, 3) float32 points in the LiDAR frame; a ring x azimuth scan, misses dropped."""
        T_rl = lidar_mount() if T_robot_lidar is None else np.asarray(T_robot_lidar, float)
        el = np.radians(np.linspace(vfov_deg[0], vfov_deg[1], rings))
        az = np.linspace(-math.pi, math.pi, azimuth_steps, endpoint=False)
        E, A = np.meshgrid(el, az, indexing="ij")
        dirs_l = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], -1)
        dirs_l = dirs_l.reshape(-1, 3)
        T_map_lidar = robot.matrix4() @ T_rl
        dirs_m = dirs_l @ T_map_lidar[:3, :3].T
        t = self.raycast(T_map_lidar[:3, 3], dirs_m)
        keep = t <= max_range
        t = t[keep]
        if noise_std > 0:
            gen = rng if rng is not None else np.random.default_rng(0)
            t = t + gen.normal(0.0, noise_std, len(t))
        return (dirs_l[keep] * t[:, None]).astype(np.float32)

    def depth_image(self, camera: CameraModel, robot: Pose2D) -> FloatArray:
        """(H, W) float32 depth along the optical axis [m], inf where nothing is hit."""
        u, v = np.meshgrid(np.arange(camera.width) + 0.5, np.arange(camera.height) + 0.5)
        rays_c = camera.backproject(np.stack([u.ravel(), v.ravel()], axis=1))
        T_map_cam = robot.matrix4() @ camera.T_robot_camera
        t = self.raycast(T_map_cam[:3, 3], rays_c @ T_map_cam[:3, :3].T)
        return (t * rays_c[:, 2]).reshape(camera.height, camera.width).astype(np.float32)

    def frame(
        self,
        robot: Pose2D,
        *,
        stamp: float = 0.0,
        camera: CameraModel | None = None,
        with_image: bool = True,
        with_depth: bool = True,
        T_robot_lidar: FloatArray | None = None,
        odom: Pose2D | None = None,
        rng: np.random.Generator | None = None,
        **lidar_kw: Any,
    ) -> SensorFrame:
        """A full ``SensorFrame`` at the robot's true pose (odometry = truth by default)."""
        T_rl = lidar_mount() if T_robot_lidar is None else T_robot_lidar
        cam = camera if camera is not None else PinholeCamera.from_fov(320, 240, 90.0)
        image = depth = None
        if with_image:
            z = self.depth_image(cam, robot)
            shade = np.where(np.isfinite(z), 230 - np.clip(z, 0, 20) * 10, 250)
            image = np.repeat(shade.astype(np.uint8)[..., None], 3, axis=2)
            depth = z if with_depth else None
        return SensorFrame(
            stamp=stamp,
            odom=odom if odom is not None else robot,
            odom_velocity=(0.0, 0.0),
            points=self.lidar(robot, T_rl, rng=rng, **lidar_kw),
            T_robot_lidar=T_rl,
            image=image,
            depth=depth,
            camera=cam if with_image else None,
            image_stamp=stamp if with_image else None,
            truth=GroundTruth(robot=robot, people=self.people, zones=()),
        )


def person(
    pid: int,
    x: float,
    y: float,
    *,
    vx: float = 0.0,
    vy: float = 0.0,
    heading: float | None = None,
    elevation: float = 0.0,
    activity: str = "standing",
) -> TruePerson:
    """A ``TruePerson`` with the defaults of the simulator's people."""
    h = math.atan2(vy, vx) if heading is None and (vx or vy) else (heading or 0.0)
    return TruePerson(
        id=pid,
        position=np.array([x, y], dtype=np.float64),
        velocity=np.array([vx, vy], dtype=np.float64),
        heading=h,
        activity=activity,
        elevation=elevation,
    )


@dataclass
class MovingCrowd:
    """People moving at constant velocity, for tracking tests: ``at(t)`` is the scene at t."""

    start: tuple[TruePerson, ...]
    walls: tuple[Wall, ...] = ()
    hidden: dict[int, tuple[float, float]] = field(default_factory=dict)
    """person id -> (t_from, t_to) during which the person is removed (a clean occlusion)"""

    def at(self, t: float) -> SyntheticScene:
        people = []
        for p in self.start:
            span = self.hidden.get(p.id)
            if span is not None and span[0] <= t < span[1]:
                continue
            people.append(
                TruePerson(
                    id=p.id,
                    position=p.position + p.velocity * t,
                    velocity=p.velocity,
                    heading=p.heading,
                    activity=p.activity,
                    elevation=p.elevation,
                    height=p.height,
                    radius=p.radius,
                )
            )
        return SyntheticScene(tuple(people), self.walls)
