"""Plain records the nav service hands to the writer (no database types here).

The nav thread builds these from each tick and passes them to a ``RecordSink``; the
writer turns them into rows. Keeping them plain lets the service run without a database
(tests, benchmarks) and keeps SQL off the control loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np


@dataclass
class SampleRecord:
    trial_id: int
    seq: int
    t: float
    x: float
    y: float
    theta: float
    v: float
    w: float
    status: str
    collision: bool
    people: list[dict[str, Any]]
    zones: list[dict[str, Any]] | None = None


@dataclass
class SelectionRecord:
    trial_id: int | None
    t: float
    stamp: float
    chosen: int
    source: str
    selector: str
    rationale: str
    descriptions: list[str]
    candidates: list[list[list[float]]]
    path: list[list[float]]
    latency: float
    fallback_reason: str = ""
    image: np.ndarray | None = None
    """(H, W, 3) uint8 RGB annotated image; stored by content hash, then dropped"""
    image_hash: str | None = None


@dataclass
class EventRecord:
    trial_id: int | None
    t: float | None
    kind: str
    payload: dict[str, Any] = field(default_factory=dict)
    who: str = "operator"


@dataclass
class TrialUpdate:
    trial_id: int
    values: dict[str, Any]
    """column -> value (status, outcome, ended_at, duration, metrics)"""


Record = SampleRecord | SelectionRecord | EventRecord | TrialUpdate


class RecordSink(Protocol):
    def put(self, record: Record) -> None:
        """Queue a record; must return at once (the nav thread calls it every tick)."""
        ...


class NullSink:
    """Discards records (a service without a database)."""

    def put(self, record: Record) -> None:
        return None


def finite_or_none(value: Any) -> Any:
    """JSON and SQL have no infinities: non-finite floats become None."""
    if isinstance(value, float | np.floating) and not math.isfinite(float(value)):
        return None
    if isinstance(value, np.generic):
        return value.item()
    return value


def round_points(points: Any, digits: int = 3) -> list[list[float]]:
    """(M, 2) array -> nested lists of rounded floats."""
    arr = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.round(arr, digits).tolist()
