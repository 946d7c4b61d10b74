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
person is then painted with a handful of fills (alpha 0) into a small RGBA patch of the
frame (alpha 255), whose coverage becomes the person's pixels in the object-id image (one fill per part instead of
one for the colour and one for the id).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache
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
_SHOE, _MOUTH_C, _EYE_C = (35, 30, 30, 0), (150, 60, 60, 0), (25, 25, 30, 0)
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
_ACTIVITIES = ["", *_POSES]
_ACT_INDEX = {a: i for i, a in enumerate(_ACTIVITIES)}
_POSE_TABLE = np.stack([_POSE_J[a] for a in _ACTIVITIES])  # (A, J, 3)
_SWING_TABLE = np.stack([_SWING_J[a] for a in _ACTIVITIES])
# Every figure point per activity (joints, torso outline, head features) and its gait swing
# (the head does not swing, so its features do not either).
_LOCAL_TABLE = np.concatenate(
    [
        _POSE_TABLE,
        np.broadcast_to(_TORSO, (len(_ACTIVITIES), len(_TORSO), 3)),
        _POSE_TABLE[:, list(_BASE).index("head"), None] + _HEAD,
    ],
    axis=1,
)
_LOCAL_SWING = np.concatenate(
    [_SWING_TABLE, np.zeros((len(_ACTIVITIES), len(_TORSO) + len(_HEAD), 3))], axis=1
)


def _dark(c: Sequence[int], k: float = 0.7) -> Color:
    return (int(c[0] * k), int(c[1] * k), int(c[2] * k))


def pose_rows(people: Sequence[TruePerson], phases: Sequence[float]) -> FloatArray:
    """(N, 8) one row per person: x, y, elevation, heading, height scale (height / 1.7),
    vx, vy, gait phase."""
    return np.array(
        [
            (*p.position.tolist(), p.elevation, p.heading, p.height / 1.7,
             *p.velocity.tolist(), ph)
            for p, ph in zip(people, phases, strict=True)
        ],
        dtype=np.float64,
    ).reshape(len(people), 8)  # fmt: skip


def body_points(pose: FloatArray, act: Sequence[int]) -> FloatArray:
    """(N, P, 3) map-frame points of everyone's figure: joints, torso outline, head
    features (in the order of ``_NAMES``, ``_TORSO``, ``_HEAD``), from their ``pose_rows``
    and their activities' indices in ``_ACTIVITIES``."""
    n = len(pose)
    walking = pose[:, 5] * pose[:, 5] + pose[:, 6] * pose[:, 6] > 0.05 * 0.05
    local = _LOCAL_TABLE[act]
    if walking.any():  # (adding no swing changes nothing)
        local = (
            local + np.where(walking, np.sin(pose[:, 7]), 0.0)[:, None, None] * _LOCAL_SWING[act]
        )
    c, s = np.cos(pose[:, 3]), np.sin(pose[:, 3])
    # Per person: rotate about z by the heading, scale heights, move to the position (the
    # rotation built transposed: a contiguous right operand multiplies faster).
    R_T = np.zeros((n, 3, 3))
    R_T[:, 0, 0], R_T[:, 1, 0], R_T[:, 0, 1], R_T[:, 1, 1], R_T[:, 2, 2] = c, -s, s, c, pose[:, 4]
    return local @ R_T + pose[:, None, :3]


# A limb's outline: corners about its far end then its near end, each as (along, across)
# multiples of half its width: straight sides and octagonal (rounded) ends.
_K = math.sqrt(0.5)
_ALONG = np.array([0, 0, _K, 1, _K, 0, 0, -_K, -1, -_K])
_ACROSS = np.array([1, 1, _K, 0, -_K, -1, -1, -_K, 0, _K])
_OUTLINE_FAR = np.array([0, 1, 1, 1, 1, 1, 0, 0, 0, 0], dtype=bool)
_KEY_A = np.array([_J["hip_l"], _J["hip_r"], _J["sh_l"], _J["sh_r"]])
_KEY_B = np.array([_J["foot_l"], _J["foot_r"], _J["ha_l"], _J["ha_r"]])
_LIMB_W_ALL = np.append(_LIMB_W, 0.012)  # the limbs and the mouth [m]
# The limbs' and the mouth's end points (the mouth's are moved along x from its centre).
_SEG_A, _SEG_B = np.append(_LIMB_A, _MOUTH), np.append(_LIMB_B, _MOUTH)
# (x, y) -> (-y, x) of a reversed pair, times the outline's multiples across the limb.
_PERP_ACROSS = np.array([-1.0, 1.0])[:, None, None, None] * _ACROSS
_DISC_TORSO = np.concatenate([_DISC_P, np.arange(_N, _N + _NT)])
_ABOVE = np.array([0.0, 0.0, 0.9])  # the middle of a person above their feet [m]


