"""LiDAR depth registration of person boxes: 3D positions for 2D detections.

Follows the paper's perception module: project the LiDAR points into the image, take the
points inside each (horizontally shrunk) person box, cluster their depths with k-means
(3 clusters) and take the dominant cluster as the person; fewer than ``min_points`` points
means no position for that box in this frame (``ok`` False), never a guess.

Choices made here, beyond the paper's sentence:
- depth = distance along the optical axis (camera z); the clusters are found on it;
- floor returns (below ``min_height`` in the robot frame) are dropped before clustering,
  since the bottom of every standing person's box looks at the floor;
- boxes are handled nearest first and a LiDAR return goes to one person at most: a far
  person's box overlapping a nearer person's takes only the returns the nearer one left
  (and none if fewer than ``min_points`` remain), so it does not jump onto the nearer body;
  a box whose position still lands on a nearer box's person gets none;
- when the box's track has a predicted depth (``prior_depth``), a cluster of at least
  ``min_points`` within ``prior_gate`` of it is taken instead of the dominant one (a person
  half hidden behind another keeps their own depth);
- a box cut at the left or right image edge is extended past it to the width its height
  implies: the LiDAR sees the rest of the body, and the shrunk box stays centred on it;
- consecutive clusters closer than ``merge_gap`` are merged first, so a person split in two
  by a fixed k does not lose the vote to the wall behind; ties go to the nearer cluster;
- the position is the dominant cluster's mean 3D point (not a range along the box-centre
  ray), pushed ``surface_offset`` further away from the LiDAR in the ground plane: the
  returns lie on the body's near surface. For a cylinder of radius r seen through the
  central fraction s of its width, the mean return is r * (s sqrt(1 - s^2) + asin s) / (2 s)
  in front of the axis (0.94 r for s = 0.6, pi/4 r for the whole width), the default
  offset. Its height is kept (someone on a ladder stands higher).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.perception.boxes import as_boxes, shrink_boxes
from navcore.perception.camera import (
    CameraModel,
    PinholeCamera,
    T_camera_lidar,
    transform_points,
)
from navcore.perception.kmeans1d import KMeans1D, kmeans_1d, kmeans_1d_many, merge_close_lists

FloatArray = npt.NDArray[np.floating[Any]]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

_DENSE_TESTS = 20_000
"""up to this many pixel-box pairs, every pair is tested (one boolean array) instead of
looking the boxes up in the column-sorted pixels"""
_COLUMN_SLACK = 1e-3
"""slack of the column pre-selection [px]: far more than the rounding of the column from
two matrix-vector products (below 1e-5 px for points in front of the near plane)"""
_DEPTH_SLACK = 1e-6
"""slack of the depth pre-selection [m]: far more than a matrix-vector product's rounding
differs from the full transform's on LiDAR coordinates (below 1e-9 m within 1 km)"""


@dataclass(frozen=True)
class RegistrationOptions:
    box_shrink_x: float = 0.6
    """fraction of the box width kept, about its centre (the sides see the background)"""
    box_shrink_y: float = 0.9
    """fraction of the box height kept"""
    clusters: int = 3
    """k of the depth k-means"""
    min_points: int = 3
    """fewer points in a box means no position this frame"""
    merge_gap: float = 0.35
    """clusters whose depths differ by less are one surface [m]"""
    min_height: float = 0.12
    """points lower than this above the floor (robot frame) are ground returns [m]"""
    max_height: float = 3.5
    """points higher than this are ignored [m]"""
    max_depth: float = 30.0
    """points further along the optical axis are ignored [m]"""
    body_radius: float = 0.2
    """radius of a person's body, for the default surface offset [m]"""
    surface_offset: float | None = None
    """pushes the mean return from the body surface to its axis [m]; None: computed from
    body_radius and box_shrink_x for a cylinder"""
    claim_margin: float = 0.15
    """a registered person's returns are claimed in their box widened by this fraction of
    its width on each side [-]"""
    duplicate_distance: float = 0.3
    """a box whose person lands this close to a nearer box's gets no position [m]"""
    prior_gate: float = 0.6
    """a cluster this close to the track's predicted depth is preferred to the dominant
    one [m]"""
    edge_margin: float = 2.0
    """a box this close to the left or right image edge is cut by it [px]"""
    edge_aspect: float = 0.3
    """width / height a cut box is extended to, past the edge"""

    def __post_init__(self) -> None:
        if not (0 < self.box_shrink_x <= 1 and 0 < self.box_shrink_y <= 1):
            raise ValueError("box_shrink_x and box_shrink_y must be in (0, 1]")
        if self.clusters < 1 or self.min_points < 1:
            raise ValueError("clusters and min_points must be >= 1")

    @property
    def offset(self) -> float:
        """The surface-to-axis offset in use [m]."""
        if self.surface_offset is not None:
            return float(self.surface_offset)
        s = self.box_shrink_x
        return self.body_radius * (s * math.sqrt(1.0 - s * s) + math.asin(s)) / (2.0 * s)


