"""The "social" selector: the offline default, a rule-based stand-in for the paper's VLM.

It reads the perceived people only (``request.people``; never ``request.truth``), infers
their social situations as weighted polygons (``situations.infer_zones``), and scores
each candidate's swept footprint against them. The swept footprint is the path widened
by the robot's half-width (Spot: 0.25 m) plus a margin; at each path sample (every
``spacing`` metres, timed at ``robot_speed`` so that zones and people that move are
where they will be when the robot gets there) the share of that width reaching into a
zone is integrated along the path. The cost of a candidate is

    zone_weight * sum_zones weight * (metres of swept footprint inside the zone)
  + personal_weight * sum_people (metres driven within ``personal_space``, squared ramp)
  + length_weight * (length - shortest length)
  - stickiness   (for the candidate that continues the last selection)

and, like a VLM, it explains its choice in one sentence and describes every path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navcore.errors import SelectorUnavailable
from navcore.geometry import SPOT_WIDTH, point_segment_distance, points_in_polygon, polygon_edges
from navcore.selection.base import SELECTORS, make_selection
from navcore.selection.situations import InferredZone, SituationOptions, infer_zones
from navcore.selection.sweep import sample_path
from navcore.types import FloatArray, Selection, SelectionRequest


@dataclass(frozen=True)
class SocialOptions(SituationOptions):
    spacing: float = 0.2
    """path sampling [m]"""
    robot_speed: float = 0.8
    """nominal speed to time the path against moving people and zones [m/s]"""
    horizon: float = 6.0
    """moving people and zones are propagated at most this long [s]"""
    half_width: float = SPOT_WIDTH / 2.0
    """half the robot's width: the swept footprint's reach to each side [m]"""
    margin: float = 0.15
    """extra clearance kept from a zone [m]"""
    zone_weight: float = 10.0
    """cost per metre of swept footprint inside a zone of weight 1"""
    personal_space: float = 1.0
    """gap to a person's body below which the path costs [m]"""
    person_radius: float = 0.2
    personal_weight: float = 2.0
    """cost per metre driven touching a person's personal space"""
    length_weight: float = 1.0
    """cost per metre of extra length"""
    stickiness: float = 0.3
    """cost bonus for the candidate that continues the last selection"""
    mention: float = 0.05
    """an intrusion below this many metres goes unmentioned [m]"""


@dataclass(frozen=True)
class SocialScores:
    """Per-candidate terms of the social cost."""

    zones: tuple[InferredZone, ...]
    intrusion: FloatArray
    """(C, Z) metres of each candidate's swept footprint inside each zone [m]"""
    crowding: FloatArray
    """(C,) weighted metres within personal space [m]"""
    min_gap: FloatArray
    """(C,) smallest gap from the footprint's side to a person's body [m] (inf: nobody)"""
    lengths: FloatArray
    """(C,) [m]"""
    total: FloatArray
    """(C,) cost (lower is better)"""


def _paths(labels: list[int]) -> str:
    """'path 2', 'paths 1 and 2', 'paths 1, 2 and 4'."""
    if len(labels) == 1:
        return f"path {labels[0]}"
    return "paths " + ", ".join(map(str, labels[:-1])) + f" and {labels[-1]}"


def _zone_depth(points: FloatArray, polygon: FloatArray) -> FloatArray:
    """(N,) signed distance of points to a polygon's boundary, negative inside [m]."""
    d = point_segment_distance(points, polygon_edges(polygon)).min(axis=1)
    return np.where(points_in_polygon(points, polygon), -d, d)


