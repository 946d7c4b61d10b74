"""Simulation person detector: boxes the people the camera really sees, with detector noise.

Stands in for a YOLO-class detector (and a pose estimator, for body facing) when running in
the simulator. For each true person it projects the body cylinder (radius, from their
elevation up to elevation + height) into the camera at the true robot pose, cuts the box at
the image edges, and tests occlusion:

- with ``frame.depth``: inside the box, pixels within ``depth_tolerance`` of the body's depth
  are the person, nearer ones occluders (people or props); the box shrinks to the person's
  visible pixels and is dropped when less than ``min_visible`` of it is seen;
- without depth: geometrically, against nearer people's projected boxes only (props are not
  in the ground truth), column by column.

Then: misses (``miss_rate``), box-edge noise, scores (lower when occluded, as real detectors
do, which feeds ByteTrack's low-score association), false positives (Poisson, low scores)
and a noisy facing in the camera's ground plane (``PersonDetection.facing`` convention).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.errors import ConfigError
from navcore.perception.base import DETECTORS
from navcore.perception.camera import CameraModel, invert_transform, optical_axis_yaw
from navcore.perception.camera import transform_points as apply
from navcore.types import PersonDetection, SensorFrame, TruePerson, wrap_angle

FloatArray = npt.NDArray[np.floating[Any]]

_ANGLES = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
_COS, _SIN = np.cos(_ANGLES), np.sin(_ANGLES)


@dataclass(frozen=True)
class SimDetectorOptions:
    box_noise_px: float = 2.0
    """1-sigma noise of each box edge [px]"""
    box_noise_rel: float = 0.02
    """additional 1-sigma edge noise as a fraction of the box height"""
    miss_rate: float = 0.03
    """probability that a visible person is not detected in a frame"""
    false_positive_rate: float = 0.05
    """mean number of false boxes per frame (Poisson)"""
    score_mean: float = 0.85
    score_std: float = 0.07
    """true-positive scores ~ N(mean, std), scaled by (0.5 + 0.5 * visible fraction)"""
    fp_score_min: float = 0.1
    fp_score_max: float = 0.6
    """false-positive scores ~ U(min, max)"""
    min_visible: float = 0.3
    """a person less visible than this (occlusion) is not detected"""
    min_in_frame: float = 0.25
    """nor one with less than this fraction of the body box inside the image"""
    min_box_height: float = 12.0
    """nor one whose box is shorter [px]"""
    max_range: float = 20.0
    """nor one further along the optical axis [m]"""
    depth_tolerance: float = 0.3
    """depth pixels within body radius + this of the body's depth belong to it [m]"""
    facing: bool = True
    """estimate body facing (a pose estimator's output)"""
    facing_std: float = 0.3
    """1-sigma noise of the facing estimate [rad]"""
    seed: int = 0


