"""ByteTrack multi-object tracking of person boxes.

Follows Zhang et al., "ByteTrack: Multi-Object Tracking by Associating Every Detection
Box" (ECCV 2022) and its reference ``BYTETracker.update``: every track (tracked and lost)
is predicted with a box Kalman filter; high-score boxes are matched first to all of them
by IoU with the Hungarian algorithm; low-score boxes are then matched to the tracks still
unmatched that were tracked in the previous frame (occluded people give low scores);
unconfirmed tracks (seen once) get the remaining high boxes; the rest of the high boxes
start new tracks; lost tracks are kept ``track_buffer`` frames (the paper's 40) before
removal, so an ID survives a short occlusion. One call of ``update`` is one camera frame.

One stage is added for a robot at a 5 Hz camera rate, where boxes move far between frames
(ego-motion, people walking across near the robot) and small far boxes give noisy IoUs:
when the caller passes each box's registered map position (``det_xy``) and each track's
predicted map position (``track_xy``), the high boxes and tracks still unmatched after the
IoU stages are matched by map distance (Hungarian, gate ``xy_gate`` growing with the
frames a track has been lost), in the spirit of 3D trackers (AB3DMOT). It also re-finds a
lost track whose image box drifted away during an occlusion.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from navcore.perception import kalman_box
from navcore.perception.boxes import as_boxes, iou_matrix, xyah_to_xyxy, xyxy_to_xyah

FloatArray = npt.NDArray[np.floating[Any]]
IntArray = npt.NDArray[np.int64]


class TrackState(enum.Enum):
    NEW = 0
    TRACKED = 1
    LOST = 2
    REMOVED = 3


@dataclass(frozen=True)
class ByteTrackOptions:
    high_threshold: float = 0.5
    """boxes with at least this score take part in the first association"""
    low_threshold: float = 0.1
    """boxes scoring in (low, high) take part in the second association only"""
    new_track_threshold: float = 0.6
    """an unmatched high box starts a track only with at least this score"""
    match_iou_high: float = 0.2
    """least IoU for the first association (ByteTrack's match_thresh 0.8 as a distance)"""
    match_iou_low: float = 0.5
    """least IoU for the second (low-score) association"""
    match_iou_unconfirmed: float = 0.3
    """least IoU to confirm a track seen once"""
    track_buffer: int = 40
    """camera frames a lost track is kept before it is removed"""
    fuse_score: bool = True
    """weight the IoU of the first association by the box score (ByteTrack's default)"""
    xy_gate: float = 0.6
    """3D association: largest map-frame distance between a box's registered position and
    a track's predicted one, for a track seen in the previous frame [m]"""
    xy_gate_per_frame: float = 0.08
    """growth of that gate per frame the track has not been seen [m]"""
    xy_gate_max: float = 1.5
    """[m]"""

    def __post_init__(self) -> None:
        if not 0.0 <= self.low_threshold <= self.high_threshold <= 1.0:
            raise ValueError("need 0 <= low_threshold <= high_threshold <= 1")
        if self.track_buffer < 0:
            raise ValueError("track_buffer must be >= 0")


@dataclass
class Track:
    """One tracklet; ``mean``/``cov`` are the box Kalman state (xyah + rates)."""

    track_id: int
    mean: FloatArray
    cov: FloatArray
    score: float
    state: TrackState = TrackState.NEW
    activated: bool = False
    start_frame: int = 0
    last_frame: int = 0
    """last frame a box was matched to this track"""
    hits: int = 1
    det_index: int = -1
    """index of the detection matched in the latest frame, -1 when none"""

    @property
    def box(self) -> FloatArray:
        """(4,) x0, y0, x1, y1 of the filtered box [px]."""
        return xyah_to_xyxy(self.mean[None, :4])[0]


@dataclass(frozen=True)
class TrackOutput:
    """A track matched to a detection in the current frame."""

    track_id: int
    box: FloatArray
    """(4,) filtered box [px]"""
    det_index: int
    """index of the matched detection in the frame's list"""
    score: float
    confirmed: bool
    """False for a track seen in this frame only (ByteTrack confirms it on its 2nd frame)"""


def _boxes(tracks: list[Track]) -> FloatArray:
    """(N, 4) ``Track.box`` of each track, converted together."""
    if not tracks:
        return np.zeros((0, 4))
    return xyah_to_xyxy(np.array([t.mean[:4] for t in tracks]))


def _assign(
    cost: FloatArray, max_cost: float
) -> tuple[list[tuple[int, int]], list[int], list[int]]:
    """Hungarian assignment refusing pairs dearer than ``max_cost``."""
    n, m = cost.shape
    if n == 0 or m == 0:
        return [], list(range(n)), list(range(m))
    big = max_cost + 1e5
    c = np.where(cost <= max_cost, cost, big)
    rows, cols = linear_sum_assignment(c)
    pairs = [(int(r), int(k)) for r, k in zip(rows, cols, strict=True) if c[r, k] <= max_cost]
    mr = {r for r, _ in pairs}
    mc = {k for _, k in pairs}
    return pairs, [r for r in range(n) if r not in mr], [k for k in range(m) if k not in mc]


@dataclass
class ByteTracker:
    """Stateful ByteTrack tracker; ``update`` once per camera frame."""

    options: ByteTrackOptions = field(default_factory=ByteTrackOptions)
    frame_id: int = 0
    tracks: list[Track] = field(default_factory=list)
    _next_id: int = 1

    def reset(self) -> None:
        self.frame_id = 0
        self.tracks = []
        self._next_id = 1

    def _predict_all(
        self, camera_motion: Mapping[int, tuple[float, float, float]] | None
    ) -> FloatArray:
        """Every track one frame ahead, its box moved by the camera motion (see
        ``update``); returns the (N, 4) predicted boxes."""
        if not self.tracks:
            return np.zeros((0, 4))
        mean = np.array([t.mean for t in self.tracks])
        cov = np.array([t.cov for t in self.tracks])
        lost = np.array([t.state != TrackState.TRACKED for t in self.tracks])
        mean[lost, 7] = 0.0  # a lost box keeps its height (as in ByteTrack)
        mean, cov = kalman_box.predict(mean, cov)
        if camera_motion:
            rows = [i for i, t in enumerate(self.tracks) if t.track_id in camera_motion]
            if rows:
                m = np.array([camera_motion[self.tracks[i].track_id] for i in rows])
                mean[rows, 0] += m[:, 0]
                mean[rows, 1] += m[:, 1]
                mean[rows, 3] *= m[:, 2]
        for i, t in enumerate(self.tracks):
            t.mean, t.cov = mean[i], cov[i]
        return xyah_to_xyxy(mean[:, :4])

    def _correct(
        self, pairs: list[tuple[Track, int]], xyah: FloatArray, scores: FloatArray
    ) -> None:
        if not pairs:
            return
        mean = np.array([t.mean for t, _ in pairs])
        cov = np.array([t.cov for t, _ in pairs])
        z = xyah[[d for _, d in pairs]]
        mean, cov = kalman_box.update(mean, cov, z)
        for i, (t, d) in enumerate(pairs):
            t.mean, t.cov = mean[i], cov[i]
            t.score = float(scores[d])
            t.det_index = d
            t.last_frame = self.frame_id
            t.hits += 1
            t.state = TrackState.TRACKED
            t.activated = True

    def update(
        self,
        boxes: FloatArray,
        scores: FloatArray,
        *,
        det_xy: FloatArray | None = None,
        track_xy: Mapping[int, FloatArray] | None = None,
        camera_motion: Mapping[int, tuple[float, float, float]] | None = None,
    ) -> list[TrackOutput]:
        """Associate one frame's (N, 4) boxes and (N,) scores.

        det_xy: (N, 2) map positions of the boxes [m] (NaN where unknown); track_xy: track
        id -> (2,) predicted map position now [m]. Both optional (the 3D stage is skipped).
        camera_motion: track id -> (du, dv [px], scale) by which the camera's own motion since
        the last frame moved and scaled the track's box (camera-motion compensation, as in
        BoT-SORT), applied to the Kalman prediction.
        Returns every track matched to a box in this frame, new unconfirmed ones included
        (``confirmed`` False), ordered by track id.
        """
        opts = self.options
        self.frame_id += 1
        b = as_boxes(boxes)
        s = np.asarray(scores, dtype=np.float64).reshape(-1)
        xyah = xyxy_to_xyah(b)
        for t in self.tracks:
            t.det_index = -1
        # The predicted boxes of all tracks, converted together: each stage below reads
        # those of tracks no earlier stage has corrected.
        pred = self._predict_all(camera_motion)
        high = np.flatnonzero(s >= opts.high_threshold)
        low = np.flatnonzero((s > opts.low_threshold) & (s < opts.high_threshold))
        rows = {id(t): i for i, t in enumerate(self.tracks)}
        confirmed = [t for t in self.tracks if t.activated]
        unconfirmed = [t for t in self.tracks if not t.activated]

        def boxes_of(tracks: list[Track]) -> FloatArray:
            return pred[[rows[id(t)] for t in tracks]]

        # 1st association: high boxes against every confirmed track, tracked or lost.
        iou = iou_matrix(boxes_of(confirmed), b[high])
        if opts.fuse_score and len(high):
            iou = iou * s[high][None, :]
        pairs, rest_t, rest_d = _assign(1.0 - iou, 1.0 - opts.match_iou_high)
        self._correct([(confirmed[r], int(high[k])) for r, k in pairs], xyah, s)
        high_left = high[rest_d]

        # 2nd association: low boxes against the still unmatched, previously tracked ones.
        r_tracked = [confirmed[i] for i in rest_t if confirmed[i].state == TrackState.TRACKED]
        if len(low) and r_tracked:
            iou = iou_matrix(boxes_of(r_tracked), b[low])
            pairs, _, _ = _assign(1.0 - iou, 1.0 - opts.match_iou_low)
            self._correct([(r_tracked[r], int(low[k])) for r, k in pairs], xyah, s)

        # Unconfirmed tracks (seen in one frame) take the remaining high boxes.
        if len(high_left) and unconfirmed:
            iou = iou_matrix(boxes_of(unconfirmed), b[high_left])
            pairs, _, rest_d = _assign(1.0 - iou, 1.0 - opts.match_iou_unconfirmed)
            self._correct([(unconfirmed[r], int(high_left[k])) for r, k in pairs], xyah, s)
            high_left = high_left[rest_d]

        # 3D stage: what is left, by map distance.
        if det_xy is not None and track_xy is not None and len(high_left):
            left = [t for t in self.tracks if t.det_index < 0 and t.track_id in track_xy]
            high_left = self._associate_xy(left, high_left, det_xy, track_xy, xyah, s)
        for t in self.tracks:
            if t.det_index < 0 and t.state == TrackState.TRACKED:
                t.state = TrackState.LOST
            elif t.det_index < 0 and t.state == TrackState.NEW:
                t.state = TrackState.REMOVED  # seen once, never again

        # New tracks from the high boxes nobody claimed.
        fresh = [int(d) for d in high_left if s[d] >= opts.new_track_threshold]
        if fresh:
            mean, cov = kalman_box.initiate(xyah[fresh])
            for i, d in enumerate(fresh):
                t = Track(
                    track_id=self._next_id,
                    mean=mean[i],
                    cov=cov[i],
                    score=float(s[d]),
                    start_frame=self.frame_id,
                    last_frame=self.frame_id,
                    det_index=d,
                )
                if self.frame_id == 1:  # ByteTrack confirms the first frame's tracks at once
                    t.activated, t.state = True, TrackState.TRACKED
                self._next_id += 1
                self.tracks.append(t)

        for t in self.tracks:
            if t.state == TrackState.LOST and self.frame_id - t.last_frame > opts.track_buffer:
                t.state = TrackState.REMOVED
        self.tracks = [t for t in self.tracks if t.state != TrackState.REMOVED]
        out = [
            t
            for t in self.tracks
            if t.state in (TrackState.TRACKED, TrackState.NEW) and t.det_index >= 0
        ]
        return [
            TrackOutput(t.track_id, box, t.det_index, t.score, t.activated)
            for t, box in zip(out, _boxes(out), strict=True)
        ]

    def _associate_xy(
        self,
        tracks: list[Track],
        dets: IntArray,
        det_xy: FloatArray,
        track_xy: Mapping[int, FloatArray],
        xyah: FloatArray,
        scores: FloatArray,
    ) -> IntArray:
        """Match tracks to boxes by map distance; returns the boxes left unmatched."""
        o = self.options
        pd = np.asarray(det_xy, dtype=np.float64).reshape(-1, 2)[dets]
        known = np.all(np.isfinite(pd), axis=1)
        if not tracks or not known.any():
            return dets
        pt = np.array([np.asarray(track_xy[t.track_id], dtype=np.float64) for t in tracks])
        lost = np.array([self.frame_id - 1 - t.last_frame for t in tracks], dtype=np.float64)
        gate = np.minimum(o.xy_gate + o.xy_gate_per_frame * np.maximum(lost, 0), o.xy_gate_max)
        dist = np.linalg.norm(pt[:, None, :] - pd[None, :, :], axis=2)
        cost = np.where(known[None, :], dist / gate[:, None], np.inf)
        pairs, _, rest = _assign(np.nan_to_num(cost, posinf=1e9), 1.0)
        self._correct([(tracks[r], int(dets[k])) for r, k in pairs], xyah, scores)
        return dets[rest]

    def merge(self, new_id: int, old_id: int) -> TrackOutput:
        """Hand the box of track ``new_id`` (matched in this frame) back to the lost track
        ``old_id`` (a re-identification made by the caller, e.g. in 3D): the old track
        takes the new one's Kalman state and match, the new track is removed."""
        new = next(t for t in self.tracks if t.track_id == new_id)
        old = next(t for t in self.tracks if t.track_id == old_id)
        if old.det_index >= 0 or new.det_index < 0:
            raise ValueError(f"cannot merge track {new_id} into {old_id}")
        old.mean, old.cov, old.score = new.mean, new.cov, new.score
        old.det_index, old.last_frame = new.det_index, self.frame_id
        old.state, old.activated = TrackState.TRACKED, True
        old.hits += 1
        self.tracks.remove(new)
        return TrackOutput(old.track_id, old.box, old.det_index, old.score, True)

    def gate(self, track_id: int) -> float:
        """The 3D association gate of a track now [m] (grows while it is lost)."""
        o = self.options
        t = next(t for t in self.tracks if t.track_id == track_id)
        lost = max(self.frame_id - 1 - t.last_frame, 0)
        return min(o.xy_gate + o.xy_gate_per_frame * lost, o.xy_gate_max)

    @property
    def live_ids(self) -> set[int]:
        """Ids of the tracks not yet removed (tracked, lost or unconfirmed)."""
        return {t.track_id for t in self.tracks}
