"""Candidate paths on the floor -> their visible runs in the camera image.

Each path (map frame, z = 0) is moved into the camera frame and clipped at the near plane
(a segment that crosses it is cut there, not dropped), projected, and clipped to the
image rectangle (Liang-Barsky); a path that leaves the view and comes back gives several
runs. For a pinhole camera straight floor segments stay straight in the image, so the
clipping is exact; for other models (fisheye) the path is first densified so that the
projected chords follow the curve. All paths are processed in one vectorised pass.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from navcore.geometry import resample_polyline
from navcore.perception.camera import (
    CameraModel,
    PinholeCamera,
    invert_transform,
    transform_points,
)
from navcore.types import FloatArray


def project_path(
    points_map: FloatArray,
    camera: CameraModel,
    T_map_robot: FloatArray,
    *,
    image_size: tuple[int, int] | None = None,
    densify: float = 0.05,
) -> tuple[FloatArray, ...]:
    """Visible runs of a floor path (M, 2) map frame [m] in the image: a tuple of (K, 2)
    pixel arrays, nearest run first. ``image_size`` is (width, height) of the image to
    draw on; pixels are scaled from the camera's resolution to it."""
    return project_paths([points_map], camera, T_map_robot, image_size=image_size, densify=densify)[
        0
    ]


def project_paths(
    paths: Sequence[FloatArray],
    camera: CameraModel,
    T_map_robot: FloatArray,
    *,
    image_size: tuple[int, int] | None = None,
    densify: float = 0.05,
) -> list[tuple[FloatArray, ...]]:
    """``project_path`` for several paths at once (one vectorised pass)."""
    polylines = []
    for path in paths:
        p: FloatArray = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if not isinstance(camera, PinholeCamera) and densify > 0 and len(p) > 1:
            p = resample_polyline(p, densify)
        polylines.append(p)
    result: list[tuple[FloatArray, ...]] = [() for _ in polylines]
    if sum(len(p) for p in polylines) < 2:
        return result
    owner = np.repeat(np.arange(len(polylines)), [len(p) for p in polylines])
    p = np.vstack(polylines)
    width, height = image_size or (camera.width, camera.height)
    sx, sy = width / camera.width, height / camera.height
    T_camera_map = invert_transform(
        np.asarray(T_map_robot, dtype=np.float64) @ camera.T_robot_camera
    )
    pc = transform_points(T_camera_map, np.column_stack([p, np.zeros(len(p))]))

    # Near plane: cut each segment where it crosses z = near.
    near = camera.min_depth + 1e-3
    a, b = pc[:-1], pc[1:]
    za, zb = a[:, 2], b[:, 2]
    keep = ((za > near) | (zb > near)) & (owner[:-1] == owner[1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        t_near = np.clip((near - za) / (zb - za), 0.0, 1.0)
    start_cut = za <= near
    end_cut = zb <= near
    a2 = np.where(start_cut[:, None], a + t_near[:, None] * (b - a), a)
    b2 = np.where(end_cut[:, None], a + t_near[:, None] * (b - a), b)
    a2, b2 = a2[keep], b2[keep]
    seg_id = np.flatnonzero(keep)
    start_cut, end_cut = start_cut[keep], end_cut[keep]
    if len(seg_id) == 0:
        return result
    uv, _ = camera.project(np.vstack([a2, b2]))
    uv = uv * (sx, sy)
    ua, ub = uv[: len(a2)], uv[len(a2) :]
    finite = np.isfinite(ua).all(axis=1) & np.isfinite(ub).all(axis=1)

    # Image rectangle: Liang-Barsky on every segment at once.
    d = ub - ua
    x_max, y_max = width - 1.0, height - 1.0
    pq = [
        (-d[:, 0], ua[:, 0]),
        (d[:, 0], x_max - ua[:, 0]),
        (-d[:, 1], ua[:, 1]),
        (d[:, 1], y_max - ua[:, 1]),
    ]
    t0 = np.zeros(len(ua))
    t1 = np.ones(len(ua))
    inside = finite.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        for pk, qk in pq:
            parallel = np.abs(pk) < 1e-12
            inside &= ~(parallel & (qk < 0))
            r = qk / pk
            t0 = np.where(~parallel & (pk < 0), np.maximum(t0, r), t0)
            t1 = np.where(~parallel & (pk > 0), np.minimum(t1, r), t1)
    inside &= t0 <= t1
    if not inside.any():
        return result
    s = ua + t0[:, None] * d
    e = ua + t1[:, None] * d
    start_cut = start_cut | (t0 > 1e-9)
    end_cut = end_cut | (t1 < 1 - 1e-9)
    idx = np.flatnonzero(inside)
    s, e, seg_id = s[idx], e[idx], seg_id[idx]
    start_cut, end_cut = start_cut[idx], end_cut[idx]
    brk = np.ones(len(idx), dtype=bool)
    brk[1:] = (seg_id[1:] != seg_id[:-1] + 1) | start_cut[1:] | end_cut[:-1]
    starts = np.flatnonzero(brk)
    stops = np.append(starts[1:], len(idx))
    runs: list[list[FloatArray]] = [[] for _ in polylines]
    for i0, i1 in zip(starts, stops, strict=True):
        runs[owner[seg_id[i0]]].append(np.vstack([s[i0 : i0 + 1], e[i0:i1]]))
    return [tuple(r) for r in runs]
