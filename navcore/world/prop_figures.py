"""How the camera draws props: boxes, plus what makes each kind recognisable.

A stepladder is an A-frame of rails and rungs with a top cap, a tripod three legs under a
camera whose lens points along the prop's front, a vending machine a red cabinet with a
lit display of cans, a coin panel and a slot, a plant a pot with a round bush; every other
kind is a shaded box. Thin parts are billboards in the depth image, box faces planes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from navcore.types import FloatArray
from navcore.world.canvas import SCALE, SHIFT, Canvas, Color
from navcore.world.schema import PropSpec
from navcore.world.view import FOG, LIGHT, clip_near, plane_coefficients

if TYPE_CHECKING:
    from navcore.world.view import View

PROP_COLORS: dict[str, Color] = {
    "ladder": (190, 196, 204), "vending-machine": (196, 32, 38), "tripod": (30, 30, 32),
    "bucket": (40, 120, 210), "bench": (140, 95, 60), "table": (170, 130, 90),
    "plant": (60, 140, 60), "box": (180, 140, 95), "pillar": (185, 185, 190),
}  # fmt: skip


_TRIPOD_WIDTHS = np.array([0.03, 0.03, 0.03, 0.035])  # legs, mast [m]
_VENDING_PANELS = 4
"""the vending machine's front: display, coin panel, slot, top band; then the cans"""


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


