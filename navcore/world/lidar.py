"""Simulated spinning 3D LiDAR (a VLP-16-like sensor) by ray casting.

The scene seen by the LiDAR is made of *vertical primitives*: wall segments, boxes (props)
and cylinders (people), each spanning a height range, plus the floor. Every beam of one
azimuth has the same horizontal direction, so it meets the same primitives at the same
horizontal distances; only its height at that distance differs. ``Lidar.ranges`` uses
this: for each primitive it finds the azimuths it covers (its angular extent seen from
the sensor), computes the 2D entry/exit distances there once, and then, per beam, clips
that interval with the distances at which the beam is inside the primitive's height
range. The nearest hit per (beam, azimuth) is a segmented minimum over the azimuth-sorted
(primitive, azimuth) pairs. ``reference_ranges`` is the plain version (every ray against
every primitive) used to check it and to time it against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from navcore.types import FloatArray

IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class LidarOptions:
    beams: int = 16
    fov_low: float = -15.0
    """lowest beam elevation [deg]"""
    fov_high: float = 15.0
    """highest beam elevation [deg]"""
    resolution: float = 0.2
    """horizontal angular step [deg]"""
    max_range: float = 30.0
    """[m]"""
    min_range: float = 0.3
    """returns nearer than this are dropped [m]"""
    range_noise: float = 0.01
    """standard deviation of the range error [m]"""
    height: float = 0.7
    """mount height above the floor [m]"""
    forward: float = 0.0
    """mount offset ahead of the robot centre [m]"""


@dataclass
class Columns:
    """Vertical primitives in some planar frame; heights are above the floor [m]."""

    segments: FloatArray = field(default_factory=lambda: np.zeros((0, 2, 2)))
    """(S, 2, 2) wall segments [m]"""
    segment_z: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    """(S, 2) bottom and top [m]"""
    box_center: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    box_half: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    """(B, 2) half sizes along the box's own axes [m]"""
    box_yaw: FloatArray = field(default_factory=lambda: np.zeros(0))
    box_z: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    cyl_center: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    cyl_radius: FloatArray = field(default_factory=lambda: np.zeros(0))
    cyl_z: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))

    def to_frame(self, x: float, y: float, theta: float) -> Columns:
        """The same primitives seen from a frame at (x, y, theta) in the current frame."""
        c, s = math.cos(theta), math.sin(theta)
        R = np.array([[c, s], [-s, c]])  # rotates current-frame vectors into the new frame
        o = np.array([x, y])
        return Columns(
            segments=(self.segments - o) @ R.T,
            segment_z=self.segment_z,
            box_center=(self.box_center - o) @ R.T,
            box_half=self.box_half,
            box_yaw=self.box_yaw - theta,
            box_z=self.box_z,
            cyl_center=(self.cyl_center - o) @ R.T,
            cyl_radius=self.cyl_radius,
            cyl_z=self.cyl_z,
        )

    @property
    def count(self) -> int:
        return len(self.segments) + len(self.box_center) + len(self.cyl_center)


def _box_slab(
    ox: FloatArray, oy: FloatArray, ux: FloatArray, uy: FloatArray, hx: FloatArray, hy: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Entry and exit distance of rays o + t u (box frame) through boxes [-hx, hx] x [-hy, hy]."""
    with np.errstate(divide="ignore", invalid="ignore"):
        tx1, tx2 = (-hx - ox) / ux, (hx - ox) / ux
        ty1, ty2 = (-hy - oy) / uy, (hy - oy) / uy
    t_in = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
    t_out = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
    return t_in, t_out


def _z_window(z: FloatArray, height: float, inv_tan: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(P, beams) horizontal-distance window in which each beam is within each primitive's
    height range [z0, z1]."""
    a = (z[:, 0, None] - height) * inv_tan[None, :]
    b = (z[:, 1, None] - height) * inv_tan[None, :]
    return np.minimum(a, b), np.maximum(a, b)


NOISE_TABLE_SIZE = 1 << 20
_noise_table: list[FloatArray] = []


def range_noise_table() -> FloatArray:
    """(NOISE_TABLE_SIZE,) float32 standard normal samples, drawn once per process from a
    fixed seed. A scan's range noise is a slice of it at a random offset: one integer drawn
    per scan instead of a normal sample per ray (drawing 28,800 normals costs more than the
    rest of turning ranges into points). Each ray's noise is still N(0, 1) times the noise
    level; two scans share noise only shifted by a random number of rays."""
    if not _noise_table:
        rng = np.random.default_rng(0x5EED)
        _noise_table.append(rng.standard_normal(NOISE_TABLE_SIZE, dtype=np.float32))
    return _noise_table[0]


_CORNERS = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]], dtype=np.float64)


