"""The visual prompt: candidate paths drawn on the robot's camera image, as in the paper.

Each candidate (map frame, on the floor z = 0) is projected into the image as a list of
visible runs (``projection.project_paths``: clipped at the near plane and to the image).
Each run is drawn as an antialiased red curve, and the candidate's number (``index + 1``;
candidates come left to right) sits in a white circle with a dark outline near the far end
of its visible part. Labels never overlap: a label that would collide with one already placed, or sit on
another candidate's curve, slides back along its own curve toward the robot.

Images are RGB, so red is (255, 0, 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from navcore.geometry import resample_polyline, truncate_polyline
from navcore.perception.camera import CameraModel
from navcore.selection.projection import project_paths
from navcore.types import Candidate, FloatArray, UInt8Array


@dataclass(frozen=True)
class DrawOptions:
    color: tuple[int, int, int] = (255, 0, 0)
    """curve colour, RGB"""
    thickness: int = 0
    """curve thickness [px]; 0 scales it to the image (3 px at 480 rows)"""
    label_radius: int = 0
    """label circle radius [px]; 0 scales it to the image (15 px at 480 rows)"""
    max_length: float = 0.0
    """draw only the first metres of each path [m]; 0 draws all of it"""
    densify: float = 0.05
    """path spacing before projecting through a non-pinhole camera [m]"""


@dataclass(frozen=True)
class CandidateOverlay:
    """Where one candidate lands in the image."""

    index: int
    runs: tuple[FloatArray, ...]
    """visible runs, each (K, 2) float64 pixels (u right, v down), nearest first [px]"""
    label_center: FloatArray | None
    """(2,) centre of the number's circle [px]; None when nothing is visible"""

    @property
    def uv(self) -> FloatArray:
        """(K, 2) all visible pixels, runs concatenated in order [px]."""
        if not self.runs:
            return np.zeros((0, 2))
        return np.vstack(self.runs)


def _scaled(value: int, height: int, width: int, divisor: float, minimum: int) -> int:
    return value if value > 0 else max(minimum, round(min(height, width) / divisor))


def _along(runs: Sequence[FloatArray], step: float) -> FloatArray:
    """(N, 2) points every ``step`` px along the runs, in path order."""
    pts = [resample_polyline(r, step) if len(r) > 1 else r for r in runs]
    return np.vstack(pts) if pts else np.zeros((0, 2))