@dataclass(frozen=True)
class Registration:
    """Per-box results of one frame (row i belongs to box i)."""

    ok: BoolArray
    """(M,) a position was found"""
    p_robot: FloatArray
    """(M, 3) person position in the robot frame [m]; NaN where not ok"""
    p_map: FloatArray
    """(M, 3) the same in the map frame [m]; NaN where not ok"""
    num_points: IntArray
    """(M,) LiDAR points inside the shrunk box"""
    num_dominant: IntArray
    """(M,) points in the dominant cluster"""
    depth: FloatArray
    """(M,) mean depth of the dominant cluster along the optical axis [m]; NaN if not ok"""


def _dominant(d: FloatArray, o: RegistrationOptions, prior: float) -> tuple[BoolArray, float]:
    """Members of the person's depth cluster among (n,) depths, and its mean depth.

    The dominant (largest) cluster, unless ``prior`` (the track's predicted depth, NaN when
    none) lies within ``prior_gate`` of a cluster with at least ``min_points`` members:
    then the nearest such cluster.
    """
    return _pick(d, kmeans_1d(d, o.clusters), o, prior)


def _dominant_many(
    ds: list[FloatArray], o: RegistrationOptions, priors: list[float]
) -> list[tuple[BoolArray, float]]:
    """``_dominant`` of several boxes' depths, their k-means set up together."""
    kms = kmeans_1d_many(ds, o.clusters)
    return [_pick(d, km, o, p) for d, km, p in zip(ds, kms, priors, strict=True)]


def _pick(
    d: FloatArray, km: KMeans1D, o: RegistrationOptions, prior: float
) -> tuple[BoolArray, float]:
    # On Python lists (the same values and choices as argmax / argmin on the arrays: the
    # first of equal ones, the nearest cluster on ties).
    group, centers, counts = merge_close_lists(km, o.merge_gap)
    best = max(range(len(counts)), key=counts.__getitem__)
    if math.isfinite(prior):
        gap = [abs(c - prior) for c in centers]
        near = [
            j for j in range(len(counts)) if counts[j] >= o.min_points and gap[j] <= o.prior_gate
        ]
        if near:
            best = min(near, key=gap.__getitem__)
    # Members: labels (searchsorted on the increasing bounds, side "right") within the run
    # of clusters merged into ``best``; the same as group[km.labels(d)] == best.
    first, last = group.index(best), len(group) - 1 - group[::-1].index(best)
    d = np.asarray(d, dtype=np.float64)
    if first > 0 and last < len(group) - 1:
        members = (d >= km.bounds[first - 1]) & (d < km.bounds[last])
    elif first > 0:
        members = d >= km.bounds[first - 1]
    elif last < len(group) - 1:
        members = d < km.bounds[last]
    else:
        members = np.ones(len(d), dtype=bool)
    return members, centers[best]


def _column_bins(u: FloatArray, width: int) -> npt.NDArray[np.int16]:
    """A non-decreasing int16 image-column bin of each u [px] (u clipped to [-2 W, 3 W],
    2000 bins): the points are sorted by it with numpy's radix sort."""
    lo, hi = -2.0 * width, 3.0 * width
    return ((np.clip(u, lo, hi) - lo) * (2000.0 / (hi - lo))).astype(np.int16)


