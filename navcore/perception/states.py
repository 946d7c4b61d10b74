"""Human states from registered track positions: smoothing, velocity, jump rejection.

The paper keeps, per track, a local temporal window of positions and rejects outliers by a
maximum velocity; people are dynamic (history and velocity) or pseudo-static (a new track:
one position). Here, per track id:

- the positions of the last ``window`` seconds are fitted with a straight line in time by
  least squares; its value at the latest observation is the smoothed position and its slope
  the velocity, once at least ``min_velocity_points`` spanning ``min_velocity_span`` are in
  the window (``dynamic`` True); before that the latest position, zero velocity;
- an observation further from the track's predicted position than ``max_speed`` x dt
  (+ ``jump_margin`` for noise) is a jump: it is held back; if the next one confirms it (an
  ID switch: the track now follows someone else) the history restarts from the two, so the
  switch never shows as a velocity spike; otherwise it was an outlier and is dropped;
- between observations the state is propagated at constant velocity and its
  ``position_std`` grows; after ``hold_time`` without observation it is no longer reported
  (``hold_time_static`` for a pseudo-static one, which cannot be propagated);
- body facing (map frame) is fused by a scalar Kalman filter on the circle.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.types import HumanState, wrap_angle

FloatArray = npt.NDArray[np.floating[Any]]


@dataclass(frozen=True)
class StateOptions:
    window: float = 1.0
    """least-squares window for smoothing and velocity [s]"""
    min_velocity_points: int = 3
    """observations needed in the window before a velocity is estimated"""
    min_velocity_span: float = 0.3
    """time those observations must span [s]"""
    max_speed: float = 2.5
    """faster apparent motion is a jump (ID switch or outlier) [m/s]"""
    jump_margin: float = 0.12
    """noise allowance added to max_speed x dt [m]"""
    confirm_jumps: bool = True
    """hold a jump back one observation (an outlier is dropped, a switch restarts history);
    False restarts the history at once"""
    history_time: float = 3.0
    """how far back ``HumanState.history`` reaches [s]"""
    hold_time: float = 1.0
    """a track unobserved for longer is not reported [s]"""
    hold_time_static: float = 0.5
    """the same for a pseudo-static track (no velocity yet, so it cannot be propagated) [s]"""
    measurement_std: float = 0.06
    """1-sigma of one registered position [m]"""
    age_std_rate: float = 0.5
    """growth of position_std while propagated without observation [m/s]"""
    facing_process_std: float = 0.6
    """random-walk noise of body facing [rad / sqrt(s)]"""

    def __post_init__(self) -> None:
        if self.window <= 0 or self.max_speed <= 0 or self.hold_time < 0:
            raise ValueError("window and max_speed must be > 0, hold_time >= 0")
        if self.min_velocity_points < 2:
            raise ValueError("min_velocity_points must be >= 2")


@dataclass
class TrackHistory:
    """Accepted observations of one track (map frame) and its facing filter."""

    options: StateOptions
    stamps: deque[float] = field(default_factory=deque)
    positions: deque[FloatArray] = field(default_factory=deque)
    """(3,) map-frame positions [m]"""
    pending: tuple[float, FloatArray] | None = None
    restarts: int = 0
    facing: float | None = None
    facing_var: float = 0.0
    facing_stamp: float = 0.0
    _cache: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)
    """``fit()`` and the history as arrays, for the history of ``_cache_key`` (emptied when
    it changes): the estimator asks for the fit several times per frame (prediction,
    camera motion, jump test, state)"""
    _cache_key: tuple[int, float] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    # -- observations --------------------------------------------------------------------
    def add(
        self,
        stamp: float,
        p_map: FloatArray,
        facing: float | None = None,
        facing_std: float | None = None,
    ) -> bool:
        """Add one registered (3,) position; returns True when it was accepted."""
        o = self.options
        p = np.asarray(p_map, dtype=np.float64).reshape(3)
        if self.stamps and stamp <= self.stamps[-1]:
            return False  # stale or duplicate observation
        if self.stamps and self._is_jump(stamp, p, *self._reference()):
            if not o.confirm_jumps:
                self._restart()
            elif self.pending is not None and self._is_jump(
                stamp, p, self.pending[1][:2], self.pending[0]
            ):
                self.pending = (stamp, p)  # agrees with neither: wait for the next one
                return False
            elif self.pending is not None:
                t0, p0 = self.pending
                self._restart()
                self._append(t0, p0)
            else:
                self.pending = (stamp, p)
                return False
        self.pending = None
        self._append(stamp, p)
        if facing is not None:
            self._fuse_facing(stamp, facing, facing_std if facing_std is not None else 0.5)
        return True

    def _is_jump(self, stamp: float, p: FloatArray, ref_xy: FloatArray, ref_t: float) -> bool:
        o = self.options
        dt = max(stamp - ref_t, 0.0)
        return float(np.hypot(*(p[:2] - ref_xy))) > o.max_speed * dt + o.jump_margin

    def _reference(self) -> tuple[FloatArray, float]:
        """Smoothed (2,) position at the latest observation and its stamp (jump reference)."""
        a, _, _, _ = self.fit()
        return a[:2], self.stamps[-1]

    def _restart(self) -> None:
        self.stamps.clear()
        self.positions.clear()
        self._cache.clear()
        self.facing = None
        self.restarts += 1

    def _append(self, stamp: float, p: FloatArray) -> None:
        self._cache.clear()
        self.stamps.append(stamp)
        self.positions.append(p)
        horizon = max(self.options.history_time, self.options.window)
        while self.stamps and self.stamps[0] < stamp - horizon - 1e-9:
            self.stamps.popleft()
            self.positions.popleft()

    def _fuse_facing(self, stamp: float, z: float, std: float) -> None:
        r = max(std, 1e-3) ** 2
        if self.facing is None:
            self.facing, self.facing_var = wrap_angle(z), r
        else:
            q = self.options.facing_process_std**2 * max(stamp - self.facing_stamp, 0.0)
            p = self.facing_var + q
            k = p / (p + r)
            self.facing = wrap_angle(self.facing + k * wrap_angle(z - self.facing))
            self.facing_var = (1 - k) * p
        self.facing_stamp = stamp

    # -- estimates -----------------------------------------------------------------------
    def fit(self) -> tuple[FloatArray, FloatArray, float, bool]:
        """Least-squares line over the window: (3,) position at the latest stamp,
        (2,) velocity [m/s], variance factor of the position, and whether it is dynamic.

        Computed once per change of the history (the arrays returned are fresh copies)."""
        fit = self._cached("fit", self._compute_fit)
        pos, vel, var_factor, dynamic = fit
        return pos.copy(), vel.copy(), var_factor, dynamic

    def _cached(self, name: str, compute: Any) -> Any:
        key = (len(self.stamps), self.stamps[-1])
        if self._cache_key != key:
            self._cache.clear()
            self._cache_key = key
        if name not in self._cache:
            self._cache[name] = compute()
        return self._cache[name]

    def _arrays(self) -> tuple[FloatArray, FloatArray]:
        """(n,) stamps and (n, 3) positions of the history (cached: do not modify)."""
        return self._cached(
            "arrays",
            lambda: (np.fromiter(self.stamps, dtype=np.float64), np.stack(list(self.positions))),
        )

    def _compute_fit(self) -> tuple[FloatArray, FloatArray, float, bool]:
        o = self.options
        t_last = self.stamps[-1]
        stamps, positions = self._arrays()
        t = stamps - t_last
        sel = t >= -o.window - 1e-9
        t = t[sel]
        p = positions[sel]
        n = len(t)
        span = float(t[-1] - t[0])
        if n < o.min_velocity_points or span < o.min_velocity_span:
            pos = p[-1].copy()
            pos[2] = float(p[:, 2].mean())
            return pos, np.zeros(2), 1.0, False
        tm = t.mean()
        dt = t - tm
        s = float(dt @ dt)
        p_mean = p[:, :2].mean(axis=0)
        slope = (dt @ (p[:, :2] - p_mean)) / s
        pos = np.empty(3)
        pos[:2] = p_mean + slope * (0.0 - tm)
        pos[2] = float(p[:, 2].mean())
        return pos, slope, 1.0 / n + tm * tm / s, True

    def predict(self, now: float, max_extrapolation: float = 1.0) -> tuple[FloatArray, float]:
        """(3,) predicted position at ``now`` [m] (constant velocity, extrapolated at most
        ``max_extrapolation`` seconds) and the time since the latest observation [s]."""
        pos, vel, _, _ = self._cached("fit", self._compute_fit)  # read only
        age = max(now - self.stamps[-1], 0.0)
        out = pos.copy()
        out[:2] += vel * min(age, max_extrapolation)
        return out, age

    def state(self, track_id: int, now: float) -> HumanState | None:
        """The track's state propagated to ``now``; None once unobserved for hold_time."""
        o = self.options
        if not self.stamps:
            return None
        t_last = self.stamps[-1]
        age = max(now - t_last, 0.0)
        if age > o.hold_time:
            return None
        pos, vel, var_factor, dynamic = self._cached("fit", self._compute_fit)  # read only
        if not dynamic and age > o.hold_time_static:
            return None
        xy = pos[:2] + vel * age
        std = math.sqrt(o.measurement_std**2 * var_factor + (o.age_std_rate * age) ** 2)
        stamps, positions = self._arrays()
        # The stamps increase: those >= now - history_time are a suffix.
        first = bisect_left(self.stamps, now - o.history_time)
        if first < len(stamps):
            hist = positions[first:, :2].copy()
            hist[-1] = xy
            hist_t = stamps[first:].copy()
            hist_t[-1] = now
        else:
            hist, hist_t = xy[None], np.array([now])
        facing, facing_std = None, None
        if self.facing is not None:
            q = o.facing_process_std**2 * max(now - self.facing_stamp, 0.0)
            facing, facing_std = self.facing, math.sqrt(self.facing_var + q)
        return HumanState(
            id=track_id,
            position=xy,
            velocity=vel.copy(),
            stamp=t_last,
            dynamic=dynamic,
            history=hist,
            history_stamps=hist_t,
            z=float(pos[2]),
            position_std=std,
            facing=facing,
            facing_std=facing_std,
        )