@dataclass(frozen=True)
class BoxFaces:
    """A box's five faces (no bottom) in the map frame, with what does not change between
    frames: corners, normals, centres and the Lambert factor of each face."""

    corners: FloatArray
    """(5, 4, 3) [m]"""
    normals: FloatArray
    """(5, 3) outward"""
    centres: FloatArray
    """(5, 3) [m]"""
    names: tuple[str, ...]
    lit: FloatArray
    """(5,) shading factor from the light"""

    @staticmethod
    def of(faces: list[tuple[FloatArray, FloatArray, str]]) -> BoxFaces:
        corners = np.stack([f[0] for f in faces])
        normals = np.stack([f[1] for f in faces])
        lit = 0.62 + 0.38 * np.maximum(normals @ LIGHT, 0.0)
        return BoxFaces(corners, normals, corners.mean(axis=1), tuple(f[2] for f in faces), lit)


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
        self.faces = BoxFaces.of(self.box_faces(np.zeros(3), (sx, sy, sz)))
        self._batch: FaceBatch | None = None
        if prop.kind == "vending-machine":
            self.decor, decor_colors = self._vending_decor()
            self.decor_colors = np.array(decor_colors, dtype=np.float64)
            # The panels one by one (the display before the cans on it), then the cans of
            # each colour in one fill (cans do not overlap each other).
            panels = [[k] for k in range(_VENDING_PANELS)]
            by_color: dict[Color, list[int]] = {}
            for k in range(_VENDING_PANELS, len(decor_colors)):
                by_color.setdefault(decor_colors[k], []).append(k)
            self.decor_fills = [np.array(g) for g in panels + list(by_color.values())]
        elif prop.kind == "ladder":
            self._init_ladder()
        elif prop.kind == "tripod":
            self._init_tripod()
        elif prop.kind == "plant":
            pot_h = 0.35 * sz
            self.pot = BoxFaces.of(self.box_faces(np.zeros(3), (0.7 * sx, 0.7 * sy, pot_h)))
            self.bush = self.local(0.0, 0.0, pot_h + 0.36 * sz)

    @property
    def boxes(self) -> list[tuple[BoxFaces, Color]]:
        """The boxes this prop paints, with their colours."""
        kind = self.prop.kind
        if kind == "ladder":
            return [(self.top, (90, 95, 105))]
        if kind == "tripod":
            return [(self.body, (35, 35, 38))]
        if kind == "plant":
            return [(self.pot, (170, 95, 60))]
        return [(self.faces, self.color)]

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

    def draw_box(self, canvas: Canvas, view: View, faces: BoxFaces, color: Color) -> dict[str, int]:
        """Paint the faces turned toward the camera; returns their ids by face name."""
        if self._batch is not None and id(faces) in self._batch.slot:
            return self._batch.draw(canvas, view, faces)
        to_cam = view.origin - faces.centres
        front = np.flatnonzero(np.einsum("ij,ij->i", faces.normals, to_cam) > 0)
        if len(front) == 0:
            return {}
        pc = view.to_cam(faces.corners[front])  # (F, 4, 3)
        z = pc[..., 2]
        near = view.near
        cam = view.cam
        zs = np.maximum(z, near)
        u, v = cam.fx * pc[..., 0] / zs + cam.cx, cam.fy * pc[..., 1] / zs + cam.cy
        fix = np.round(np.clip(np.stack([u, v], axis=-1), -1e5, 1e5) * SCALE).astype(np.int32)
        box = np.stack([u.min(axis=1), v.min(axis=1), u.max(axis=1), v.max(axis=1)], axis=1)
        dist = np.sqrt(np.einsum("ij,ij->i", to_cam[front], to_cam[front]))
        f = (1.0 - np.exp(-dist / view.fog))[:, None] if view.fog > 0 else np.zeros((len(front), 1))
        shade = np.array(color, dtype=np.float64) * (faces.lit[front, None] * (1.0 - f)) + FOG * f
        colors = np.clip(shade, 0, 255).astype(int).tolist()
        zmin, zmax = z.min(axis=1).tolist(), z.max(axis=1).tolist()
        drawn: dict[str, int] = {}
        for j, k in enumerate(front.tolist()):
            if zmax[j] < near:
                continue
            p = pc[j]
            plane = plane_coefficients(p)
            if plane is None:
                continue
            col = (colors[j][0], colors[j][1], colors[j][2])
            oid = _paint_face(canvas, view, p, plane, col, zmin[j] < near, box[j].tolist(), fix[j])
            if oid is not None:
                drawn[faces.names[k]] = oid
        return drawn

    def draw(self, canvas: Canvas, view: View, batch: FaceBatch | None = None) -> None:
        """Paint the prop; ``batch``: its boxes already projected with everyone else's."""
        self._batch = batch
        try:
            self._draw(canvas, view)
        finally:
            self._batch = None

    def _draw(self, canvas: Canvas, view: View) -> None:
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
        fix = np.rint(np.minimum(np.maximum(view.uv(pc), -1e5), 1e5) * SCALE).astype(np.int32)
        dist = float(np.linalg.norm(view.origin - self.anchor))
        f = 1.0 - math.exp(-dist / view.fog) if view.fog > 0 else 0.0
        colors = np.minimum(np.maximum(self.decor_colors * (1.0 - f) + FOG * f, 0), 255)
        colors = colors.astype(int).tolist()
        rgb, aa = canvas.rgb, cv2.LINE_AA
        for group in self.decor_fills:
            r, g, b = colors[group[0]]
            if len(group) == 1:
                cv2.fillConvexPoly(rgb, fix[group[0]], (r, g, b), aa, SHIFT)
            else:
                cv2.fillPoly(rgb, list(fix[group]), (r, g, b), aa, SHIFT)

    def _init_ladder(self) -> None:
        sx, sy, sz = self.prop.size
        rail = 0.05
        rods: list[tuple[FloatArray, FloatArray, float, int]] = []  # a, b, width, 0 dark/1 lit
        # Back legs first (they are farther from a climber's side), then the stepped side.
        for y in (-sy / 2, sy / 2):
            rods.append((self.local(sx / 2, y, 0), self.local(0.06, y, sz), rail, 0))
        frac = 0.45
        z = frac * sz
        xa, xb = -sx / 2 + (sx / 2 - 0.06) * frac, sx / 2 - (sx / 2 - 0.06) * frac
        for y in (-sy / 2, sy / 2):
            rods.append((self.local(xa, y, z), self.local(xb, y, z), 0.02, 0))
        for y in (-sy / 2, sy / 2):
            rods.append((self.local(-sx / 2, y, 0), self.local(-0.06, y, sz), rail, 1))
        for k in range(1, int((sz - 0.15) / 0.28) + 1):
            z = 0.28 * k
            xs = -sx / 2 + (sx / 2 - 0.06) * z / sz
            rods.append((self.local(xs, -sy / 2, z), self.local(xs, sy / 2, z), 0.045, 1))
        self.rods = np.array([[a, b] for a, b, _, _ in rods])
        self.rod_width = np.array([w for _, _, w, _ in rods])
        self.rod_lit = [lit for _, _, _, lit in rods]
        self.top = BoxFaces.of(
            self.box_faces(np.array([0.0, 0.0, sz - 0.07]), (0.22, sy + 0.04, 0.07))
        )

    def _ladder(self, canvas: Canvas, view: View) -> None:
        dist = float(np.linalg.norm(view.origin - self.anchor))
        oid = canvas.billboard_id(max(float(view.to_cam(self.anchor)[2]), view.near))
        col, dark = (
            view.shade(self.color, None, dist),
            view.shade(_dark(self.color, 0.75), None, dist),
        )
        colors = [col if lit else dark for lit in self.rod_lit]
        draw_rods(canvas, view, self.rods, self.rod_width, colors, oid)
        self.draw_box(canvas, view, self.top, (90, 95, 105))

    def _init_tripod(self) -> None:
        sx, sy, sz = self.prop.size
        head = sz - 0.16
        r = min(sx, sy) / 2
        self.feet = [
            self.local(-r * math.cos(ang), r * math.sin(ang), 0.0)
            for ang in (math.radians(a) for a in (0.0, 120.0, 240.0))
        ]
        self.apex = self.local(0.0, 0.0, head - 0.05)
        self.mast = self.local(0, 0, head)
        self.body = BoxFaces.of(self.box_faces(np.array([-0.02, 0.0, head]), (0.13, 0.16, 0.11)))
        self.lens = (self.local(0.045, 0, head + 0.055), self.local(0.13, 0, head + 0.055))
        self.tripod_points = np.array([self.anchor, *self.lens])
        self.feet_xy = [(float(f[0]), float(f[1])) for f in self.feet]
        self.tripod_rods = np.array([[self.apex, f] for f in self.feet] + [[self.apex, self.mast]])

    def _tripod(self, canvas: Canvas, view: View) -> None:
        # The anchor and the lens's ends projected together.
        pc = view.to_cam(self.tripod_points)
        oid = canvas.billboard_id(max(float(pc[0, 2]), view.near))
        ox, oy, _ = view.origin.tolist()
        order = sorted(range(3), key=lambda k: -math.hypot(ox - self.feet_xy[k][0],
                                                           oy - self.feet_xy[k][1]))  # fmt: skip
        rods = self.tripod_rods[[*order, 3]]
        draw_rods(canvas, view, rods, _TRIPOD_WIDTHS, [(40, 40, 44)] * 3 + [(60, 60, 64)], oid)
        self.draw_box(canvas, view, self.body, (35, 35, 38))
        # The lens points along the prop's front (at whoever is being photographed).
        (_, za), (_, zb) = pc[1:, 1:].tolist()
        lens_a, lens_b = self.lens
        if min(za, zb) < view.near:  # clipped at the near plane
            draw_rod(canvas, view, lens_a, lens_b, 0.08, (20, 20, 22), oid)
            seg = _segment(view, lens_b, lens_b)
            if seg is None:
                return
            uv_b, z_b = seg[0], seg[2]
        else:
            uv = view.uv(pc[1:])
            canvas.line(uv[0], uv[1], 0.08 * view.cam.fx / ((za + zb) / 2), (20, 20, 22), oid)
            uv_b, z_b = uv[1], zb
        fx, fy, _ = self.fwd.tolist()
        lx, ly, _ = lens_b.tolist()
        if fx * (ox - lx) + fy * (oy - ly) > 0:
            canvas.circle(uv_b, 0.03 * view.cam.fx / z_b, (70, 90, 130), None)

    def _plant(self, canvas: Canvas, view: View) -> None:
        """A pot with a round bush of leaves on it."""
        sx, sy, _ = self.prop.size
        self.draw_box(canvas, view, self.pot, (170, 95, 60))
        centre = self.bush
        pc = view.to_cam(centre[None])[0]
        if pc[2] < view.near:
            return
        cam = view.cam
        px = cam.fx / pc[2]
        u, v = cam.fx * pc[0] / pc[2] + cam.cx, cam.fy * pc[1] / pc[2] + cam.cy
        dist = float(np.linalg.norm(view.origin - centre))
        r = 0.5 * max(sx, sy) * px
        discs = [(u + dx * r, v - dy * r, k * r) for dx, dy, k in _BUSH]
        x0 = max(int(min(x - k for x, _, k in discs)) - 1, 0)
        y0 = max(int(min(y - k for _, y, k in discs)) - 1, 0)
        x1 = min(int(max(x + k for x, _, k in discs)) + 2, cam.width)
        y1 = min(int(max(y + k for _, y, k in discs)) + 2, cam.height)
        if x1 <= x0 or y1 <= y0:
            return
        oid = canvas.billboard_id(float(pc[2]))
        patch = canvas.open_patch(x0, y0, x1, y1)
        for (x, y, k), col in zip(discs, _BUSH_COLORS, strict=True):
            r, g, b = view.shade(col, None, dist)
            c = (round((x - x0) * SCALE), round((y - y0) * SCALE))
            cv2.circle(patch, c, round(max(k, 0.5) * SCALE), (r, g, b, 0), -1, cv2.LINE_AA, SHIFT)
        canvas.close_patch(patch, x0, y0, oid)


