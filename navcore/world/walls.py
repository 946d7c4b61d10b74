"""Walls for the camera: cut into panels (so that sorting by distance orders them right
against the people and props in front of them), with glass frames and skirting as strips
in the wall's plane, and painted in merged runs.

Each frame projects every panel's corners and strips in one pass (``WallFrame``). The
painter's list holds one item per visible panel; panels of one wall that follow each other
in that list with nothing in between overlapping them on screen form a group
(``group_panels``), and a group is painted as one polygon per run of adjacent panels (a
wall's adjacent panels share its plane, so their union is one planar quad), with one
skirting or frame strip per run instead of one per panel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import cv2
import numpy as np

from navcore.types import FloatArray
from navcore.world.canvas import SCALE, SHIFT, Canvas, Color
from navcore.world.scene import Scene
from navcore.world.view import FOG, LIGHT, View, clip_near, plane_coefficients

if TYPE_CHECKING:
    from navcore.world.render import CameraOptions

WALL_COLOR = (214, 206, 190)
GLASS_COLOR = (150, 200, 225)
FRAME_COLOR, STREAK_COLOR, SKIRT_COLOR = (95, 105, 115), (215, 235, 245), (120, 112, 100)
Box = Sequence[float]
"""pixel bounding box (x0, y0, x1, y1)"""
N_STRIPS = 4
"""per panel: skirting or bottom frame, top frame, mullion, streak"""
MERGED_STRIPS = 2
"""the first strips run along the wall and merge across a run of panels"""


@dataclass(frozen=True)
class WallPanels:
    """Walls cut into panels, with the decoration strips on each (map frame)."""

    corners: FloatArray
    """(P, 4, 3) bottom-a, bottom-b, top-b, top-a [m]; a wall's panels in order from a to b"""
    normals: FloatArray
    """(P, 3) horizontal unit normals"""
    glass: FloatArray
    """(P,) bool"""
    wall: FloatArray
    """(P,) index of the wall each panel belongs to"""
    strips: FloatArray
    """(P, S, 4, 3) decoration strips in the wall's plane: start-bottom, end-bottom, end-top,
    start-top [m]"""
    strip_on: FloatArray
    """(P, S) bool"""
    strip_color: FloatArray
    """(P, S, 3) RGB"""

    @property
    def centres(self) -> FloatArray:
        return self.corners.mean(axis=1)

    @cached_property
    def points(self) -> FloatArray:
        """(4 P + 4 S_on, 3) every corner, then panel by panel the corners of the strips
        that are on, for one projection (``strip_base`` says where each strip is)."""
        return np.concatenate(
            [self.corners.reshape(-1, 3), self.strips[self.strip_on].reshape(-1, 3)]
        )

    @cached_property
    def strip_base(self) -> list[list[int]]:
        """Per panel and strip: the index of the strip's first corner in ``points`` (-1 for
        a strip that is off)."""
        on = self.strip_on.reshape(-1)
        first = 4 * len(self.corners) + 4 * (np.cumsum(on) - 1)
        return np.where(on, first, -1).reshape(self.strip_on.shape).tolist()

    @cached_property
    def strip_starts(self) -> np.ndarray:
        """(P,) where each panel's strip corners start among those of ``points`` after the
        panels' corners (every panel has a strip on: skirting or frames)."""
        return 4 * np.concatenate([[0], np.cumsum(self.strip_on.sum(axis=1))[:-1]])

    @cached_property
    def base_color(self) -> FloatArray:
        """(P, 3) unshaded RGB of each panel: glass or wall."""
        return np.where(self.glass[:, None], GLASS_COLOR, WALL_COLOR).astype(np.float64)

    @cached_property
    def strip_kinds(self) -> list[tuple[list[int], list[int]]]:
        """Per panel: its strips that are on, those merged along a run and those drawn
        panel by panel."""
        return [
            ([s for s in range(MERGED_STRIPS) if on[s]],
             [s for s in range(MERGED_STRIPS, N_STRIPS) if on[s]])
            for on in self.strip_on.tolist()
        ]  # fmt: skip

    @cached_property
    def lists(self) -> tuple[list[bool], list[int]]:
        """``glass`` and ``wall`` as lists (read item by item every frame)."""
        return self.glass.tolist(), self.wall.tolist()


