"""Incremental episode metrics for the live console.

``RunningMetrics(header).update(sample)`` returns, after each sample, exactly what
``compute_metrics`` returns on the log made of the samples given so far (same episode
window, same per-sample geometry, same summation order), at O(people + zones) per sample.
"""

from __future__ import annotations

import math

import numpy as np

from navcore.geometry import footprint_polygon
from navcore.metrics.episode import EpisodeHeader, EpisodeSample
from navcore.metrics.social import (
    NO_PERSON_GAP,
    PSV_GAP,
    TFP_HALF_ANGLE,
    TFP_RANGE,
    EpisodeMetrics,
    goal_reached,
    person_gaps,
    within_time_limit,
    zone_overlap,
)


class RunningMetrics:
    """Metrics of a growing episode; samples after the episode ended are ignored."""

    def __init__(self, header: EpisodeHeader) -> None:
        self.header = header
        self._psv = 0
        self._tfp = 0
        self._sit = 0
        self._max_sir = 0.0
        self._collisions = 0
        self._path = 0.0
        self._min_gap = math.inf
        self._prev_contact = False
        self._prev_xy: tuple[float, float] | None = None
        self._success = False
        self._nt = header.time_limit
        self._done = False
        self.elapsed = 0.0
        """``t`` of the latest sample in the episode window [s] (for display)"""

    @property
    def done(self) -> bool:
        """True once the goal was reached or the time limit passed."""
        return self._done

    def update(self, sample: EpisodeSample) -> EpisodeMetrics:
        h = self.header
        if not self._done and not within_time_limit(h, sample):
            self._done = True
        if not self._done:
            self._add(sample)
            if goal_reached(h, sample):
                self._success, self._nt, self._done = True, sample.t, True
        return self.metrics()

    def _add(self, s: EpisodeSample) -> None:
        h = self.header
        self.elapsed = s.t
        robot = np.asarray(s.robot, dtype=np.float64)
        gap_min = math.inf
        if len(s.people):
            gap, dist, bearing = person_gaps(
                robot[None],
                np.asarray(s.people, dtype=np.float64).reshape(1, -1, 2),
                length=h.footprint_length,
                width=h.footprint_width,
                radius=h.person_radius,
            )
            gap_min = float(gap.min())
            if np.any((dist <= TFP_RANGE) & (bearing <= TFP_HALF_ANGLE)):
                self._tfp += 1
        if gap_min < PSV_GAP:
            self._psv += 1
        self._min_gap = min(self._min_gap, gap_min)
        contact = gap_min <= 0.0 or bool(s.collision)
        if contact and not self._prev_contact:
            self._collisions += 1
        self._prev_contact = contact
        if s.zones:
            fp = footprint_polygon(*s.robot, h.footprint_length, h.footprint_width)
            sir = zone_overlap(fp, robot[:2], s.zones)
            if sir > 0.0:
                self._sit += 1
                self._max_sir = max(self._max_sir, sir)
        xy = (float(robot[0]), float(robot[1]))
        if self._prev_xy is not None:
            self._path += float(np.hypot(xy[0] - self._prev_xy[0], xy[1] - self._prev_xy[1]))
        self._prev_xy = xy

    def metrics(self) -> EpisodeMetrics:
        dt = self.header.dt
        return EpisodeMetrics(
            nt=float(self._nt),
            psv=self._psv * dt,
            tfp=self._tfp * dt,
            sit=self._sit * dt,
            max_sir=100.0 * self._max_sir,
            success=self._success,
            collisions=self._collisions,
            path_length=self._path,
            min_gap=float(min(self._min_gap, NO_PERSON_GAP)),
        )
