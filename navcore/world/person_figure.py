"""How the camera draws people, as projected 3D figures.

A person is a small articulated figure in their body frame (x forward, y left, z up from
the feet): legs, a torso in a shirt colour, arms posed by activity (a phone at the ear,
hands at a tripod camera, an arm up wiping glass with a cloth, a hand on the hip posing),
and a head whose hair is at the back and whose face (eyes, nose) is at the front, so that
which way someone faces can be read from any side. Parts are painted far to near; walkers
swing their legs and arms with their gait phase. The figure is a billboard for the depth
image (one depth, at the chest).

The geometry of everyone in view (joints, limb outlines, disc centres and radii, colours,
the order of the parts) is computed in one vectorised pass per frame (``Figures``); each
person is then painted with a handful of fills into a small RGBA patch of the frame, whose
coverage becomes the person's pixels in the object-id image (one fill per part instead of
one for the colour and one for the id).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import cv2
import numpy as np

from navcore.types import FloatArray, TruePerson
from navcore.world.canvas import SCALE, SHIFT, Canvas, Color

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
_J = {n: i for i, n in enumerate(_NAMES)}
_N = len(_NAMES)

# Torso outline: hips narrower than the shoulders, rounded shoulders; depth +-0.1 m.
_TORSO = np.array(
    [
        [x, y, z]
        for x in (-0.1, 0.1)
        for y, z in ((-0.16, 0.86), (0.16, 0.86), (-0.2, 1.38), (0.2, 1.38), (-0.15, 1.47),
                     (0.15, 1.47))
    ]
)  # fmt: skip
_NT = len(_TORSO)
# Offsets from the head centre: face and hair centres, eyes, nose, mouth.
_HEAD = np.array([[0.03, 0.0, 0.0], [-0.035, 0.0, 0.015], [0.095, 0.04, 0.02],
                  [0.095, -0.04, 0.02], [0.11, 0.0, -0.015], [0.1, 0.0, -0.055]])  # fmt: skip
_FACE, _HAIR, _EYE_L, _EYE_R, _NOSE, _MOUTH = range(_N + _NT, _N + _NT + 6)

# Limbs as (from joint, to joint, width [m]): legs, upper arm and forearm per side, neck.
_LIMBS = [("hip_l", "foot_l", 0.13), ("hip_r", "foot_r", 0.13),
          ("sh_l", "el_l", 0.09), ("el_l", "ha_l", 0.075),
          ("sh_r", "el_r", 0.09), ("el_r", "ha_r", 0.075), ("neck", "head", 0.08)]  # fmt: skip
_LIMB_A = np.array([_J[a] for a, _, _ in _LIMBS])
_LIMB_B = np.array([_J[b] for _, b, _ in _LIMBS])
_LIMB_W = np.array([w for _, _, w in _LIMBS])
# Discs as (point, radius [m]): shoes, hands, face, hair, eyes, nose.
_DISC_P = np.array([_J["foot_l"], _J["foot_r"], _J["ha_l"], _J["ha_r"], _FACE, _HAIR,
                    _EYE_L, _EYE_R, _NOSE])  # fmt: skip
_DISC_R = np.array([0.055, 0.055, 0.045, 0.045, 0.1, 0.108, 0.016, 0.016, 0.022])
_SHOE_L, _SHOE_R, _HAND_L, _HAND_R, _D_FACE, _D_HAIR, _D_EYE_L, _D_EYE_R, _D_NOSE = range(9)
_SHOE, _MOUTH_C, _EYE_C = (35, 30, 30, 255), (150, 60, 60, 255), (25, 25, 30, 255)
_FOG = np.array([200.0, 205.0, 210.0])


def _pose_arrays() -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
    """Per activity: joints (J, 3) standing still, and the gait swing (J, 3) that a walker
    adds times the sine of their phase (feet, and the hands and elbows the pose leaves
    free)."""
    poses, swings = {}, {}
    for act in [*_POSES, ""]:
        j = dict(_BASE)
        j.update(_POSES.get(act, {}))
        poses[act] = np.array([j[n] for n in _NAMES])
        sw = np.zeros((_N, 3))
        for side, sign in (("l", 1.0), ("r", -1.0)):
            sw[_J[f"foot_{side}"], 0] = 0.22 * sign
            if f"ha_{side}" not in _POSES.get(act, {}):
                sw[_J[f"ha_{side}"], 0] = -0.2 * sign
                sw[_J[f"el_{side}"], 0] = -0.08 * sign
        swings[act] = sw
    return poses, swings


_POSE_J, _SWING_J = _pose_arrays()


def _dark(c: Color, k: float = 0.7) -> Color:
    return (int(c[0] * k), int(c[1] * k), int(c[2] * k))


def body_points(people: Sequence[TruePerson], phases: Sequence[float]) -> FloatArray:
    """(N, P, 3) map-frame points of everyone's figure: joints, torso outline, head
    features (in the order of ``_NAMES``, ``_TORSO``, ``_HEAD``)."""
    n = len(people)
    joints = np.empty((n, _N, 3))
    heading, scale, origin = np.empty(n), np.empty(n), np.empty((n, 3))
    for i, p in enumerate(people):
        act = p.activity if p.activity in _POSES else ""
        vx, vy = float(p.velocity[0]), float(p.velocity[1])
        if vx * vx + vy * vy > 0.05 * 0.05:
            joints[i] = _POSE_J[act] + math.sin(phases[i]) * _SWING_J[act]
        else:
            joints[i] = _POSE_J[act]
        heading[i], scale[i] = p.heading, p.height / 1.7
        origin[i] = (p.position[0], p.position[1], p.elevation)
    head = joints[:, _J["head"]][:, None, :] + _HEAD[None]
    local = np.concatenate([joints, np.broadcast_to(_TORSO, (n, _NT, 3)), head], axis=1)
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    x, y = local[..., 0], local[..., 1]
    out = np.empty_like(local)
    out[..., 0] = origin[:, 0, None] + c * x - s * y
    out[..., 1] = origin[:, 1, None] + s * x + c * y
    out[..., 2] = origin[:, 2, None] + local[..., 2] * scale[:, None]
    return out


class Figures:
    """Everyone's projected figure in one frame, ready to paint person by person."""

    def __init__(
        self,
        view: View,
        people: Sequence[TruePerson],
        phases: Sequence[float],
        shirts: Sequence[Color | None],
    ) -> None:
        self.people = people
        n = len(people)
        self.visible = np.zeros(n, dtype=bool)
        if n == 0:
            return
        pc = view.to_cam(body_points(people, phases))  # (N, P, 3)
        z = pc[..., 2]
        ok = z.min(axis=1) >= view.near
        zs = np.where(ok[:, None], z, 1.0)
        cam = view.cam
        uv = np.stack([cam.fx * pc[..., 0] / zs + cam.cx, cam.fy * pc[..., 1] / zs + cam.cy], -1)
        chest = zs[:, _N : _N + _NT].mean(axis=1)
        heights = np.array([p.height for p in people])
        px = heights / 1.7 * cam.fx / chest  # pixels per metre at the chest
        # The patch each figure is painted in: its outline plus a margin, inside the image.
        pad = 0.15 * px
        lo = uv.min(axis=1) - pad[:, None]
        hi = uv.max(axis=1) + pad[:, None]
        x0 = np.clip(np.floor(lo[:, 0]), 0, cam.width).astype(int)
        y0 = np.clip(np.floor(lo[:, 1]), 0, cam.height).astype(int)
        x1 = np.clip(np.ceil(hi[:, 0]) + 2, 0, cam.width).astype(int)
        y1 = np.clip(np.ceil(hi[:, 1]) + 2, 0, cam.height).astype(int)
        ok &= (x1 > x0) & (y1 > y0)
        self.visible = ok
        self.chest = chest.tolist()
        self.px = px.tolist()
        self.box = np.stack([x0, y0, x1, y1], axis=1).tolist()
        # Fixed-point pixels relative to each patch's corner.
        corner = np.stack([x0, y0], axis=1)[:, None, :]
        fix = np.clip((uv - corner) * SCALE, -1e5, 1e5)
        # Limbs as thick segments with rounded (octagonal) ends.
        a, b = fix[:, _LIMB_A], fix[:, _LIMB_B]  # (N, L, 2)
        d = b - a
        length = np.maximum(np.hypot(d[..., 0], d[..., 1]), 1e-9)
        half = np.maximum(_LIMB_W[None] * px[:, None], 1.0) * (SCALE / 2)
        u = d / length[..., None] * half[..., None]
        nrm = np.stack([-u[..., 1], u[..., 0]], -1)
        k = math.sqrt(0.5)
        outline = [a + nrm, b + nrm, b + k * (nrm + u), b + u, b + k * (u - nrm), b - nrm]
        outline += [a - nrm, a - k * (nrm + u), a - u, a + k * (nrm - u)]
        self.limbs = np.round(np.stack(outline, axis=2)).astype(np.int32)  # (N, L, 10, 2)
        # The mouth: a short horizontal bar.
        m = fix[:, _MOUTH]
        mw, mh = 0.02 * px * SCALE, np.maximum(0.006 * px, 0.5) * SCALE
        self.mouth = np.round(
            np.stack(
                [
                    np.stack([m[:, 0] - mw, m[:, 1] - mh], -1),
                    np.stack([m[:, 0] + mw, m[:, 1] - mh], -1),
                    np.stack([m[:, 0] + mw, m[:, 1] + mh], -1),
                    np.stack([m[:, 0] - mw, m[:, 1] + mh], -1),
                ],
                axis=1,
            )
        ).astype(np.int32)  # (N, 4, 2)
        self.disc_c = np.round(fix[:, _DISC_P]).astype(int).tolist()  # (N, D, 2)
        self.disc_r = np.round(np.maximum(_DISC_R[None] * px[:, None], 0.5) * SCALE)
        self.disc_r = self.disc_r.astype(int).tolist()
        self.torso = np.round(fix[:, _N : _N + _NT]).astype(np.int32)  # (N, T, 2)
        # Painting order of the parts, far to near: legs, arms, torso, head.
        zj = zs[:, :_N]
        keys = np.stack(
            [
                (zj[:, _J["hip_l"]] + zj[:, _J["foot_l"]]) / 2,
                (zj[:, _J["hip_r"]] + zj[:, _J["foot_r"]]) / 2,
                (zj[:, _J["sh_l"]] + zj[:, _J["ha_l"]]) / 2,
                (zj[:, _J["sh_r"]] + zj[:, _J["ha_r"]]) / 2,
                chest,
                zj[:, _J["head"]] - 0.01,
            ],
            axis=1,
        )
        self.order = np.argsort(-keys, axis=1, kind="stable").tolist()
        zh = zs[:, _FACE : _EYE_R + 1]
        self.face_first = (zh[:, 0] >= zh[:, 1]).tolist()  # the face is at the back
        self.face_seen = ((zh[:, 0] < zh[:, 1]) & (px > 30)).tolist()
        head_z = zj[:, _J["head"]] + 0.02
        self.eyes_seen = np.stack([zh[:, 2] < head_z, zh[:, 3] < head_z], 1).tolist()
        # Colours with the fog at the chest distance.
        f = 1.0 - np.exp(-chest / view.fog) if view.fog > 0 else np.zeros(n)
        ids = [int(p.id) for p in people]

        def fogged(cols: list[Color]) -> list[Color]:
            c = np.array(cols, dtype=np.float64) * (1.0 - f)[:, None] + _FOG * f[:, None]
            return [(r, g, b_, 255) for r, g, b_ in np.clip(c, 0, 255).astype(int).tolist()]

        self.shirt = fogged(
            [s or SHIRTS[k % len(SHIRTS)] for s, k in zip(shirts, ids, strict=True)]
        )
        self.trousers = fogged([TROUSERS[k % len(TROUSERS)] for k in ids])
        self.skin = fogged([SKIN[(k * 7 + 1) % len(SKIN)] for k in ids])
        self.hair = fogged([HAIR[(k * 3 + 2) % len(HAIR)] for k in ids])

    def distance(self, view: View) -> list[float]:
        """Painter's distance of each person (from the camera to their middle) [m]."""
        if not self.people:
            return []
        anchor = np.array([[p.position[0], p.position[1], p.elevation + 0.9] for p in self.people])
        return np.linalg.norm(view.to_cam(anchor), axis=1).tolist()

    def draw(self, canvas: Canvas, i: int) -> None:
        """Paint person ``i`` (a billboard at their chest depth)."""
        if not self.visible[i]:
            return
        x0, y0, x1, y1 = self.box[i]
        oid = canvas.billboard_id(self.chest[i])
        patch = canvas.open_patch(x0, y0, x1, y1)
        px = self.px[i]
        limbs, dc, dr = self.limbs[i], self.disc_c[i], self.disc_r[i]
        shirt, trousers, skin = self.shirt[i], self.trousers[i], self.skin[i]
        poly, circle, aa = cv2.fillConvexPoly, cv2.circle, cv2.LINE_AA
        small = px <= 40  # shoes and hands are sub-pixel further away
        for what in self.order[i]:
            if what < 2:
                poly(patch, limbs[what], trousers, aa, SHIFT)
                if not small:
                    circle(patch, dc[what], dr[what], _SHOE, -1, aa, SHIFT)
            elif what < 4:
                k = 2 + 2 * (what - 2)
                poly(patch, limbs[k], shirt, aa, SHIFT)
                poly(patch, limbs[k + 1], skin, aa, SHIFT)
                if not small:
                    h = _HAND_L + what - 2
                    circle(patch, dc[h], dr[h], skin, -1, aa, SHIFT)
                if what == 3:
                    self._held(patch, i, px)
            elif what == 4:
                hull = cv2.convexHull(self.torso[i])
                poly(patch, hull, shirt, aa, SHIFT)
            else:
                poly(patch, limbs[6], skin, aa, SHIFT)
                discs = [(_D_FACE, skin), (_D_HAIR, self.hair[i])]
                if not self.face_first[i]:
                    discs.reverse()
                for d, col in discs:
                    circle(patch, dc[d], dr[d], col, -1, aa, SHIFT)
                if self.face_seen[i]:
                    for e, seen in zip((_D_EYE_L, _D_EYE_R), self.eyes_seen[i], strict=True):
                        if seen:
                            circle(patch, dc[e], dr[e], _EYE_C, -1, aa, SHIFT)
                    nose = (*_dark(skin[:3], 0.85), 255)
                    circle(patch, dc[_D_NOSE], dr[_D_NOSE], nose, -1, aa, SHIFT)
                    poly(patch, self.mouth[i], _MOUTH_C, aa, SHIFT)
        canvas.close_patch(patch, x0, y0, oid)

    def _held(self, patch: np.ndarray, i: int, px: float) -> None:
        """Small things in the right hand: a phone, a cloth."""
        activity = self.people[i].activity
        if activity == "phoning":
            w, h, col = 0.035 * px, 0.06 * px, (20, 20, 25, 255)
        elif activity == "wiping":
            w, h, col = 0.07 * px, 0.07 * px, (250, 225, 70, 255)
        else:
            return
        x, y = self.disc_c[i][_HAND_R]
        w, h = round(w * SCALE), round(h * SCALE)
        quad = np.array([[x - w, y - h], [x + w, y - h], [x + w, y + h], [x - w, y + h]], np.int32)
        cv2.fillConvexPoly(patch, quad, col, cv2.LINE_AA, SHIFT)
