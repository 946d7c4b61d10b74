"""The simulated RGB camera: a painter's-algorithm renderer with an exact depth image.

The frame starts from a precomputed background (sky above the horizon, the floor below,
with its depth from the floor plane, which is fixed for a camera mounted on a robot
standing on a flat floor). Floor tiles are drawn as projected lines. Then every wall
panel (walls are split into short panels so that sorting by distance works), prop and
person is painted from the farthest to the nearest: walls and box faces as filled convex
polygons (clipped at the near plane), glass translucent, people and the thin parts of
props as projected 3D figures (``figures.py``). The depth image comes from the object-id
image (``canvas.py``): each planar face's depth from its plane equation, billboards at
their distance.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from navcore.errors import ConfigError
from navcore.perception.camera import PinholeCamera, camera_mount, invert_transform
from navcore.types import FloatArray, Pose2D, TruePerson
from navcore.world import figures
from navcore.world.canvas import Canvas, Color
from navcore.world.scene import Scene

LIGHT = np.array([0.35, -0.55, 0.76])  # direction toward the light, map frame
WALL_COLOR = (214, 206, 190)
GLASS_COLOR = (150, 200, 225)
FLOOR_COLOR = np.array([168, 160, 150], dtype=np.float64)
SKY_TOP, SKY_HORIZON = np.array([120, 160, 210.0]), np.array([215, 228, 240.0])
FOG = np.array([200, 205, 210], dtype=np.float64)
_FOG = (200.0, 205.0, 210.0)
_LIGHT = (0.35, -0.55, 0.76)


@dataclass(frozen=True)
class CameraOptions:
    width: int = 640
    """[px]"""
    height: int = 480
    """[px]"""
    hfov: float = 90.0
    """horizontal field of view [deg]"""
    mount_height: float = 1.0
    """optical centre above the floor [m]"""
    forward: float = 0.3
    """ahead of the robot centre [m]"""
    lateral: float = 0.0
    """to the robot's left [m]"""
    pitch: float = 0.0
    """downward tilt [deg]"""
    panel: float = 1.5
    """walls are split into panels this long for the painter's ordering [m]"""
    tile: float = 1.0
    """floor tile size [m]; 0 = plain floor"""
    glass_alpha: float = 0.35
    """opacity of glass"""
    fog: float = 40.0
    """distance over which colours fade toward the haze colour [m]; 0 = none"""

    def camera(self) -> PinholeCamera:
        f = (self.width / 2.0) / math.tan(math.radians(self.hfov) / 2.0)
        mount = camera_mount(
            height=self.mount_height,
            forward=self.forward,
            lateral=self.lateral,
            pitch=math.radians(self.pitch),
        )
        return PinholeCamera(
            width=self.width,
            height=self.height,
            fx=f,
            fy=f,
            cx=self.width / 2.0,
            cy=self.height / 2.0,
            T_robot_camera=mount,
        )


