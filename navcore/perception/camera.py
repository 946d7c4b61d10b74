"""Camera models: pinhole and fisheye (OpenCV's equidistant model), with their mounting.

Both models share one interface: ``project`` maps (N, 3) points in the camera frame
(OpenCV axes: z forward, x right, y down) to (N, 2) pixels plus a validity mask, and
``backproject`` maps pixels to unit rays. Points at or behind the image plane
(z <= ``min_depth``) are never projected: their mask is False and their pixels NaN.

``T_robot_camera`` places the camera on the robot; ``camera_mount`` builds it from a
mounting height, forward offset and pitch, the usual way a frontal camera is specified.
LiDAR points reach the image through the robot frame: ``T_camera_lidar`` =
inverse(T_robot_camera) @ T_robot_lidar (``project_lidar``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]
BoolArray = npt.NDArray[np.bool_]

# Rotation that takes robot axes (x fwd, y left, z up) to OpenCV camera axes
# (x right, y down, z fwd) for a camera looking straight ahead: p_cam = R @ p_robot.
R_CAMERA_ROBOT_LEVEL = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


def camera_mount(
    *, height: float = 1.0, forward: float = 0.3, lateral: float = 0.0, pitch: float = 0.0
) -> FloatArray:
    """(4, 4) T_robot_camera for a frontal camera.

    height: optical centre above the floor [m]; forward, lateral: offset from the robot
    centre [m]; pitch: downward tilt [rad] (positive looks at the floor).
    """
    cp, sp = math.cos(pitch), math.sin(pitch)
    # Pitch down about the robot's y axis (positive pitch -> optical axis below horizon).
    R_robot_tilted = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    R_robot_camera = R_robot_tilted @ R_CAMERA_ROBOT_LEVEL.T
    T = np.eye(4)
    T[:3, :3] = R_robot_camera
    T[:3, 3] = [forward, lateral, height]
    return T


_FEW_POINTS = 16
"""up to this many points, transform_points adds the offset by broadcasting (one call;
the column-by-column adds pay off for many points) and a pinhole projects on Python
floats"""
_EYE4 = np.eye(4)
_EYE4.flags.writeable = False


def transform_points(T_a_b: FloatArray, p_b: FloatArray) -> FloatArray:
    """Apply a (4, 4) transform to (N, 3) points."""
    p = np.asarray(p_b, dtype=np.float64)
    T = np.asarray(T_a_b, dtype=np.float64)
    # p @ R.T + t, by numpy's fast paths: a contiguous R^T, and the offset added column by
    # column (broadcasting a (3,) row over many points is several times slower). The same
    # values.
    out = p @ np.ascontiguousarray(T[:3, :3].T)
    if out.ndim == 2 and len(out) > _FEW_POINTS:
        for k in range(3):
            out[:, k] += T[k, 3]
    else:
        out += T[:3, 3]
    return out


def invert_transform(T_a_b: FloatArray) -> FloatArray:
    """(4, 4) T_b_a from T_a_b."""
    R = T_a_b[:3, :3]
    T = _EYE4.copy()
    T[:3, :3] = R.T
    T[:3, 3] = -R.T @ T_a_b[:3, 3]
    return T


class CameraModel(Protocol):
    # Read-only members, so that the frozen camera dataclasses satisfy the protocol.
    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    @property
    def T_robot_camera(self) -> FloatArray:
        """(4, 4) camera pose on the robot"""
        ...

    @property
    def min_depth(self) -> float: ...

    @property
    def K(self) -> FloatArray: ...

    def project(self, p_camera: FloatArray) -> tuple[FloatArray, BoolArray]:
        """(N, 3) camera-frame points -> ((N, 2) pixels, (N,) in front and inside image)."""
        ...

    def project_unclipped(self, p_camera: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Like ``project`` but keeps pixels outside the image (still refuses points behind)."""
        ...

    def backproject(self, uv: FloatArray) -> FloatArray:
        """(N, 2) pixels -> (N, 3) unit rays in the camera frame."""
        ...


