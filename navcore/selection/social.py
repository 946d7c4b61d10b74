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
  + contact_weight * metres driven with the footprint's side touching a person's body
  + length_weight * (length - shortest length)
  - stickiness   (for the candidate that continues the last selection)

Zones of standing people are remembered for ``memory`` seconds (tracks flicker and the
people leave the camera's view as the robot nears them), so the selector keeps a little
state; it forgets when the stamps go backwards (a new run). Like a VLM, it explains its
choice in one sentence and describes every path (``explain``).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from navcore.errors import SelectorUnavailable
from navcore.geometry import SPOT_WIDTH, point_segment_distance, polygon_edges
from navcore.selection.base import SELECTORS, make_selection
from navcore.selection.explain import SocialScores, describe_path, explain_choice
from navcore.selection.situations import InferredZone, SituationOptions, infer_zones
from navcore.selection.sweep import sample_paths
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
    contact_weight: float = 100.0
    """cost per metre driven with the footprint's side on a person's body"""
    length_weight: float = 1.0
    """cost per metre of extra length"""
    stickiness: float = 1.0
    """cost bonus for the candidate that continues the last selection (keeps the choice
    from flipping between near-equal detours as the candidates are replanned)"""
    stick_horizon: float = 5.0
    """how much of each candidate is compared with the last selection [m]"""
    memory: float = 4.0
    """zones of standing people are remembered this long after they were last inferred,
    so a situation that leaves the camera's view as the robot nears it still counts [s];
    0 forgets at once"""
    merge_distance: float = 0.4
    """zones of the same kind whose centres are this close are one situation [m]"""
    mention: float = 0.05
    """an intrusion below this many metres goes unmentioned [m]"""


_FAMILY = {"line-of-sight": "conversation"}  # a facing pair either way


def _same(a: InferredZone, b: InferredZone, distance: float) -> bool:
    """Whether two zones are the same situation (same kind, centres close)."""
    if _FAMILY.get(a.kind, a.kind) != _FAMILY.get(b.kind, b.kind):
        return False
    return bool(np.linalg.norm(a.centre - b.centre) <= distance)


def _dedupe(zones: tuple[InferredZone, ...], distance: float) -> tuple[InferredZone, ...]:
    """Zones with duplicates (e.g. from a duplicated track) removed, first kept."""
    out: list[InferredZone] = []
    for z in zones:
        if not any(_same(z, k, distance) for k in out):
            out.append(z)
    return tuple(out)


def _zone_depths(points: FloatArray, polygons: list[FloatArray]) -> FloatArray:
    """(N, Z) signed distance of points to each polygon's boundary, negative inside [m].

    All polygons' edges in one pass: distances to every edge, then the minimum and the
    even-odd crossing count per polygon (``reduceat`` over its run of edges).
    """
    if not polygons:
        return np.zeros((len(points), 0))
    edges = np.vstack([polygon_edges(poly) for poly in polygons])  # (E, 2, 2)
    first = np.cumsum([0] + [len(poly) for poly in polygons[:-1]])
    a, b = edges[:, 0], edges[:, 1]
    ab = b - a
    px, py = points[:, 0:1], points[:, 1:2]
    ax, ay, abx, aby = a[:, 0], a[:, 1], ab[:, 0], ab[:, 1]
    t = np.clip(((px - ax) * abx + (py - ay) * aby) / np.maximum(abx**2 + aby**2, 1e-18), 0, 1)
    dist2 = (px - ax - t * abx) ** 2 + (py - ay - t * aby) ** 2
    crosses = (ay > py) != (b[:, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = ax + (py - ay) * abx / aby
    hits = (crosses & (px < x_at)).astype(np.int32)
    d = np.sqrt(np.minimum.reduceat(dist2, first, axis=1))
    inside = np.add.reduceat(hits, first, axis=1) % 2 == 1
    return np.where(inside, -d, d)


@SELECTORS.register("social", options=SocialOptions)
class SocialSelector:
    """Choose the candidate that disturbs the perceived social situations least."""

    name = "social"

    def __init__(self, options: SocialOptions | None = None) -> None:
        self.options = options or SocialOptions()
        self._memory: list[tuple[float, InferredZone]] = []
        self._last_stamp = -np.inf
        self._lock = threading.Lock()

    def reset(self) -> None:
        """Forget remembered zones."""
        with self._lock:
            self._memory = []
            self._last_stamp = -np.inf

    def zones(self, request: SelectionRequest) -> tuple[InferredZone, ...]:
        """The zones inferred from ``request.people`` plus the remembered ones."""
        o = self.options
        fresh = _dedupe(infer_zones(request.people, o), o.merge_distance)
        if o.memory <= 0:
            return fresh
        stamp = request.stamp
        with self._lock:
            if stamp < self._last_stamp - 1e-9:
                self._memory = []
            self._last_stamp = stamp
            kept = [
                (s, z)
                for s, z in self._memory
                if 0.0 <= stamp - s <= o.memory
                and not any(_same(z, f, o.merge_distance) for f in fresh)
            ]
            standing = [(stamp, z) for z in fresh if not np.any(z.velocity != 0.0)]
            self._memory = standing + kept
        return fresh + tuple(z for _, z in kept)

    def scores(self, request: SelectionRequest) -> SocialScores:
        o = self.options
        cands = request.candidates
        zones = self.zones(request)
        samples = sample_paths([c.points for c in cands], o.spacing)
        counts = [len(s.xy) for s in samples]
        xy = np.vstack([s.xy for s in samples])
        ds = np.concatenate([s.ds for s in samples])
        t = np.concatenate([s.times(o.robot_speed, o.horizon) for s in samples])
        owner = np.repeat(np.arange(len(cands)), counts)
        reach = o.half_width + o.margin

        # Signed depth of every sample in every zone; a moving zone is met where it will be
        # (the static zone seen from xy - v t).
        depth = np.empty((len(xy), len(zones)))
        moving = [z for z, zone in enumerate(zones) if np.any(zone.velocity != 0.0)]
        static = [z for z in range(len(zones)) if z not in moving]
        depth[:, static] = _zone_depths(xy, [zones[z].polygon for z in static])
        for z in moving:
            pts = xy - t[:, None] * zones[z].velocity
            depth[:, z] = _zone_depths(pts, [zones[z].polygon])[:, 0]
        share = np.clip((reach - depth) / (2 * reach), 0.0, 1.0)
        intrusion = np.zeros((len(cands), len(zones)))
        np.add.at(intrusion, owner, share * ds[:, None])

        crowding: FloatArray = np.zeros(len(cands))
        contact: FloatArray = np.zeros(len(cands))
        min_gap = np.full(len(cands), np.inf)
        if request.people:
            pos = np.array([p.position for p in request.people], dtype=np.float64).reshape(-1, 2)
            vel = np.array([p.velocity for p in request.people], dtype=np.float64).reshape(-1, 2)
            # Standing people's tracked velocities are noise: propagating them for seconds
            # would walk them into paths they will never reach.
            vel[np.linalg.norm(vel, axis=1) < o.static_speed] = 0.0
            at = pos[None] + t[:, None, None] * vel[None]  # (N, P, 2) where they will be
            gap = np.linalg.norm(at - xy[:, None], axis=-1) - o.half_width - o.person_radius
            ramp = np.clip(1.0 - gap / o.personal_space, 0.0, 1.0) ** 2
            crowding = np.bincount(owner, ramp.sum(axis=1) * ds, len(cands)).astype(np.float64)
            touching = (gap < 0.0).any(axis=1) * ds
            contact = np.bincount(owner, touching, len(cands)).astype(np.float64)
            nearest = gap.min(axis=1)
            np.minimum.at(min_gap, owner, nearest)

        lengths = np.array([c.length for c in cands], dtype=np.float64)
        weights = np.array([zn.weight for zn in zones])
        total = (
            o.zone_weight * (intrusion @ weights if len(zones) else 0.0)
            + o.personal_weight * crowding
            + o.contact_weight * contact
            + o.length_weight * (lengths - lengths.min())
        )
        if request.recent and o.stickiness > 0:
            k = self._continuing(request, samples, o.stick_horizon)
            if k is not None:
                total[k] -= o.stickiness
        return SocialScores(
            zones, intrusion, crowding, contact, min_gap, lengths, np.asarray(total)
        )

    @staticmethod
    def _continuing(request: SelectionRequest, samples: list, horizon: float) -> int | None:
        """The candidate whose first ``horizon`` metres stay within 0.5 m (on average) of
        the last selected path, if any."""
        ref = np.asarray(request.recent[-1].path, dtype=np.float64).reshape(-1, 2)
        if len(ref) < 2:
            return None
        segs = np.stack([ref[:-1], ref[1:]], axis=1)
        # All candidates' samples against the path in one call (row by row the same
        # distances), then each candidate's mean over its own run of rows.
        heads = [s.xy[s.s <= horizon] for s in samples]
        nearest = point_segment_distance(np.concatenate(heads), segs).min(axis=1)
        ends = np.cumsum([len(h) for h in heads]).tolist()
        mean = [float(nearest[e - len(h) : e].mean()) for h, e in zip(heads, ends, strict=True)]
        k = int(np.argmin(mean))
        return k if mean[k] < 0.5 else None

    def describe(self, sc: SocialScores, i: int) -> str:
        """One line about candidate ``i``."""
        return describe_path(sc, i, self.options.mention)

    def explain(self, sc: SocialScores, k: int) -> str:
        """One sentence on why candidate ``k`` was chosen."""
        return explain_choice(sc, k, self.options.mention)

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
