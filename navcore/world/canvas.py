"""A drawing surface for the painter's-algorithm camera: RGB, an object-id image and the
per-object inverse-depth planes that turn the id image into a depth image.

Every drawn object gets an id and an inverse-depth plane ``1/z = a x' + b y' + c`` in
normalised image coordinates (``x' = (u - cx) / fx``, ``y' = (v - cy) / fy``): exact for a
planar face (``(a, b, c) = n / d`` for the face's plane ``n . p = d`` in the camera frame)
and ``(0, 0, 1/z)`` for a billboard at depth ``z``. Objects are painted far to near, so the
id image ends up holding the front-most object at each pixel; ``depth`` evaluates each
object's plane over the pixels it won (inside its bounding box only), into the depth image
that starts as the floor's depth (a vertical plane seen by a level camera has one depth
per column).
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from navcore.types import FloatArray

SHIFT = 3  # sub-pixel bits for OpenCV drawing
SCALE = 1 << SHIFT
Color = tuple[int, int, int]
Point = Sequence[float] | FloatArray


class Canvas:
    def __init__(
        self,
        background: np.ndarray,
        floor_depth: FloatArray,
        xn: FloatArray,
        yn: FloatArray,
        ids: np.ndarray | None = None,
        first_id: int = 1,
        frame: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """background: (H, W, 3) uint8 RGB; floor_depth: (H, W) float32 depth of the floor
        (inf where there is none); xn: (W,), yn: (H,) normalised pixel coordinates; ids:
        (H, W) uint16 buffer to reuse for the id image; first_id: this frame's first object
        id. With ``first_id`` 1 the buffer is cleared; above 1 it is kept as it is, on the
        promise that it holds only ids below ``first_id`` (earlier frames', which no object
        of this frame has), so it need not be cleared every frame. frame: the RGB and depth
        images to paint into, already holding ``background`` and ``floor_depth`` (copies of
        them otherwise)."""
        if frame is None:
            frame = (background.copy(), floor_depth.copy())
        self.rgb = frame[0]
        if ids is None:
            ids = np.zeros(background.shape[:2], dtype=np.uint16)
        elif first_id <= 1:
            ids.fill(0)
        self.ids = ids
        self.first_id = max(first_id, 1)
        self.h, self.w = background.shape[:2]
        # The depth image itself (returned by ``depth``); billboards painted in patches
        # write theirs here at once, planes get theirs in ``depth``.
        self._depth = frame[1]
        self._xn, self._yn = xn, yn
        self._planes: list[tuple[float, float, float]] = []
        self._boxes: list[list[int]] = []

    # -- ids -------------------------------------------------------------------------------
    def new_id(self, plane: tuple[float, float, float]) -> int:
        """A fresh object id with its inverse-depth plane (a, b, c)."""
        oid = self.first_id + len(self._planes)
        if oid > 65535:
            raise RuntimeError("too many objects in one frame")
        self._planes.append(plane)
        self._boxes.append([self.w, self.h, 0, 0])
        return oid

    @property
    def next_id(self) -> int:
        """The first id after this frame's objects."""
        return self.first_id + len(self._planes)

    def billboard_id(self, depth: float) -> int:
        return self.new_id((0.0, 0.0, 1.0 / max(depth, 1e-6)))

    def grow(self, oid: int, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Extend the object's bounding box by a pixel rectangle; False when off-image."""
        if x1 < 0 or y1 < 0 or x0 >= self.w or y0 >= self.h:
            return False
        b = self._boxes[oid - self.first_id]
        xa, ya = max(int(x0), 0), max(int(y0), 0)
        xb, yb = min(int(x1) + 2, self.w), min(int(y1) + 2, self.h)
        if xa < b[0]:
            b[0] = xa
        if ya < b[1]:
            b[1] = ya
        if xb > b[2]:
            b[2] = xb
        if yb > b[3]:
            b[3] = yb
        return True

    def _grow(self, oid: int, uv: FloatArray) -> bool:
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        return self.grow(oid, float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    # -- drawing ---------------------------------------------------------------------------
    @staticmethod
    def _fix(uv: FloatArray) -> np.ndarray:
        return np.rint(np.minimum(np.maximum(uv, -1e5), 1e5) * SCALE).astype(np.int32)

    def polygon(
        self, uv: FloatArray, color: Color, oid: int, *, track: bool = True, aa: bool = True
    ) -> None:
        """Fill a convex polygon given by (K, 2) pixel coordinates (``aa``: anti-aliased)."""
        if len(uv) < 3 or (track and not self._grow(oid, uv)):
            return
        pts = self._fix(uv)
        cv2.fillConvexPoly(self.rgb, pts, color, cv2.LINE_AA if aa else cv2.LINE_8, SHIFT)
        cv2.fillConvexPoly(self.ids, pts, oid, cv2.LINE_8, SHIFT)

    def fill(self, pts: np.ndarray, color: Color, oid: int) -> None:
        """Fill a convex polygon given in fixed-point pixels (K, 2) int32 (``SHIFT`` bits),
        anti-aliased, with its id (the caller grew the object's box)."""
        cv2.fillConvexPoly(self.rgb, pts, color, cv2.LINE_AA, SHIFT)
        cv2.fillConvexPoly(self.ids, pts, oid, cv2.LINE_8, SHIFT)

    def paint(self, uv: FloatArray, color: Color) -> None:
        """Colour only (a decoration on a surface already drawn with its id)."""
        if len(uv) >= 3:
            cv2.fillConvexPoly(self.rgb, self._fix(uv), color, cv2.LINE_AA, SHIFT)

    def blend(self, uv: FloatArray, color: Color, alpha: float, oid: int) -> None:
        """A translucent convex polygon (glass) over what is already drawn."""
        if len(uv) < 3 or not self._grow(oid, uv):
            return
        x0, y0 = max(int(np.floor(uv[:, 0].min())), 0), max(int(np.floor(uv[:, 1].min())), 0)
        x1 = min(int(np.ceil(uv[:, 0].max())) + 1, self.w)
        y1 = min(int(np.ceil(uv[:, 1].max())) + 1, self.h)
        if x1 <= x0 or y1 <= y0:
            return
        sub = self.rgb[y0:y1, x0:x1]
        layer = sub.copy()
        pts = self._fix(uv - np.array([x0, y0]))
        cv2.fillConvexPoly(layer, pts, color, cv2.LINE_AA, SHIFT)
        cv2.addWeighted(layer, alpha, sub, 1.0 - alpha, 0.0, dst=sub)
        cv2.fillConvexPoly(self.ids, self._fix(uv), oid, cv2.LINE_8, SHIFT)

    def blend_fixed(self, pts: np.ndarray, color: Color, alpha: float, oid: int) -> None:
        """``blend`` of a polygon given in fixed-point pixels (K, 2) int32 (the caller grew
        the object's box)."""
        self.blend_many([pts], [color], alpha, oid)

    def blend_many(
        self, polys: list[np.ndarray], colors: list[Color], alpha: float, oid: int
    ) -> None:
        """``blend_fixed`` of several convex polygons that do not overlap (fixed-point
        pixels, each (K, 2) int32, the caller grew the object's box) in one blend over their
        common box."""
        allp = polys[0] if len(polys) == 1 else np.concatenate(polys)
        x0, y0 = max(int(allp[:, 0].min()) >> SHIFT, 0), max(int(allp[:, 1].min()) >> SHIFT, 0)
        x1 = min((int(allp[:, 0].max()) >> SHIFT) + 2, self.w)
        y1 = min((int(allp[:, 1].max()) >> SHIFT) + 2, self.h)
        if x1 <= x0 or y1 <= y0:
            return
        sub = self.rgb[y0:y1, x0:x1]
        layer = sub.copy()
        corner = np.array([x0 << SHIFT, y0 << SHIFT], dtype=np.int32)
        for pts, color in zip(polys, colors, strict=True):
            cv2.fillConvexPoly(layer, pts - corner, color, cv2.LINE_AA, SHIFT)
            cv2.fillConvexPoly(self.ids, pts, oid, cv2.LINE_8, SHIFT)
        cv2.addWeighted(layer, alpha, sub, 1.0 - alpha, 0.0, dst=sub)

    def line(
        self,
        a: Point,
        b: Point,
        width: float,
        color: Color,
        oid: int | None,
        *,
        track: bool = True,
    ) -> None:
        """A thick line between two pixels; ``width`` [px]; oid None = colour only;
        ``track=False`` when the caller already grew the object's box."""
        t = max(round(width), 1)
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        if max(abs(ax), abs(ay), abs(bx), abs(by)) > 5e5:
            return
        if oid is not None and track:
            pad = t / 2 + 1
            if not self.grow(
                oid, min(ax, bx) - pad, min(ay, by) - pad, max(ax, bx) + pad, max(ay, by) + pad
            ):
                return
        p0, p1 = (round(ax * SCALE), round(ay * SCALE)), (round(bx * SCALE), round(by * SCALE))
        cv2.line(self.rgb, p0, p1, color, t, cv2.LINE_AA, SHIFT)
        if oid is not None:
            cv2.line(self.ids, p0, p1, oid, t, cv2.LINE_8, SHIFT)

    def circle(
        self,
        c: Point,
        radius: float,
        color: Color,
        oid: int | None,
        *,
        track: bool = True,
    ) -> None:
        r = max(radius, 0.5)
        cx, cy = float(c[0]), float(c[1])
        if max(abs(cx), abs(cy)) > 5e5:
            return
        if (
            oid is not None
            and track
            and not self.grow(oid, cx - r - 1, cy - r - 1, cx + r + 1, cy + r + 1)
        ):
            return
        cc, rr = (round(cx * SCALE), round(cy * SCALE)), round(r * SCALE)
        cv2.circle(self.rgb, cc, rr, color, -1, cv2.LINE_AA, SHIFT)
        if oid is not None:
            cv2.circle(self.ids, cc, rr, oid, -1, cv2.LINE_8, SHIFT)

    def open_patch(self, x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
        """An (h, w, 4) uint8 RGBA copy of the frame's pixels [x0, x1) x [y0, y1), alpha 255,
        to paint one billboard object into with alpha 0 (alpha falls where it covers)."""
        return cv2.cvtColor(self.rgb[y0:y1, x0:x1], cv2.COLOR_RGB2RGBA)

    def close_patch(self, patch: np.ndarray, x0: int, y0: int, oid: int) -> None:
        """Put a painted patch of a billboard back: its colours into the frame, and where at
        least half of a pixel is covered (what a non-anti-aliased fill would cover) the
        billboard's inverse depth, written at once, with id 0 (no plane to evaluate later;
        an object painted over it later sets its own id)."""
        h, w = patch.shape[:2]
        cv2.cvtColor(patch, cv2.COLOR_RGBA2RGB, dst=self.rgb[y0 : y0 + h, x0 : x0 + w])
        covered = cv2.extractChannel(patch, 3) < 128
        depth = np.float32(1.0) / np.float32(self._planes[oid - self.first_id][2])
        np.copyto(self._depth[y0 : y0 + h, x0 : x0 + w], depth, where=covered)
        np.copyto(self.ids[y0 : y0 + h, x0 : x0 + w], 0, where=covered)

    def polylines(self, segments_uv: FloatArray, color: Color, width: int = 1) -> None:
        """Colour-only line segments, e.g. floor markings: (L, 2, 2) pixels."""
        if len(segments_uv):
            pts = list(self._fix(segments_uv))
            cv2.polylines(self.rgb, pts, False, color, width, cv2.LINE_AA, SHIFT)

    # -- depth -----------------------------------------------------------------------------
    def depth(self) -> np.ndarray:
        """(H, W) float32 depth along the optical axis [m]; inf where nothing was hit."""
        depth = self._depth
        xn, yn = self._xn, self._yn
        one = np.float32(1.0)
        with np.errstate(divide="ignore"):  # (a zero inverse depth is at infinity)
            for k, (a, b, c) in enumerate(self._planes):
                x0, y0, x1, y1 = self._boxes[k]
                if x1 <= x0 or y1 <= y0:
                    continue
                won = self.ids[y0:y1, x0:x1] == self.first_id + k
                box = depth[y0:y1, x0:x1]
                if a == 0.0 and b == 0.0:  # a billboard: one depth
                    np.copyto(box, one / np.float32(c), where=won)
                    continue
                row = np.float32(a) * xn[x0:x1] + np.float32(c)
                if b == 0.0:
                    # A vertical plane seen by a level camera (a wall): one depth per column.
                    vals = cv2.repeat((one / row)[None, :], y1 - y0, 1)
                else:
                    vals = one / (row[None, :] + (np.float32(b) * yn[y0:y1])[:, None])
                # A masked copy in OpenCV: several times faster than numpy's on large boxes.
                cv2.copyTo(vals, won.view(np.uint8), box)
        return depth