@DETECTORS.register("sim", options=SimDetectorOptions)
class SimDetector:
    """Ground-truth-based detector; needs ``frame.truth`` and ``frame.camera``."""

    def __init__(self, options: SimDetectorOptions | None = None, *, seed: int | None = None):
        self.options = options or SimDetectorOptions()
        self._rng = np.random.default_rng(self.options.seed if seed is None else seed)

    def reset(self, seed: int | None = None) -> None:
        self._rng = np.random.default_rng(self.options.seed if seed is None else seed)

    def detect(self, frame: SensorFrame) -> list[PersonDetection]:
        if frame.image is None or frame.camera is None:
            return []
        if frame.truth is None:
            raise ConfigError("the 'sim' detector needs simulator ground truth (frame.truth)")
        cam = frame.camera
        T_map_robot = frame.truth.robot.matrix4()
        T_cam_map = invert_transform(T_map_robot @ cam.T_robot_camera)
        visible = self.visible_boxes(frame.truth.people, cam, T_cam_map, frame.depth)
        axis_yaw = optical_axis_yaw(cam, T_map_robot)
        return self._corrupt(visible, cam, axis_yaw)

    # -- what the camera sees ----------------------------------------------------------
    def visible_boxes(
        self,
        people: tuple[TruePerson, ...],
        camera: CameraModel,
        T_camera_map: FloatArray,
        depth: FloatArray | None,
    ) -> list[tuple[TruePerson, FloatArray, float]]:
        """(person, cut and occlusion-shrunk box (4,), visible fraction) of each seen person."""
        o = self.options
        projected = []
        if not people:
            return []
        # Every person's chest point and body outline (a ring of points at the feet and at
        # the head) transformed and projected in one pass; the values are those of doing it
        # person by person.
        n, k = len(people), len(_ANGLES)
        px = np.array([p.position[0] for p in people], dtype=np.float64)
        py = np.array([p.position[1] for p in people], dtype=np.float64)
        radius = np.array([p.radius for p in people], dtype=np.float64)[:, None]
        elevation = np.array([p.elevation for p in people], dtype=np.float64)
        height = np.array([p.height for p in people], dtype=np.float64)
        # The outlines' points (n x 2k rows), then the chest points (n rows).
        pts = np.empty((n * (2 * k + 1), 3))
        body = pts[: n * 2 * k].reshape(n, 2 * k, 3)
        body[:, :k, 0] = body[:, k:, 0] = px[:, None] + radius * _COS
        body[:, :k, 1] = body[:, k:, 1] = py[:, None] + radius * _SIN
        body[:, :k, 2] = elevation[:, None]
        body[:, k:, 2] = (elevation + height)[:, None]
        chest = pts[n * 2 * k :]
        chest[:, 0], chest[:, 1], chest[:, 2] = px, py, elevation + 0.55 * height
        p_cam = apply(T_camera_map, pts)
        depth_of = p_cam[n * 2 * k :, 2].tolist()
        uv_all, front_all = camera.project_unclipped(p_cam[: n * 2 * k])
        uv_all = uv_all.reshape(n, 2 * k, 2)
        in_front = front_all.reshape(n, 2 * k).all(axis=1).tolist()
        # Each body's box (min and max over its outline); rows behind the camera hold NaN
        # and are skipped below.
        lo, hi = uv_all.min(axis=1).tolist(), uv_all.max(axis=1).tolist()
        w, h = float(camera.width), float(camera.height)
        for i, person in enumerate(people):
            if depth_of[i] > o.max_range:
                continue
            if not in_front[i]:  # partly behind the camera: too close to box
                continue
            full = [lo[i][0], lo[i][1], hi[i][0], hi[i][1]]
            # np.clip(full, 0, [w, h, w, h]) on the four floats
            cut = [min(max(full[0], 0.0), w), min(max(full[1], 0.0), h)]
            cut += [min(max(full[2], 0.0), w), min(max(full[3], 0.0), h)]
            area = (full[2] - full[0]) * (full[3] - full[1])
            cut_area = max(cut[2] - cut[0], 0.0) * max(cut[3] - cut[1], 0.0)
            if (
                area <= 0
                or cut_area / area < o.min_in_frame
                or full[3] - full[1] < o.min_box_height
            ):
                continue
            projected.append((person, np.array(cut), depth_of[i]))
        projected.sort(key=lambda item: item[2])  # nearest first
        out = []
        for i, (person, cut, z) in enumerate(projected):
            if depth is not None:
                box, vis = self._depth_visibility(cut, z, person.radius, depth)
            else:
                nearer = [p[1] for p in projected[:i]]
                box, vis = _geometric_visibility(cut, nearer)
            if vis >= o.min_visible and box[3] - box[1] >= o.min_box_height * 0.5:
                out.append((person, box, vis))
        return out

    def _depth_visibility(
        self, cut: FloatArray, z: float, radius: float, depth: FloatArray
    ) -> tuple[FloatArray, float]:
        c0, r0 = math.floor(cut[0]), math.floor(cut[1])
        c1, r1 = math.ceil(cut[2]), math.ceil(cut[3])
        patch = np.asarray(depth)[r0:r1, c0:c1]
        if patch.size == 0:
            return cut, 0.0
        tol = radius + self.options.depth_tolerance
        # The person's pixels (row-major: their rows increase), the nearer ones counted.
        rows, cols = np.nonzero(np.abs(patch - z) <= tol)
        seen, hidden = len(rows), int(np.count_nonzero(patch < z - tol))
        if seen == 0:
            return cut, 0.0
        box = np.array(
            [
                max(cut[0], c0 + int(cols.min())),
                max(cut[1], r0 + int(rows[0])),
                min(cut[2], c0 + int(cols.max()) + 1),
                min(cut[3], r0 + int(rows[-1]) + 1),
            ],
            dtype=np.float64,
        )
        return box, seen / (seen + hidden)

    # -- detector noise ------------------------------------------------------------------
    def _corrupt(
        self,
        visible: list[tuple[TruePerson, FloatArray, float]],
        camera: CameraModel,
        axis_yaw: float,
    ) -> list[PersonDetection]:
        o, rng = self.options, self._rng
        w, h = float(camera.width), float(camera.height)
        dets = []
        for person, box, vis in visible:
            if rng.random() < o.miss_rate:
                continue
            std = math.hypot(o.box_noise_px, o.box_noise_rel * (box[3] - box[1]))
            x0, y0, x1, y1 = (box + rng.normal(0.0, std, 4)).tolist()
            # sorted corners, then np.clip(b, 0, [w, h, w, h]), on Python floats
            x0, x1 = min(max(min(x0, x1), 0.0), w), min(max(max(x0, x1), 0.0), w)
            y0, y1 = min(max(min(y0, y1), 0.0), h), min(max(max(y0, y1), 0.0), h)
            if x1 - x0 < 1.0 or y1 - y0 < 1.0:
                continue
            b = np.array([x0, y0, x1, y1])
            score = min(max(rng.normal(o.score_mean, o.score_std), 0.05), 0.99)
            score *= 0.5 + 0.5 * vis
            facing = facing_std = None
            if o.facing:
                facing = wrap_angle(person.heading - axis_yaw + rng.normal(0.0, o.facing_std))
                facing_std = o.facing_std
            dets.append(PersonDetection(b, score, facing, facing_std))
        for _ in range(int(rng.poisson(o.false_positive_rate))):
            bh = rng.uniform(30.0, 0.6 * h)
            bw = bh * rng.uniform(0.3, 0.5)
            x0, y0 = rng.uniform(0.0, max(w - bw, 1.0)), rng.uniform(0.0, max(h - bh, 1.0))
            score = float(rng.uniform(o.fp_score_min, o.fp_score_max))
            dets.append(PersonDetection(np.array([x0, y0, x0 + bw, y0 + bh]), score))
        return dets


def _geometric_visibility(
    cut: FloatArray, nearer: list[FloatArray], columns: int = 32
) -> tuple[FloatArray, float]:
    """Visible fraction of a box behind nearer people's boxes, and the visible columns' box.

    A column of the box is hidden when a nearer box spans it and covers at least half the
    box's rows."""
    xs = np.linspace(cut[0], cut[2], columns + 1)
    mid = (xs[:-1] + xs[1:]) / 2
    hidden = np.zeros(columns, dtype=bool)
    height = max(cut[3] - cut[1], 1e-9)
    for nb in nearer:
        v = max(min(cut[3], nb[3]) - max(cut[1], nb[1]), 0.0) / height
        if v >= 0.5:
            hidden |= (mid >= nb[0]) & (mid <= nb[2])
    if hidden.all():
        return cut, 0.0
    seen = np.flatnonzero(~hidden)
    box = np.array([xs[seen[0]], cut[1], xs[seen[-1] + 1], cut[3]])
    return box, float((~hidden).mean())
