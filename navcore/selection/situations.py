"""Social situations inferred from perceived people only, as polygons ("inferred zones").

The ``social`` selector stands in for the paper's VLM when no model is served: it reads
the same cues a person would from the perceived ``HumanState``s (never the simulator's
ground truth) and turns them into the kinds of zones the paper's scenarios define:

- two standing people facing each other a few metres apart (perceived ``facing``, with
  its ``facing_std`` widening the tolerance): a conversation (<= 2 m) or a photo's line of
  sight (further): the space between them. One facing the other whose facing is unknown
  counts, with less weight, as a line of sight;
- two people walking together (similar velocity, close): the gap between them, moving
  with them;
- three or more standing people one behind the other, each facing the next (a queue):
  the space between consecutive people and in front of the head (toward what they
  queue for); the tail stays open, so a path round the end costs nothing;
- a person raised above the floor (the registered point's height ``z`` well above a
  standing person's ~1 m: a ladder): a wide fall zone around them.

Every zone is a simple polygon in the map frame with a weight and a velocity.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from navcore.geometry import rectangle_polygon
from navcore.types import FloatArray, HumanState, wrap_angle


@dataclass(frozen=True)
class SituationOptions:
    static_speed: float = 0.5
    """people slower than this are standing [m/s] (tracked velocities of standing people are
    noisy; walkers move at about 1 m/s)"""
    facing_max_std: float = 1.0
    """a facing less certain than this is treated as unknown [rad]"""
    face_tolerance: float = math.radians(35.0)
    """facing within this of the direction to the other person counts as facing them [rad]"""
    face_min_distance: float = 0.4
    face_max_distance: float = 4.5
    """facing pairs further apart than this are not together [m]"""
    conversation_distance: float = 2.0
    """facing pairs up to this far apart are a conversation, beyond it a line of sight [m]"""
    pair_width_min: float = 0.8
    pair_width_max: float = 1.6
    pair_width_ratio: float = 0.4
    """width of the space between a facing pair, as a fraction of their distance"""
    group_max_distance: float = 2.0
    """walkers further apart than this are not together [m]"""
    group_speed_difference: float = 0.35
    """walkers whose velocities differ by more are not together [m/s]"""
    group_depth: float = 0.8
    """extent of the gap between walkers along their motion [m]"""
    queue_min_people: int = 3
    queue_spacing_min: float = 0.3
    queue_spacing_max: float = 1.6
    """consecutive people in a queue stand this far apart [m]"""
    queue_tolerance: float = math.radians(30.0)
    """the next person in a queue is within this of one's facing [rad]"""
    queue_width: float = 0.8
    queue_head_extension: float = 1.5
    """the zone continues this far in front of the head of the queue [m]"""
    raised_z: float = 1.5
    """a registered point higher than this above the floor means a raised person [m]"""
    raised_berth: float = 1.5
    """half-size of the fall zone around a raised person [m]"""
    weight_fall: float = 1.5
    weight_pair: float = 1.0
    weight_group: float = 1.0
    weight_queue: float = 1.0


@dataclass(frozen=True)
class InferredZone:
    kind: str
    """conversation, line-of-sight, group, queue, queue-head, fall-zone"""
    polygon: FloatArray
    """(K, 2) counter-clockwise vertices, map frame [m]"""
    people: tuple[int, ...]
    """ids of the people it comes from"""
    weight: float
    """how much entering it matters, relative to the other zones"""
    label: str
    """how an explanation names it, e.g. 'the conversation between persons 3 and 4'"""
    velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    """(2,) the zone moves with this velocity [m/s]"""

    @functools.cached_property
    def centre(self) -> FloatArray:
        """(2,) mean of the polygon's vertices [m] (computed once)"""
        return self.polygon.mean(axis=0)


def _names(ids: Sequence[int]) -> str:
    if len(ids) == 1:
        return f"person {ids[0]}"
    return "persons " + ", ".join(str(i) for i in ids[:-1]) + f" and {ids[-1]}"


def _between(p: FloatArray, q: FloatArray, width: float) -> FloatArray:
    """(4, 2) rectangle spanning p -> q with the given width [m]."""
    d = q - p
    mid = (p + q) / 2.0
    return rectangle_polygon(mid[0], mid[1], float(np.hypot(*d)), width, math.atan2(d[1], d[0]))


def _facings(people: Sequence[HumanState], max_std: float) -> FloatArray:
    """(N,) facing [rad], NaN where unknown or too uncertain."""
    out = np.full(len(people), np.nan)
    for i, p in enumerate(people):
        if p.facing is not None and (p.facing_std is None or p.facing_std <= max_std):
            out[i] = p.facing
    return out


def _tolerance(base: float, people: Sequence[HumanState], i: int) -> float:
    std = people[i].facing_std or 0.0
    return min(base + std, math.radians(60.0))