class FaceBatch:
    """The box faces of all props, projected together once per frame (``project``), then
    painted box by box in the painter's order (``draw``)."""

    def __init__(self, props: list[PropFigure]) -> None:
        self.slot: dict[int, int] = {}  # id of a BoxFaces -> index of its first face
        corners, normals, centres, lit, colors = [], [], [], [], []
        self._keep: list[BoxFaces] = []  # the slot keys stay alive
        for prop in props:
            for faces, color in prop.boxes:
                self.slot[id(faces)] = len(lit)
                self._keep.append(faces)
                corners.append(faces.corners)
                normals.append(faces.normals)
                centres.append(faces.centres)
                lit += faces.lit.tolist()
                colors += [color] * len(faces.corners)
        self.n = len(lit)
        if self.n:
            self.corners = np.concatenate(corners)
            self.normals = np.concatenate(normals)
            self.centres = np.concatenate(centres)
            self.lit_color = np.array(colors, dtype=np.float64) * np.array(lit)[:, None]

    def project(self, view: View) -> None:
        if self.n == 0:
            return
        to_cam = view.origin - self.centres
        self.front = (np.einsum("ij,ij->i", self.normals, to_cam) > 0).tolist()
        pc = view.to_cam(self.corners)  # (F, 4, 3)
        z = pc[..., 2]
        zs = np.maximum(z, view.near)
        uv = view.uv(pc, zs[..., None])
        self.fix = np.rint(np.minimum(np.maximum(uv, -1e5), 1e5) * SCALE).astype(np.int32)
        self.box = np.concatenate([uv.min(axis=1), uv.max(axis=1)], axis=1).tolist()
        dist = np.sqrt(np.einsum("ij,ij->i", to_cam, to_cam))
        f = (1.0 - np.exp(-dist / view.fog))[:, None] if view.fog > 0 else np.zeros((self.n, 1))
        colors = np.minimum(np.maximum(self.lit_color * (1.0 - f) + FOG * f, 0), 255)
        self.colors = colors.astype(int).tolist()
        self.zmin, self.zmax = z.min(axis=1).tolist(), z.max(axis=1).tolist()
        self.pc = pc

    def draw(self, canvas: Canvas, view: View, faces: BoxFaces) -> dict[str, int]:
        """``PropFigure.draw_box`` from the projected faces."""
        first = self.slot[id(faces)]
        near = view.near
        drawn: dict[str, int] = {}
        for j in range(first, first + len(faces.corners)):
            if not self.front[j] or self.zmax[j] < near:
                continue
            p = self.pc[j]
            plane = plane_coefficients(p)
            if plane is None:
                continue
            clipped = self.zmin[j] < near
            oid = _paint_face(
                canvas, view, p, plane, self.colors[j], clipped, self.box[j], self.fix[j]
            )
            if oid is not None:
                drawn[faces.names[j - first]] = oid
        return drawn