class View:
    """One frame's camera pose: map -> camera transform and pinhole projection."""

    def __init__(self, camera: PinholeCamera, T_map_robot: FloatArray, fog: float) -> None:
        T_map_cam = T_map_robot @ camera.T_robot_camera
        T = invert_transform(T_map_cam)
        self.R, self.t = T[:3, :3], T[:3, 3]
        self.origin = T_map_cam[:3, 3]
        self.cam = camera
        self.near = max(camera.min_depth, 0.05)
        self.fog = fog

    def to_cam(self, p_map: FloatArray) -> FloatArray:
        return np.asarray(p_map) @ self.R.T + self.t

    def uv(self, p_cam: FloatArray) -> FloatArray:
        c = self.cam
        z = p_cam[..., 2]
        return np.stack([c.fx * p_cam[..., 0] / z + c.cx, c.fy * p_cam[..., 1] / z + c.cy], -1)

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
    (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = p_cam[0], p_cam[1], p_cam[2]
    ux, uy, uz = x1 - x0, y1 - y0, z1 - z0
    vx, vy, vz = x2 - x0, y2 - y0, z2 - z0
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    d = nx * x0 + ny * y0 + nz * z0
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if norm < 1e-12 or abs(d) < 1e-7 * norm:
        return None
    return (float(nx / d), float(ny / d), float(nz / d))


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


@dataclass(frozen=True)
class _Panels:
    """Walls cut into panels, with the decoration rods drawn on each (map frame)."""

    corners: FloatArray
    """(P, 4, 3) bottom-a, bottom-b, top-b, top-a [m]"""
    normals: FloatArray
    """(P, 3) horizontal unit normals"""
    glass: FloatArray
    """(P,) bool"""
    wall: FloatArray
    """(P,) index of the wall each panel belongs to"""
    rods: FloatArray
    """(P, R, 2, 3) decoration rods (glass frames, skirting) [m]"""
    rod_width: FloatArray
    """(P, R) [m]; 0 = no rod"""
    rod_color: FloatArray
    """(P, R, 3) RGB"""


def _split_walls(scene: Scene, panel: float) -> _Panels:
    corners, normals, glass, wall, rods, widths, colors = [], [], [], [], [], [], []
    frame, streak, skirt = (95, 105, 115), (215, 235, 245), (120, 112, 100)
    up = np.array([0.0, 0.0, 1.0])
    for w, ((a, b), h, g) in enumerate(
        zip(scene.walls, scene.wall_heights, scene.wall_glass, strict=True)
    ):
        n = max(math.ceil(float(np.hypot(*(b - a))) / panel), 1)
        s = np.linspace(0.0, 1.0, n + 1)
        pts = a[None] + s[:, None] * (b - a)[None]
        d = (b - a) / np.hypot(*(b - a))
        for i in range(n):
            c = np.array([[*pts[i], 0.0], [*pts[i + 1], 0.0], [*pts[i + 1], h], [*pts[i], h]])
            corners.append(c)
            normals.append([-d[1], d[0], 0.0])
            glass.append(g)
            wall.append(w)
            if g:
                s0 = c[0] + 0.25 * (c[1] - c[0]) + 0.4 * up
                s1 = c[0] + 0.6 * (c[1] - c[0]) + min(2.2, h - 0.3) * up
                rods.append([[c[0], c[3]], [c[0], c[1]], [c[3], c[2]], [s0, s1]])
                widths.append([0.06, 0.08, 0.06, 0.05])
                colors.append([frame, frame, frame, streak])
            else:
                z = 0.05 * up
                rods.append([[c[0] + z, c[1] + z], [c[0], c[0]], [c[0], c[0]], [c[0], c[0]]])
                widths.append([0.1, 0.0, 0.0, 0.0])
                colors.append([skirt, skirt, skirt, skirt])
    return _Panels(
        corners=np.array(corners, dtype=np.float64).reshape(-1, 4, 3),
        normals=np.array(normals, dtype=np.float64).reshape(-1, 3),
        glass=np.array(glass, dtype=bool),
        wall=np.array(wall, dtype=np.int64),
        rods=np.array(rods, dtype=np.float64).reshape(-1, 4, 2, 3),
        rod_width=np.array(widths, dtype=np.float64).reshape(-1, 4),
        rod_color=np.array(colors, dtype=np.float64).reshape(-1, 4, 3),
    )


def _clip_rods(view: View, pc: FloatArray) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """(..., 2, 3) camera-frame rods -> pixels (..., 2, 2), mean depth (...), visible (...)."""
    a, b = pc[..., 0, :], pc[..., 1, :]
    near = view.near
    ok = (a[..., 2] > near) | (b[..., 2] > near)
    dz = np.where(np.abs(b[..., 2] - a[..., 2]) > 1e-12, b[..., 2] - a[..., 2], 1e-12)
    t = np.clip((near - a[..., 2]) / dz, 0.0, 1.0)[..., None]
    cut = a + t * (b - a)
    a2 = np.where((a[..., 2] < near)[..., None], cut, a)
    b2 = np.where((b[..., 2] < near)[..., None], cut, b)
    p = np.stack([a2, b2], axis=-2)
    p[..., 2] = np.maximum(p[..., 2], near)
    return view.uv(p), p[..., 2].mean(axis=-1), ok


class Renderer:
    """Renders one scenario's scene from the robot's camera."""

    def __init__(self, scene: Scene, camera: PinholeCamera, options: CameraOptions) -> None:
        if not isinstance(camera, PinholeCamera):
            raise ConfigError("the simulator renders pinhole cameras only", field="camera")
        self.scene, self.camera, self.options = scene, camera, options
        w, h = camera.width, camera.height
        self.xn = ((np.arange(w) - camera.cx) / camera.fx).astype(np.float32)
        self.yn = ((np.arange(h) - camera.cy) / camera.fy).astype(np.float32)
        self.floor_inv, self.background = self._background()
        self.panels = _split_walls(scene, options.panel)
        self.panel_centres = self.panels.corners.mean(axis=1)
        self.props = [figures.PropFigure(p) for p in scene.props]
        self.shirts: dict[int, Color] = {
            p.id: p.shirt for p in scene.scenario.people if p.shirt is not None
        }
        self.tiles = self._tiles()

    def _background(self) -> tuple[np.ndarray, np.ndarray]:
        """Floor inverse depth (H, W) float32 and the sky/floor background (H, W, 3)."""
        cam = self.camera
        R, t = cam.T_robot_camera[:3, :3], cam.T_robot_camera[:3, 3]
        n_c = R.T @ np.array([0.0, 0.0, 1.0])  # floor normal in the camera frame
        d_c = -t[2]  # floor plane n_c . p = d_c (the floor is t[2] below the camera)
        inv = (n_c[0] * self.xn[None, :] + n_c[1] * self.yn[:, None] + n_c[2]) / d_c
        inv = np.where(inv > 1e-6, inv, 0.0)
        rays = np.stack(np.broadcast_arrays(self.xn[None, :], self.yn[:, None], 1.0), -1)
        up = (rays @ R.T)[..., 2] / np.linalg.norm(rays, axis=-1)  # sine of the elevation
        sky_k = np.clip(up / 0.6, 0.0, 1.0)[..., None]
        sky = SKY_HORIZON * (1 - sky_k) + SKY_TOP * sky_k
        with np.errstate(divide="ignore"):
            dist = np.where(inv > 0, 1.0 / np.maximum(inv, 1e-9), np.inf)[..., None]
        fog = self.options.fog
        f = 1.0 - np.exp(-dist / fog) if fog > 0 else np.zeros_like(dist)
        floor = FLOOR_COLOR * (1 - f) + FOG * f
        img = np.where(inv[..., None] > 0, floor, sky)
        return inv.astype(np.float32), np.clip(img, 0, 255).astype(np.uint8)

    def _tiles(self) -> FloatArray:
        """(L, 2, 3) floor tile lines inside the scene bounds, map frame [m]."""
        s = self.options.tile
        if s <= 0:
            return np.zeros((0, 2, 3))
        x0, x1, y0, y1 = self.scene.bounds
        xs = np.arange(math.ceil(x0 / s), math.floor(x1 / s) + 1) * s
        ys = np.arange(math.ceil(y0 / s), math.floor(y1 / s) + 1) * s
        lines = [[[x, y0, 0.0], [x, y1, 0.0]] for x in xs]
        lines += [[[x0, y, 0.0], [x1, y, 0.0]] for y in ys]
        return np.array(lines, dtype=np.float64).reshape(-1, 2, 3)

    def _draw_tiles(self, canvas: Canvas, view: View) -> None:
        if len(self.tiles) == 0:
            return
        pc = view.to_cam(self.tiles)
        a, b = pc[:, 0], pc[:, 1]
        keep = (a[:, 2] > view.near) | (b[:, 2] > view.near)
        a, b = a[keep], b[keep]
        # Clip each line at the near plane, keeping the visible end.
        t = np.clip(
            (view.near - a[:, 2]) / np.where(b[:, 2] != a[:, 2], b[:, 2] - a[:, 2], 1), 0, 1
        )
        a2 = np.where((a[:, 2] < view.near)[:, None], a + t[:, None] * (b - a), a)
        b2 = np.where((b[:, 2] < view.near)[:, None], a + t[:, None] * (b - a), b)
        canvas.polylines(np.stack([view.uv(a2), view.uv(b2)], axis=1), (140, 133, 124), 1)

    def render(
        self,
        pose: Pose2D,
        people: Sequence[TruePerson],
        phases: Sequence[float] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(H, W, 3) uint8 RGB and (H, W) float32 depth [m] from the robot at ``pose``."""
        view = View(self.camera, pose.matrix4(), self.options.fog)
        canvas = Canvas(self.background, self.floor_inv, self.xn, self.yn)
        self._draw_tiles(canvas, view)
        items: list[tuple[float, int, Callable[[], None]]] = []
        items += self._panel_items(canvas, view)
        for prop in self.props:
            dist = float(np.linalg.norm(view.to_cam(prop.anchor)))
            items.append((dist, 1, _bind(prop.draw, canvas, view)))
        for i, person in enumerate(people):
            ph = float(phases[i]) if phases is not None else 0.0
            anchor = np.array([person.position[0], person.position[1], person.elevation + 0.9])
            dist = float(np.linalg.norm(view.to_cam(anchor)))
            # People stand on props (a ladder): draw them just after what is under them.
            if person.elevation > 0:
                dist -= 0.3
            shirt = self.shirts.get(int(person.id))
            items.append((dist, 2, _bind_person(canvas, view, person, ph, shirt)))
        items.sort(key=lambda it: (-it[0], it[1]))
        for _, _, draw in items:
            draw()
        return canvas.rgb, canvas.depth()

    def _panel_items(
        self, canvas: Canvas, view: View
    ) -> list[tuple[float, int, Callable[[], None]]]:
        P = self.panels
        pc = view.to_cam(P.corners)  # (P, 4, 3)
        z = pc[..., 2]
        tan_h = (self.camera.width / 2.0) / self.camera.fx
        tan_v = (self.camera.height / 2.0) / self.camera.fy
        x, y = pc[..., 0], pc[..., 1]
        vis = (z > view.near).any(axis=1)
        vis &= ~(x < -z * tan_h - 1e-6).all(axis=1) & ~(x > z * tan_h + 1e-6).all(axis=1)
        vis &= ~(y < -z * tan_v - 1e-6).all(axis=1) & ~(y > z * tan_v + 1e-6).all(axis=1)
        idx = np.flatnonzero(vis)
        if len(idx) == 0:
            return []
        centres = self.panel_centres[idx]
        dist = np.linalg.norm(centres - view.origin, axis=1)
        n = P.normals[idx]
        facing = np.sign(np.sum(n[:, :2] * (view.origin[:2] - centres[:, :2]), axis=1))
        n = n * np.where(facing == 0, 1.0, facing)[:, None]
        k = 0.62 + 0.38 * np.maximum(n @ LIGHT, 0.0)
        base = np.where(P.glass[idx, None], GLASS_COLOR, WALL_COLOR) * k[:, None]
        fog = np.zeros((len(idx), 1))
        if self.options.fog > 0:
            fog = (1.0 - np.exp(-dist / self.options.fog))[:, None]
        colors = np.clip(base * (1 - fog) + FOG * fog, 0, 255).astype(int)
        rod_uv, rod_z, rod_ok = _clip_rods(view, view.to_cam(P.rods[idx]))
        rod_px = P.rod_width[idx] * self.camera.fx / np.maximum(rod_z, view.near)
        rod_ok &= P.rod_width[idx] > 0
        rod_col = np.clip(P.rod_color[idx] * (1 - fog[..., None]) + FOG * fog[..., None], 0, 255)
        # One id per wall: its panels share the wall's plane.
        wall_ids: dict[int, int | None] = {}
        for w in np.unique(P.wall[idx]):
            first = int(idx[np.flatnonzero(P.wall[idx] == w)[0]])
            plane = plane_coefficients(pc[first])
            wall_ids[int(w)] = canvas.new_id(plane) if plane is not None else None
        alpha = self.options.glass_alpha
        near_ok = np.asarray((z[idx] >= view.near).all(axis=1), dtype=bool)
        uv_all = view.uv(np.where(near_ok[:, None, None], pc[idx], 1.0))
        items = []
        for j, i in enumerate(idx):
            oid = wall_ids[int(P.wall[i])]
            if oid is None:
                continue
            col = (int(colors[j, 0]), int(colors[j, 1]), int(colors[j, 2]))
            rods = [
                (rod_uv[j, r], float(rod_px[j, r]), tuple(int(c) for c in rod_col[j, r]))
                for r in range(rod_uv.shape[1])
                if rod_ok[j, r]
            ]
            if near_ok[j]:
                uv = uv_all[j]
            else:
                clipped = clip_near(pc[i], view.near)
                if len(clipped) < 3:
                    continue
                uv = view.uv(clipped)
            glass = bool(P.glass[i])
            item = _bind_panel(canvas, uv, col, oid, alpha if glass else None, rods)
            items.append((float(dist[j]), 0, item))
        return items


def _bind(fn: Callable[[Canvas, View], None], canvas: Canvas, view: View) -> Callable[[], None]:
    return lambda: fn(canvas, view)


def _bind_person(
    canvas: Canvas, view: View, person: TruePerson, phase: float, shirt: Color | None
) -> Callable[[], None]:
    return lambda: figures.draw_person(canvas, view, person, phase, shirt)


def _bind_panel(
    canvas: Canvas,
    uv: FloatArray,
    color: Color,
    oid: int,
    alpha: float | None,
    rods: list[tuple[FloatArray, float, tuple[int, ...]]],
) -> Callable[[], None]:
    def draw() -> None:
        if alpha is None:
            canvas.polygon(uv, color, oid, aa=False)  # big and mostly overdrawn: no AA
        else:
            canvas.blend(uv, color, alpha, oid)
        for r_uv, width, col in rods:
            canvas.line(r_uv[0], r_uv[1], width, col, None)  # type: ignore[arg-type]

    return draw