@lru_cache(maxsize=64)
def _base_colors(people: tuple[tuple[int, Color | None], ...]) -> FloatArray:
    """(N, 4, 3) shirt, trousers, skin and hair colours of people given as (id, shirt or
    None); the same every frame, so kept."""
    return np.array(
        [
            [shirt or SHIRTS[k % len(SHIRTS)], TROUSERS[k % len(TROUSERS)],
             SKIN[(k * 7 + 1) % len(SKIN)], HAIR[(k * 3 + 2) % len(HAIR)]]
            for k, shirt in people
        ],
        dtype=np.float64,
    ).reshape(len(people), 4, 3)  # fmt: skip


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
        n_all = len(people)
        self.visible: list[bool] = [False] * n_all
        self.box: list[list[int]] = [[0, 0, 0, 0]] * n_all
        self.distance: list[float] = []
        self._slot: dict[int, int] = {}  # person -> row of the arrays below
        if n_all == 0:
            return
        # Only who may be in view gets a figure: every figure point lies within 1.5 m of
        # the person's middle, so one farther behind the camera or out of the field of view
        # cannot be seen.
        cam = view.cam
        pose = pose_rows(people, phases)
        pm = view.to_cam(pose[:, :3] + _ABOVE)
        self.distance = np.sqrt(np.einsum("ij,ij->i", pm, pm)).tolist()
        tan_h = cam.width / 2.0 / cam.fx
        maybe = (pm[:, 2] > view.near - 1.5) & (np.abs(pm[:, 0]) <= (pm[:, 2] + 1.5) * tan_h + 2.0)
        rows = np.flatnonzero(maybe).tolist()
        if not rows:
            return
        self._slot = {i: j for j, i in enumerate(rows)}
        n = len(rows)
        if n < n_all:
            people = [people[i] for i in rows]
            shirts = [shirts[i] for i in rows]
            pose = pose[rows]
        self.activity = [p.activity for p in people]
        points = body_points(pose, [_ACT_INDEX.get(a, 0) for a in self.activity])
        # Camera-frame x, y, z each as one contiguous (N, P) block: reductions along the
        # last axis are far cheaper than across interleaved coordinates.
        pc = np.ascontiguousarray(
            view.to_cam(points.reshape(-1, 3)).reshape(n, -1, 3).transpose(2, 0, 1)
        )
        z = pc[2]
        ok = z.min(axis=1) >= view.near
        zs = np.where(ok[:, None], z, 1.0)
        # (2, N, P) pixel u and v.
        uv = pc[:2] * view.f[:, None, None] / zs + view.c[:, None, None]
        chest = zs[:, _N : _N + _NT].sum(axis=1) / _NT
        px = pose[:, 4] * cam.fx / chest  # pixels per metre at the chest
        # The patch each figure is painted in: its outline plus a margin, inside the image.
        pad = 0.15 * px
        ext = np.concatenate([np.floor(uv.min(axis=2) - pad), np.ceil(uv.max(axis=2) + pad) + 2])
        lim = np.array([cam.width, cam.height, cam.width, cam.height])[:, None]
        box = np.minimum(np.maximum(ext, 0), lim).astype(int)  # (4, N)
        ok &= (box[2] > box[0]) & (box[3] > box[1])
        for i, seen, b in zip(rows, ok.tolist(), box.T.tolist(), strict=True):
            self.visible[i], self.box[i] = seen, b
        self.chest = chest.tolist()
        self.px = px.tolist()
        # Fixed-point pixels relative to each patch's corner.
        fuv = (uv - box[:2, :, None]) * SCALE
        # Limbs and the mouth (a short horizontal bar) as thick segments with rounded ends:
        # (2, N, L + 1) their ends' u and v.
        mouth_w = (0.02 * SCALE) * px
        a, b = fuv[:, :, _SEG_A], fuv[:, :, _SEG_B]
        a[0, :, -1] -= mouth_w
        b[0, :, -1] += mouth_w
        d = b - a
        half = np.maximum(_LIMB_W_ALL * px[:, None], 1.0) * (SCALE / 2)
        k = half / np.maximum(np.sqrt(d[0] * d[0] + d[1] * d[1]), 1e-9)
        d = (d * k)[..., None]  # half a width along the limb
        ends = np.where(_OUTLINE_FAR, b[..., None], a[..., None])  # (2, N, L + 1, 10)
        outline = ends + d * _ALONG + d[::-1] * _PERP_ACROSS
        self.limbs = np.rint(outline).transpose(1, 2, 3, 0).astype(np.int32, order="C")
        # Disc centres and the torso outline, rounded together.
        dt = np.rint(fuv[:, :, _DISC_TORSO]).transpose(1, 2, 0).astype(np.int32, order="C")
        self.disc_c = dt[:, : len(_DISC_P)].tolist()  # (N, D, 2)
        self.torso = dt[:, len(_DISC_P) :]  # (N, T, 2)
        disc_r = np.rint(np.maximum(_DISC_R * px[:, None], 0.5) * SCALE)
        self.disc_r = disc_r.astype(int).tolist()
        # Painting order of the parts, far to near: legs, arms, torso, head.
        keys = np.empty((n, 6))
        keys[:, :4] = (zs[:, _KEY_A] + zs[:, _KEY_B]) / 2
        keys[:, 4] = chest
        keys[:, 5] = zs[:, _J["head"]] - 0.01
        self.order = np.argsort(-keys, axis=1, kind="stable").tolist()
        # Per person (in Python floats: a few comparisons each): the face at the back, the
        # face seen (and big enough for its features), each eye in front of the head.
        zh, head_z = zs[:, _FACE : _EYE_R + 1].tolist(), (zs[:, _J["head"]] + 0.02).tolist()
        self.face_first = [face >= hair for face, hair, *_ in zh]
        self.face_seen = [z[0] < z[1] and p > 30 for z, p in zip(zh, self.px, strict=True)]
        self.eyes_seen = [[z[2] < h, z[3] < h] for z, h in zip(zh, head_z, strict=True)]
        # Colours with the fog at the chest distance, alpha 0 (what covers the patch).
        f = (1.0 - np.exp(-chest / view.fog) if view.fog > 0 else np.zeros(n))[:, None, None]
        base = _base_colors(tuple((int(p.id), s) for p, s in zip(people, shirts, strict=True)))
        rgba = np.zeros((n, 4, 4), dtype=int)
        rgba[..., :3] = base * (1.0 - f) + _FOG * f  # within 0..255
        # (N, 4) shirt, trousers, skin, hair.
        self.colors: list[list[list[int]]] = rgba.tolist()

    def draw(self, canvas: Canvas, i: int) -> None:
        """Paint person ``i`` (a billboard at their chest depth)."""
        if not self.visible[i]:
            return
        x0, y0, x1, y1 = self.box[i]
        i = self._slot[i]  # from here on: the row of the arrays
        oid = canvas.billboard_id(self.chest[i])
        patch = canvas.open_patch(x0, y0, x1, y1)
        px = self.px[i]
        limbs, dc, dr = self.limbs[i], self.disc_c[i], self.disc_r[i]
        shirt, trousers, skin, hair = self.colors[i]
        poly, circle, aa = cv2.fillConvexPoly, cv2.circle, cv2.LINE_AA
        small = px <= 40  # shoes are sub-pixel further away
        for what in self.order[i]:
            if what < 2:
                poly(patch, limbs[what], trousers, aa, SHIFT)
                if not small:
                    circle(patch, dc[what], dr[what], _SHOE, -1, aa, SHIFT)
            elif what < 4:
                k = 2 + 2 * (what - 2)
                poly(patch, limbs[k], shirt, aa, SHIFT)
                poly(patch, limbs[k + 1], skin, aa, SHIFT)
                if what == 3:
                    self._held(patch, i, px)
            elif what == 4:
                hull = cv2.convexHull(self.torso[i])
                poly(patch, hull, shirt, aa, SHIFT)
            else:
                poly(patch, limbs[6], skin, aa, SHIFT)
                discs = [(_D_FACE, skin), (_D_HAIR, hair)]
                if not self.face_first[i]:
                    discs.reverse()
                for d, col in discs:
                    circle(patch, dc[d], dr[d], col, -1, aa, SHIFT)
                if self.face_seen[i]:
                    for e, seen in zip((_D_EYE_L, _D_EYE_R), self.eyes_seen[i], strict=True):
                        if seen:
                            circle(patch, dc[e], dr[e], _EYE_C, -1, aa, SHIFT)
                    nose = (*_dark(skin[:3], 0.85), 0)
                    circle(patch, dc[_D_NOSE], dr[_D_NOSE], nose, -1, aa, SHIFT)
                    poly(patch, limbs[7], _MOUTH_C, aa, SHIFT)
        canvas.close_patch(patch, x0, y0, oid)

    def _held(self, patch: np.ndarray, i: int, px: float) -> None:
        """Small things in the right hand: a phone, a cloth."""
        activity = self.activity[i]
        if activity == "phoning":
            w, h, col = 0.035 * px, 0.06 * px, (20, 20, 25, 0)
        elif activity == "wiping":
            w, h, col = 0.07 * px, 0.07 * px, (250, 225, 70, 0)
        else:
            return
        x, y = self.disc_c[i][_HAND_R]
        w, h = round(w * SCALE), round(h * SCALE)
        quad = np.array([[x - w, y - h], [x + w, y - h], [x + w, y + h], [x - w, y + h]], np.int32)
        cv2.fillConvexPoly(patch, quad, col, cv2.LINE_AA, SHIFT)
