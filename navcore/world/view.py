"""One camera frame's geometry: the map -> camera transform, projection, shading, and the
painting of planar faces (clipped at the near plane, with their inverse-depth plane)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from navcore.perception.camera import PinholeCamera, invert_transform
from navcore.types import FloatArray
from navcore.world.canvas import Canvas, Color

LIGHT = np.array([0.35, -0.55, 0.76])  # direction toward the light, map frame
FOG = np.array([200, 205, 210], dtype=np.float64)  # haze colour
_FOG = (200.0, 205.0, 210.0)
_LIGHT = (0.35, -0.55, 0.76)


class View:
    """One frame's camera pose: map -> camera transform and pinhole projection."""

    def __init__(self, camera: PinholeCamera, T_map_robot: FloatArray, fog: float) -> None:
        T_map_cam = T_map_robot @ camera.T_robot_camera
        T = invert_transform(T_map_cam)
        self.R, self.t = T[:3, :3], T[:3, 3]
        self._T = np.ascontiguousarray(T[:3])  # (3, 4) [R | t] for cv2.transform
        self.origin = T_map_cam[:3, 3]
        self.cam = camera
        self.f, self.c = np.array([camera.fx, camera.fy]), np.array([camera.cx, camera.cy])
        self.near = max(camera.min_depth, 0.05)
        self.fog = fog

    def to_cam(self, p_map: FloatArray) -> FloatArray:
        """Map-frame points (..., 3) in the camera frame: one OpenCV pass (R p + t per point,
        about a third of numpy's product plus sum; the same to within a unit in the last
        place)."""
        p = np.asarray(p_map, dtype=np.float64)
        if p.size == 0:
            return p @ self.R.T + self.t
        return cv2.transform(p.reshape(-1, 1, 3), self._T).reshape(p.shape)

    def uv(self, p_cam: FloatArray, z: FloatArray | None = None) -> FloatArray:
        """Pixels (..., 2) of camera-frame points (..., 3); ``z`` (..., 1) replaces their
        depth (e.g. clamped to the near plane)."""
        return p_cam[..., :2] * self.f / (p_cam[..., 2:] if z is None else z) + self.c

    def shade(self, color: Sequence[float], normal_map: FloatArray | None, dist: float) -> Color:
        """Lambert-shaded, fogged colour of a surface [RGB 0..255]."""
        k = 1.0
        if normal_map is not None:
            n = normal_map
            lit = float(n[0]) * _LIGHT[0] + float(n[1]) * _LIGHT[1] + float(n[2]) * _LIGHT[2]
            k = 0.62 + 0.38 * max(lit, 0.0)
        f = 1.0 - math.exp(-dist / self.fog) if self.fog > 0 else 0.0
        g = k * (1.0 - f)
        r, gr, b = (min(max(int(c * g + h * f), 0), 255) for c, h in zip(color, _FOG, strict=True))
        return (r, gr, b)


def clip_near(p_cam: FloatArray, near: float) -> FloatArray:
    """Sutherland-Hodgman clip of a (K, 3) camera-frame polygon to z >= near."""
    out = []
    n = len(p_cam)
    for i in range(n):
        a, b = p_cam[i], p_cam[(i + 1) % n]
        ina, inb = a[2] >= near, b[2] >= near
        if ina:
            out.append(a)
        if ina != inb:
            t = (near - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return np.array(out).reshape(-1, 3)


def plane_coefficients(p_cam: FloatArray) -> tuple[float, float, float] | None:
    """Inverse-depth plane (a, b, c) of a planar polygon (K, 3) in the camera frame, or
    None when the camera sees it edge-on."""
    # In Python floats: a few dozen operations on numpy scalars cost several times more.
    (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = np.asarray(p_cam)[:3].tolist()
    ux, uy, uz = x1 - x0, y1 - y0, z1 - z0
    vx, vy, vz = x2 - x0, y2 - y0, z2 - z0
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    d = nx * x0 + ny * y0 + nz * z0
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if norm < 1e-12 or abs(d) < 1e-7 * norm:
        return None
    return (nx / d, ny / d, nz / d)


def draw_face(
    canvas: Canvas,
    view: View,
    p_map: FloatArray,
    color: Color,
    *,
    alpha: float | None = None,
    p_cam: FloatArray | None = None,
    oid: int | None = None,
) -> int | None:
    """Paint a planar convex polygon (K, 3) given in the map frame; returns its id (a new
    one unless ``oid`` names the plane it lies in)."""
    pc = view.to_cam(p_map) if p_cam is None else p_cam
    z = pc[:, 2]
    if z.max() < view.near:
        return None
    if oid is None:
        plane = plane_coefficients(pc)
        if plane is None:
            return None
        oid = canvas.new_id(plane)
    if z.min() < view.near:
        pc = clip_near(pc, view.near)
        if len(pc) < 3:
            return None
    uv = view.uv(pc)
    if alpha is None:
        canvas.polygon(uv, color, oid)
    else:
        canvas.blend(uv, color, alpha, oid)
    return oid