def _strip(a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray) -> list[FloatArray]:
    """A strip from a to b, between the offsets lo and hi across it."""
    return [a + lo, b + lo, b + hi, a + hi]


def split_walls(scene: Scene, panel: float) -> WallPanels:
    corners, normals, glass, wall, strips, on, colors = [], [], [], [], [], [], []
    up = np.array([0.0, 0.0, 1.0])
    for w, ((a, b), h, g) in enumerate(
        zip(scene.walls, scene.wall_heights, scene.wall_glass, strict=True)
    ):
        n = max(math.ceil(float(np.hypot(*(b - a))) / panel), 1)
        s = np.linspace(0.0, 1.0, n + 1)
        pts = a[None] + s[:, None] * (b - a)[None]
        d = (b - a) / np.hypot(*(b - a))
        d3 = np.array([d[0], d[1], 0.0])
        normal = np.array([-d[1], d[0], 0.0])
        for i in range(n):
            c = np.array([[*pts[i], 0.0], [*pts[i + 1], 0.0], [*pts[i + 1], h], [*pts[i], h]])
            corners.append(c)
            normals.append(normal)
            glass.append(g)
            wall.append(w)
            if g:
                # Frames along the bottom and the top, a mullion at the panel's start, and a
                # streak of light across the pane (widths as the rods they replace).
                s0 = c[0] + 0.25 * (c[1] - c[0]) + 0.4 * up
                s1 = c[0] + 0.6 * (c[1] - c[0]) + min(2.2, h - 0.3) * up
                along = (s1 - s0) / np.linalg.norm(s1 - s0)
                across = np.cross(normal, along)
                strips.append(
                    [
                        _strip(c[0], c[1], -0.04 * up, 0.04 * up),
                        _strip(c[3], c[2], -0.03 * up, 0.03 * up),
                        _strip(c[0], c[3], -0.03 * d3, 0.03 * d3),
                        _strip(s0, s1, -0.025 * across, 0.025 * across),
                    ]
                )
                on.append([True] * N_STRIPS)
                colors.append([FRAME_COLOR, FRAME_COLOR, FRAME_COLOR, STREAK_COLOR])
            else:
                strips.append([_strip(c[0], c[1], 0.0 * up, 0.1 * up)] + [[c[0]] * 4] * 3)
                on.append([True, False, False, False])
                colors.append([SKIRT_COLOR] * N_STRIPS)
    return WallPanels(
        corners=np.array(corners, dtype=np.float64).reshape(-1, 4, 3),
        normals=np.array(normals, dtype=np.float64).reshape(-1, 3),
        glass=np.array(glass, dtype=bool),
        wall=np.array(wall, dtype=np.int64),
        strips=np.array(strips, dtype=np.float64).reshape(-1, N_STRIPS, 4, 3),
        strip_on=np.array(on, dtype=bool).reshape(-1, N_STRIPS),
        strip_color=np.array(colors, dtype=np.float64).reshape(-1, N_STRIPS, 3),
    )


