"""The per-tick state snapshot: built once, serialised once, shared by every consumer.

The JSON document is what the live WebSocket streams and ``GET /api/state`` returns:
robot, command, goal, people, a summary of the predictions (mean future track and spread
per person), candidates (decimated to ``MAX_POINTS`` points each), the reference and the
followed path, the selection with its rationale, running trial metrics, loop figures.
Sinks that need the full arrays (the 3D view) read ``Snapshot.result``.
"""

from __future__ import annotations

import json
import logging
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from navcore.pipeline_types import TickResult
from navcore.types import SensorFrame, VelocityCommand

log = logging.getLogger(__name__)

MAX_POINTS = 60
"""most points sent per path"""


@dataclass(frozen=True)
class Snapshot:
    seq: int
    data: dict[str, Any]
    text: str
    """``data`` as JSON, serialised once per tick"""
    result: TickResult | None = None
    frame: SensorFrame | None = None


class TickSink(Protocol):
    """Receives every tick's snapshot on the nav thread; must return quickly."""

    def publish(self, snapshot: Snapshot) -> None: ...


def publish_to(sinks: list[TickSink], snapshot: Snapshot) -> None:
    """Hand ``snapshot`` to each sink; a sink that fails is logged and the others go on."""
    for sink in sinks:
        try:
            sink.publish(snapshot)
        except Exception:
            log.exception("tick sink %r failed", sink)


def _f(x: Any, digits: int = 3) -> float | None:
    v = float(x)
    return round(v, digits) if math.isfinite(v) else None


def _points(points: Any, max_points: int = MAX_POINTS) -> list[list[float]]:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) > max_points:
        idx = np.unique(np.linspace(0, len(p) - 1, max_points).round().astype(int))
        p = p[idx]
    p = np.where(np.isfinite(p), p, 0.0)
    return np.round(p, 3).tolist()


def _predictions(result: TickResult) -> dict[str, Any] | None:
    pred = result.predictions
    if pred is None or pred.samples.ndim != 4:
        return None
    people = []
    for k, pid in enumerate(pred.ids):
        s = np.asarray(pred.samples[k], dtype=np.float64)  # (S, T, 2)
        mean = s.mean(axis=0)
        spread = float(np.linalg.norm(s - mean, axis=-1).mean()) if s.size else 0.0
        people.append({"id": int(pid), "mean": _points(mean), "spread": _f(spread)})
    return {"dt": _f(pred.dt), "horizon": _f(pred.horizon), "people": people}


def _selection(result: TickResult) -> dict[str, Any] | None:
    sel = result.selection
    if sel is None:
        return None
    return {
        "index": int(sel.index),
        "label": int(sel.index) + 1,
        "source": sel.source,
        "selector": sel.selector,
        "rationale": sel.rationale,
        "descriptions": list(sel.descriptions),
        "latency": _f(sel.latency),
        "stamp": _f(sel.stamp),
        "plan_stamp": None if sel.plan_stamp is None else _f(sel.plan_stamp),
        "fallback_reason": getattr(sel, "fallback_reason", ""),
    }


def build_snapshot(
    seq: int,
    result: TickResult,
    frame: SensorFrame | None,
    *,
    status: str,
    command: VelocityCommand,
    context: Mapping[str, Any],
) -> Snapshot:
    """The snapshot of one tick; ``context`` adds service state (mode, trial, loop)."""
    robot = result.robot
    zones = []
    truth = frame.truth if frame is not None else None
    if truth is not None:
        zones = [{"id": z.id, "kind": z.kind, "polygon": _points(z.polygon)} for z in truth.zones]
    data: dict[str, Any] = {
        "seq": seq,
        "stamp": _f(result.stamp),
        "wall": round(time.time(), 3),
        "status": status,
        **context,
        "robot": {"x": _f(robot.x), "y": _f(robot.y), "theta": _f(robot.theta)},
        "command": {"v": _f(command.v), "w": _f(command.w)},
        "goal": None if result.goal is None else _points(result.goal)[0],
        "people": [
            {
                "id": int(p.id),
                "xy": _points(p.position)[0],
                "v": _points(p.velocity)[0],
                "dynamic": bool(p.dynamic),
            }
            for p in result.people
        ],
        "predictions": _predictions(result),
        "candidates": [
            {
                "index": int(c.index),
                "label": int(c.index) + 1,
                "length": _f(c.length),
                "points": _points(c.points),
            }
            for c in result.candidates
        ],
        "plan_stamp": None if result.plan_stamp is None else _f(result.plan_stamp),
        "reference": None if result.reference is None else _points(result.reference),
        "followed": None if result.followed is None else int(result.followed.index),
        "followed_path": None if result.followed is None else _points(result.followed.points),
        "selection": _selection(result),
        "subgoal": None if result.subgoal is None else _points(result.subgoal)[0],
        "recovery": result.recovery,
        "error": result.error,
        "zones": zones,
        "timings": {k: _f(v, 2) for k, v in result.timings.items()},
    }
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return Snapshot(seq=seq, data=data, text=text, result=result, frame=frame)