class Lidar:
    """Ranges and points of one full revolution, in the LiDAR frame."""

    def __init__(self, options: LidarOptions | None = None) -> None:
        self.options = o = options or LidarOptions()
        self.n_az = round(360.0 / o.resolution)
        self.step = 2.0 * math.pi / self.n_az
        self.azimuth = np.arange(self.n_az) * self.step
        self.cos_a, self.sin_a = np.cos(self.azimuth), np.sin(self.azimuth)
        self.elevation = np.radians(np.linspace(o.fov_low, o.fov_high, o.beams))
        tan_e = np.tan(self.elevation)
        if np.any(np.abs(tan_e) < 1e-9):
            tan_e = np.where(np.abs(tan_e) < 1e-9, 1e-9, tan_e)  # a level beam: huge window
        self.inv_tan = 1.0 / tan_e
        self.cos_e, self.sin_e = np.cos(self.elevation), np.sin(self.elevation)
        self.floor_t = np.where(tan_e < 0, -o.height / tan_e, np.inf)
        # Per-ray unit direction (3, beams * n_az), for turning ranges into points, and the
        # factor from horizontal distance to range per ray.
        self._dir = np.stack(
            [
                (self.cos_e[:, None] * self.cos_a[None, :]).ravel(),
                (self.cos_e[:, None] * self.sin_a[None, :]).ravel(),
                np.repeat(self.sin_e, self.n_az),
            ]
        ).astype(np.float32)
        self._inv_cos = 1.0 / self.cos_e[:, None]

    @property
    def T_robot_lidar(self) -> FloatArray:
        T = np.eye(4)
        T[0, 3], T[2, 3] = self.options.forward, self.options.height
        return T

    # -- angular extents -------------------------------------------------------------------
    def _index_range(self, start: FloatArray, span: FloatArray) -> tuple[IntArray, IntArray]:
        i0 = np.ceil(start / self.step - 1e-9).astype(np.int64)
        i1 = np.floor((start + span) / self.step + 1e-9).astype(np.int64)
        return i0, np.maximum(i1 - i0 + 1, 0)

    def _pairs(self, i0: IntArray, counts: IntArray) -> tuple[IntArray, IntArray]:
        """Flat (primitive index, azimuth index) for every azimuth each primitive covers."""
        total = int(counts.sum())
        prim = np.repeat(np.arange(len(counts)), counts)
        first = np.cumsum(counts) - counts
        az = np.repeat(i0 - first, counts) + np.arange(total)
        return prim, az % self.n_az

    def ranges(self, cols: Columns) -> FloatArray:
        """(beams, n_az) horizontal distance to the first hit [m] (inf: none), primitives
        given in the LiDAR's planar frame (a view of an azimuth-major array)."""
        return self._ranges_by_azimuth(cols).T

    def _ranges_by_azimuth(self, cols: Columns) -> FloatArray:
        """(n_az, beams) horizontal distance to the first hit [m] (inf: none).

        Every array over (primitive, azimuth) pairs holds one row of the beams per pair:
        gathering the pairs' rows and reducing them per azimuth then runs over contiguous
        memory."""
        n_az = self.n_az
        n_s, n_b, n_c = len(cols.segments), len(cols.box_center), len(cols.cyl_center)
        if n_s + n_b + n_c == 0:
            return np.tile(self.floor_t, (n_az, 1))
        # The azimuths each primitive covers (its angular extent seen from the sensor; all
        # of them for a box or cylinder the sensor is under or over), all primitives at
        # once: walls, then boxes, then cylinders.
        starts, spans, above = [], [], []
        if n_s:
            a, b = cols.segments[:, 0], cols.segments[:, 1]
            pa, pb = np.arctan2(a[:, 1], a[:, 0]), np.arctan2(b[:, 1], b[:, 0])
            d = (pb - pa + math.pi) % (2 * math.pi) - math.pi
            starts.append(np.where(d >= 0, pa, pb))
            spans.append(np.abs(d))
            above.append(np.zeros(n_s, dtype=bool))
        if n_b:
            c, hxy, yaw = cols.box_center, cols.box_half, cols.box_yaw
            cy, sy = np.cos(yaw), np.sin(yaw)
            # The sensor origin in each box's frame, and whether it is inside its footprint.
            box_ox = -(cy * c[:, 0] + sy * c[:, 1])
            box_oy = -(-sy * c[:, 0] + cy * c[:, 1])
            above.append((np.abs(box_ox) <= hxy[:, 0]) & (np.abs(box_oy) <= hxy[:, 1]))
            lx, ly = _CORNERS[None, :, 0] * hxy[:, None, 0], _CORNERS[None, :, 1] * hxy[:, None, 1]
            wx = c[:, None, 0] + cy[:, None] * lx - sy[:, None] * ly
            wy = c[:, None, 1] + sy[:, None] * lx + cy[:, None] * ly
            pc = np.arctan2(c[:, 1], c[:, 0])
            rel = (np.arctan2(wy, wx) - pc[:, None] + math.pi) % (2 * math.pi) - math.pi
            r0 = rel.min(axis=1)
            starts.append(pc + r0)
            spans.append(rel.max(axis=1) - r0)
        if n_c:
            c, r = cols.cyl_center, cols.cyl_radius
            dist = np.hypot(c[:, 0], c[:, 1])
            half = np.arcsin(np.minimum(r / np.maximum(dist, 1e-9), 1.0))
            pc = np.arctan2(c[:, 1], c[:, 0])
            starts.append(pc - half)
            spans.append(2 * half)
            above.append(dist <= r)
        start, span = np.concatenate(starts) % (2 * math.pi), np.concatenate(spans)
        inside = np.concatenate(above)
        start[inside], span[inside] = 0.0, 2 * math.pi - self.step / 2  # n_az azimuths
        i0, cnt = self._index_range(start, span)
        prim, az = self._pairs(i0, cnt)
        if len(prim) == 0:
            return np.tile(self.floor_t, (n_az, 1))
        # Entry and exit distance per pair (the pairs come grouped by primitive).
        e_s, e_b = int(cnt[:n_s].sum()), int(cnt[: n_s + n_b].sum())
        t_in, t_out = np.empty(len(prim)), np.empty(len(prim))
        if e_s:  # walls: one crossing distance per azimuth
            p, k = prim[:e_s], az[:e_s]
            a, e = cols.segments[:, 0], cols.segments[:, 1] - cols.segments[:, 0]
            num = a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = num[p] / (self.cos_a[k] * e[p, 1] - self.sin_a[k] * e[p, 0])
            t = np.where(t > 0, t, np.inf)
            t_in[:e_s] = t
            t_out[:e_s] = t
        if e_b > e_s:
            p, k = prim[e_s:e_b] - n_s, az[e_s:e_b]
            ang = self.azimuth[k] - yaw[p]
            hx, hy = hxy[p, 0], hxy[p, 1]
            b_in, b_out = _box_slab(box_ox[p], box_oy[p], np.cos(ang), np.sin(ang), hx, hy)
            ok = (b_in <= b_out) & (b_out > 0)
            t_in[e_s:e_b] = np.where(ok, b_in, np.inf)
            t_out[e_s:e_b] = np.where(ok, b_out, -np.inf)
        if len(prim) > e_b:
            p, k = prim[e_b:] - n_s - n_b, az[e_b:]
            c, r = cols.cyl_center, cols.cyl_radius
            bproj = c[p, 0] * self.cos_a[k] + c[p, 1] * self.sin_a[k]
            disc = (r * r - (c[:, 0] * c[:, 0] + c[:, 1] * c[:, 1]))[p] + bproj * bproj
            sq = np.sqrt(np.maximum(disc, 0.0))
            ok = disc >= 0
            t_in[e_b:] = np.where(ok, bproj - sq, np.inf)
            t_out[e_b:] = np.where(ok, bproj + sq, -np.inf)
        # Per beam, the distance window in which it is inside each primitive's height range.
        z = np.concatenate([cols.segment_z[:n_s], cols.box_z[:n_b], cols.cyl_z[:n_c]])
        lo, hi = _z_window(z, self.options.height, self.inv_tan)  # (primitives, beams)
        t_hit = np.take(lo, prim, axis=0)  # (pairs, beams)
        np.maximum(t_hit, t_in[:, None], out=t_hit)
        upto = np.take(hi, prim, axis=0)
        np.minimum(upto, t_out[:, None], out=upto)
        t_hit = np.where((t_hit <= upto) & (t_hit >= 0), t_hit, np.inf)
        # Nearest hit per azimuth over the azimuth-sorted pairs: the first pair of each
        # azimuth, then, rank by rank, the second, third ... pair of the azimuths that have
        # that many (each rank touches every azimuth at most once).
        order = np.argsort(az, kind="stable")
        az_sorted = az[order]
        new = np.empty(len(az), dtype=bool)
        new[0] = True
        np.not_equal(az_sorted[1:], az_sorted[:-1], out=new[1:])
        first = np.flatnonzero(new)
        nearest = np.take(t_hit, order[first], axis=0)
        if len(first) < len(az):
            group = np.cumsum(new) - 1
            rank = np.arange(len(az)) - first[group]
            for r in range(1, int(rank.max()) + 1):
                at = np.flatnonzero(rank == r)
                g = group[at]
                nearest[g] = np.minimum(nearest[g], np.take(t_hit, order[at], axis=0))
        if len(first) == n_az:  # every azimuth meets something (inside a room)
            return np.minimum(nearest, self.floor_t, out=nearest)
        best = np.tile(self.floor_t, (n_az, 1))
        hit = az_sorted[first]
        best[hit] = np.minimum(best[hit], nearest)
        return best

    def points(self, t: FloatArray, rng: np.random.Generator | None = None) -> FloatArray:
        """(N, 3) float32 points in the LiDAR frame from (beams, n_az) horizontal distances,
        dropping misses and out-of-range returns and adding range noise (a slice of the
        noise table at an offset drawn from ``rng``, see ``range_noise_table``)."""
        o = self.options
        r = (t * self._inv_cos).astype(np.float32).ravel()
        keep = (r <= o.max_range) & (r >= o.min_range)
        if rng is not None and o.range_noise > 0:
            table = range_noise_table()
            off = int(rng.integers(0, len(table) - r.size + 1))
            r += np.float32(o.range_noise) * table[off : off + r.size]
        # Every ray's point, then each coordinate compressed to the kept rays: three 1-D
        # compressions are several times cheaper than selecting rows of an (N, 3) array.
        with np.errstate(invalid="ignore"):  # a miss (inf) along a zero direction component
            xyz = self._dir * r
        pts = np.empty((int(np.count_nonzero(keep)), 3), dtype=np.float32)
        for k in range(3):
            pts[:, k] = xyz[k][keep]
        return pts

    def scan(
        self, cols_map: Columns, x: float, y: float, theta: float, rng: np.random.Generator | None
    ) -> FloatArray:
        """(N, 3) float32 points in the LiDAR frame for a sensor at (x, y, theta) in the map
        (the LiDAR's own planar pose, not the robot's)."""
        return self.points(self.ranges(cols_map.to_frame(x, y, theta)), rng)


