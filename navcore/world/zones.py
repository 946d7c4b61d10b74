"""Ground-truth social zones at one instant, from their specs and the people's poses.

Fixed zones are returned as given. An attached zone is its body-frame polygon placed at
the person's pose, so it moves and turns with them. A band zone (conversation, line of
sight, queue) is a strip of the given width centred on the polyline through its anchors
(people and fixed points), with mitred joints and both ends lengthened by ``extend``; it
follows the people it is anchored to.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from navcore.errors import ScenarioError
from navcore.geometry import ensure_ccw
from navcore.types import FloatArray, SocialZone
from navcore.world.schema import ZoneSpec


def band_polygon(centre_line: FloatArray, width: float, extend: float = 0.0) -> FloatArray:
    """(2K, 2) counter-clockwise strip of ``width`` around a (K, 2) polyline [m].

    Joints are mitred (the offset at an inner vertex follows the bisector of its two
    segments, scaled so the strip keeps its width); both ends are pushed out by ``extend``.
    """
    p = np.asarray(centre_line, dtype=np.float64).copy()
    seg = np.diff(p, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    if np.any(seg_len < 1e-9):
        raise ValueError("band anchors must be distinct consecutive points")
    tangent = seg / seg_len[:, None]
    p[0] -= tangent[0] * extend
    p[-1] += tangent[-1] * extend
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    offsets = np.empty_like(p)
    offsets[0], offsets[-1] = normal[0], normal[-1]
    if len(p) > 2:
        mid = normal[:-1] + normal[1:]
        mid /= np.maximum(np.linalg.norm(mid, axis=1, keepdims=True), 1e-9)
        cos_half = np.maximum(np.sum(mid * normal[1:], axis=1, keepdims=True), 0.2)
        offsets[1:-1] = mid / cos_half
    h = width / 2.0
    left, right = p + h * offsets, p - h * offsets
    # Out along the right side and back along the left: counter-clockwise.
    return np.vstack([right, left[::-1]])


def zone_at(
    spec: ZoneSpec, positions: Mapping[int, FloatArray], headings: Mapping[int, float]
) -> SocialZone:
    """The zone's polygon given each person's (2,) position [m] and heading [rad]."""
    if spec.polygon is not None and spec.attach_person is None:
        return SocialZone(spec.id, spec.kind, np.asarray(spec.polygon, dtype=np.float64))
    if spec.attach_person is not None:
        assert spec.polygon is not None
        c = positions[spec.attach_person]
        th = headings[spec.attach_person]
        cs, sn = math.cos(th), math.sin(th)
        loc = np.asarray(spec.polygon, dtype=np.float64)
        poly = np.stack(
            [c[0] + cs * loc[:, 0] - sn * loc[:, 1], c[1] + sn * loc[:, 0] + cs * loc[:, 1]],
            axis=1,
        )
        return SocialZone(spec.id, spec.kind, ensure_ccw(poly))
    line = np.array(
        [positions[a] if isinstance(a, int) else a for a in spec.anchors], dtype=np.float64
    )
    try:
        poly = band_polygon(line, spec.width, spec.extend)
    except ValueError as exc:
        raise ScenarioError(f"zone '{spec.id}': {exc}", field="zones") from None
    return SocialZone(spec.id, spec.kind, poly)


def zones_at(
    specs: tuple[ZoneSpec, ...], positions: Mapping[int, FloatArray], headings: Mapping[int, float]
) -> tuple[SocialZone, ...]:
    return tuple(zone_at(z, positions, headings) for z in specs)
