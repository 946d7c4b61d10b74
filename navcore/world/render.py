"""The simulated RGB camera: a painter's-algorithm renderer with an exact depth image.

The frame starts from a precomputed background (sky above the horizon, the floor below,
with its depth from the floor plane, which is fixed for a camera mounted on a robot
standing on a flat floor). Floor tiles are drawn as projected lines. Then every wall
panel (walls are split into short panels so that sorting by distance works), prop and
person is painted from the farthest to the nearest: walls and box faces as filled convex
polygons (clipped at the near plane), glass translucent, people and the thin parts of
props as projected 3D figures (``person_figure.py``, ``prop_figures.py``). The depth image comes from the object-id
image (``canvas.py``): each planar face's depth from its plane equation, billboards at
their distance.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from operator import itemgetter

import cv2
import numpy as np

from navcore.errors import ConfigError
from navcore.perception.camera import PinholeCamera, camera_mount
from navcore.types import FloatArray, Pose2D, TruePerson
from navcore.world.canvas import SCALE, SHIFT, Canvas, Color
from navcore.world.person_figure import Figures
from navcore.world.prop_figures import FaceBatch, PropFigure
from navcore.world.scene import Scene
from navcore.world.view import FOG, View
from navcore.world.walls import Box, WallFrame, paint_order, split_walls

IDS_PER_FRAME = 8192
"""ids always left for one frame's objects before the id buffer is cleared"""
FLOOR_COLOR = np.array([168, 160, 150], dtype=np.float64)
SKY_TOP, SKY_HORIZON = np.array([120, 160, 210.0]), np.array([215, 228, 240.0])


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


