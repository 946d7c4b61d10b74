"""How the camera draws a person, as a projected 3D figure.

A person is a small articulated figure in their body frame (x forward, y left, z up from
the feet): legs, a torso in a shirt colour, arms posed by activity (a phone at the ear,
hands at a tripod camera, an arm up wiping glass with a cloth, a hand on the hip posing),
and a head whose hair is at the back and whose face (eyes, nose) is at the front, so that
which way someone faces can be read from any side. Parts are painted far to near; walkers
swing their legs and arms with their gait phase. The figure is a billboard for the depth
image (one depth, at the chest).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import cv2
import numpy as np

from navcore.types import FloatArray, TruePerson
from navcore.world.canvas import Canvas, Color

if TYPE_CHECKING:
    from navcore.world.view import View

SHIRTS = [(200, 45, 45), (45, 95, 200), (45, 150, 75), (235, 160, 35), (135, 65, 165),
          (35, 160, 170), (225, 225, 225), (240, 205, 45), (235, 110, 150), (90, 90, 95)]  # fmt: skip
TROUSERS = [(40, 42, 60), (75, 75, 82), (32, 52, 95), (125, 105, 75), (25, 25, 28)]
SKIN = [(236, 190, 152), (205, 152, 112), (160, 110, 78), (115, 78, 54)]
HAIR = [(45, 32, 26), (95, 62, 32), (22, 22, 24), (165, 125, 65), (120, 40, 30)]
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
