"""ORCA half-planes and the new velocity of one agent (the robot).

Follows van den Berg, Guy, Lin and Manocha, "Reciprocal n-Body Collision Avoidance"
(ISRR 2011) and RVO2's ``Agent::computeNewVelocity``:

- for each neighbour within the time horizon ``tau`` the velocity obstacle is the
  truncated cone of relative velocities that collide within ``tau``; ``u`` is the smallest
  change of the relative velocity that leaves it (projection on the cut-off circle or on a
  leg), and the permitted half-plane is bounded by the line through ``v + share * u``
  perpendicular to ``u`` (``share = 1/2`` is plain ORCA; see ``responsibility.py``);
- agents that already overlap use a cut-off circle of one time step instead;
- static obstacles (``ObstacleSet`` edges) give lines with the whole ``u`` (the obstacle
  does not move), built in nearest-first order and skipped when earlier lines already
  cover them; they stay hard in the infeasible fallback.

The agent lines are computed for all neighbours at once with numpy; the obstacle lines
depend on the lines built before them, so they are built in a loop.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from navcore.control.linear_program import EPSILON, Line, solve_velocity
from navcore.control.obstacles import ObstacleSet
from navcore.types import FloatArray


@dataclass(frozen=True)
class OrcaSolution:
    """The new velocity and the half-planes it was chosen in."""

    velocity: FloatArray
    """(2,) new velocity [m/s]"""
    lines: tuple[Line, ...]
    """obstacle lines first, then one line per neighbour (in the given order)"""
    num_obstacle_lines: int
    feasible: bool
    """False when no velocity satisfied every line (the least-violating one was taken)"""


def agent_lines(
    position: FloatArray,
    velocity: FloatArray,
    radius: float,
    others_position: FloatArray,
    others_velocity: FloatArray,
    others_radius: FloatArray,
    share: FloatArray,
    *,
    time_horizon: float,
    time_step: float,
) -> tuple[FloatArray, FloatArray]:
    """ORCA lines against N moving discs, vectorised.

    position, velocity: (2,) this agent [m], [m/s]; others_*: (N, 2), (N, 2), (N,);
    share: (N,) this agent's part of ``u`` (1/2 in plain ORCA). Returns (N, 2) points
    [m/s] and (N, 2) unit directions; the permitted side is the left of each line.
    """
    rel_p = np.asarray(others_position, dtype=np.float64) - position
    rel_v = np.asarray(velocity, dtype=np.float64) - others_velocity
    dist_sq = np.einsum("ij,ij->i", rel_p, rel_p)
    comb = radius + np.asarray(others_radius, dtype=np.float64)
    comb_sq = comb * comb
    apart = dist_sq > comb_sq
    inv_t = np.where(apart, 1.0 / time_horizon, 1.0 / time_step)

    # Vector from the cut-off centre (rel_p / tau, or rel_p / dt when overlapping) to rel_v.
    w = rel_v - inv_t[:, None] * rel_p
    w_sq = np.einsum("ij,ij->i", w, w)
    dot = np.einsum("ij,ij->i", w, rel_p)
    on_circle = ~apart | ((dot < 0.0) & (dot * dot > comb_sq * w_sq))

    w_len = np.sqrt(w_sq)
    degenerate = w_len <= 1e-12  # coincident agents with rel_v == rel_p / dt
    safe_len = np.where(degenerate, 1.0, w_len)
    unit_w = np.where(degenerate[:, None], np.array([1.0, 0.0]), w / safe_len[:, None])
    circle_dir = np.stack([unit_w[:, 1], -unit_w[:, 0]], axis=1)
    circle_u = ((comb * inv_t) - np.where(degenerate, 0.0, w_len))[:, None] * unit_w

    leg = np.sqrt(np.maximum(dist_sq - comb_sq, 0.0))
    safe_d = np.where(apart, dist_sq, 1.0)[:, None]  # legs are only used when apart
    px, py = rel_p[:, 0], rel_p[:, 1]
    left_leg = np.stack([px * leg - py * comb, px * comb + py * leg], axis=1) / safe_d
    right_leg = -np.stack([px * leg + py * comb, -px * comb + py * leg], axis=1) / safe_d
    on_left = (px * w[:, 1] - py * w[:, 0]) > 0.0
    leg_dir = np.where(on_left[:, None], left_leg, right_leg)
    proj = np.einsum("ij,ij->i", rel_v, leg_dir)
    leg_u = proj[:, None] * leg_dir - rel_v

    direction = np.where(on_circle[:, None], circle_dir, leg_dir)
    u = np.where(on_circle[:, None], circle_u, leg_u)
    point = velocity + np.asarray(share, dtype=np.float64)[:, None] * u
    return point, direction


def _away_from(rx: float, ry: float, edge_dir: Sequence[float]) -> Line:
    """Line through v = 0 forbidding motion towards a vertex at (rx, ry) that the agent
    already touches; at the vertex itself (rx = ry = 0) the edge's own line is used."""
    n = math.hypot(rx, ry)
    if n <= 1e-12:
        return (0.0, 0.0, -float(edge_dir[0]), -float(edge_dir[1]))
    return (0.0, 0.0, -ry / n, rx / n)