@dataclass
class HumanStateBuilder:
    """Keeps one ``TrackHistory`` per track id and turns them into ``HumanState`` s."""

    options: StateOptions = field(default_factory=StateOptions)
    tracks: dict[int, TrackHistory] = field(default_factory=dict)

    def reset(self) -> None:
        self.tracks.clear()

    def observe(
        self,
        track_id: int,
        stamp: float,
        p_map: FloatArray,
        facing: float | None = None,
        facing_std: float | None = None,
    ) -> bool:
        """Record one registered position of a track; False when rejected or held back."""
        hist = self.tracks.get(track_id)
        if hist is None:
            hist = self.tracks[track_id] = TrackHistory(self.options)
        return hist.add(stamp, p_map, facing, facing_std)

    def forget(self, keep_ids: set[int]) -> None:
        """Drop the histories of tracks the tracker has removed."""
        for tid in [t for t in self.tracks if t not in keep_ids]:
            del self.tracks[tid]

    def states(self, now: float, ids: set[int] | None = None) -> tuple[HumanState, ...]:
        """States of all (or the given) tracks at ``now``, ordered by id."""
        out = []
        for tid in sorted(self.tracks):
            if ids is not None and tid not in ids:
                continue
            s = self.tracks[tid].state(tid, now)
            if s is not None:
                out.append(s)
        return tuple(out)