class WallFrame:
    """The wall panels seen in one frame: which are in view, their painter's distances,
    screen boxes and colours, and every corner projected once."""

    def __init__(
        self, panels: WallPanels, centres: FloatArray, view: View, options: CameraOptions
    ) -> None:
        P = panels
        self.panels, self.view = P, view
        n_p = len(P.corners)
        self.items: list[tuple[float, int, Box]] = []
        """(distance [m], panel, screen box) of the panels in view"""
        self._oid: dict[int, int] = {}
        if n_p == 0:
            return
        pc = view.to_cam(P.points)
        self.pc = pc
        near = view.near
        # The corners' x, y and z, each one contiguous (P, 4) block.
        x, y, z = np.ascontiguousarray(pc[: 4 * n_p].reshape(n_p, 4, 3).transpose(2, 0, 1))
        cam = view.cam
        zh, zv = z * ((cam.width / 2.0) / cam.fx), z * ((cam.height / 2.0) / cam.fy)
        # In view: some corner in front of the near plane, and not all beyond one side.
        beyond = np.empty((4, n_p, 4), dtype=bool)
        np.less(x, -zh - 1e-6, out=beyond[0])
        np.greater(x, zh + 1e-6, out=beyond[1])
        np.less(y, -zv - 1e-6, out=beyond[2])
        np.greater(y, zv + 1e-6, out=beyond[3])
        vis = (z > near).any(axis=1) & ~beyond.all(axis=2).any(axis=0)
        idx = np.flatnonzero(vis)
        if len(idx) == 0:
            return
        # Every point in fixed-point pixels (valid where in front of the near plane).
        self.front_arr = pc[:, 2] >= near
        self.front = self.front_arr.tolist()
        # Per panel: its corners and every strip point in front of the near plane.
        corner_front: np.ndarray = self.front_arr[: 4 * n_p].reshape(n_p, 4).all(axis=1)  # type: ignore[assignment]
        self.all_front = bool(self.front_arr.all())
        if not self.all_front:
            strips_front = np.logical_and.reduceat(self.front_arr[4 * n_p :], P.strip_starts)
            self.panel_front = (corner_front & strips_front).tolist()
        zs = np.maximum(pc[:, 2], near)
        uv = pc[:, :2] / zs[:, None] * view.f + view.c
        self.fix = np.rint(np.minimum(np.maximum(uv, -1e5), 1e5) * SCALE).astype(np.int32)
        # Screen boxes: of the corners, or the whole image where a panel crosses the near
        # plane (its projection is unbounded there).
        c = uv[: 4 * n_p].reshape(n_p, 4, 2)[idx]
        box = np.concatenate([c.min(axis=1), c.max(axis=1)], axis=1)
        box[~corner_front[idx]] = (0.0, 0.0, float(cam.width), float(cam.height))
        mid = centres[idx]
        to_mid = mid - view.origin
        dist = np.sqrt(np.add.reduce(to_mid * to_mid, axis=1))
        n = P.normals[idx]
        facing = np.sign(np.add.reduce(n[:, :2] * (view.origin[:2] - mid[:, :2]), axis=1))
        n = n * np.where(facing == 0, 1.0, facing)[:, None]
        k = 0.62 + 0.38 * np.maximum(n @ LIGHT, 0.0)
        base = P.base_color[idx] * k[:, None]
        fog = np.zeros((len(idx), 1))
        if options.fog > 0:
            fog = (1.0 - np.exp(-dist / options.fog))[:, None]
        colors = np.minimum(np.maximum(base * (1 - fog) + FOG * fog, 0), 255)
        strip_col = P.strip_color[idx] * (1 - fog[..., None]) + FOG * fog[..., None]
        # Colours as lists (OpenCV takes any sequence), indexed by panel (those in view set).
        color_all = np.zeros((n_p, 3), dtype=int)
        color_all[idx] = colors
        self.color: list[Color] = color_all.tolist()  # type: ignore[assignment]
        strip_all = np.zeros((n_p, N_STRIPS, 3), dtype=int)
        strip_all[idx] = strip_col
        self.strip_color: list[list[Color]] = strip_all.tolist()  # type: ignore[assignment]
        ids = idx.tolist()
        boxes = box.tolist()
        self.items = list(zip(dist.tolist(), ids, boxes, strict=True))
        self.box: dict[int, Box] = dict(zip(ids, boxes, strict=True))
        self.glass, self.wall = P.lists
        self.n_panels = n_p
        self.strip_base = P.strip_base
        # One id per wall: its panels share the wall's plane.
        self.wall_plane: dict[int, tuple[float, float, float] | None] = {}
        for i in ids:
            w = self.wall[i]
            if w not in self.wall_plane:
                self.wall_plane[w] = plane_coefficients(pc[4 * i : 4 * i + 4])

    def _strip_point(self, panel: int, s: int, k: int) -> int:
        return self.strip_base[panel][s] + k

    def _fill(
        self, canvas: Canvas, pts: list[int], color: Color, oid: int | None, alpha: float | None
    ) -> None:
        """Fill the convex quad through the four given projected points (clipped at the near
        plane where needed): with the wall's id, translucent, or (oid None) colour only."""
        front = self.front
        if front[pts[0]] and front[pts[1]] and front[pts[2]] and front[pts[3]]:
            # (a single panel's corners are a slice)
            fix = self.fix[pts[0] : pts[0] + 4] if pts[1] == pts[0] + 1 else self.fix[pts]
            if oid is None:
                cv2.fillConvexPoly(canvas.rgb, fix, color, cv2.LINE_AA, SHIFT)
            elif alpha is None:
                cv2.fillConvexPoly(canvas.rgb, fix, color, cv2.LINE_8, SHIFT)  # big: no AA
                cv2.fillConvexPoly(canvas.ids, fix, oid, cv2.LINE_8, SHIFT)
            else:
                canvas.blend_fixed(fix, color, alpha, oid)
            return
        clipped = clip_near(self.pc[pts], self.view.near)
        if len(clipped) < 3:
            return
        uv = self.view.uv(clipped)
        if oid is None:
            canvas.paint(uv, color)
        elif alpha is None:
            canvas.polygon(uv, color, oid, track=False, aa=False)
        else:
            canvas.blend(uv, color, alpha, oid)

    def draw_group(self, canvas: Canvas, panels: Sequence[int], options: CameraOptions) -> None:
        """Paint panels of one wall (all in view), merged into runs of adjacent panels."""
        first = panels[0]
        w = self.wall[first]
        plane = self.wall_plane.get(w)
        if plane is None:
            return
        oid = self._oid.get(w)
        if oid is None:
            oid = self._oid[w] = canvas.new_id(plane)
        # Runs (first, last panel) of adjacent panels, cut where the fog has changed the
        # colour by a few levels from the run's first (a run is painted in the colour of its
        # middle panel).
        order = sorted(panels)
        col, box = self.color, self.box
        step = 8 if self.glass[first] else 3  # colour steps show less through glass
        runs: list[tuple[int, int]] = []
        i = j = order[0]
        c0 = col[i]
        for p in order[1:]:
            c1 = col[p]
            if (
                p == j + 1
                and abs(c0[0] - c1[0]) <= step
                and abs(c0[1] - c1[1]) <= step
                and abs(c0[2] - c1[2]) <= step
            ):
                j = p
            else:
                runs.append((i, j))
                i = j = p
                c0 = c1
        runs.append((i, j))
        alpha = options.glass_alpha if self.glass[first] else None
        quads: list[tuple[list[int], Color]] = []
        for i, j in runs:
            x0, y0, x1, y1 = box[i]
            for p in range(i + 1, j + 1):
                q = box[p]
                x0, y0, x1, y1 = min(x0, q[0]), min(y0, q[1]), max(x1, q[2]), max(y1, q[3])
            canvas.grow(oid, x0, y0, x1, y1)
            quads.append(([4 * i, 4 * j + 1, 4 * j + 2, 4 * i + 3], col[(i + j + 1) // 2]))
        if alpha is not None and len(quads) > 1 and all(self.front[q] for q, _ in quads for q in q):
            # Glass: every run tinted in one blend over their common box.
            canvas.blend_many([self.fix[q] for q, _ in quads], [k for _, k in quads], alpha, oid)
        else:
            for q, color in quads:
                self._fill(canvas, q, color, oid, alpha)
        # Strips that do not overlap go in one fill: the merged ones (along the bottom and
        # the top), then each kind of per-panel strip.
        along, each = self.panels.strip_kinds[first]  # the same on every panel of a wall
        sp = self._strip_point
        if self.all_front or all(self.panel_front[p] for p in panels):
            # Every point in front of the near plane: the fixed-point strips as they are
            # (a wall's panels have the same strips: one strip kind recurs at one stride).
            fix, base = self.fix, self.strip_base
            stride = 4 * (len(along) + len(each))
            rgb, aa = canvas.rgb, cv2.LINE_AA
            for i, j in runs:
                strip_color = self.strip_color[(i + j + 1) // 2]
                if along:
                    a, b = base[i][along[0]], base[j][along[0]]
                    ends = [
                        [a + 4 * k, b + 4 * k + 1, b + 4 * k + 2, a + 4 * k + 3]
                        for k in range(len(along))
                    ]
                    cv2.fillPoly(rgb, list(fix[ends]), strip_color[0], aa, SHIFT)
                for s in each:
                    a = base[i][s]
                    polys = [fix[k : k + 4] for k in range(a, a + (j - i + 1) * stride, stride)]
                    cv2.fillPoly(rgb, polys, strip_color[s], aa, SHIFT)
            return
        for i, j in runs:
            strip_color = self.strip_color[(i + j + 1) // 2]
            if along:
                polys = [[sp(i, s, 0), sp(j, s, 1), sp(j, s, 2), sp(i, s, 3)] for s in along]
                self._fill_many(canvas, polys, strip_color[0])
            for s in each:
                polys = [
                    [sp(p, s, 0), sp(p, s, 1), sp(p, s, 2), sp(p, s, 3)] for p in range(i, j + 1)
                ]
                self._fill_many(canvas, polys, strip_color[s])

    def _fill_many(self, canvas: Canvas, polys: list[list[int]], color: Color) -> None:
        """Colour-only fill of polygons that do not overlap: those in front of the near
        plane in one anti-aliased fill, the others clipped one by one."""
        idx = np.array(polys)
        ok = self.front_arr[idx].all(axis=1)
        if ok.all():
            cv2.fillPoly(canvas.rgb, list(self.fix[idx]), color, cv2.LINE_AA, SHIFT)
            return
        if ok.any():
            cv2.fillPoly(canvas.rgb, list(self.fix[idx[ok]]), color, cv2.LINE_AA, SHIFT)
        for q, whole in zip(polys, ok.tolist(), strict=True):
            if not whole:
                self._fill(canvas, q, color, None, None)


def overlaps(a: Box, b: Box) -> bool:
    return a[0] <= b[2] and b[0] <= a[2] and a[1] <= b[3] and b[1] <= a[3]


def paint_order(
    entries: Sequence[tuple[int, int, Box, int]],
) -> list[tuple[int, int | list[int]]]:
    """Painter's slots from entries (kind, ref, screen box, wall or -1) sorted far to near:
    (kind, ref) for each entry that is not a wall panel, and (0, panels) for a group of one
    wall's panels, painted at the place of its farthest one. A panel joins its wall's open
    group when nothing painted since the group's place overlaps it on screen (then moving it
    earlier changes nothing), else it opens a new group."""
    slots: list[tuple[int, int | list[int]]] = []
    # wall -> [panels, union of the boxes painted since (None: none yet), first entry not
    # yet in that union]; the union is brought up to date only when the wall's next panel
    # asks (the entries since its place that are not of its wall: those of its wall
    # joined it or opened a group in its stead).
    groups: dict[int, list] = {}
    boxes: list[Box] = []
    walls: list[int] = []
    for e, (kind, ref, box, wall) in enumerate(entries):
        if wall >= 0:
            g = groups.get(wall)
            if g is not None:
                ub = g[1]
                for k in range(g[2], e):
                    if walls[k] != wall:
                        b = boxes[k]
                        ub = b if ub is None else (
                            min(ub[0], b[0]), min(ub[1], b[1]), max(ub[2], b[2]), max(ub[3], b[3])
                        )  # fmt: skip
                g[1], g[2] = ub, e
            if g is not None and (g[1] is None or not overlaps(g[1], box)):
                g[0].append(ref)
            else:
                g = groups[wall] = [[ref], None, e + 1]
                slots.append((0, g[0]))
        else:
            slots.append((kind, ref))
        boxes.append(box)
        walls.append(wall)
    return slots