def reference_ranges(lidar: Lidar, cols: Columns) -> FloatArray:
    """The plain ray cast: every one of the beams x azimuths rays against every primitive,
    fully vectorised but without sharing work between the beams of one azimuth."""
    h = lidar.options.height
    ne, na = len(lidar.elevation), lidar.n_az
    ux = np.tile(lidar.cos_a, ne)
    uy = np.tile(lidar.sin_a, ne)
    tan_e = np.repeat(1.0 / lidar.inv_tan, na)
    best = np.repeat(lidar.floor_t, na)

    def height_ok(t: FloatArray, z: FloatArray) -> BoolArray:
        zt = h + t * tan_e[:, None]
        return (zt >= z[None, :, 0]) & (zt <= z[None, :, 1])

    if len(cols.segments):
        a, e = cols.segments[:, 0], cols.segments[:, 1] - cols.segments[:, 0]
        den = ux[:, None] * e[None, :, 1] - uy[:, None] * e[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[None, :, 0] * e[None, :, 1] - a[None, :, 1] * e[None, :, 0]) / den
            s = (a[None, :, 0] * uy[:, None] - a[None, :, 1] * ux[:, None]) / den
        ok = (t > 0) & (s >= 0) & (s <= 1) & height_ok(t, cols.segment_z)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    if len(cols.box_center):
        c, hxy, yaw = cols.box_center, cols.box_half, cols.box_yaw
        cy, sy = np.cos(yaw), np.sin(yaw)
        ox = -(cy * c[:, 0] + sy * c[:, 1])
        oy = -(-sy * c[:, 0] + cy * c[:, 1])
        bux = ux[:, None] * cy[None] + uy[:, None] * sy[None]
        buy = -ux[:, None] * sy[None] + uy[:, None] * cy[None]
        t_in, t_out = _box_slab(ox[None], oy[None], bux, buy, hxy[None, :, 0], hxy[None, :, 1])
        # First height-admissible distance inside [t_in, t_out]: enter at t_in, or where the
        # beam crosses the top / bottom face.
        lo_z = (cols.box_z[None, :, 0] - h) / tan_e[:, None]
        hi_z = (cols.box_z[None, :, 1] - h) / tan_e[:, None]
        lo, hi = np.minimum(lo_z, hi_z), np.maximum(lo_z, hi_z)
        t = np.maximum(t_in, lo)
        ok = (t <= np.minimum(t_out, hi)) & (t >= 0) & (t_in <= t_out)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    if len(cols.cyl_center):
        c, r = cols.cyl_center, cols.cyl_radius
        b = ux[:, None] * c[None, :, 0] + uy[:, None] * c[None, :, 1]
        disc = r[None] ** 2 - (np.sum(c * c, axis=1)[None] - b**2)
        sq = np.sqrt(np.maximum(disc, 0.0))
        t_in, t_out = b - sq, b + sq
        lo_z = (cols.cyl_z[None, :, 0] - h) / tan_e[:, None]
        hi_z = (cols.cyl_z[None, :, 1] - h) / tan_e[:, None]
        lo, hi = np.minimum(lo_z, hi_z), np.maximum(lo_z, hi_z)
        t = np.maximum(t_in, lo)
        ok = (disc >= 0) & (t <= np.minimum(t_out, hi)) & (t >= 0)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    return best.reshape(ne, na)