def obstacle_lines(
    position: FloatArray,
    velocity: FloatArray,
    radius: float | FloatArray,
    obstacles: ObstacleSet,
    edges: npt.NDArray[np.int64] | Sequence[int],
    *,
    time_horizon: float,
) -> list[Line]:
    """ORCA lines against static obstacle edges (indices ``edges``, nearest first)."""
    lines: list[Line] = []
    inv_t = 1.0 / time_horizon
    ox, oy = float(position[0]), float(position[1])
    vx, vy = float(velocity[0]), float(velocity[1])
    # One radius for every edge (RVO2), or one per edge (indexed by its first vertex).
    per_edge: list[float] | None = None
    if np.ndim(radius):
        per_edge = np.asarray(radius, dtype=np.float64).tolist()
        r = 0.0
    else:
        r = float(radius)
    r_sq = r * r
    # plain lists: scalar access to numpy arrays would dominate this loop
    pts: list[list[float]] = obstacles.points.tolist()
    nxt: list[int] = obstacles.next.tolist()
    prv: list[int] = obstacles.prev.tolist()
    dirs: list[list[float]] = obstacles.direction.tolist()
    convex: list[bool] = obstacles.convex.tolist()

    def cut(px: float, py: float, dx: float, dy: float) -> Line:
        # line along (dx, dy) through the cut-off point offset by r / tau to its left
        return (px + r * inv_t * -dy, py + r * inv_t * dx, dx, dy)

    for e in edges:
        i1 = int(e)
        i2 = nxt[i1]
        if per_edge is not None:
            r = per_edge[i1]
            r_sq = r * r
        r1x, r1y = pts[i1][0] - ox, pts[i1][1] - oy
        r2x, r2y = pts[i2][0] - ox, pts[i2][1] - oy

        covered = False
        for qx, qy, dx, dy in lines:
            a = (inv_t * r1x - qx) * dy - (inv_t * r1y - qy) * dx - inv_t * r
            b = (inv_t * r2x - qx) * dy - (inv_t * r2y - qy) * dx - inv_t * r
            if a >= -EPSILON and b >= -EPSILON:
                covered = True
                break
        if covered:
            continue

        d1, d2 = r1x * r1x + r1y * r1y, r2x * r2x + r2y * r2y
        obx, oby = pts[i2][0] - pts[i1][0], pts[i2][1] - pts[i1][1]
        s = (-r1x * obx - r1y * oby) / (obx * obx + oby * oby)
        lx, ly = -r1x - s * obx, -r1y - s * oby
        d_line = lx * lx + ly * ly

        if s < 0.0 and d1 <= r_sq:  # already touching the left vertex
            if convex[i1]:
                lines.append(_away_from(r1x, r1y, dirs[i1]))
            continue
        if s > 1.0 and d2 <= r_sq:  # touching the right vertex
            if convex[i2] and r2x * dirs[i2][1] - r2y * dirs[i2][0] >= 0.0:
                lines.append(_away_from(r2x, r2y, dirs[i2]))
            continue
        if 0.0 <= s <= 1.0 and d_line <= r_sq:  # touching the edge itself
            lines.append((0.0, 0.0, -dirs[i1][0], -dirs[i1][1]))
            continue

        # Legs of the (truncated) velocity obstacle; seen obliquely, both from one vertex.
        if s < 0.0 and d_line <= r_sq:
            if not convex[i1]:
                continue
            i2 = i1
            leg = math.sqrt(d1 - r_sq)
            left = ((r1x * leg - r1y * r) / d1, (r1x * r + r1y * leg) / d1)
            right = ((r1x * leg + r1y * r) / d1, (-r1x * r + r1y * leg) / d1)
        elif s > 1.0 and d_line <= r_sq:
            if not convex[i2]:
                continue
            i1 = i2
            leg = math.sqrt(d2 - r_sq)
            left = ((r2x * leg - r2y * r) / d2, (r2x * r + r2y * leg) / d2)
            right = ((r2x * leg + r2y * r) / d2, (-r2x * r + r2y * leg) / d2)
        else:
            if convex[i1]:
                leg = math.sqrt(d1 - r_sq)
                left = ((r1x * leg - r1y * r) / d1, (r1x * r + r1y * leg) / d1)
            else:  # non-convex left vertex: the left leg extends the cut-off line
                left = (-dirs[i1][0], -dirs[i1][1])
            if convex[i2]:
                leg = math.sqrt(d2 - r_sq)
                right = ((r2x * leg + r2y * r) / d2, (-r2x * r + r2y * leg) / d2)
            else:
                right = (dirs[i1][0], dirs[i1][1])

        # A leg may not point into the neighbouring edge; then that edge's line replaces
        # it, and a velocity projected onto such a "foreign" leg adds no constraint.
        nb = prv[i1]
        left_foreign = right_foreign = False
        if convex[i1] and left[0] * -dirs[nb][1] - left[1] * -dirs[nb][0] >= 0.0:
            left = (-dirs[nb][0], -dirs[nb][1])
            left_foreign = True
        if convex[i2] and right[0] * dirs[i2][1] - right[1] * dirs[i2][0] <= 0.0:
            right = (dirs[i2][0], dirs[i2][1])
            right_foreign = True

        lcx, lcy = inv_t * (pts[i1][0] - ox), inv_t * (pts[i1][1] - oy)
        rcx, rcy = inv_t * (pts[i2][0] - ox), inv_t * (pts[i2][1] - oy)
        cvx, cvy = rcx - lcx, rcy - lcy
        same = i1 == i2
        t = 0.5 if same else ((vx - lcx) * cvx + (vy - lcy) * cvy) / (cvx * cvx + cvy * cvy)
        t_left = (vx - lcx) * left[0] + (vy - lcy) * left[1]
        t_right = (vx - rcx) * right[0] + (vy - rcy) * right[1]

        if (t < 0.0 and t_left < 0.0) or (same and t_left < 0.0 and t_right < 0.0):
            wx, wy = vx - lcx, vy - lcy
            n = math.hypot(wx, wy)
            wx, wy = wx / n, wy / n
            lines.append((lcx + r * inv_t * wx, lcy + r * inv_t * wy, wy, -wx))
            continue
        if t > 1.0 and t_right < 0.0:
            wx, wy = vx - rcx, vy - rcy
            n = math.hypot(wx, wy)
            wx, wy = wx / n, wy / n
            lines.append((rcx + r * inv_t * wx, rcy + r * inv_t * wy, wy, -wx))
            continue

        inf = math.inf
        d_cut = (
            inf
            if (t < 0.0 or t > 1.0 or same)
            else (vx - lcx - t * cvx) ** 2 + (vy - lcy - t * cvy) ** 2
        )
        d_left = (
            inf
            if t_left < 0.0
            else (vx - lcx - t_left * left[0]) ** 2 + (vy - lcy - t_left * left[1]) ** 2
        )
        d_right = (
            inf
            if t_right < 0.0
            else (vx - rcx - t_right * right[0]) ** 2 + (vy - rcy - t_right * right[1]) ** 2
        )
        if d_cut <= d_left and d_cut <= d_right:
            lines.append(cut(lcx, lcy, -dirs[i1][0], -dirs[i1][1]))
        elif d_left <= d_right:
            if not left_foreign:
                lines.append(cut(lcx, lcy, left[0], left[1]))
        elif not right_foreign:
            lines.append(cut(rcx, rcy, -right[0], -right[1]))
    return lines