def infer_zones(
    people: Sequence[HumanState], options: SituationOptions | None = None
) -> tuple[InferredZone, ...]:
    """The social situations among ``people`` as weighted polygons."""
    o = options or SituationOptions()
    n = len(people)
    if n == 0:
        return ()
    pos = np.array([p.position for p in people], dtype=np.float64).reshape(n, 2)
    vel = np.array([p.velocity for p in people], dtype=np.float64).reshape(n, 2)
    ids = [p.id for p in people]
    speed = np.linalg.norm(vel, axis=1)
    standing = speed < o.static_speed
    facing = _facings(people, o.facing_max_std)
    diff = pos[None, :, :] - pos[:, None, :]  # diff[i, j] = p_j - p_i
    dist = np.linalg.norm(diff, axis=-1)
    bearing = np.arctan2(diff[..., 1], diff[..., 0])  # from i toward j
    zones: list[InferredZone] = []

    for i in range(n):
        if people[i].z > o.raised_z:
            square = rectangle_polygon(pos[i, 0], pos[i, 1], 2 * o.raised_berth, 2 * o.raised_berth)
            zones.append(
                InferredZone(
                    "fall-zone",
                    square,
                    (ids[i],),
                    o.weight_fall,
                    f"the fall zone around {_names([ids[i]])} up high",
                )
            )

    # Pairs: facing each other while standing; walking together.
    for i in range(n):
        for j in range(i + 1, n):
            d = dist[i, j]
            if standing[i] and standing[j] and o.face_min_distance <= d <= o.face_max_distance:
                a_i = (
                    abs(wrap_angle(facing[i] - bearing[i, j])) if not np.isnan(facing[i]) else None
                )
                a_j = (
                    abs(wrap_angle(facing[j] - bearing[j, i])) if not np.isnan(facing[j]) else None
                )
                tol_i, tol_j = (
                    _tolerance(o.face_tolerance, people, i),
                    _tolerance(o.face_tolerance, people, j),
                )
                both = a_i is not None and a_j is not None and a_i <= tol_i and a_j <= tol_j
                one = (a_i is not None and a_j is None and a_i <= tol_i / 2) or (
                    a_j is not None and a_i is None and a_j <= tol_j / 2
                )
                if both or one:
                    kind = (
                        "conversation" if both and d <= o.conversation_distance else "line-of-sight"
                    )
                    width = float(
                        np.clip(o.pair_width_ratio * d, o.pair_width_min, o.pair_width_max)
                    )
                    what = "conversation" if kind == "conversation" else "line of sight"
                    zones.append(
                        InferredZone(
                            kind,
                            _between(pos[i], pos[j], width),
                            (ids[i], ids[j]),
                            o.weight_pair * (1.0 if both else 0.7),
                            f"the {what} between {_names([ids[i], ids[j]])}",
                        )
                    )
            elif (
                not standing[i]
                and not standing[j]
                and d <= o.group_max_distance
                and np.linalg.norm(vel[i] - vel[j]) <= o.group_speed_difference
            ):
                zones.append(
                    InferredZone(
                        "group",
                        _between(pos[i], pos[j], o.group_depth),
                        (ids[i], ids[j]),
                        o.weight_group,
                        f"the gap between {_names([ids[i], ids[j]])} walking together",
                        velocity=(vel[i] + vel[j]) / 2.0,
                    )
                )

    zones.extend(_queues(people, pos, dist, bearing, standing, facing, o))
    return tuple(zones)


def _queues(
    people: Sequence[HumanState],
    pos: FloatArray,
    dist: FloatArray,
    bearing: FloatArray,
    standing: np.ndarray,
    facing: FloatArray,
    o: SituationOptions,
) -> list[InferredZone]:
    """Chains of standing people, each facing the next one ahead of them."""
    n = len(people)
    ahead = np.full(n, -1)
    for i in range(n):
        if not standing[i] or np.isnan(facing[i]):
            continue
        tol = _tolerance(o.queue_tolerance, people, i)
        best = -1
        for j in range(n):
            if j == i or not standing[j]:
                continue
            if not o.queue_spacing_min <= dist[i, j] <= o.queue_spacing_max:
                continue
            if abs(wrap_angle(bearing[i, j] - facing[i])) > tol:
                continue
            if not np.isnan(facing[j]) and abs(wrap_angle(facing[j] - facing[i])) > tol:
                continue  # the next one in a queue faces the same way
            if best < 0 or dist[i, j] < dist[i, best]:
                best = j
        ahead[i] = best
    # A queue is a chain: when two people have the same one ahead, the nearer one wins.
    for j in range(n):
        behind = np.flatnonzero(ahead == j)
        if len(behind) > 1:
            keep = behind[np.argmin(dist[behind, j])]
            ahead[behind[behind != keep]] = -1
    has_behind = np.zeros(n, dtype=bool)
    has_behind[ahead[ahead >= 0]] = True
    zones: list[InferredZone] = []
    for tail in range(n):
        if has_behind[tail] or ahead[tail] < 0:
            continue
        chain = [tail]
        while ahead[chain[-1]] >= 0 and ahead[chain[-1]] not in chain:
            chain.append(int(ahead[chain[-1]]))
        if len(chain) < o.queue_min_people:
            continue
        ids = tuple(people[k].id for k in chain)
        label = f"the queue of {_names(sorted(ids))}"
        for a, b in itertools.pairwise(chain):
            zones.append(
                InferredZone(
                    "queue", _between(pos[a], pos[b], o.queue_width), ids, o.weight_queue, label
                )
            )
        head = chain[-1]
        direction = facing[head] if not np.isnan(facing[head]) else bearing[chain[-2], head]
        front = pos[head] + o.queue_head_extension * np.array(
            [math.cos(direction), math.sin(direction)]
        )
        zones.append(
            InferredZone(
                "queue-head", _between(pos[head], front, o.queue_width), ids, o.weight_queue, label
            )
        )
    return zones
