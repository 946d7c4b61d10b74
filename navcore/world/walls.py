"""Walls for the camera: cut into panels (so that sorting by distance orders them right
against the people and props in front of them), with glass frames and skirting as rods,
and turned into painter's items for one frame."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from navcore.types import FloatArray
from navcore.world.canvas import Canvas, Color
from navcore.world.scene import Scene
from navcore.world.view import FOG, LIGHT, View, clip_near, plane_coefficients

if TYPE_CHECKING:
    from navcore.world.render import CameraOptions

WALL_COLOR = (214, 206, 190)
GLASS_COLOR = (150, 200, 225)


@dataclass(frozen=True)
class WallPanels:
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


def split_walls(scene: Scene, panel: float) -> WallPanels:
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
    return WallPanels(
        corners=np.array(corners, dtype=np.float64).reshape(-1, 4, 3),
        normals=np.array(normals, dtype=np.float64).reshape(-1, 3),
        glass=np.array(glass, dtype=bool),
        wall=np.array(wall, dtype=np.int64),
        rods=np.array(rods, dtype=np.float64).reshape(-1, 4, 2, 3),
        rod_width=np.array(widths, dtype=np.float64).reshape(-1, 4),
        rod_color=np.array(colors, dtype=np.float64).reshape(-1, 4, 3),
    )


def clip_rods(view: View, pc: FloatArray) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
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


def panel_items(
    panels: WallPanels, centres: FloatArray, canvas: Canvas, view: View, options: CameraOptions
) -> list[tuple[float, int, Callable[[], None]]]:
    """Painter's items (distance, order, draw) for the wall panels in view; one object id
    per wall, since its panels share the wall's plane."""
    P = panels
    pc = view.to_cam(P.corners)  # (P, 4, 3)
    z = pc[..., 2]
    tan_h = (view.cam.width / 2.0) / view.cam.fx
    tan_v = (view.cam.height / 2.0) / view.cam.fy
    x, y = pc[..., 0], pc[..., 1]
    vis = (z > view.near).any(axis=1)
    vis &= ~(x < -z * tan_h - 1e-6).all(axis=1) & ~(x > z * tan_h + 1e-6).all(axis=1)
    vis &= ~(y < -z * tan_v - 1e-6).all(axis=1) & ~(y > z * tan_v + 1e-6).all(axis=1)
    idx = np.flatnonzero(vis)
    if len(idx) == 0:
        return []
    mid = centres[idx]
    dist = np.linalg.norm(mid - view.origin, axis=1)
    n = P.normals[idx]
    facing = np.sign(np.sum(n[:, :2] * (view.origin[:2] - mid[:, :2]), axis=1))
    n = n * np.where(facing == 0, 1.0, facing)[:, None]
    k = 0.62 + 0.38 * np.maximum(n @ LIGHT, 0.0)
    base = np.where(P.glass[idx, None], GLASS_COLOR, WALL_COLOR) * k[:, None]
    fog = np.zeros((len(idx), 1))
    if options.fog > 0:
        fog = (1.0 - np.exp(-dist / options.fog))[:, None]
    colors = np.clip(base * (1 - fog) + FOG * fog, 0, 255).astype(int)
    rod_uv, rod_z, rod_ok = clip_rods(view, view.to_cam(P.rods[idx]))
    rod_px = P.rod_width[idx] * view.cam.fx / np.maximum(rod_z, view.near)
    rod_ok &= P.rod_width[idx] > 0
    rod_col = np.clip(P.rod_color[idx] * (1 - fog[..., None]) + FOG * fog[..., None], 0, 255)
    # One id per wall: its panels share the wall's plane.
    wall_ids: dict[int, int | None] = {}
    for w in np.unique(P.wall[idx]):
        first = int(idx[np.flatnonzero(P.wall[idx] == w)[0]])
        plane = plane_coefficients(pc[first])
        wall_ids[int(w)] = canvas.new_id(plane) if plane is not None else None
    alpha = options.glass_alpha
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