def _points_in_boxes(uv: FloatArray, width: int, boxes: FloatArray) -> tuple[IntArray, IntArray]:
    """The pixels of (N, 2) ``uv`` inside each of (M, 4) boxes (bounds included), all boxes
    in one pass: (K,) indices into ``uv``, box after box (within a box in index order for
    up to ``_DENSE_TESTS`` pixel-box pairs, else in column order), and (M,) how many per
    box.

    The pixels are sorted by column bin, so that a box's columns are one contiguous run of
    them, tested exactly on that run only; only the pixels in a bin some box reaches are
    sorted (the rest of the image holds no hit, and leaving it out changes no run: a
    stable sort keeps the order of what remains).
    """
    b = as_boxes(boxes)
    m = len(b)
    if len(uv) * m <= _DENSE_TESTS:  # few pixels: every pixel against every box at once
        u, v = uv[:, 0], uv[:, 1]
        hit = (u >= b[:, 0:1]) & (u <= b[:, 2:3]) & (v >= b[:, 1:2]) & (v <= b[:, 3:4])
        box, idx = np.nonzero(hit)  # box after box, in index order within a box
        return idx, np.bincount(box, minlength=m)
    bad = np.isnan(b).any(axis=1)  # a NaN side holds no pixel
    edges = _column_bins(np.where(bad[:, None], 0.0, b[:, [0, 2]]), width).astype(np.int64)
    bins = _column_bins(uv[:, 0], width)
    # The bins covered by at least one box (a slice per box: a frame has a few boxes).
    covered = np.zeros(2001, dtype=bool)
    for first, last in edges[~bad].tolist():
        covered[first : last + 1] = True
    keep = np.flatnonzero(covered[bins])
    kept = bins[keep]
    order = keep[np.argsort(kept, kind="stable")]
    sorted_bins = bins[order]
    lo = sorted_bins.searchsorted(edges[:, 0], side="left")
    hi = sorted_bins.searchsorted(edges[:, 1], side="right")
    run = np.where(bad, 0, np.maximum(hi - lo, 0))
    box = np.repeat(np.arange(m), run)
    pos = np.arange(len(box)) + np.repeat(lo - (np.cumsum(run) - run), run)
    idx = order[pos]
    u, v, bb = uv[idx, 0], uv[idx, 1], b[box]
    hit = (u >= bb[:, 0]) & (u <= bb[:, 2]) & (v >= bb[:, 1]) & (v <= bb[:, 3])
    return idx[hit], np.bincount(box[hit], minlength=m)


def _row_product(p: FloatArray, row: FloatArray) -> FloatArray:
    """``p @ row`` for (N, 3) points, for pre-selections only (which allow for rounding):
    a row along an axis (one entry +-1, the others 0: a level mounting) reads that
    column, without the product."""
    nonzero = np.flatnonzero(row)
    if len(nonzero) == 1 and abs(row[nonzero[0]]) == 1.0:
        j = int(nonzero[0])
        return p[:, j] if row[j] > 0 else -p[:, j]
    return p @ row


def _in_pinhole_columns(
    p_l: FloatArray, z_row: FloatArray, T_cl: FloatArray, camera: PinholeCamera, boxes: FloatArray
) -> IntArray:
    """Indices of the (N, 3) LiDAR points whose pinhole image column may fall within some
    box's columns: a superset of the points any box holds, so that only those are
    transformed and projected.

    The column is computed from two rows of the transform (``z_row``: the third, without
    its offset), matrix-vector products whose last bits may differ from the full
    transform's; the column ranges are widened by ``_COLUMN_SLACK`` for that. Points at or
    behind the near plane are kept (the exact depth test drops them).
    """
    x = _row_product(p_l, T_cl[0, :3]) + T_cl[0, 3]
    z = z_row + T_cl[2, 3]
    near = z <= camera.min_depth + _DEPTH_SLACK
    with np.errstate(divide="ignore", invalid="ignore"):
        u = camera.fx * x / z + camera.cx
    # The union of the boxes' column ranges as sorted disjoint intervals: a column is
    # inside one when an odd number of interval edges lie at or before it.
    spans = sorted(
        (a - _COLUMN_SLACK, c + _COLUMN_SLACK)
        for a, c in np.asarray(boxes)[:, [0, 2]].tolist()
        if a <= c  # a NaN side holds no pixel (comparisons with NaN are False)
    )
    edges: list[float] = []
    for a, c in spans:
        if edges and a <= edges[-1]:
            edges[-1] = max(edges[-1], c)
        else:
            edges += [a, c]
    odd = np.searchsorted(np.array(edges), u, side="right") & 1
    return np.flatnonzero(odd.astype(bool) | near)