@SELECTORS.register("social", options=SocialOptions)
class SocialSelector:
    """Choose the candidate that disturbs the perceived social situations least."""

    name = "social"

    def __init__(self, options: SocialOptions | None = None) -> None:
        self.options = options or SocialOptions()

    def scores(self, request: SelectionRequest) -> SocialScores:
        o = self.options
        cands = request.candidates
        zones = infer_zones(request.people, o)
        samples = [sample_path(c.points, o.spacing) for c in cands]
        counts = [len(s.xy) for s in samples]
        xy = np.vstack([s.xy for s in samples])
        ds = np.concatenate([s.ds for s in samples])
        t = np.concatenate([s.times(o.robot_speed, o.horizon) for s in samples])
        owner = np.repeat(np.arange(len(cands)), counts)
        reach = o.half_width + o.margin

        intrusion = np.zeros((len(cands), len(zones)))
        lo, hi = xy.min(axis=0) - reach, xy.max(axis=0) + reach
        for z, zone in enumerate(zones):
            moving = bool(np.any(zone.velocity != 0.0))
            pts = xy - t[:, None] * zone.velocity if moving else xy
            box_lo, box_hi = zone.polygon.min(axis=0), zone.polygon.max(axis=0)
            if not moving and (np.any(box_hi < lo) or np.any(box_lo > hi)):
                continue
            share = np.clip((reach - _zone_depth(pts, zone.polygon)) / (2 * reach), 0.0, 1.0)
            intrusion[:, z] = np.bincount(owner, weights=share * ds, minlength=len(cands))

        crowding: FloatArray = np.zeros(len(cands))
        min_gap = np.full(len(cands), np.inf)
        if request.people:
            pos = np.array([p.position for p in request.people], dtype=np.float64).reshape(-1, 2)
            vel = np.array([p.velocity for p in request.people], dtype=np.float64).reshape(-1, 2)
            at = pos[None] + t[:, None, None] * vel[None]  # (N, P, 2) where they will be
            gap = np.linalg.norm(at - xy[:, None], axis=-1) - o.half_width - o.person_radius
            ramp = np.clip(1.0 - gap / o.personal_space, 0.0, 1.0) ** 2
            crowding = np.bincount(owner, ramp.sum(axis=1) * ds, len(cands)).astype(np.float64)
            nearest = gap.min(axis=1)
            np.minimum.at(min_gap, owner, nearest)

        lengths = np.array([c.length for c in cands], dtype=np.float64)
        weights = np.array([zn.weight for zn in zones])
        total = (
            o.zone_weight * (intrusion @ weights if len(zones) else 0.0)
            + o.personal_weight * crowding
            + o.length_weight * (lengths - lengths.min())
        )
        if request.recent and o.stickiness > 0:
            k = self._continuing(request, samples)
            if k is not None:
                total[k] -= o.stickiness
        return SocialScores(zones, intrusion, crowding, min_gap, lengths, np.asarray(total))

    @staticmethod
    def _continuing(request: SelectionRequest, samples: list) -> int | None:
        """The candidate within 0.5 m (on average) of the last selected path, if any."""
        ref = np.asarray(request.recent[-1].path, dtype=np.float64).reshape(-1, 2)
        if len(ref) < 2:
            return None
        segs = np.stack([ref[:-1], ref[1:]], axis=1)
        mean = [float(point_segment_distance(s.xy, segs).min(axis=1).mean()) for s in samples]
        k = int(np.argmin(mean))
        return k if mean[k] < 0.5 else None

    def _crossed(self, sc: SocialScores, i: int) -> list[str]:
        labels: list[str] = []
        for z in np.flatnonzero(sc.intrusion[i] > self.options.mention):
            if sc.zones[z].label not in labels:
                labels.append(sc.zones[z].label)
        return labels

    def describe(self, sc: SocialScores, i: int) -> str:
        """One line about candidate ``i``."""
        crossed = self._crossed(sc, i)
        gap = sc.min_gap[i]
        near = f"; closest person {max(gap, 0.0):.1f} m" if np.isfinite(gap) else ""
        what = (
            "passes through " + " and ".join(crossed)
            if crossed
            else "keeps out of every social zone"
        )
        return f"Path {i + 1} ({sc.lengths[i]:.1f} m) {what}{near}."

    def explain(self, sc: SocialScores, k: int) -> str:
        """One sentence on why candidate ``k`` was chosen."""
        mine = self._crossed(sc, k)
        avoided: list[str] = []
        by: dict[str, list[int]] = {}
        for i in range(len(sc.lengths)):
            if i == k:
                continue
            for label in self._crossed(sc, i):
                if label not in mine:
                    by.setdefault(label, []).append(i + 1)
                    if label not in avoided:
                        avoided.append(label)
        extra = sc.lengths[k] - sc.lengths.min()
        longer = f", only {extra:.1f} m longer than the shortest" if extra > 0.1 else ""
        if not sc.zones and not np.isfinite(sc.min_gap).any():
            return f"Path {k + 1} is the shortest and nobody is near it."
        gap = sc.min_gap[k]
        clear = (
            f" and stays {max(gap, 0.0):.1f} m from the nearest person" if np.isfinite(gap) else ""
        )
        if not mine:
            if avoided:
                others = "; ".join(f"{_paths(by[a])} would cross {a}" for a in avoided)
                return f"Path {k + 1} keeps out of {' and '.join(avoided)}{clear}{longer}, while {others}."
            return f"Path {k + 1} keeps out of every social zone{clear}{longer}."
        return (
            f"Every path disturbs someone; path {k + 1} intrudes least, only brushing "
            f"{' and '.join(mine)}{clear}."
        )

    def select(self, request: SelectionRequest) -> Selection:
        if not request.candidates:
            raise SelectorUnavailable("no candidates to choose from")
        sc = self.scores(request)
        k = int(np.argmin(sc.total))
        return make_selection(
            request,
            k,
            source="builtin",
            selector=self.name,
            rationale=self.explain(sc, k),
            descriptions=tuple(self.describe(sc, i) for i in range(len(request.candidates))),
        )