class FramePool:
    """The RGB and depth images handed out by the renderer, reused for a later frame once
    nothing else refers to them (a fresh pair costs page faults on every frame): a frame a
    caller keeps, or any view of it, is never painted over."""

    def __init__(self, size: int = 3) -> None:
        self.size = size
        self._pairs: list[tuple[np.ndarray, np.ndarray]] = []
        # What getrefcount says of an array that only a tuple holds (it counts its own
        # argument on some interpreters and not on others).
        probe = (np.empty(0),)
        self._free = sys.getrefcount(probe[0])

    def take(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A pair of images holding copies of ``rgb`` (H, W, 3) and ``depth`` (H, W), or
        (H, 1) for a depth that is the same along each row (written without reading a
        whole image)."""
        for pair in self._pairs:
            # Referenced only by the pool's tuple: free.
            if sys.getrefcount(pair[0]) <= self._free and sys.getrefcount(pair[1]) <= self._free:
                np.copyto(pair[0], rgb)
                np.copyto(pair[1], depth)
                return pair[0], pair[1]
        fresh = (rgb.copy(), np.array(np.broadcast_to(depth, rgb.shape[:2])))
        if len(self._pairs) < self.size:
            self._pairs.append(fresh)
        return fresh[0], fresh[1]


class Renderer:
    """Renders one scenario's scene from the robot's camera."""

    def __init__(self, scene: Scene, camera: PinholeCamera, options: CameraOptions) -> None:
        if not isinstance(camera, PinholeCamera):
            raise ConfigError("the simulator renders pinhole cameras only", field="camera")
        self.scene, self.camera, self.options = scene, camera, options
        w, h = camera.width, camera.height
        self.xn = ((np.arange(w) - camera.cx) / camera.fx).astype(np.float32)
        self.yn = ((np.arange(h) - camera.cy) / camera.fy).astype(np.float32)
        floor_inv, self.background = self._background()
        with np.errstate(divide="ignore"):
            self.floor_depth = np.float32(1.0) / floor_inv  # inf above the horizon
        # A level camera sees the floor at one depth along each row: a frame's depth image
        # starts as that column, broadcast.
        level = bool((self.floor_depth == self.floor_depth[:, :1]).all())
        self._floor_start = self.floor_depth[:, :1].copy() if level else self.floor_depth
        self.panels = split_walls(scene, options.panel)
        self.panel_centres = self.panels.corners.mean(axis=1)
        self.props = [PropFigure(p) for p in scene.props]
        self.prop_faces = FaceBatch(self.props)
        hulls = np.array([p.hull(0.15) for p in self.props]).reshape(-1, 3)
        anchors = np.array([p.anchor for p in self.props]).reshape(-1, 3)
        self.prop_points = np.concatenate([hulls, anchors])
        self.shirts: dict[int, Color] = {
            p.id: p.shirt for p in scene.scenario.people if p.shirt is not None
        }
        self.tiles = self._tiles()
        self._ids = np.zeros((h, w), dtype=np.uint16)
        self._next_id = 1  # the id buffer holds only ids below this (see Canvas)
        self._frames = FramePool()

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
        # Every tile line at once: clipped at the near plane, projected, drawn in one call.
        near = view.near
        pc = view.to_cam(self.tiles.reshape(-1, 3)).reshape(-1, 2, 3)
        pc = pc[(pc[:, 0, 2] >= near) | (pc[:, 1, 2] >= near)]
        if len(pc) == 0:
            return
        a, b = pc[:, 0], pc[:, 1]
        za, zb = a[:, 2:], b[:, 2:]
        with np.errstate(divide="ignore", invalid="ignore"):
            cut = a + (near - za) / (zb - za) * (b - a)  # where the line crosses the near plane
        ends = np.where(pc[..., 2:] < near, cut[:, None], pc)  # (L, 2, 3)
        z = np.maximum(ends[..., 2:], near)
        uv = view.uv(ends, z)
        pts = np.rint(np.minimum(np.maximum(uv * SCALE, -8e5), 8e5)).astype(np.int32)
        cv2.polylines(canvas.rgb, list(pts), False, (140, 133, 124), 1, cv2.LINE_8, SHIFT)

    def _prop_boxes(self, view: View) -> tuple[list[Box], list[float]]:
        """Screen boxes of the props (their boxes with a margin; the whole image for a prop
        reaching behind the near plane) and their painter's distances [m]."""
        k = len(self.props)
        if k == 0:
            return [], []
        pc = view.to_cam(self.prop_points)  # (8 K + K, 3): hull corners, then anchors
        dist = np.sqrt(np.einsum("ij,ij->i", pc[8 * k :], pc[8 * k :])).tolist()
        cam = view.cam
        hull = pc[: 8 * k].reshape(k, 8, 3)
        z = hull[..., 2]
        uv = view.uv(hull, np.maximum(z, view.near)[..., None])
        box = np.concatenate([uv.min(axis=1), uv.max(axis=1)], axis=1)
        box[(z < view.near).any(axis=1)] = (0.0, 0.0, float(cam.width), float(cam.height))
        return box.tolist(), dist

    def render(
        self,
        pose: Pose2D,
        people: Sequence[TruePerson],
        phases: Sequence[float] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(H, W, 3) uint8 RGB and (H, W) float32 depth [m] from the robot at ``pose``."""
        view = View(self.camera, pose.matrix4(), self.options.fog)
        # The id image stays inside the renderer: one buffer serves every frame, cleared
        # only when the ids run out (each frame's objects take ids after the last frame's).
        if self._next_id > 65535 - IDS_PER_FRAME:
            self._next_id = 1
        frame = self._frames.take(self.background, self._floor_start)
        canvas = Canvas(
            self.background,
            self.floor_depth,
            self.xn,
            self.yn,
            self._ids,
            self._next_id,
            frame,
        )
        del frame  # the canvas's references only, so that the pool sees who else holds it
        self._next_id = 65536  # until this frame is done: a frame that fails clears the buffer
        self._draw_tiles(canvas, view)
        walls = WallFrame(self.panels, self.panel_centres, view, self.options)
        self.prop_faces.project(view)
        # (-distance, kind, ref, screen box, wall); kind 0 panel, 1 prop, 2 person.
        items: list[tuple[float, int, int, Box, int]] = [
            (-dist, 0, p, box, walls.wall[p]) for dist, p, box in walls.items
        ]
        boxes, dists = self._prop_boxes(view)
        for k, (box, dist) in enumerate(zip(boxes, dists, strict=True)):
            items.append((-dist, 1, k, box, -1))
        shirts = [self.shirts.get(int(p.id)) for p in people]
        phases = phases if phases is not None else [0.0] * len(people)
        figures = Figures(view, people, phases, shirts)
        for i, (person, dist) in enumerate(zip(people, figures.distance, strict=True)):
            # People stand on props (a ladder): draw them just after what is under them.
            if person.elevation > 0:
                dist -= 0.3
            box = figures.box[i] if figures.visible[i] else (-1.0, -1.0, -1.0, -1.0)
            items.append((-dist, 2, i, box, -1))
        items.sort(key=itemgetter(0, 1))  # far to near; at one distance by kind
        for kind, ref in paint_order([(it[1], it[2], it[3], it[4]) for it in items]):
            if kind == 0:
                walls.draw_group(canvas, ref, self.options)  # type: ignore[arg-type]
            elif kind == 1:
                self.props[ref].draw(canvas, view, self.prop_faces)  # type: ignore[index]
            else:
                figures.draw(canvas, ref)  # type: ignore[arg-type]
        self._next_id = canvas.next_id
        return canvas.rgb, canvas.depth()