def _place_labels(
    overlays: list[tuple[int, tuple[FloatArray, ...]]], radius: int, width: int, height: int
) -> list[FloatArray | None]:
    """Label centres, each near its run's far end, clear of earlier labels and other curves.

    Spots are tried every ``radius`` pixels from the far end back toward the robot; the
    first one at least a label's width from the labels already placed and two radii from
    every other curve wins, else the first one clear of the labels. "Near another curve"
    is looked up in a grid of ``radius``-sized cells holding one bit per candidate, grown
    by two cells: a curve within two radii is always found (one up to three may be too).
    """
    samples = [_along(runs, max(radius / 2.0, 1.0)) for _, runs in overlays]
    lo = np.array([radius + 1.0, radius + 1.0])
    hi = np.array([width - radius - 2.0, height - radius - 2.0])
    cell = float(max(radius, 1))
    gw, gh = int(width // cell) + 1, int(height // cell) + 1
    top = np.array([gw - 1, gh - 1])
    near = np.zeros((gh, gw), dtype=np.uint64)
    if len(samples) <= 64:
        bits = np.zeros((gh, gw), dtype=np.uint64)
        for k, pts in enumerate(samples):
            if len(pts):
                # np.clip(cells, 0, top) as two ufunc calls (the same cells)
                c = np.minimum(np.maximum((pts // cell).astype(np.int64), 0), top)
                bits[c[:, 1], c[:, 0]] |= np.uint64(1 << k)
        # Grown by two cells each way: the OR over the 5 x 5 neighbourhood, as a row pass
        # then a column pass (OR is associative: the same bits as the 25 shifted ORs).
        padded = np.pad(bits, 2)
        rows = np.zeros((gh + 4, gw), dtype=np.uint64)
        for dx in range(5):
            rows |= padded[:, dx : dx + gw]
        for dy in range(5):
            near |= rows[dy : dy + gh]
    placed: list[FloatArray] = []
    centres: list[FloatArray | None] = []
    for k, pts in enumerate(samples):
        if len(pts) == 0:
            centres.append(None)
            continue
        spots = np.minimum(np.maximum(pts[::-2], lo), hi)  # far end first, every radius px
        if placed:
            d = spots[:, None, :] - np.array(placed)[None, :, :]
            dl = np.min(d[..., 0] ** 2 + d[..., 1] ** 2, axis=1)
        else:
            dl = np.full(len(spots), np.inf)
        free = dl >= (2 * radius + 2) ** 2
        c = np.minimum(np.maximum((spots // cell).astype(np.int64), 0), top)
        others = np.uint64(~(1 << k) & ((1 << 64) - 1))
        clear = (near[c[:, 1], c[:, 0]] & others) == 0
        good = np.flatnonzero(free & clear)
        if len(good) == 0:
            good = np.flatnonzero(free)
        # crowded everywhere: the spot furthest from the other labels
        best = spots[good[0]] if len(good) else spots[int(np.argmax(dl))]
        placed.append(best)
        centres.append(best)
    return centres


def layout_candidates(
    candidates: Sequence[Candidate],
    camera: CameraModel,
    T_map_robot: FloatArray,
    *,
    image_size: tuple[int, int] | None = None,
    options: DrawOptions | None = None,
) -> tuple[CandidateOverlay, ...]:
    """Where each candidate's curve and label go in an image of ``image_size`` (w, h)."""
    opts = options or DrawOptions()
    width, height = image_size or (camera.width, camera.height)
    radius = _scaled(opts.label_radius, height, width, 32.0, 8)
    paths = [
        c.points if opts.max_length <= 0 else truncate_polyline(c.points, opts.max_length)
        for c in candidates
    ]
    all_runs = project_paths(
        paths, camera, T_map_robot, image_size=(width, height), densify=opts.densify
    )
    projected = [(c.index, runs) for c, runs in zip(candidates, all_runs, strict=True)]
    centres = _place_labels(projected, radius, width, height)
    return tuple(
        CandidateOverlay(index=i, runs=runs, label_center=centre)
        for (i, runs), centre in zip(projected, centres, strict=True)
    )


def _draw_label(image: UInt8Array, centre: FloatArray, text: str, radius: int) -> None:
    font = cv2.FONT_HERSHEY_SIMPLEX
    cx, cy = round(float(centre[0])), round(float(centre[1]))
    outline = max(1, radius // 6)
    cv2.circle(image, (cx, cy), radius, (255, 255, 255), -1, cv2.LINE_AA)
    cv2.circle(image, (cx, cy), radius, (30, 30, 30), outline, cv2.LINE_AA)
    thick = max(1, radius // 7)
    (tw, th), _ = cv2.getTextSize(text, font, 1.0, thick)
    scale = min(1.1 * radius / th, 1.4 * radius / tw)
    (tw, th), _ = cv2.getTextSize(text, font, scale, thick)
    org = (cx - tw // 2, cy + th // 2)
    cv2.putText(image, text, org, font, scale, (20, 20, 20), thick, cv2.LINE_AA)


def draw_candidates(
    image: UInt8Array,
    candidates: Sequence[Candidate],
    camera: CameraModel,
    T_map_robot: FloatArray,
    *,
    options: DrawOptions | None = None,
) -> tuple[UInt8Array, list[FloatArray]]:
    """Draw the numbered candidates on a copy of ``image`` (H, W, 3) uint8 RGB.

    T_map_robot: (4, 4) robot pose in the map at the time the image was taken.
    Returns the annotated image and, per candidate, (K, 2) pixels of its visible part.
    """
    opts = options or DrawOptions()
    out = np.ascontiguousarray(image, dtype=np.uint8).copy()
    height, width = out.shape[:2]
    thickness = _scaled(opts.thickness, height, width, 160.0, 2)
    radius = _scaled(opts.label_radius, height, width, 32.0, 8)
    overlays = layout_candidates(
        candidates, camera, T_map_robot, image_size=(width, height), options=opts
    )
    shift = 4  # sub-pixel vertices: coordinates are multiplied by 2**shift
    curves = [
        np.round(run * (1 << shift)).astype(np.int32).reshape(-1, 1, 2)
        for o in overlays
        for run in o.runs
    ]
    if curves:
        cv2.polylines(out, curves, False, opts.color, thickness, cv2.LINE_AA, shift)
    for o in overlays:
        if o.label_center is not None:
            _draw_label(out, o.label_center, str(o.index + 1), radius)
    return out, [o.uv for o in overlays]


def depth_overlay(
    image: UInt8Array,
    depth: FloatArray,
    *,
    mode: str = "side",
    max_depth: float = 10.0,
    alpha: float = 0.5,
    colormap: str = "jet",
) -> UInt8Array:
    """The teacher prompt's depth view: depth as 0-255 where low means further.

    depth: (H, W) along the optical axis [m], inf/NaN where nothing was hit (shown as 0,
    the furthest). ``mode`` "side" puts the colour-mapped depth to the right of the image,
    "blend" mixes it in with weight ``alpha``. Returns (H, W or 2W, 3) uint8 RGB.
    """
    d = np.asarray(depth, dtype=np.float32)
    valid = np.isfinite(d) & (d > 0)
    near = 1.0 - np.clip(np.where(valid, d, max_depth), 0.0, max_depth) / max_depth
    u8 = np.round(255.0 * near).astype(np.uint8)
    if u8.shape[:2] != image.shape[:2]:
        size = (image.shape[1], image.shape[0])
        u8 = np.asarray(cv2.resize(u8, size, interpolation=cv2.INTER_NEAREST), dtype=np.uint8)
    if colormap == "gray":
        coloured: UInt8Array = np.repeat(u8[:, :, None], 3, axis=2)
    else:
        maps = {
            "jet": cv2.COLORMAP_JET,
            "turbo": cv2.COLORMAP_TURBO,
            "inferno": cv2.COLORMAP_INFERNO,
        }
        if colormap not in maps:
            raise ValueError(f"unknown colormap {colormap!r} (known: gray, {', '.join(maps)})")
        coloured = np.asarray(
            cv2.cvtColor(cv2.applyColorMap(u8, maps[colormap]), cv2.COLOR_BGR2RGB), dtype=np.uint8
        )
    img = np.ascontiguousarray(image, dtype=np.uint8)
    if mode == "side":
        return np.hstack([img, coloured])
    if mode == "blend":
        return np.asarray(cv2.addWeighted(img, 1.0 - alpha, coloured, alpha, 0.0), dtype=np.uint8)
    raise ValueError(f"depth overlay mode must be 'side' or 'blend', not {mode!r}")