def _paint_face(
    canvas: Canvas,
    view: View,
    p: FloatArray,
    plane: Any,
    color: Color,
    clipped: bool,
    box: list[float],
    fix: Any,
) -> int | None:
    """Paint one box face (camera-frame corners ``p``); its id, or None when the near
    plane clips it away. A face crossing the near plane is clipped and drawn as a polygon;
    one in front of it uses its fixed-point corners ``fix`` inside the screen ``box``."""
    if clipped:
        p = clip_near(p, view.near)
        if len(p) < 3:
            return None
        oid = canvas.new_id(plane)
        canvas.polygon(view.uv(p), color, oid)
        return oid
    oid = canvas.new_id(plane)
    x0, y0, x1, y1 = box
    if canvas.grow(oid, x0, y0, x1, y1):
        canvas.fill(fix, color, oid)
    return oid


_BUSH = ((0.0, 0.15, 1.0), (-0.45, -0.1, 0.75), (0.45, -0.05, 0.75), (0.0, -0.45, 0.8))
_BUSH_COLORS = ((50, 125, 55), (40, 110, 45), (60, 140, 60), (70, 150, 65))


def draw_rods(
    canvas: Canvas,
    view: View,
    rods: FloatArray,
    widths: FloatArray,
    colors: list[Color],
    oid: int,
) -> None:
    """Rods (R, 2, 3) map frame of ``widths`` (R,) [m], one billboard object, painted in
    order into one patch of the frame (clipped at the near plane)."""
    pc = view.to_cam(rods)
    a, b = pc[:, 0], pc[:, 1]
    near = view.near
    za, zb = a[:, 2:], b[:, 2:]
    keep = ((za >= near) | (zb >= near))[:, 0]
    if not keep.any():
        return
    dz = np.where(zb != za, zb - za, 1.0)
    ends = np.empty_like(pc)  # (R, 2, 3)
    a = ends[:, 0] = np.where(za < near, a + (near - za) / dz * (b - a), a)
    ends[:, 1] = np.where(zb < near, b + (near - zb) / dz * (a - b), b)
    ends = ends[keep]
    cam = view.cam
    z = np.maximum(ends[..., 2:], near)
    uv = np.minimum(np.maximum(view.uv(ends, z), -1e5), 1e5)  # (K, 2, 2)
    thick = np.maximum(np.rint(widths[keep] * cam.fx / z[..., 0].mean(axis=1)), 1).astype(int)
    pad = float(thick.max()) / 2 + 1
    (u0, v0), (u1, v1) = uv.min(axis=(0, 1)).tolist(), uv.max(axis=(0, 1)).tolist()
    x0, y0 = max(int(u0 - pad), 0), max(int(v0 - pad), 0)
    x1, y1 = min(int(u1 + pad) + 2, cam.width), min(int(v1 + pad) + 2, cam.height)
    if x1 <= x0 or y1 <= y0:
        return
    fuv = np.rint((uv - np.array([x0, y0])) * SCALE).astype(int).tolist()
    patch = canvas.open_patch(x0, y0, x1, y1)
    line, aa = cv2.line, cv2.LINE_AA
    cols = [c for c, k in zip(colors, keep.tolist(), strict=True) if k]
    for (pa, pb), t, (r, g, bl) in zip(fuv, thick.tolist(), cols, strict=True):
        line(patch, pa, pb, (r, g, bl, 0), t, aa, SHIFT)
    canvas.close_patch(patch, x0, y0, oid)
