"""The linear programs of ORCA: the velocity closest to the preferred one in the ORCA region.

Follows van den Berg, Guy, Lin and Manocha, "Reciprocal n-Body Collision Avoidance"
(ISRR 2011), section 5, and the RVO2 library's ``linearProgram1/2/3``:

- a *line* ``(px, py, dx, dy)`` bounds the half-plane of permitted velocities
  ``{v : det(d, p - v) <= 0}``, i.e. the region to the LEFT of the directed line through
  ``p`` along the unit direction ``d``;
- ``solve_lp2`` is the randomised-incremental 2-D LP (here in the given order, as RVO2
  does): keep the optimum, and when a line is violated re-optimise on that line with the
  1-D LP ``solve_lp1`` subject to the earlier lines and the max-speed disc;
- ``solve_lp3`` is the fallback when the 2-D LP is infeasible: it keeps the first
  ``num_hard`` lines (static obstacles) hard and minimises the largest violation of the
  others, by the same incremental scheme on the bisectors of each violated line with the
  earlier ones (a 3-D LP in (v, distance) projected onto 2-D).

Scalar Python floats are used on purpose: the LPs touch a few dozen lines one at a time,
where numpy's per-call overhead would cost more than the arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Line = tuple[float, float, float, float]
"""(px, py, dx, dy): a point on the line [m/s] and its unit direction"""

EPSILON = 1e-5
"""parallel-line threshold on det(d1, d2), the value RVO2 uses"""


def violation(line: Line, vx: float, vy: float) -> float:
    """How far (v) lies on the forbidden (right) side of ``line`` [m/s]; <= 0 when permitted."""
    px, py, dx, dy = line
    return dx * (py - vy) - dy * (px - vx)


def solve_lp1(
    lines: Sequence[Line],
    line_no: int,
    radius: float,
    opt: tuple[float, float],
    direction_opt: bool,
) -> tuple[bool, float, float]:
    """Optimum on line ``line_no`` subject to lines ``[0, line_no)`` and ``|v| <= radius``.

    With ``direction_opt`` the objective is the extreme point along ``opt`` (a unit vector),
    otherwise the point closest to ``opt``. Returns (feasible, vx, vy).
    """
    px, py, dx, dy = lines[line_no]
    dot = px * dx + py * dy
    disc = dot * dot + radius * radius - (px * px + py * py)
    if disc < 0.0:
        return False, 0.0, 0.0  # the max-speed disc misses the line entirely
    sq = math.sqrt(disc)
    t_left, t_right = -dot - sq, -dot + sq
    for i in range(line_no):
        qx, qy, ex, ey = lines[i]
        denom = dx * ey - dy * ex
        numer = ex * (py - qy) - ey * (px - qx)
        if abs(denom) <= EPSILON:
            if numer < 0.0:
                return False, 0.0, 0.0  # (almost) parallel and line i excludes line_no
            continue
        t = numer / denom
        if denom >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return False, 0.0, 0.0
    if direction_opt:
        t = t_right if opt[0] * dx + opt[1] * dy > 0.0 else t_left
    else:
        t = dx * (opt[0] - px) + dy * (opt[1] - py)
        t = min(max(t, t_left), t_right)
    return True, px + t * dx, py + t * dy


def solve_lp2(
    lines: Sequence[Line],
    radius: float,
    opt: tuple[float, float],
    direction_opt: bool,
    start: tuple[float, float] | None = None,
) -> tuple[int, float, float]:
    """Incremental 2-D LP. Returns (index of the first line it fails on, or ``len(lines)``
    when feasible, vx, vy); on failure (vx, vy) is the optimum of the lines before it."""
    ox, oy = opt
    if direction_opt:
        rx, ry = ox * radius, oy * radius
    elif ox * ox + oy * oy > radius * radius:
        n = math.hypot(ox, oy)
        rx, ry = ox / n * radius, oy / n * radius
    else:
        rx, ry = ox, oy
    for i, (px, py, dx, dy) in enumerate(lines):
        if dx * (py - ry) - dy * (px - rx) > 0.0:
            ok, nx, ny = solve_lp1(lines, i, radius, opt, direction_opt)
            if not ok:
                return i, rx, ry
            rx, ry = nx, ny
    return len(lines), rx, ry


def solve_lp3(
    lines: Sequence[Line], num_hard: int, begin: int, radius: float, result: tuple[float, float]
) -> tuple[float, float]:
    """Minimise the largest violation of lines ``[num_hard, ...)`` keeping ``[0, num_hard)``
    hard, starting from line ``begin`` where the 2-D LP failed with ``result``."""
    rx, ry = result
    distance = 0.0
    for i in range(begin, len(lines)):
        pix, piy, dix, diy = lines[i]
        if dix * (piy - ry) - diy * (pix - rx) <= distance:
            continue
        proj: list[Line] = list(lines[:num_hard])
        for j in range(num_hard, i):
            pjx, pjy, djx, djy = lines[j]
            det_ij = dix * djy - diy * djx
            if abs(det_ij) <= EPSILON:
                if dix * djx + diy * djy > 0.0:
                    continue  # same direction: line j adds nothing beyond line i
                qx, qy = 0.5 * (pix + pjx), 0.5 * (piy + pjy)
            else:
                s = (djx * (piy - pjy) - djy * (pix - pjx)) / det_ij
                qx, qy = pix + s * dix, piy + s * diy
            bx, by = djx - dix, djy - diy
            n = math.hypot(bx, by)
            proj.append((qx, qy, bx / n, by / n))
        fail, nx, ny = solve_lp2(proj, radius, (-diy, dix), True)
        if fail >= len(proj):
            rx, ry = nx, ny
        # else: round-off only (the current result is feasible by construction); keep it
        distance = dix * (piy - ry) - diy * (pix - rx)
    return rx, ry


def solve_velocity(
    lines: Sequence[Line], num_hard: int, max_speed: float, preferred: tuple[float, float]
) -> tuple[float, float, bool]:
    """The ORCA velocity: closest to ``preferred`` within all lines and ``max_speed``, or the
    least-violating one (hard lines kept) when that is empty. Returns (vx, vy, feasible)."""
    fail, vx, vy = solve_lp2(lines, max_speed, preferred, False)
    if fail < len(lines):
        vx, vy = solve_lp3(lines, num_hard, fail, max_speed, (vx, vy))
        return vx, vy, False
    return vx, vy, True
