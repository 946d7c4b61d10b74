"""People estimators: the paper's sensor pipeline and a ground-truth stand-in.

"sensors" (the paper's human motion extraction): on each camera frame, the detector's
boxes get LiDAR depth (k-means registration, with the predicted depth of a track that
projects into the box as a prior) and odometry takes them into the map frame; ByteTrack
associates the boxes with the tracks (its IoU stages on Kalman boxes moved by the camera's
own motion from odometry, then map distance for what is left; a new track whose first
position lands near a lost track's prediction is that person back and keeps the old ID);
each track's history gives smoothed positions, velocities and fused facing
(``states.py``). On ticks without a camera image the tracks are only propagated (constant
velocity), so ``update`` returns states at the tick rate. Positions are stamped with the
LiDAR time (``frame.stamp``), the source of the 3D position.

"ground_truth" builds the same ``HumanState`` s from the simulator's truth, for ablations:
exact position and velocity, facing = body heading, z = elevation + ``z_fraction`` x body
height (about 1 m for someone standing on the floor, as a registration would give).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.errors import ConfigError
from navcore.perception.base import DETECTORS, PERCEPTION, Detector
from navcore.perception.bytetrack import ByteTracker, ByteTrackOptions, TrackOutput, TrackState
from navcore.perception.camera import (
    CameraModel,
    invert_transform,
    optical_axis_yaw,
    project_world,
    transform_points,
)
from navcore.perception.registration import DepthRegistrar, RegistrationOptions
from navcore.perception.states import HumanStateBuilder, StateOptions
from navcore.registry import make_options
from navcore.types import (
    FloatArray,
    HumanState,
    PersonDetection,
    SensorFrame,
    TruePerson,
    wrap_angle,
)


@dataclass(frozen=True)
class SensorsEstimatorOptions:
    detector: Mapping[str, Any] = field(default_factory=lambda: {"plugin": "sim"})
    """detector config, ``{"plugin": name, **params}``"""
    tracker: Mapping[str, Any] = field(default_factory=dict)
    """ByteTrackOptions fields"""
    registration: Mapping[str, Any] = field(default_factory=dict)
    """RegistrationOptions fields"""
    states: Mapping[str, Any] = field(default_factory=dict)
    """StateOptions fields"""
    cmc_depth: float = 5.0
    """depth assumed for the camera-motion compensation of a track not yet registered [m]"""
    predict_time: float = 8.0
    """tracks unobserved for up to this long take part in the 3D association and give
    depth priors [s] (about ByteTrack's 40-frame buffer at 5 Hz)"""


@PERCEPTION.register("sensors", options=SensorsEstimatorOptions)
class SensorsEstimator:
    """Detector + ByteTrack + LiDAR depth registration + human-state builder."""

    def __init__(
        self,
        options: SensorsEstimatorOptions | None = None,
        *,
        seed: int | None = None,
        detector: Detector | None = None,
    ) -> None:
        self.options = o = options or SensorsEstimatorOptions()
        if detector is None:
            det_cfg = dict(o.detector)
            if seed is not None and det_cfg.get("plugin") == "sim":
                det_cfg.setdefault("seed", int(seed))
            detector = DETECTORS.build(det_cfg)
        self.detector = detector
        self.tracker = ByteTracker(
            make_options(ByteTrackOptions, o.tracker, where="perception.sensors.tracker")
        )
        self.registrar = DepthRegistrar(
            make_options(
                RegistrationOptions, o.registration, where="perception.sensors.registration"
            )
        )
        self.builder = HumanStateBuilder(
            make_options(StateOptions, o.states, where="perception.sensors.states")
        )
        self._confirmed: set[int] = set()
        self._camera_pose: tuple[FloatArray, FloatArray] | None = None
        """T_map_camera of the latest camera frame and its inverse"""
        self.last_detections: list[PersonDetection] = []
        """the detections of the latest camera frame (for display)"""
        self.last_tracks: list[TrackOutput] = []
        """the tracks matched in the latest camera frame, with their boxes (for display)"""

    def reset(self) -> None:
        self.tracker.reset()
        self.builder.reset()
        self._confirmed.clear()
        self._camera_pose = None
        self.last_detections = []
        self.last_tracks = []
        reset = getattr(self.detector, "reset", None)
        if callable(reset):
            reset()

    def update(self, frame: SensorFrame) -> tuple[HumanState, ...]:
        if frame.image is not None and frame.camera is not None:
            self._camera_update(frame, frame.camera)
        return self.builder.states(frame.stamp, ids=self._confirmed)

    def _camera_update(self, frame: SensorFrame, camera: CameraModel) -> None:
        dets = self.detector.detect(frame)
        self.last_detections = dets
        boxes = np.array([d.box for d in dets], dtype=np.float64).reshape(-1, 4)
        scores = np.array([d.score for d in dets], dtype=np.float64)
        T_map_robot = frame.odom.matrix4()
        T_map_camera = T_map_robot @ camera.T_robot_camera
        T_camera_map = invert_transform(T_map_camera)
        predicted = {
            tid: hist.predict(frame.stamp)
            for tid, hist in self.builder.tracks.items()
            if hist.stamps and frame.stamp - hist.stamps[-1] <= self.options.predict_time
        }
        reg = self.registrar.register(
            frame.points,
            frame.T_robot_lidar,
            camera,
            boxes,
            T_map_robot,
            prior_depth=self._prior_depth(boxes, predicted, camera, T_camera_map),
        )
        matched = self.tracker.update(
            boxes,
            scores,
            det_xy=reg.p_map[:, :2],
            track_xy={tid: p[:2] for tid, (p, _) in predicted.items()},
            camera_motion=self._camera_motion(camera, T_camera_map),
        )
        self._camera_pose = (T_map_camera, T_camera_map)
        matched = self._reidentify(matched, reg.ok, reg.p_map[:, :2], predicted)
        self.last_tracks = matched
        live = self.tracker.live_ids
        self._confirmed = {t.track_id for t in self.tracker.tracks if t.activated} & live
        self.builder.forget(live)
        axis_yaw = optical_axis_yaw(camera, T_map_robot)
        for m in matched:
            if not reg.ok[m.det_index]:
                continue
            det = dets[m.det_index]
            facing = None if det.facing is None else wrap_angle(det.facing + axis_yaw)
            self.builder.observe(
                m.track_id, frame.stamp, reg.p_map[m.det_index], facing, det.facing_std
            )

    def _reidentify(
        self,
        matched: list[TrackOutput],
        ok: npt.NDArray[np.bool_],
        det_xy: FloatArray,
        predicted: dict[int, tuple[FloatArray, float]],
    ) -> list[TrackOutput]:
        """A track with no position yet whose box registers near a lost track's predicted
        position is that lost person back (their image box drifted away while hidden): the
        lost track takes the box and keeps its ID."""
        lost = {
            t.track_id
            for t in self.tracker.tracks
            if t.state == TrackState.LOST and t.track_id in predicted
        }
        out = []
        for m in matched:
            if lost and ok[m.det_index] and m.track_id not in self.builder.tracks:
                ids = sorted(lost)
                dist = [float(np.hypot(*(predicted[i][0][:2] - det_xy[m.det_index]))) for i in ids]
                k = int(np.argmin(dist))
                if dist[k] <= self.tracker.gate(ids[k]):
                    m = self.tracker.merge(m.track_id, ids[k])
                    lost.discard(ids[k])
            out.append(m)
        return out

    def _camera_motion(
        self, camera: CameraModel, T_camera_map: FloatArray
    ) -> dict[int, tuple[float, float, float]]:
        """Image shift and scale of each track's box caused by the camera's own motion
        since the last camera frame (odometry), treating the person as still: their last
        registered position, or the box centre's ray at ``cmc_depth`` for tracks without
        one, is projected with the old and the new camera pose (``T_camera_map``: the new
        one's inverse)."""
        tracks = self.tracker.tracks
        if self._camera_pose is None or not tracks:
            return {}
        T_map_prev, prev = self._camera_pose
        anchors = np.empty((len(tracks), 3))
        for i, t in enumerate(tracks):
            hist = self.builder.tracks.get(t.track_id)
            if hist is not None and hist.stamps:
                anchors[i] = hist.fit()[0]
            else:
                ray = camera.backproject(t.mean[None, :2])[0]
                p_cam = ray * (self.options.cmc_depth / max(ray[2], 1e-6))
                anchors[i] = transform_points(T_map_prev, p_cam[None])[0]
        p_old = transform_points(prev, anchors)
        p_new = transform_points(T_camera_map, anchors)
        uv_old, ok_old = camera.project_unclipped(p_old)
        uv_new, ok_new = camera.project_unclipped(p_new)
        shift = (uv_new - uv_old).tolist()
        z_old, z_new = p_old[:, 2].tolist(), p_new[:, 2].tolist()
        ok = (ok_old & ok_new).tolist()
        # The scale is np.clip(z_old / z_new, 0.5, 2.0), on Python floats (both in front).
        return {
            t.track_id: (shift[i][0], shift[i][1], min(max(z_old[i] / z_new[i], 0.5), 2.0))
            for i, t in enumerate(tracks)
            if ok[i]
        }

    def _prior_depth(
        self,
        boxes: FloatArray,
        predicted: dict[int, tuple[FloatArray, float]],
        camera: CameraModel,
        T_camera_map: FloatArray,
    ) -> FloatArray:
        """(M,) a prior body-surface depth along the optical axis for each box [m]: that of
        the track whose predicted position projects inside the box's columns, nearest its
        centre (NaN where none does)."""
        prior = np.full(len(boxes), np.nan)
        if not predicted or not len(boxes):
            return prior
        p_map = np.array([p for p, _ in predicted.values()])
        p_cam = transform_points(T_camera_map, p_map)
        uv, front = camera.project_unclipped(p_cam)
        z = p_cam[:, 2]
        if not front.any():
            return prior
        u, z = uv[front, 0], z[front]
        cu = (boxes[:, 0] + boxes[:, 2]) / 2
        inside = (u[None, :] >= boxes[:, None, 0]) & (u[None, :] <= boxes[:, None, 2])
        gap = np.where(inside, np.abs(u[None, :] - cu[:, None]), np.inf)
        best = np.argmin(gap, axis=1)
        has = np.isfinite(gap[np.arange(len(boxes)), best])
        prior[has] = z[best[has]] - self.registrar.options.offset
        return prior


@dataclass(frozen=True)
class GroundTruthEstimatorOptions:
    max_range: float = math.inf
    """people further from the robot are not reported [m]"""
    visible_only: bool = False
    """report only people whose centre projects into the (latest) camera image"""
    history_time: float = 3.0
    """how far back ``HumanState.history`` reaches [s]"""
    z_fraction: float = 0.6
    """z = elevation + z_fraction x body height"""
    position_std: float = 0.01
    """reported 1-sigma position uncertainty [m]"""


@PERCEPTION.register("ground_truth", options=GroundTruthEstimatorOptions)
class GroundTruthEstimator:
    """HumanStates straight from ``frame.truth`` (the simulator's people)."""

    def __init__(self, options: GroundTruthEstimatorOptions | None = None, **_: Any) -> None:
        self.options = options or GroundTruthEstimatorOptions()
        self._history: dict[int, deque[tuple[float, FloatArray]]] = {}
        self._camera: CameraModel | None = None

    def reset(self) -> None:
        self._history.clear()
        self._camera = None

    def _visible(self, person: TruePerson, frame: SensorFrame) -> bool:
        if self._camera is None or frame.truth is None:
            return False
        centre = np.array([[*person.position, person.elevation + 0.5 * person.height]])
        _, ok, _ = project_world(self._camera, frame.truth.robot.matrix4(), centre)
        return bool(ok[0])

    def update(self, frame: SensorFrame) -> tuple[HumanState, ...]:
        if frame.truth is None:
            raise ConfigError("the 'ground_truth' perception needs simulator truth (frame.truth)")
        o = self.options
        if frame.camera is not None:
            self._camera = frame.camera
        robot = frame.truth.robot
        out = []
        seen = set()
        for p in frame.truth.people:
            seen.add(p.id)
            hist = self._history.setdefault(p.id, deque())
            if not hist or frame.stamp > hist[-1][0]:
                hist.append((frame.stamp, np.asarray(p.position, dtype=np.float64).copy()))
            while hist and hist[0][0] < frame.stamp - o.history_time - 1e-9:
                hist.popleft()
            if robot.distance_to(p.position) > o.max_range:
                continue
            if o.visible_only and not self._visible(p, frame):
                continue
            out.append(
                HumanState(
                    id=p.id,
                    position=np.asarray(p.position, dtype=np.float64).copy(),
                    velocity=np.asarray(p.velocity, dtype=np.float64).copy(),
                    stamp=frame.stamp,
                    dynamic=True,
                    history=np.stack([h[1] for h in hist]),
                    history_stamps=np.array([h[0] for h in hist]),
                    z=p.elevation + o.z_fraction * p.height,
                    position_std=o.position_std,
                    facing=p.heading,
                    facing_std=0.0,
                )
            )
        for pid in [k for k in self._history if k not in seen]:
            del self._history[pid]
        return tuple(sorted(out, key=lambda s: s.id))
