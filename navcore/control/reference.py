"""A bridge to the reference RVO2 library (the ``pyrvo`` package), for agreement checks.

``Scene`` is a set of ORCA agents and static obstacles; ``rvo2_step`` runs one RVO2 step
on it and returns every agent's new velocity and ORCA lines; ``our_solutions`` computes the
same with ``orca.orca_velocity`` (share 1/2); ``compare_scene`` sets them side by side. RVO2 works in float32, so the scene is rounded to
float32 first, and RVO2's obstacle kd-tree may split edges into collinear pieces: the
obstacles we use are read back from the simulator after ``process_obstacles`` so both
sides see the same edges. Only benchmarks, scripts and tests import this module.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from navcore.control.linear_program import Line, violation
from navcore.control.obstacles import ObstacleSet
from navcore.control.orca import OrcaSolution, orca_velocity
from navcore.errors import MissingDependency
from navcore.types import FloatArray


def import_pyrvo() -> Any:
    try:
        import pyrvo
    except ImportError as exc:
        raise MissingDependency(f"the reference RVO2 needs the 'pyrvo' package ({exc})") from exc
    return pyrvo


def _f32(a: Any) -> FloatArray:
    return np.asarray(a, dtype=np.float32).astype(np.float64)


@dataclass(frozen=True)
class Scene:
    """ORCA agents (all with the same horizons) and obstacle polygons / segments."""

    position: FloatArray
    """(N, 2) [m]"""
    velocity: FloatArray
    """(N, 2) current velocities [m/s]"""
    preferred: FloatArray
    """(N, 2) preferred velocities [m/s]"""
    radius: FloatArray
    """(N,) [m]"""
    max_speed: FloatArray
    """(N,) [m/s]"""
    obstacles: tuple[FloatArray, ...] = field(default_factory=tuple)
    """(P, 2) polygons, counter-clockwise; P = 2 is a segment"""
    time_horizon: float = 2.5
    time_horizon_obst: float = 1.0
    time_step: float = 0.1

    def rounded(self) -> Scene:
        """The same scene at float32 precision (what RVO2 computes with)."""
        return Scene(
            _f32(self.position),
            _f32(self.velocity),
            _f32(self.preferred),
            _f32(self.radius),
            _f32(self.max_speed),
            tuple(_f32(o) for o in self.obstacles),
            float(np.float32(self.time_horizon)),
            float(np.float32(self.time_horizon_obst)),
            float(np.float32(self.time_step)),
        )


def build_simulator(scene: Scene) -> tuple[Any, ObstacleSet]:
    """An ``RVOSimulator`` holding the scene, and its processed obstacles as ours."""
    pyrvo = import_pyrvo()
    n = len(scene.position)
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(scene.time_step)
    for i in range(n):
        sim.add_agent(
            tuple(scene.position[i]),
            1e4,  # neighbour distance: everyone is a neighbour
            max(n, 1),
            scene.time_horizon,
            scene.time_horizon_obst,
            float(scene.radius[i]),
            float(scene.max_speed[i]),
            tuple(scene.velocity[i]),
        )
        sim.set_agent_pref_velocity(i, tuple(scene.preferred[i]))
    for poly in scene.obstacles:
        sim.add_obstacle([tuple(v) for v in poly])
    sim.process_obstacles()
    return sim, _read_obstacles(sim, scene.obstacles)


def _read_obstacles(sim: Any, originals: Sequence[FloatArray]) -> ObstacleSet:
    """The simulator's obstacle vertices after kd-tree splitting. Original vertices keep
    their own direction and convexity; split vertices are convex and share the direction
    of the original edge they lie on (as ``KdTree::buildObstacleTreeRecursive`` sets)."""
    base = ObstacleSet.from_polygons(list(originals))
    v0 = len(base)
    count = int(sim.get_num_obstacle_vertices())
    points = np.array([sim.get_obstacle_vertex(i).to_tuple() for i in range(count)])
    nxt = np.array([sim.get_next_obstacle_vertex(i) for i in range(count)], dtype=np.int64)
    prv = np.array([sim.get_prev_obstacle_vertex(i) for i in range(count)], dtype=np.int64)
    direction = np.zeros((count, 2))
    convex = np.ones(count, dtype=bool)
    direction[:v0], convex[:v0] = base.direction, base.convex
    for i in range(v0, count):
        j = int(prv[i])
        while j >= v0:
            j = int(prv[j])
        direction[i] = base.direction[j]
    return ObstacleSet(points.reshape(-1, 2), nxt, prv, direction, convex)


def rvo2_step(scene: Scene) -> tuple[FloatArray, list[list[Line]]]:
    """RVO2's new velocities (N, 2) [m/s] after one step, and each agent's ORCA lines."""
    sim, _ = build_simulator(scene)
    sim.do_step()
    n = len(scene.position)
    velocities = np.array([sim.get_agent_velocity(i).to_tuple() for i in range(n)])
    lines = []
    for i in range(n):
        rows = []
        for k in range(int(sim.get_agent_num_orca_lines(i))):
            (dx, dy), (px, py) = sim.get_agent_orca_line(i, k)
            rows.append((float(px), float(py), float(dx), float(dy)))
        lines.append(rows)
    return velocities.reshape(n, 2), lines


def our_solutions(scene: Scene, obstacles: ObstacleSet | None = None) -> list[OrcaSolution]:
    """``orca_velocity`` for every agent with the plain 1/2 rule, neighbours nearest first
    (RVO2's order)."""
    n = len(scene.position)
    out = []
    for i in range(n):
        others = np.array([j for j in range(n) if j != i], dtype=np.int64)
        d = np.sum((scene.position[others] - scene.position[i]) ** 2, axis=1)
        others = others[np.argsort(d, kind="stable")]
        out.append(
            orca_velocity(
                scene.position[i],
                scene.velocity[i],
                float(scene.radius[i]),
                scene.preferred[i],
                float(scene.max_speed[i]),
                others_position=scene.position[others],
                others_velocity=scene.velocity[others],
                others_radius=scene.radius[others],
                share=0.5,
                obstacles=obstacles,
                time_horizon=scene.time_horizon,
                time_horizon_obst=scene.time_horizon_obst,
                time_step=scene.time_step,
            )
        )
    return out


@dataclass(frozen=True)
class AgentComparison:
    """One agent's new velocity, ours against RVO2's."""

    error: float
    """|ours - RVO2| [m/s]"""
    line_error: float
    """largest difference of any ORCA line coordinate (inf if the counts differ)"""
    feasible: bool
    """whether our LP found a velocity satisfying every line"""
    our_violation: float
    """largest violation of a neighbour line by our velocity [m/s] (<= 0: none)"""
    rvo2_violation: float
    """the same for RVO2's velocity, measured on the same lines"""
    rvo2_speed_excess: float
    """|RVO2's velocity| - max speed [m/s] (> 0: RVO2 left its own speed disc)"""
    our_speed_excess: float
    """|our velocity| - max speed [m/s]"""

    @property
    def roundoff_case(self) -> bool:
        """An infeasible LP where ours stays in the speed disc and is at least as good as
        RVO2's answer once RVO2's own excursion beyond its speed disc is allowed for (a
        point that far outside can lower a unit-normal violation by at most that much).
        The 3-D fallback is ill-conditioned there, and RVO2 computes in float32."""
        slack = max(self.rvo2_speed_excess, 0.0) + 1e-6
        inside = self.our_speed_excess <= 1e-9
        return not self.feasible and inside and self.our_violation <= self.rvo2_violation + slack


def compare_scene(scene: Scene) -> list[AgentComparison]:
    """Every agent of ``scene``, ours against RVO2's, on the same (processed) obstacles."""
    _, obstacles = build_simulator(scene)
    ours = our_solutions(scene, obstacles)
    ref, ref_lines = rvo2_step(scene)
    out = []
    for i, sol in enumerate(ours):
        if len(ref_lines[i]) == len(sol.lines):
            diff = np.abs(np.array(sol.lines) - np.array(ref_lines[i]))
            line_error = float(diff.max()) if diff.size else 0.0
        else:
            line_error = math.inf
        soft = sol.lines[sol.num_obstacle_lines :]
        out.append(
            AgentComparison(
                error=float(np.linalg.norm(sol.velocity - ref[i])),
                line_error=line_error,
                feasible=sol.feasible,
                our_violation=max((violation(ln, *sol.velocity) for ln in soft), default=0.0),
                rvo2_violation=max((violation(ln, *ref[i]) for ln in soft), default=0.0),
                rvo2_speed_excess=float(np.linalg.norm(ref[i]) - scene.max_speed[i]),
                our_speed_excess=float(np.linalg.norm(sol.velocity) - scene.max_speed[i]),
            )
        )
    return out


def random_scene(rng: np.random.Generator) -> Scene:
    """A crowded random scene: 2-14 agents in a 6 m square (some overlapping, some fast),
    0-6 obstacle segments, sometimes a box and sometimes an L-shaped (non-convex) block."""
    n = int(rng.integers(2, 15))
    position = rng.uniform(-3.0, 3.0, (n, 2))
    max_speed = rng.uniform(0.5, 1.5, n)
    velocity = rng.normal(0.0, 0.6, (n, 2))
    preferred = rng.normal(0.0, 1.0, (n, 2))
    radius = rng.uniform(0.2, 0.6, n)
    obstacles: list[FloatArray] = []
    for _ in range(int(rng.integers(0, 7))):
        a = rng.uniform(-4.0, 4.0, 2)
        obstacles.append(np.stack([a, a + rng.normal(0.0, 1.5, 2)]))
    if rng.random() < 0.3:
        c, h = rng.uniform(-3.0, 3.0, 2), rng.uniform(0.2, 0.8, 2)
        box = c + np.array([[-h[0], -h[1]], [h[0], -h[1]], [h[0], h[1]], [-h[0], h[1]]])
        obstacles.append(box)  # counter-clockwise
    if rng.random() < 0.3:  # an L: one non-convex vertex
        ell = np.array([[0, 0], [2, 0], [2, 0.6], [0.6, 0.6], [0.6, 2], [0, 2]]) - 0.8
        yaw = float(rng.uniform(0.0, 2 * np.pi))
        rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        obstacles.append(ell @ rot.T * rng.uniform(0.5, 1.5) + rng.uniform(-3.0, 3.0, 2))
    return Scene(
        position,
        velocity,
        preferred,
        radius,
        max_speed,
        tuple(obstacles),
        time_horizon=float(rng.uniform(1.0, 5.0)),
        time_horizon_obst=float(rng.uniform(0.5, 2.0)),
    ).rounded()


def compare_random_scenes(num_scenes: int, seed: int = 0) -> list[list[AgentComparison]]:
    """``compare_scene`` on ``num_scenes`` scenes from ``random_scene`` (seeded)."""
    rng = np.random.default_rng(seed)
    return [compare_scene(random_scene(rng)) for _ in range(num_scenes)]
