"""The static part of a scenario (walls, props, bounds, robot footprint) as plain data.

Both views draw it: the console fetches it as JSON (``GET /api/console/map``) and the
3D view turns it into boxes. Walls are segments with a height; props are boxes with a
centre, size (depth along the front, width, height) and yaw [rad]. All in the map frame [m].
"""

from __future__ import annotations

import math
from typing import Any

from navcore.world import load_scenario
from navcore.world.robot import RobotOptions
from navcore.world.scene import Scene

WALL_THICKNESS = 0.1
"""drawn thickness of a wall [m] (walls are segments in the scenario)"""


def scenario_map(
    scenario: Any,
    *,
    robot_length: float | None = None,
    robot_width: float | None = None,
    bounds: tuple[float, float, float, float] | None = None,
) -> dict[str, Any]:
    """The JSON-able map of a scenario (a ``Scenario`` or a listed scenario's name)."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    robot = RobotOptions()
    if bounds is None:
        bounds = Scene(sc).bounds
    start = sc.robot.start
    return {
        "scenario": sc.name,
        "description": sc.description,
        "bounds": [round(float(v), 3) for v in bounds],
        "walls": [
            {
                "a": [float(w.a[0]), float(w.a[1])],
                "b": [float(w.b[0]), float(w.b[1])],
                "height": float(w.height),
                "glass": bool(w.glass),
            }
            for w in sc.walls
        ],
        "props": [
            {
                "id": p.id,
                "kind": p.kind,
                "center": [float(p.center[0]), float(p.center[1])],
                "size": [float(v) for v in p.size],
                "yaw": float(p.yaw),
                "elevation": float(p.elevation),
                "color": list(p.color) if p.color is not None else None,
                "polygon": [[round(float(x), 3), round(float(y), 3)] for x, y in p.polygon()],
            }
            for p in sc.props
        ],
        "start": {"x": float(start.x), "y": float(start.y), "theta": float(start.theta)},
        "goal": [float(sc.robot.goal[0]), float(sc.robot.goal[1])],
        "robot": {
            "length": float(robot_length if robot_length is not None else robot.length),
            "width": float(robot_width if robot_width is not None else robot.width),
        },
    }


def backend_map(backend: Any) -> dict[str, Any] | None:
    """The map of the simulator a backend runs (None for a backend without one)."""
    sim = getattr(backend, "sim", None)
    if sim is None:
        return None
    robot = sim.config.robot
    return scenario_map(
        sim.scenario,
        robot_length=robot.length,
        robot_width=robot.width,
        bounds=tuple(float(v) for v in sim.bounds),
    )


def wall_box(
    wall: dict[str, Any],
) -> tuple[tuple[float, float, float], tuple[float, float, float], float]:
    """(centre (x, y, z), dimensions (length, thickness, height), yaw) of a wall's box."""
    (ax, ay), (bx, by) = wall["a"], wall["b"]
    length = math.hypot(bx - ax, by - ay)
    height = float(wall["height"])
    centre = ((ax + bx) / 2.0, (ay + by) / 2.0, height / 2.0)
    return (
        centre,
        (max(length, WALL_THICKNESS), WALL_THICKNESS, height),
        math.atan2(by - ay, bx - ax),
    )
