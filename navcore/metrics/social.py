"""Social-navigation metrics of one episode (NT, PSV, TFP, SIT, Max SIR and the rest).

Definitions follow the design card (ARCHITECTURE.md, "Metrics") and the paper's table
(Fang et al., "From Obstacles to Etiquette"):

- The robot footprint is a ``footprint_length x footprint_width`` rectangle (Spot:
  1.1 m x 0.5 m) centred on the robot, long side along its heading; a person is a disc of
  radius ``person_radius`` (0.2 m).
- The *gap* between footprint and person is the distance from the person's centre to the
  rectangle (0 inside) minus the person's radius; it is negative when they overlap.
- The *episode window* is every sample with ``t <= time_limit``, up to and including the
  first sample at which the robot centre is within ``goal_tolerance`` of the goal; samples
  after that (a log that keeps recording at the goal) do not count.
- Durations are ``(number of window samples where the condition holds) * dt``.

NT is the ``t`` of the first sample within the goal tolerance (``success = True``), else
``time_limit`` (90 s) and ``success = False`` (also for a log that ends early). PSV counts
``gap < 0.25 m`` to any person; TFP counts a person centre within 3 m of the robot centre
and within +-15 deg of its heading (both bounds inclusive); SIT counts footprint-zone
overlap area > 0 (beyond 1e-12 m^2 of round-off); Max SIR is the largest overlap area /
zone area in percent. ``collisions`` counts contact *events*: rising edges of the per-sample
contact signal "gap <= 0 to any person, or the sample's ``collision`` flag" (one event per
contact however long it lasts, and a simultaneous flag and person contact count once).
``path_length`` sums the robot centre's displacement between consecutive window samples.
``min_gap`` is the smallest gap to any person over the window, capped at ``NO_PERSON_GAP``
(1000 m): with nobody ever present it is that finite cap, so the value is never None, NaN
or inf and the metrics always serialise to strict JSON.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from navcore.geometry import footprint_polygon, intersection_area, polygon_area
from navcore.metrics.episode import EpisodeHeader, EpisodeLog, EpisodeSample
from navcore.types import FloatArray, SocialZone

PSV_GAP = 0.25  # [m] personal-space violation: gap below this
TFP_RANGE = 3.0  # [m] frontal-presence range
TFP_HALF_ANGLE = math.radians(15.0)  # [rad] half-width of the frontal cone
NO_PERSON_GAP = 1000.0  # [m] min_gap cap, reported when no person is ever present
AREA_EPS = 1e-12  # [m^2] overlap areas at or below this are round-off, not overlap


@dataclass(frozen=True)
class EpisodeMetrics:
    """The metrics of one episode (or of a prefix of one, see ``RunningMetrics``)."""

    nt: float
    """navigation time [s]; ``time_limit`` when the goal was not reached"""
    psv: float
    """personal-space violation time [s]"""
    tfp: float
    """time with a person in the frontal cone [s]"""
    sit: float
    """social-zone intrusion time [s]"""
    max_sir: float
    """largest footprint-zone overlap / zone area [%]"""
    success: bool
    collisions: int
    """number of contact events"""
    path_length: float
    """[m]"""
    min_gap: float
    """smallest footprint-to-person gap [m]; ``NO_PERSON_GAP`` when nobody was present"""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def person_gaps(
    robot: FloatArray, people: FloatArray, *, length: float, width: float, radius: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Footprint-to-disc gaps and frontal-cone geometry, vectorised.

    robot: (..., 3) poses (x [m], y [m], theta [rad]); people: (..., N, 2) positions [m].
    Returns (..., N) arrays: gap [m], centre distance [m], |bearing| from the heading [rad].
    """
    r = np.asarray(robot, dtype=np.float64)[..., None, :]
    p = np.asarray(people, dtype=np.float64)
    dx, dy = p[..., 0] - r[..., 0], p[..., 1] - r[..., 1]
    c, s = np.cos(r[..., 2]), np.sin(r[..., 2])
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    ex = np.maximum(np.abs(lx) - length / 2.0, 0.0)
    ey = np.maximum(np.abs(ly) - width / 2.0, 0.0)
    gap = np.hypot(ex, ey) - radius
    return gap, np.hypot(dx, dy), np.abs(np.arctan2(ly, lx))


