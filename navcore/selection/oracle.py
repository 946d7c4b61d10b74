"""The "oracle" selector: scores candidates by the simulator's ground-truth social zones.

An upper bound for benchmarks and a labeller for training data; it needs
``request.truth`` and refuses to run without it. Each candidate is driven in thought at a
nominal speed: at every sample the robot's footprint (the 1.1 m x 0.5 m Spot rectangle
along the path tangent, as in the SIT / Max SIR metrics) is intersected exactly with
every zone. A zone whose people are all moving (walking-talk) moves with their mean
velocity; so do the people. The cost is

    zone_weight * sum_k (overlap_k / footprint area) * ds_k      (metres "inside" a zone)
  + personal_weight * metres driven with a gap below ``personal_space`` to a person
  + length_weight * (length - shortest length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navcore.errors import SelectorUnavailable
from navcore.geometry import (
    SPOT_LENGTH,
    SPOT_WIDTH,
    footprint_polygon,
    intersection_area,
    point_polygon_distance,
)
from navcore.selection.base import SELECTORS, make_selection
from navcore.selection.sweep import sample_path
from navcore.types import FloatArray, GroundTruth, Selection, SelectionRequest


@dataclass(frozen=True)
class OracleOptions:
    spacing: float = 0.1
    """footprint sampling along the path [m]"""
    robot_speed: float = 0.8
    """nominal speed to time the path for moving zones and people [m/s]"""
    horizon: float = 8.0
    """moving zones and people are propagated at most this long [s]"""
    moving_speed: float = 0.2
    """a zone moves when all its people are faster than this [m/s]"""
    zone_weight: float = 20.0
    """cost per metre driven with the whole footprint inside a zone"""
    personal_space: float = 0.5
    """gap from the footprint to a person's disc below which it costs [m]"""
    personal_weight: float = 4.0
    """cost per metre driven too close to a person"""
    length_weight: float = 1.0
    """cost per metre of extra length"""


def _zone_velocities(truth: GroundTruth, moving_speed: float) -> list[FloatArray]:
    """Per zone, the (2,) velocity it moves with [m/s] (zero unless all its people move)."""
    out: list[FloatArray] = []
    pos = np.array([p.position for p in truth.people]).reshape(-1, 2)
    vel = np.array([p.velocity for p in truth.people]).reshape(-1, 2)
    for zone in truth.zones:
        if len(pos) == 0:
            out.append(np.zeros(2))
            continue
        near = point_polygon_distance(pos, zone.polygon) <= 0.5
        speeds = np.linalg.norm(vel[near], axis=1)
        moving = bool(near.any() and np.all(speeds > moving_speed))
        out.append(vel[near].mean(axis=0) if moving else np.zeros(2))
    return out


@SELECTORS.register("oracle", options=OracleOptions)
class OracleSelector:
    """Choose the candidate that intrudes least on the ground-truth social zones."""

    name = "oracle"

    def __init__(self, options: OracleOptions | None = None) -> None:
        self.options = options or OracleOptions()

    def costs(self, request: SelectionRequest) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(C,) total cost, (C,) metres inside zones, (C,) metres too close to people."""
        truth = request.truth
        if truth is None:
            raise SelectorUnavailable(
                "the oracle selector needs the simulator's ground truth (request.truth); "
                "this request has none (real data?): use 'social' or 'vlm' instead"
            )
        o = self.options
        fp_area = SPOT_LENGTH * SPOT_WIDTH
        reach = float(np.hypot(SPOT_LENGTH, SPOT_WIDTH)) / 2.0
        zone_v = _zone_velocities(truth, o.moving_speed)
        people_xy = np.array([p.position for p in truth.people]).reshape(-1, 2)
        people_v = np.array([p.velocity for p in truth.people]).reshape(-1, 2)
        radii = np.array([p.radius for p in truth.people])
        lengths = np.array([c.length for c in request.candidates])
        inside = np.zeros(len(lengths))
        close = np.zeros(len(lengths))
        for ci, cand in enumerate(request.candidates):
            smp = sample_path(cand.points, o.spacing)
            t = smp.times(o.robot_speed, o.horizon)
            for zone, v in zip(truth.zones, zone_v, strict=True):
                # the zone at time t equals the static zone seen from xy - v t
                rel = smp.xy - t[:, None] * v
                hit = np.flatnonzero(point_polygon_distance(rel, zone.polygon) < reach)
                for k in hit:
                    fp = footprint_polygon(rel[k, 0], rel[k, 1], smp.heading[k])
                    inside[ci] += intersection_area(zone.polygon, fp) / fp_area * smp.ds[k]
            if len(people_xy):
                at = people_xy[None] + t[:, None, None] * people_v[None]  # (N, P, 2)
                gap = np.linalg.norm(at - smp.xy[:, None], axis=-1) - SPOT_WIDTH / 2 - radii
                close[ci] = float(np.sum(smp.ds[:, None] * (gap < o.personal_space)))
        total = (
            o.zone_weight * inside
            + o.personal_weight * close
            + o.length_weight * (lengths - lengths.min())
        )
        return total, inside, close

    def select(self, request: SelectionRequest) -> Selection:
        if not request.candidates:
            raise SelectorUnavailable("no candidates to choose from")
        total, inside, close = self.costs(request)
        k = int(np.argmin(total))
        kinds = sorted({z.kind for z in request.truth.zones}) if request.truth else []
        descriptions = tuple(
            f"Path {i + 1} ({c.length:.1f} m) spends {inside[i]:.2f} m inside social zones "
            f"and {close[i]:.1f} m close to people."
            for i, c in enumerate(request.candidates)
        )
        if inside[k] <= 1e-9:
            what = f"keeps out of every ground-truth social zone ({', '.join(kinds) or 'none'})"
        else:
            what = f"intrudes least on the ground-truth social zones ({inside[k]:.2f} m)"
        rationale = f"Path {k + 1} {what} at {request.candidates[k].length:.1f} m long."
        return make_selection(
            request,
            k,
            source="builtin",
            selector=self.name,
            rationale=rationale,
            descriptions=descriptions,
        )
