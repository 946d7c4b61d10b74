"""Ground-truth social zones at one instant, from their specs and the people's poses.

Fixed zones are returned as given. An attached zone is its body-frame polygon placed at
the person's pose, so it moves and turns with them. A band zone (conversation, line of
sight, queue) is a strip of the given width centred on the polyline through its anchors
(people and fixed points), with mitred joints and both ends lengthened by ``extend``; it
follows the people it is anchored to.
"""

from __future__ import annotations

import itertools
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
    # A few points per band, every step: plain floats are several times cheaper than small
    # arrays here.
    p = np.asarray(centre_line, dtype=np.float64).reshape(-1, 2).tolist()
    tangents = []
    for (ax, ay), (bx, by) in itertools.pairwise(p):
        length = math.hypot(bx - ax, by - ay)
        if length < 1e-9:
            raise ValueError("band anchors must be distinct consecutive points")
        tangents.append(((bx - ax) / length, (by - ay) / length))
    (t0x, t0y), (t1x, t1y) = tangents[0], tangents[-1]
    p[0] = [p[0][0] - t0x * extend, p[0][1] - t0y * extend]
    p[-1] = [p[-1][0] + t1x * extend, p[-1][1] + t1y * extend]
    normals = [(-ty, tx) for tx, ty in tangents]
    offsets = [normals[0]]
    for (ax, ay), (bx, by) in itertools.pairwise(normals):
        mx, my = ax + bx, ay + by
        norm = max(math.hypot(mx, my), 1e-9)
        mx, my = mx / norm, my / norm
        cos_half = max(mx * bx + my * by, 0.2)
        offsets.append((mx / cos_half, my / cos_half))
    offsets.append(normals[-1])
    h = width / 2.0
    right = [(x - h * ox, y - h * oy) for (x, y), (ox, oy) in zip(p, offsets, strict=True)]
    left = [(x + h * ox, y + h * oy) for (x, y), (ox, oy) in zip(p, offsets, strict=True)]
    # Out along the right side and back along the left: counter-clockwise.
    return np.array(right + left[::-1], dtype=np.float64)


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