def zone_overlap(footprint: FloatArray, center: FloatArray, zones: tuple[SocialZone, ...]) -> float:
    """Largest overlap area / zone area over ``zones`` [fraction], -1 when there is none.

    footprint: (4, 2) rectangle corners [m]; center: (2,) its centre [m]. Zones whose
    bounding box is farther than the footprint's circumradius are skipped without clipping.
    """
    best = -1.0
    reach = float(np.max(np.linalg.norm(footprint - center, axis=1)))
    for z in zones:
        poly = np.asarray(z.polygon, dtype=np.float64)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        if np.any(center < lo - reach) or np.any(center > hi + reach):
            continue
        area = polygon_area(poly)
        if area <= AREA_EPS:
            continue
        inter = intersection_area(poly, footprint)  # zone may be non-convex; footprint is not
        if inter > AREA_EPS:
            best = max(best, inter / area)
    return best


@dataclass
class _Window:
    """Which samples belong to the episode, and how it ended."""

    count: int
    success: bool
    nt: float


def goal_reached(header: EpisodeHeader, sample: EpisodeSample) -> bool:
    """Whether the robot centre is within the goal tolerance at this sample."""
    gx, gy = header.goal
    return math.hypot(sample.robot[0] - gx, sample.robot[1] - gy) <= header.goal_tolerance


def within_time_limit(header: EpisodeHeader, sample: EpisodeSample) -> bool:
    """Whether the sample lies inside the trial's time limit (1 ns of slack for round-off)."""
    return sample.t <= header.time_limit + 1e-9


def _window(log: EpisodeLog) -> _Window:
    h = log.header
    for k, s in enumerate(log.samples):
        if not within_time_limit(h, s):
            return _Window(k, False, h.time_limit)
        if goal_reached(h, s):
            return _Window(k + 1, True, s.t)
    return _Window(len(log.samples), False, h.time_limit)


def _padded_people(samples: list[EpisodeSample]) -> tuple[FloatArray, np.ndarray]:
    """(S, Nmax, 2) positions (0 where padded) and the (S, Nmax) validity mask."""
    n = max((len(s.people) for s in samples), default=0)
    pos = np.zeros((len(samples), n, 2))
    mask = np.zeros((len(samples), n), dtype=bool)
    for k, s in enumerate(samples):
        m = len(s.people)
        if m:
            pos[k, :m] = np.asarray(s.people, dtype=np.float64).reshape(-1, 2)
            mask[k, :m] = True
    return pos, mask


def rising_edges(signal: np.ndarray) -> int:
    """Number of False -> True transitions, counting a True first element as one."""
    b = np.asarray(signal, dtype=bool)
    if b.size == 0:
        return 0
    return int(b[0]) + int(np.count_nonzero(b[1:] & ~b[:-1]))


def compute_metrics(log: EpisodeLog) -> EpisodeMetrics:
    """All metrics of an episode log (definitions in the module docstring)."""
    h = log.header
    win = _window(log)
    samples = log.samples[: win.count]
    if not samples:
        return EpisodeMetrics(h.time_limit, 0.0, 0.0, 0.0, 0.0, False, 0, 0.0, NO_PERSON_GAP)
    robot = np.array([s.robot for s in samples], dtype=np.float64)
    pos, mask = _padded_people(samples)
    gap, dist, bearing = person_gaps(
        robot, pos, length=h.footprint_length, width=h.footprint_width, radius=h.person_radius
    )
    gap = np.where(mask, gap, np.inf)
    frontal = mask & (dist <= TFP_RANGE) & (bearing <= TFP_HALF_ANGLE)
    sample_gap = gap.min(axis=1) if gap.shape[1] else np.full(len(samples), np.inf)
    contact = (sample_gap <= 0.0) | np.array([s.collision for s in samples], dtype=bool)

    sir = np.full(len(samples), -1.0)
    for k, s in enumerate(samples):
        if s.zones:
            fp = footprint_polygon(*s.robot, h.footprint_length, h.footprint_width)
            sir[k] = zone_overlap(fp, robot[k, :2], s.zones)

    # sequential (cumsum) rather than pairwise summation, so RunningMetrics matches exactly
    steps = np.hypot(*np.diff(robot[:, :2], axis=0).T) if len(robot) > 1 else np.zeros(1)
    return EpisodeMetrics(
        nt=float(win.nt),
        psv=int(np.count_nonzero(sample_gap < PSV_GAP)) * h.dt,
        tfp=int(np.count_nonzero(frontal.any(axis=1))) * h.dt,
        sit=int(np.count_nonzero(sir > 0.0)) * h.dt,
        max_sir=100.0 * max(float(sir.max()), 0.0),
        success=win.success,
        collisions=rising_edges(contact),
        path_length=float(np.cumsum(steps)[-1]),
        min_gap=float(min(float(sample_gap.min()), NO_PERSON_GAP)),
    )
