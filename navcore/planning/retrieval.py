"""Following an earlier choice across replans (the paper's retrieval step).

A selection is made on one candidate set and answered seconds later, when the planner has
replanned. The reference path (the chosen candidate's points) is matched to the current
candidate whose first ``horizon`` metres are nearest in symmetric Hausdorff distance,
after trimming the part of the reference the robot has already passed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.geometry import (
    hausdorff,
    resample_polyline,
    truncate_polyline,
)
from navcore.types import Candidate

FloatArray = npt.NDArray[np.floating[Any]]

_DENSITY = 0.1  # [m] spacing of the compared points


def trim_behind(path: FloatArray, position: FloatArray) -> FloatArray:
    """The part of an (M, 2) polyline from its point nearest ``position`` (2,) onward."""
    p = np.asarray(path, dtype=np.float64)
    if len(p) < 2:
        return p.copy()
    # ``point_segment_distance(position, segments)``, column by column: the same
    # arithmetic in a third of the array calls (this runs for every candidate on every
    # replan).
    px, py = (float(v) for v in np.asarray(position, dtype=np.float64).reshape(2))
    ax, ay = p[:-1, 0], p[:-1, 1]
    abx, aby = p[1:, 0] - ax, p[1:, 1] - ay
    denom = np.maximum(abx * abx + aby * aby, 1e-18)
    t = np.clip(((px - ax) * abx + (py - ay) * aby) / denom, 0.0, 1.0)
    dx, dy = px - (ax + t * abx), py - (ay + t * aby)
    k = int(np.argmin(np.sqrt(dx * dx + dy * dy)))
    a, b = p[k], p[k + 1]
    ab = b - a
    t = float(np.clip(np.dot(np.asarray(position) - a, ab) / max(np.dot(ab, ab), 1e-18), 0, 1))
    return np.vstack([a + t * ab, p[k + 1 :]])


def _dense(points: FloatArray, horizon: float) -> FloatArray:
    return resample_polyline(truncate_polyline(points, horizon), _DENSITY)


def retrieve(
    candidates: Sequence[Candidate],
    reference: FloatArray,
    *,
    horizon: float = 3.0,
    position: FloatArray | None = None,
) -> Candidate:
    """The candidate nearest the reference path (M, 2) [m] over the first ``horizon`` [m].

    ``position`` (2,) is the robot's current position; by default the candidates' common
    first point. Ties go to the lower index. Raises ValueError without candidates.
    """
    if not candidates:
        raise ValueError("retrieve needs at least one candidate")
    ref = np.asarray(reference, dtype=np.float64).reshape(-1, 2)
    if len(ref) == 0:
        raise ValueError("the reference path is empty")
    here = np.asarray(candidates[0].points[0] if position is None else position, dtype=float)
    ref_near = _dense(trim_behind(ref, here), horizon)
    gaps = [hausdorff(_dense(trim_behind(c.points, here), horizon), ref_near) for c in candidates]
    return candidates[int(np.argmin(gaps))]