class DepthRegistrar:
    """Registers LiDAR depth to person boxes (stateless, but for a cached transform)."""

    def __init__(self, options: RegistrationOptions | None = None) -> None:
        self.options = options or RegistrationOptions()
        self._T_cl: tuple[bytes, FloatArray] | None = None

    def _camera_lidar(self, camera: CameraModel, T_robot_lidar: FloatArray) -> FloatArray:
        """``T_camera_lidar``, kept while the camera and LiDAR mountings stay the same (they
        are fixed on a robot)."""
        key = np.asarray(camera.T_robot_camera).tobytes() + T_robot_lidar.tobytes()
        if self._T_cl is None or self._T_cl[0] != key:
            self._T_cl = (key, T_camera_lidar(camera, T_robot_lidar))
        return self._T_cl[1]

    def extend_cut_boxes(self, boxes: FloatArray, camera: CameraModel) -> FloatArray:
        """Boxes touching the left or right image edge, widened past it to the width their
        height implies (``edge_aspect``): the body goes on beyond the image, and the
        LiDAR sees it there."""
        o = self.options
        b = as_boxes(boxes).copy()
        w_min = o.edge_aspect * (b[:, 3] - b[:, 1])
        left = b[:, 0] <= o.edge_margin
        right = b[:, 2] >= camera.width - o.edge_margin
        b[left, 0] = np.minimum(b[left, 0], b[left, 2] - w_min[left])
        b[right, 2] = np.maximum(b[right, 2], b[right, 0] + w_min[right])
        return b

    def register(
        self,
        points: FloatArray,
        T_robot_lidar: FloatArray,
        camera: CameraModel,
        boxes: FloatArray,
        T_map_robot: FloatArray,
        prior_depth: FloatArray | None = None,
    ) -> Registration:
        """points: (N, 3) LiDAR frame [m]; boxes: (M, 4) [px]; T_map_robot: (4, 4) odometry;
        prior_depth: (M,) each box's track's predicted depth along the optical axis [m],
        NaN where there is none."""
        o = self.options
        b = as_boxes(boxes)
        m = len(b)
        ok = np.zeros(m, dtype=bool)
        p_robot = np.full((m, 3), np.nan)
        num_points = np.zeros(m, dtype=np.int64)
        num_dom = np.zeros(m, dtype=np.int64)
        depth = np.full(m, np.nan)
        p_l = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        T_rl = np.asarray(T_robot_lidar, dtype=np.float64)
        if m and len(p_l):
            # Height first (one row of the transform), and the depth along the optical axis
            # by one row of the camera transform too, so only plausible points are
            # transformed and projected. That row is a matrix-vector product whose last bit
            # may differ from the full transform's, so it pre-selects with a slack; the
            # exact depth test is made on the transformed points (the same values as
            # transforming all of them: the product is computed row by row).
            if T_rl[2, 0] == 0.0 and T_rl[2, 1] == 0.0 and T_rl[2, 2] == 1.0:
                z_robot = p_l[:, 2] + T_rl[2, 3]  # a level LiDAR: the same values, cheaper
            else:
                z_robot = p_l @ T_rl[2, :3] + T_rl[2, 3]
            T_cl = self._camera_lidar(camera, T_rl)
            z_row = _row_product(p_l, T_cl[2, :3])
            plausible = (
                (z_robot >= o.min_height)
                & (z_robot <= o.max_height)
                & (z_row > camera.min_depth - T_cl[2, 3] - _DEPTH_SLACK)
                & (z_row <= o.max_depth - T_cl[2, 3] + _DEPTH_SLACK)
            )
            sel = np.flatnonzero(plausible)
            p_l = p_l.take(sel, 0)
            prior = np.full(m, np.nan) if prior_depth is None else np.asarray(prior_depth, float)
            full = self.extend_cut_boxes(b, camera)
            # Each box's points as increasing indices into p_l (the order of the points),
            # looked up with those of the claim boxes (below) in one pass.
            shrunk = shrink_boxes(full, o.box_shrink_x, o.box_shrink_y)
            claim_boxes = shrink_boxes(full, 1.0 + 2.0 * o.claim_margin, 1.0)
            queries = np.concatenate([shrunk, claim_boxes])
            if isinstance(camera, PinholeCamera):
                p_l = p_l.take(_in_pinhole_columns(p_l, z_row.take(sel), T_cl, camera, queries), 0)
            p_cam = transform_points(T_cl, p_l)
            # Only points in front of the camera (z > min_depth, which no camera projects) and
            # within max_depth are projected.
            z_cam = p_cam[:, 2]
            near = np.flatnonzero((z_cam > camera.min_depth) & (z_cam <= o.max_depth))
            # Unclipped: a box cut at the image edge is extended past it (extend_cut_boxes).
            uv, vis = camera.project_unclipped(p_cam.take(near, 0))
            if not vis.all():
                near, uv = near[vis], uv[vis]
            # near: index into p_l (and z_cam, the depth along the optical axis) of each
            # visible point; boxes are looked up by the points' image columns.
            hits, counts = _points_in_boxes(uv, camera.width, queries)
            hits = near[hits]
            num_points = counts[:m].astype(np.int64)
            n_own = int(num_points.sum())
            own, around = hits[:n_own], hits[n_own:]
            box = np.repeat(np.arange(m), num_points)
            own = own[np.lexsort((own, box))]  # box after box, increasing within a box
            # Each box's run of ``own`` (and below of ``around``), as slices.
            ends = list(itertools.accumulate(counts.tolist()))
            starts = [0, *ends[:-1]]
            cand = {
                i: own[starts[i] : ends[i]] for i in range(m) if ends[i] - starts[i] >= o.min_points
            }
            depths = [z_cam[idx] for idx in cand.values()]
            first = dict(
                zip(cand, _dominant_many(depths, o, [prior[i] for i in cand]), strict=True)
            )
            # Nearest person first; each LiDAR return belongs to one person at most: the
            # returns at a registered person's depth anywhere in their (whole) box are
            # theirs, so a far box overlapping a nearer one is not given the nearer body.
            in_full: list[IntArray] = []
            if len(first) > 1:
                claim_runs = zip(starts[m:], ends[m:], strict=True)
                in_full = [around[a - n_own : e - n_own] for a, e in claim_runs]
            done: list[int] = []
            claimed = np.zeros(len(p_l), dtype=bool)
            R_rl_T, t_rl = T_rl[:3, :3].T, T_rl[:3, 3]
            for i in sorted(first, key=lambda k: first[k][1]):
                idx = cand[i]
                members, d_mean = first[i]
                taken = claimed[idx]
                if taken.any():
                    idx = idx[~taken]
                    if len(idx) < o.min_points:
                        continue
                    members, d_mean = _dominant(z_cam[idx], o, prior[i])
                sel = idx[members]
                if in_full:
                    c = in_full[i]
                    claimed[c[np.abs(z_cam[c] - d_mean) <= o.merge_gap]] = True
                num_dom[i] = len(sel)
                depth[i] = d_mean
                # transform_points(T_rl, p_l[sel]).mean(axis=0), in fewer array calls
                q = p_l[sel] @ R_rl_T + t_rl
                p_i = np.add.reduce(q, axis=0) / len(q)
                if done:
                    gap = np.hypot(p_robot[done, 0] - p_i[0], p_robot[done, 1] - p_i[1])
                    if (gap < o.duplicate_distance).any():
                        continue  # the same body as a nearer box: not this box's person
                p_robot[i] = p_i
                ok[i] = True
                done.append(i)
            if o.offset and ok.any():
                origin = T_rl[:2, 3]
                ray = p_robot[ok, :2] - origin
                dist = np.linalg.norm(ray, axis=1, keepdims=True)
                p_robot[ok, :2] += ray / np.maximum(dist, 1e-9) * o.offset
        T = np.asarray(T_map_robot, dtype=np.float64)
        p_map = np.full((m, 3), np.nan)
        if ok.any():
            p_map[ok] = transform_points(T, p_robot[ok])
        return Registration(ok, p_robot, p_map, num_points, num_dom, depth)
