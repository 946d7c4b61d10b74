"""Progress monitoring and recovery behaviours (Navigation2 style: wait, rotate, back up).

``ProgressMonitor`` says the robot is stuck when, over the last ``window`` seconds, it
moved less than ``min_progress`` metres (start-to-end displacement). ``Recovery`` then
runs one behaviour at a time, in order: *wait* (stand still, people may clear the way),
*rotate* in place (turn towards the sub-goal side, a new view and a new ORCA start), *back
up* (reverse slowly, if nothing is behind). After each behaviour the controller takes
over again with a fresh window; if the robot is still stuck the next behaviour follows.
Moving ``min_progress`` away from where the last behaviour ended resets the order to
*wait*. After ``max_cycles`` full rounds without progress it raises
``FailedToMakeProgress`` (0 = keep cycling, the default, so a long-lived service never
stops on its own).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from navcore.errors import FailedToMakeProgress
from navcore.types import FloatArray

BEHAVIOURS = ("wait", "rotate", "back_up")


@dataclass(frozen=True)
class RecoveryOptions:
    window: float = 5.0
    """[s] progress is measured over this long"""
    min_progress: float = 0.3
    """[m] less displacement than this in ``window`` means stuck"""
    wait_time: float = 2.0
    """[s]"""
    rotate_angle: float = math.pi / 2
    """[rad] how far the rotate behaviour turns"""
    rotate_speed: float = 0.6
    """[rad/s]"""
    backup_distance: float = 0.3
    """[m]"""
    backup_speed: float = 0.15
    """[m/s]"""
    max_cycles: int = 0
    """full wait-rotate-back-up rounds before giving up (0 = never)"""

    def duration(self, behaviour: str) -> float:
        if behaviour == "wait":
            return self.wait_time
        if behaviour == "rotate":
            return self.rotate_angle / max(self.rotate_speed, 1e-9)
        return self.backup_distance / max(self.backup_speed, 1e-9)


class ProgressMonitor:
    """Displacement over a sliding time window."""

    def __init__(self, window: float, min_progress: float) -> None:
        self.window = window
        self.min_progress = min_progress
        self._history: deque[tuple[float, float, float]] = deque()

    def reset(self) -> None:
        self._history.clear()

    def update(self, stamp: float, position: FloatArray) -> bool:
        """Record the position; True when a full window shows too little displacement."""
        x, y = float(position[0]), float(position[1])
        if self._history and stamp < self._history[-1][0]:
            self._history.clear()  # time went backwards (a reset episode)
        self._history.append((stamp, x, y))
        while len(self._history) > 1 and self._history[1][0] <= stamp - self.window:
            self._history.popleft()
        t0, x0, y0 = self._history[0]
        if stamp - t0 < self.window:
            return False
        return math.hypot(x - x0, y - y0) < self.min_progress


class Recovery:
    """The recovery state machine; ``update`` returns the active behaviour or None."""

    def __init__(self, options: RecoveryOptions | None = None) -> None:
        self.options = options or RecoveryOptions()
        self.monitor = ProgressMonitor(self.options.window, self.options.min_progress)
        self.reset()

    def reset(self) -> None:
        self.monitor.reset()
        self.active: str | None = None
        self.started = 0.0
        self.direction = 1.0
        """+1 counter-clockwise, -1 clockwise: the rotate behaviour's sense"""
        self._next = 0
        self._cycles = 0
        self._ended_at: FloatArray | None = None

    def update(self, stamp: float, position: FloatArray, *, turn_hint: float = 0.0) -> str | None:
        """Advance with the robot's position; ``turn_hint``'s sign picks the rotation sense
        (e.g. the heading error to the sub-goal). Raises ``FailedToMakeProgress`` after
        ``max_cycles`` fruitless rounds."""
        o = self.options
        pos = np.asarray(position, dtype=np.float64)
        if self.active is not None:
            if stamp - self.started < o.duration(self.active):
                return self.active
            self._finish(pos)
        if self._ended_at is not None and np.linalg.norm(pos - self._ended_at) >= o.min_progress:
            self._next, self._cycles, self._ended_at = 0, 0, None
        if not self.monitor.update(stamp, pos):
            return None
        if o.max_cycles and self._cycles >= o.max_cycles:
            raise FailedToMakeProgress(
                f"moved less than {o.min_progress} m in {o.window} s after "
                f"{self._cycles} rounds of wait, rotate, back up"
            )
        self.active = BEHAVIOURS[self._next]
        self.started = stamp
        self.direction = 1.0 if turn_hint >= 0.0 else -1.0
        return self.active

    def _finish(self, position: FloatArray) -> None:
        self.active = None
        self.monitor.reset()
        self._ended_at = position.copy()
        self._next += 1
        if self._next == len(BEHAVIOURS):
            self._next = 0
            self._cycles += 1
