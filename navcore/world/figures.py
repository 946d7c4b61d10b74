"""How the camera draws people and props, as projected 3D figures.

A person is a small articulated figure in their body frame (x forward, y left, z up from
the feet): legs, a box torso in a shirt colour, arms posed by activity (a phone at the ear,
hands at a tripod camera, an arm up wiping glass with a cloth, a hand on the hip posing),
and a head whose hair is at the back and whose face (eyes, nose) is at the front, so that
which way someone faces can be read from any side. Parts are painted far to near. The
figure is a billboard for the depth image (one depth, at the chest).

Props are boxes; their kind adds what makes them recognisable: a stepladder is an A-frame
of rails and rungs, a tripod three legs under a camera with a lens pointing at its front,
a vending machine a red cabinet with a lit display of cans and a coin panel.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import cv2
import numpy as np

from navcore.types import FloatArray, TruePerson
from navcore.world.canvas import Canvas, Color
from navcore.world.schema import PropSpec

if TYPE_CHECKING:
    from navcore.world.render import View

SHIRTS = [(200, 45, 45), (45, 95, 200), (45, 150, 75), (235, 160, 35), (135, 65, 165),
          (35, 160, 170), (225, 225, 225), (240, 205, 45), (235, 110, 150), (90, 90, 95)]  # fmt: skip
TROUSERS = [(40, 42, 60), (75, 75, 82), (32, 52, 95), (125, 105, 75), (25, 25, 28)]
SKIN = [(236, 190, 152), (205, 152, 112), (160, 110, 78), (115, 78, 54)]
HAIR = [(45, 32, 26), (95, 62, 32), (22, 22, 24), (165, 125, 65), (120, 40, 30)]
PROP_COLORS: dict[str, Color] = {
    "ladder": (190, 196, 204), "vending-machine": (196, 32, 38), "tripod": (30, 30, 32),
    "bucket": (40, 120, 210), "bench": (140, 95, 60), "table": (170, 130, 90),
    "plant": (60, 140, 60), "box": (180, 140, 95), "pillar": (185, 185, 190),
}  # fmt: skip

# Body-frame joints of a 1.7 m person [m]: x forward, y left, z up.
_BASE = {
    "hip_l": (0.0, 0.09, 0.88), "hip_r": (0.0, -0.09, 0.88),
    "foot_l": (0.0, 0.11, 0.03), "foot_r": (0.0, -0.11, 0.03),
    "sh_l": (0.0, 0.2, 1.42), "sh_r": (0.0, -0.2, 1.42),
    "el_l": (0.0, 0.24, 1.14), "el_r": (0.0, -0.24, 1.14),
    "ha_l": (0.02, 0.25, 0.88), "ha_r": (0.02, -0.25, 0.88),
    "neck": (0.0, 0.0, 1.46), "head": (0.0, 0.0, 1.6),
}  # fmt: skip
_POSES: dict[str, dict[str, tuple[float, float, float]]] = {
    "phoning": {"el_r": (0.12, -0.25, 1.24), "ha_r": (0.03, -0.12, 1.56)},
    "photographing": {
        "el_l": (0.18, 0.22, 1.3),
        "ha_l": (0.3, 0.07, 1.47),
        "el_r": (0.18, -0.22, 1.3),
        "ha_r": (0.3, -0.07, 1.47),
        "head": (0.04, 0.0, 1.59),
    },
    "posing": {
        "el_l": (-0.02, 0.36, 1.15),
        "ha_l": (0.0, 0.2, 0.96),
        "el_r": (0.05, -0.34, 1.58),
        "ha_r": (0.1, -0.3, 1.84),
        "foot_l": (0.08, 0.16, 0.03),
    },
    "wiping": {
        "el_r": (0.22, -0.22, 1.62),
        "ha_r": (0.45, -0.16, 1.88),
        "el_l": (0.15, 0.25, 1.16),
        "ha_l": (0.3, 0.2, 1.05),
    },
    "queuing": {
        "el_l": (0.06, 0.23, 1.13),
        "ha_l": (0.17, 0.05, 0.98),
        "el_r": (0.06, -0.23, 1.13),
        "ha_r": (0.17, -0.05, 0.98),
    },
    "talking": {"el_r": (0.1, -0.25, 1.16), "ha_r": (0.3, -0.16, 1.26)},
}
_NAMES = list(_BASE)


def _dark(c: Color, k: float = 0.7) -> Color:
    return (int(c[0] * k), int(c[1] * k), int(c[2] * k))


def _joints(person: TruePerson, phase: float) -> dict[str, tuple[float, float, float]]:
    j = dict(_BASE)
    j.update(_POSES.get(person.activity, {}))
    if float(np.hypot(*person.velocity)) > 0.05:
        s = math.sin(phase)
        for side, sign in (("l", 1.0), ("r", -1.0)):
            fx, fy, fz = j[f"foot_{side}"]
            j[f"foot_{side}"] = (fx + 0.22 * sign * s, fy, fz)
            if person.activity not in _POSES or f"ha_{side}" not in _POSES[person.activity]:
                hx, hy, hz = j[f"ha_{side}"]
                ex, ey, ez = j[f"el_{side}"]
                j[f"ha_{side}"] = (hx - 0.2 * sign * s, hy, hz)
                j[f"el_{side}"] = (ex - 0.08 * sign * s, ey, ez)
    return j


def _to_map(person: TruePerson, local: FloatArray) -> FloatArray:
    """(N, 3) body-frame points -> map frame."""
    c, s = math.cos(person.heading), math.sin(person.heading)
    k = person.height / 1.7
    x, y, z = local[:, 0], local[:, 1], local[:, 2] * k
    return np.stack(
        [
            person.position[0] + c * x - s * y,
            person.position[1] + s * x + c * y,
            person.elevation + z,
        ],
        axis=1,
    )


# Torso outline: hips narrower than the shoulders, rounded shoulders; depth +-0.1 m.
_TORSO = np.array(
    [
        [x, y, z]
        for x in (-0.1, 0.1)
        for y, z in ((-0.16, 0.86), (0.16, 0.86), (-0.2, 1.38), (0.2, 1.38), (-0.15, 1.47),
                     (0.15, 1.47))
    ]
)  # fmt: skip
# Offsets from the head centre: face and hair centres, eyes, nose, mouth.
_HEAD = np.array([[0.03, 0.0, 0.0], [-0.035, 0.0, 0.015], [0.095, 0.04, 0.02],
                  [0.095, -0.04, 0.02], [0.11, 0.0, -0.015], [0.1, 0.0, -0.055]])  # fmt: skip
_N = len(_NAMES)
_NT = len(_TORSO)


def draw_person(
    canvas: Canvas, view: View, person: TruePerson, phase: float, shirt: Color | None = None
) -> None:
    """Paint one person; ``phase`` is their gait phase [rad], ``shirt`` an RGB override."""
    pid = int(person.id)
    j = _joints(person, phase)
    joints = np.array([j[n] for n in _NAMES])
    local = np.vstack([joints, _TORSO, np.array(j["head"]) + _HEAD])
    pc = view.to_cam(_to_map(person, local))
    z = pc[:, 2]
    if z.min() < view.near:
        return
    uv_arr = view.uv(pc)
    lo, hi = uv_arr.min(axis=0), uv_arr.max(axis=0)
    chest = float(z[_N : _N + _NT].mean())
    px = person.height / 1.7 * view.cam.fx / chest  # pixels per metre at the chest
    oid = canvas.billboard_id(chest)
    pad = 0.15 * px
    if not canvas.grow(oid, lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad):
        return
    uv = uv_arr.tolist()
    P = dict(zip(_NAMES, uv[:_N], strict=True))
    Z = dict(zip(_NAMES, z[:_N].tolist(), strict=True))
    face_uv, hair_uv, eye_l, eye_r, nose, mouth = uv[_N + _NT :]
    face_z, hair_z, eye_lz, eye_rz = z[_N + _NT : _N + _NT + 4].tolist()
    shade = view.shade  # with no normal: the fog only
    shirt_c = shade(shirt or SHIRTS[pid % len(SHIRTS)], None, chest)
    trousers = shade(TROUSERS[pid % len(TROUSERS)], None, chest)
    skin = shade(SKIN[(pid * 7 + 1) % len(SKIN)], None, chest)
    hair = shade(HAIR[(pid * 3 + 2) % len(HAIR)], None, chest)
    parts = [
        ((Z["hip_l"] + Z["foot_l"]) / 2, 0),
        ((Z["hip_r"] + Z["foot_r"]) / 2, 1),
        ((Z["sh_l"] + Z["ha_l"]) / 2, 2),
        ((Z["sh_r"] + Z["ha_r"]) / 2, 3),
        (chest, 4),
        (Z["head"] - 0.01, 5),
    ]
    parts.sort(key=lambda q: -q[0])
    line, circle = canvas.line, canvas.circle
    for _, what in parts:
        if what < 2:
            sd = "lr"[what]
            line(P[f"hip_{sd}"], P[f"foot_{sd}"], 0.13 * px, trousers, oid, track=False)
            if px > 40:  # shoes and hands are sub-pixel further away
                circle(P[f"foot_{sd}"], 0.055 * px, (35, 30, 30), None)
        elif what < 4:
            sd = "lr"[what - 2]
            line(P[f"sh_{sd}"], P[f"el_{sd}"], 0.09 * px, shirt_c, oid, track=False)
            line(P[f"el_{sd}"], P[f"ha_{sd}"], 0.075 * px, skin, oid, track=False)
            if px > 40:
                circle(P[f"ha_{sd}"], 0.045 * px, skin, None)
            if sd == "r":
                _held(canvas, person.activity, P["ha_r"], px)
        elif what == 4:
            hull = cv2.convexHull(uv_arr[_N : _N + _NT].astype(np.float32)).reshape(-1, 2)
            canvas.polygon(hull.astype(np.float64), shirt_c, oid, track=False)
        else:
            line(P["neck"], P["head"], 0.08 * px, skin, oid, track=False)
            discs = [(face_z, face_uv, skin, 0.1), (hair_z, hair_uv, hair, 0.108)]
            discs.sort(key=lambda q: -q[0])
            for _, c_uv, col, r in discs:
                circle(c_uv, r * px, col, oid, track=False)
            if face_z < hair_z and px > 30:  # the face is toward the camera
                for ez, e_uv in ((eye_lz, eye_l), (eye_rz, eye_r)):
                    if ez < Z["head"] + 0.02:
                        circle(e_uv, 0.016 * px, (25, 25, 30), None)
                circle(nose, 0.022 * px, _dark(skin, 0.85), None)
                m = 0.02 * px
                line(
                    (mouth[0] - m, mouth[1]),
                    (mouth[0] + m, mouth[1]),
                    0.012 * px,
                    (150, 60, 60),
                    None,
                )


def _held(canvas: Canvas, activity: str, hand: list[float], px: float) -> None:
    """Small things in the right hand: a phone, a cloth."""
    if activity == "phoning":
        w, h, col = 0.035 * px, 0.06 * px, (20, 20, 25)
    elif activity == "wiping":
        w, h, col = 0.07 * px, 0.07 * px, (250, 225, 70)
    else:
        return
    x, y = hand
    canvas.paint(np.array([[x - w, y - h], [x + w, y - h], [x + w, y + h], [x - w, y + h]]), col)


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
        from navcore.world.render import clip_near, plane_coefficients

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
