"""How the camera draws props: boxes, plus what makes each kind recognisable.

A stepladder is an A-frame of rails and rungs with a top cap, a tripod three legs under a
camera whose lens points along the prop's front, a vending machine a red cabinet with a
lit display of cans, a coin panel and a slot, a plant a pot with a round bush; every other
kind is a shaded box. Thin parts are billboards in the depth image, box faces planes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from navcore.types import FloatArray
from navcore.world.canvas import Canvas, Color
from navcore.world.schema import PropSpec
from navcore.world.view import clip_near, plane_coefficients

if TYPE_CHECKING:
    from navcore.world.view import View

PROP_COLORS: dict[str, Color] = {
    "ladder": (190, 196, 204), "vending-machine": (196, 32, 38), "tripod": (30, 30, 32),
    "bucket": (40, 120, 210), "bench": (140, 95, 60), "table": (170, 130, 90),
    "plant": (60, 140, 60), "box": (180, 140, 95), "pillar": (185, 185, 190),
}  # fmt: skip


def _dark(c: Color, k: float = 0.7) -> Color:
    return (int(c[0] * k), int(c[1] * k), int(c[2] * k))


def _segment(
    view: View, a: FloatArray, b: FloatArray
) -> tuple[FloatArray, FloatArray, float] | None:
    """Project a map-frame segment, clipped at the near plane: (uv_a, uv_b, mean depth)."""
    pa, pb = view.to_cam(np.stack([a, b]))
    if pa[2] < view.near and pb[2] < view.near:
        return None
    if pa[2] < view.near:
        pa = pa + (view.near - pa[2]) / (pb[2] - pa[2]) * (pb - pa)
    elif pb[2] < view.near:
        pb = pb + (view.near - pb[2]) / (pa[2] - pb[2]) * (pa - pb)
    uv = view.uv(np.stack([pa, pb]))
    return uv[0], uv[1], float((pa[2] + pb[2]) / 2)


def draw_rod(
    canvas: Canvas,
    view: View,
    a: FloatArray,
    b: FloatArray,
    width: float,
    color: Color,
    oid: int | None,
) -> None:
    """A rod of ``width`` [m] between two map points."""
    seg = _segment(view, a, b)
    if seg is not None:
        ua, ub, z = seg
        canvas.line(ua, ub, width * view.cam.fx / z, color, oid)


class PropFigure:
    """A prop's box faces in the map frame and its kind-specific drawing."""

    def __init__(self, prop: PropSpec) -> None:
        self.prop = prop
        c, s = math.cos(prop.yaw), math.sin(prop.yaw)
        self.fwd, self.left = np.array([c, s, 0.0]), np.array([-s, c, 0.0])
        self.base = np.array([prop.center[0], prop.center[1], prop.elevation])
        sx, sy, sz = prop.size
        self.anchor = self.base + np.array([0.0, 0.0, sz / 2])
        self.color: Color = prop.color or PROP_COLORS.get(prop.kind, (170, 170, 170))
        self.faces = self.box_faces(np.zeros(3), (sx, sy, sz))
        if prop.kind == "vending-machine":
            self.decor, self.decor_colors = self._vending_decor()

    def hull(self, margin: float) -> FloatArray:
        """(8, 3) corners of the prop's box grown by ``margin`` [m] (all it draws is inside)."""
        sx, sy, sz = self.prop.size
        hx, hy = sx / 2 + margin, sy / 2 + margin
        return np.array(
            [
                self.local(x, y, z)
                for x in (-hx, hx)
                for y in (-hy, hy)
                for z in (-margin, sz + margin)
            ]
        )

    def local(self, x: float, y: float, z: float) -> FloatArray:
        return self.base + x * self.fwd + y * self.left + np.array([0.0, 0.0, z])

    def box_faces(
        self, offset: FloatArray, size: tuple[float, float, float]
    ) -> list[tuple[FloatArray, FloatArray, str]]:
        """Faces (corners (4, 3) map, outward normal (3,), name) of a box in the prop frame,
        offset (3,) = local (x, y, z) of its bottom centre."""
        hx, hy, sz = size[0] / 2, size[1] / 2, size[2]
        ox, oy, oz = offset

        def P(x: float, y: float, z: float) -> FloatArray:
            return self.local(ox + x, oy + y, oz + z)

        up = np.array([0.0, 0.0, 1.0])
        return [
            (np.array([P(hx, -hy, 0), P(hx, hy, 0), P(hx, hy, sz), P(hx, -hy, sz)]), self.fwd, "front"),
            (np.array([P(-hx, hy, 0), P(-hx, -hy, 0), P(-hx, -hy, sz), P(-hx, hy, sz)]), -self.fwd, "back"),
            (np.array([P(hx, hy, 0), P(-hx, hy, 0), P(-hx, hy, sz), P(hx, hy, sz)]), self.left, "left"),
            (np.array([P(-hx, -hy, 0), P(hx, -hy, 0), P(hx, -hy, sz), P(-hx, -hy, sz)]), -self.left, "right"),
            (np.array([P(hx, -hy, sz), P(hx, hy, sz), P(-hx, hy, sz), P(-hx, -hy, sz)]), up, "top"),
        ]  # fmt: skip

    def draw_box(
        self,
        canvas: Canvas,
        view: View,
        faces: list[tuple[FloatArray, FloatArray, str]],
        color: Color,
    ) -> dict[str, int]:
        """Paint the faces turned toward the camera; returns their ids by face name."""
        corners = np.stack([f[0] for f in faces])
        normals = np.stack([f[1] for f in faces])
        centres = corners.mean(axis=1)
        to_cam = view.origin - centres
        front = np.sum(normals * to_cam, axis=1) > 0
        pc = view.to_cam(corners)
        dist = np.linalg.norm(to_cam, axis=1)
        drawn: dict[str, int] = {}
        for k in np.flatnonzero(front):
            p = pc[k]
            if p[:, 2].max() < view.near:
                continue
            plane = plane_coefficients(p)
            if plane is None:
                continue
            if p[:, 2].min() < view.near:
                p = clip_near(p, view.near)
                if len(p) < 3:
                    continue
            oid = canvas.new_id(plane)
            canvas.polygon(view.uv(p), view.shade(color, normals[k], float(dist[k])), oid)
            drawn[faces[k][2]] = oid
        return drawn

    def draw(self, canvas: Canvas, view: View) -> None:
        kind = self.prop.kind
        if kind == "ladder":
            self._ladder(canvas, view)
        elif kind == "tripod":
            self._tripod(canvas, view)
        elif kind == "plant":
            self._plant(canvas, view)
        else:
            drawn = self.draw_box(canvas, view, self.faces, self.color)
            if kind == "vending-machine" and "front" in drawn:
                self._vending_front(canvas, view)

    def _vending_decor(self) -> tuple[FloatArray, list[Color]]:
        """Quads (Q, 4, 3) on the machine's front (display, cans, coin panel, slot)."""
        sx, sy, sz = self.prop.size
        x = sx / 2 + 0.005
        quads: list[tuple[float, float, float, float, float]] = []
        colors: list[Color] = []
        for (y0, y1, z0, z1), col in (
            ((-0.42 * sy, 0.2 * sy, 0.42 * sz, 0.93 * sz), (200, 225, 235)),
            ((0.25 * sy, 0.44 * sy, 0.45 * sz, 0.75 * sz), (60, 60, 66)),
            ((-0.38 * sy, 0.15 * sy, 0.1 * sz, 0.2 * sz), (25, 25, 28)),
            ((-0.5 * sy, 0.5 * sy, 0.95 * sz, 1.0 * sz), (250, 250, 250)),
        ):
            quads.append((x, y0, y1, z0, z1))
            colors.append(col)
        cans = [(230, 60, 50), (50, 110, 220), (240, 200, 50), (60, 170, 80), (240, 130, 40)]
        for row in range(4):
            z0 = (0.46 + 0.12 * row) * sz
            for k in range(5):
                y0 = (-0.38 + 0.11 * k) * sy
                quads.append((x + 0.002, y0, y0 + 0.07 * sy, z0, z0 + 0.08 * sz))
                colors.append(cans[(k + row) % 5])
        pts = np.array(
            [
                [
                    self.local(qx, y0, z0),
                    self.local(qx, y1, z0),
                    self.local(qx, y1, z1),
                    self.local(qx, y0, z1),
                ]
                for qx, y0, y1, z0, z1 in quads
            ]
        )
        return pts, colors

    def _vending_front(self, canvas: Canvas, view: View) -> None:
        pc = view.to_cam(self.decor)
        if pc[..., 2].min() < view.near:
            return
        uv = view.uv(pc)
        dist = float(np.linalg.norm(view.origin - self.anchor))
        for q, col in zip(uv, self.decor_colors, strict=True):
            canvas.paint(q, view.shade(col, None, dist))

    def _ladder(self, canvas: Canvas, view: View) -> None:
        sx, sy, sz = self.prop.size
        rail, col = 0.05, self.color
        dark = _dark(col, 0.75)
        dist = float(np.linalg.norm(view.origin - self.anchor))
        oid = canvas.billboard_id(max(float(view.to_cam(self.anchor)[2]), view.near))
        col, dark = view.shade(col, None, dist), view.shade(dark, None, dist)
        # Back legs first (they are farther from a climber's side), then the stepped side.
        for y in (-sy / 2, sy / 2):
            draw_rod(
                canvas, view, self.local(sx / 2, y, 0), self.local(0.06, y, sz), rail, dark, oid
            )
        for frac in (0.45,):
            z = frac * sz
            xa = -sx / 2 + (sx / 2 - 0.06) * frac
            xb = sx / 2 - (sx / 2 - 0.06) * frac
            for y in (-sy / 2, sy / 2):
                draw_rod(canvas, view, self.local(xa, y, z), self.local(xb, y, z), 0.02, dark, oid)
        for y in (-sy / 2, sy / 2):
            draw_rod(
                canvas, view, self.local(-sx / 2, y, 0), self.local(-0.06, y, sz), rail, col, oid
            )
        steps = int((sz - 0.15) / 0.28)
        for k in range(1, steps + 1):
            z = 0.28 * k
            xs = -sx / 2 + (sx / 2 - 0.06) * z / sz
            draw_rod(
                canvas, view, self.local(xs, -sy / 2, z), self.local(xs, sy / 2, z), 0.045, col, oid
            )
        top = self.box_faces(np.array([0.0, 0.0, sz - 0.07]), (0.22, sy + 0.04, 0.07))
        self.draw_box(canvas, view, top, (90, 95, 105))

    def _tripod(self, canvas: Canvas, view: View) -> None:
        sx, sy, sz = self.prop.size
        head = sz - 0.16
        oid = canvas.billboard_id(max(float(view.to_cam(self.anchor)[2]), view.near))
        r = min(sx, sy) / 2
        legs = []
        for ang in (math.radians(a) for a in (0.0, 120.0, 240.0)):
            foot = self.local(-r * math.cos(ang), r * math.sin(ang), 0.0)
            legs.append((float(np.linalg.norm(view.origin - foot)), foot))
        legs.sort(key=lambda t: -t[0])
        apex = self.local(0.0, 0.0, head - 0.05)
        for _, foot in legs:
            draw_rod(canvas, view, apex, foot, 0.03, (40, 40, 44), oid)
        draw_rod(canvas, view, apex, self.local(0, 0, head), 0.035, (60, 60, 64), oid)
        body = self.box_faces(np.array([-0.02, 0.0, head]), (0.13, 0.16, 0.11))
        self.draw_box(canvas, view, body, (35, 35, 38))
        # The lens points along the prop's front (at whoever is being photographed).
        lens_a, lens_b = self.local(0.045, 0, head + 0.055), self.local(0.13, 0, head + 0.055)
        draw_rod(canvas, view, lens_a, lens_b, 0.08, (20, 20, 22), oid)
        seg = _segment(view, lens_b, lens_b)
        if seg is not None and float(np.dot(self.fwd, view.origin - lens_b)) > 0:
            canvas.circle(seg[0], 0.03 * view.cam.fx / seg[2], (70, 90, 130), None)

    def _plant(self, canvas: Canvas, view: View) -> None:
        """A pot with a round bush of leaves on it."""
        sx, sy, sz = self.prop.size
        pot_h = 0.35 * sz
        pot = self.box_faces(np.zeros(3), (0.7 * sx, 0.7 * sy, pot_h))
        self.draw_box(canvas, view, pot, (170, 95, 60))
        centre = self.local(0.0, 0.0, pot_h + 0.36 * sz)
        pc = view.to_cam(centre[None])[0]
        if pc[2] < view.near:
            return
        uv = view.uv(pc[None])[0]
        px = view.cam.fx / pc[2]
        dist = float(np.linalg.norm(view.origin - centre))
        oid = canvas.billboard_id(float(pc[2]))
        r = 0.5 * max(sx, sy) * px
        for (dx, dy, k), col in zip(
            ((0.0, 0.15, 1.0), (-0.45, -0.1, 0.75), (0.45, -0.05, 0.75), (0.0, -0.45, 0.8)),
            ((50, 125, 55), (40, 110, 45), (60, 140, 60), (70, 150, 65)),
            strict=True,
        ):
            canvas.circle((uv[0] + dx * r, uv[1] - dy * r), k * r, view.shade(col, None, dist), oid)