@dataclass(frozen=True)
class PinholeCamera:
    """An ideal pinhole camera (no distortion)."""

    width: int = 640
    height: int = 480
    fx: float = 320.0
    fy: float = 320.0
    cx: float = 320.0
    cy: float = 240.0
    T_robot_camera: FloatArray = field(default_factory=camera_mount)
    """(4, 4) camera pose on the robot"""
    min_depth: float = 0.05
    """points nearer than this along the optical axis are not projected [m]"""

    @staticmethod
    def from_fov(
        width: int = 640, height: int = 480, hfov_deg: float = 90.0, **mount: float
    ) -> PinholeCamera:
        f = (width / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)
        return PinholeCamera(
            width=width,
            height=height,
            fx=f,
            fy=f,
            cx=width / 2.0,
            cy=height / 2.0,
            T_robot_camera=camera_mount(**mount),
        )

    @property
    def K(self) -> FloatArray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project(self, p_camera: FloatArray) -> tuple[FloatArray, BoolArray]:
        p = np.asarray(p_camera, dtype=np.float64).reshape(-1, 3)
        z = p[:, 2]
        front = z > self.min_depth
        uv = np.full((p.shape[0], 2), np.nan)
        zf = z[front]
        uv[front, 0] = self.fx * p[front, 0] / zf + self.cx
        uv[front, 1] = self.fy * p[front, 1] / zf + self.cy
        inside = front.copy()
        inside[front] = (
            (uv[front, 0] >= 0)
            & (uv[front, 0] < self.width)
            & (uv[front, 1] >= 0)
            & (uv[front, 1] < self.height)
        )
        return uv, inside

    def project_unclipped(self, p_camera: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Like ``project`` but keeps pixels outside the image (still refuses z <= min)."""
        p = np.asarray(p_camera, dtype=np.float64).reshape(-1, 3)
        if len(p) <= _FEW_POINTS:  # on Python floats: the same IEEE operations, no arrays
            fx, fy, cx, cy, near = self.fx, self.fy, self.cx, self.cy, self.min_depth
            rows = p.tolist()
            nan = math.nan
            pix = [
                (fx * x / z + cx, fy * y / z + cy) if z > near else (nan, nan) for x, y, z in rows
            ]
            return np.array(pix, dtype=np.float64).reshape(-1, 2), np.array(
                [z > near for _, _, z in rows], dtype=bool
            )
        front = p[:, 2] > self.min_depth
        if front.all():  # the usual case: no masked copies (the same values)
            uv = np.empty((p.shape[0], 2))
            uv[:, 0] = self.fx * p[:, 0] / p[:, 2] + self.cx
            uv[:, 1] = self.fy * p[:, 1] / p[:, 2] + self.cy
            return uv, front
        uv = np.full((p.shape[0], 2), np.nan)
        uv[front, 0] = self.fx * p[front, 0] / p[front, 2] + self.cx
        uv[front, 1] = self.fy * p[front, 1] / p[front, 2] + self.cy
        return uv, front

    def backproject(self, uv: FloatArray) -> FloatArray:
        q = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
        rays = np.stack(
            [(q[:, 0] - self.cx) / self.fx, (q[:, 1] - self.cy) / self.fy, np.ones(len(q))],
            axis=1,
        )
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)


@dataclass(frozen=True)
class FisheyeCamera:
    """OpenCV's fisheye (equidistant, Kannala-Brandt) model: r = f * theta_d,
    theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)."""

    width: int = 640
    height: int = 480
    fx: float = 200.0
    fy: float = 200.0
    cx: float = 320.0
    cy: float = 240.0
    D: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    T_robot_camera: FloatArray = field(default_factory=camera_mount)
    min_depth: float = 0.05
    max_theta: float = math.radians(95.0)
    """rays further than this from the optical axis are not projected [rad]"""

    @property
    def K(self) -> FloatArray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def _distort(self, theta: FloatArray) -> FloatArray:
        k1, k2, k3, k4 = self.D
        t2 = theta * theta
        return theta * (1 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))))

    def project(self, p_camera: FloatArray) -> tuple[FloatArray, BoolArray]:
        uv, front = self.project_unclipped(p_camera)
        inside = front.copy()
        inside[front] = (
            (uv[front, 0] >= 0)
            & (uv[front, 0] < self.width)
            & (uv[front, 1] >= 0)
            & (uv[front, 1] < self.height)
        )
        return uv, inside

    def project_unclipped(self, p_camera: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Like ``project`` but keeps pixels outside the image (still refuses points behind)."""
        p = np.asarray(p_camera, dtype=np.float64).reshape(-1, 3)
        r_xy = np.hypot(p[:, 0], p[:, 1])
        theta = np.arctan2(r_xy, p[:, 2])
        # A fisheye sees beyond 90 deg, but "behind the camera" is still never projected.
        front = (p[:, 2] > self.min_depth) & (theta <= self.max_theta)
        theta_d = self._distort(theta)
        scale = np.where(
            r_xy > 1e-12, theta_d / np.maximum(r_xy, 1e-12), 1.0 / np.maximum(p[:, 2], 1e-12)
        )
        uv = np.stack(
            [self.fx * p[:, 0] * scale + self.cx, self.fy * p[:, 1] * scale + self.cy], axis=1
        )
        uv[~front] = np.nan
        return uv, front

    def backproject(self, uv: FloatArray) -> FloatArray:
        q = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
        mx = (q[:, 0] - self.cx) / self.fx
        my = (q[:, 1] - self.cy) / self.fy
        theta_d = np.hypot(mx, my)
        theta = theta_d.copy()
        for _ in range(20):  # Newton on theta_d = distort(theta)
            k1, k2, k3, k4 = self.D
            t2 = theta * theta
            f = self._distort(theta) - theta_d
            df = 1 + t2 * (3 * k1 + t2 * (5 * k2 + t2 * (7 * k3 + 9 * k4 * t2)))
            theta = theta - f / df
        s = np.where(theta_d > 1e-12, np.sin(theta) / np.maximum(theta_d, 1e-12), 1.0)
        rays = np.stack([mx * s, my * s, np.cos(theta)], axis=1)
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def project_world(
    camera: CameraModel, T_map_robot: FloatArray, p_map: FloatArray
) -> tuple[FloatArray, BoolArray, FloatArray]:
    """Project (N, 3) map-frame points; returns pixels, validity and camera-frame depth z.

    T_map_robot: (4, 4) robot pose in the map.
    """
    T_camera_map = invert_transform(T_map_robot @ camera.T_robot_camera)
    p_cam = transform_points(T_camera_map, p_map)
    uv, ok = camera.project(p_cam)
    return uv, ok, p_cam[:, 2]