def orca_velocity(
    position: FloatArray,
    velocity: FloatArray,
    radius: float,
    preferred: FloatArray,
    max_speed: float,
    *,
    others_position: FloatArray,
    others_velocity: FloatArray,
    others_radius: FloatArray,
    share: FloatArray | float = 0.5,
    obstacles: ObstacleSet | None = None,
    obstacle_edges: npt.NDArray[np.int64] | Sequence[int] | None = None,
    obstacle_radius: float | FloatArray | None = None,
    time_horizon: float = 2.5,
    time_horizon_obst: float = 1.0,
    time_step: float = 0.1,
) -> OrcaSolution:
    """New velocity of one agent among N neighbours (given in the order their lines are
    added, nearest first as RVO2 does) and static obstacles.

    ``obstacle_edges`` are the edges of ``obstacles`` to consider, nearest first; by
    default those within ``time_horizon_obst * max_speed + obstacle_radius`` (RVO2's
    range). ``obstacle_radius`` is the agent's radius against obstacles (default
    ``radius``; RVO2 has one radius for both), or (V,) radii, one per edge (indexed by
    the edge's first vertex), for a non-circular robot.
    """
    p = np.asarray(position, dtype=np.float64)
    v = np.asarray(velocity, dtype=np.float64)
    r_obst = radius if obstacle_radius is None else obstacle_radius
    lines: list[Line] = []
    if obstacles is not None and len(obstacles):
        reach = float(np.max(r_obst)) if np.ndim(r_obst) else float(r_obst)
        edges = (
            obstacles.neighbors(p, time_horizon_obst * max_speed + reach)
            if obstacle_edges is None
            else obstacle_edges
        )
        lines = obstacle_lines(p, v, r_obst, obstacles, edges, time_horizon=time_horizon_obst)
    num_obst = len(lines)
    n = len(others_position)
    if n:
        share_arr = np.broadcast_to(np.asarray(share, dtype=np.float64), (n,))
        pts, dirs = agent_lines(
            p,
            v,
            radius,
            np.asarray(others_position, dtype=np.float64).reshape(n, 2),
            np.asarray(others_velocity, dtype=np.float64).reshape(n, 2),
            np.broadcast_to(np.asarray(others_radius, dtype=np.float64), (n,)),
            share_arr,
            time_horizon=time_horizon,
            time_step=time_step,
        )
        lines.extend(map(tuple, np.concatenate([pts, dirs], axis=1).tolist()))
    pref = (float(preferred[0]), float(preferred[1]))
    vx, vy, feasible = solve_velocity(lines, num_obst, max_speed, pref)
    return OrcaSolution(np.array([vx, vy]), tuple(lines), num_obst, feasible)