def T_camera_lidar(camera: CameraModel, T_robot_lidar: FloatArray) -> FloatArray:
    """(4, 4) transform LiDAR frame -> camera frame, through the robot frame."""
    return invert_transform(camera.T_robot_camera) @ np.asarray(T_robot_lidar, dtype=np.float64)


def project_lidar(
    camera: CameraModel, T_robot_lidar: FloatArray, p_lidar: FloatArray
) -> tuple[FloatArray, BoolArray, FloatArray]:
    """Project (N, 3) LiDAR-frame points into the image.

    Returns (N, 2) pixels (NaN for points behind the camera), (N,) validity (in front and
    inside the image) and (N, 3) the points in the camera frame [m].
    """
    p_cam = transform_points(T_camera_lidar(camera, T_robot_lidar), p_lidar)
    uv, ok = camera.project(p_cam)
    return uv, ok, p_cam


def backproject_depth(camera: CameraModel, uv: FloatArray, depth: FloatArray) -> FloatArray:
    """(N, 2) pixels with (N,) depth along the optical axis [m] -> (N, 3) camera points."""
    rays = camera.backproject(uv)
    z = np.asarray(depth, dtype=np.float64).reshape(-1)
    return rays * (z / rays[:, 2])[:, None]


def optical_axis_yaw(camera: CameraModel, T_map_robot: FloatArray) -> float:
    """Map-frame yaw of the camera's optical axis projected on the ground plane [rad].

    A facing angle in the camera's ground plane (0 = along the optical axis, positive to
    the camera's left) becomes a map-frame facing by adding this yaw.
    """
    axis = (np.asarray(T_map_robot, dtype=np.float64) @ camera.T_robot_camera)[:3, 2]
    return float(math.atan2(axis[1], axis[0]))
