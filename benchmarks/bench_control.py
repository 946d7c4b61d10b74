"""Control-stage speed: one ORCA robot velocity with 20 neighbours and 10 obstacle segments.

Run: ``taskset -c 1 python -m benchmarks.bench_control``. Prints the median time of each
case against its target, and the reference RVO2 (pyrvo, compiled C++) on the same scene:
its ``doStep`` computes every agent's velocity (robot + 20 neighbours, kd-trees included),
so its per-agent time is that divided by 21.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

from navcore.control import ObstacleSet, OrcaController, RobotState, orca_velocity
from navcore.control.costmap_segments import obstacle_segments_from_costmap
from navcore.control.reference import Scene, build_simulator
from navcore.errors import MissingDependency
from navcore.types import Costmap, HumanState, Pose2D

TARGET_MS = 1.0


def scene(seed: int = 0) -> dict[str, np.ndarray]:
    """Robot at the origin driving +x; 20 people 1.2-4.5 m away; 10 segments within reach
    of the obstacle horizon (1.4 m), so every one of them yields a constraint."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(1.2, 4.5, 20)
    a = rng.uniform(-np.pi, np.pi, 20)
    people = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    people_v = rng.normal(0.0, 0.6, (20, 2))
    b = np.linspace(-np.pi, np.pi, 10, endpoint=False) + rng.uniform(-0.2, 0.2, 10)
    d = rng.uniform(0.9, 1.3, 10)
    mid = np.stack([d * np.cos(b), d * np.sin(b)], axis=1)
    tangent = np.stack([-np.sin(b), np.cos(b)], axis=1) * 0.25
    segments = np.stack([mid - tangent, mid + tangent], axis=1)
    return dict(
        people=people,
        people_v=people_v,
        segments=segments,
        velocity=np.array([0.6, 0.05]),
        preferred=np.array([0.8, 0.0]),
    )


def median_ms(fn: Callable[[], object], number: int, repeat: int = 7) -> float:
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - t) / number * 1e3)
    return statistics.median(runs)


def rvo2_step_ms(sim: object, ref: Scene, number: int) -> float:
    """Median time of ``doStep`` alone, the agents put back on the scene before each."""
    times = []
    for _ in range(number):
        for i in range(len(ref.position)):
            sim.set_agent_position(i, tuple(ref.position[i]))  # type: ignore[attr-defined]
            sim.set_agent_velocity(i, tuple(ref.velocity[i]))  # type: ignore[attr-defined]
        t = time.perf_counter()
        sim.do_step()  # type: ignore[attr-defined]
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def main() -> None:
    s = scene()
    radius, person_r = 0.61, 0.25

    def ours() -> object:
        return orca_velocity(
            np.zeros(2),
            s["velocity"],
            radius,
            s["preferred"],
            0.8,
            others_position=s["people"],
            others_velocity=s["people_v"],
            others_radius=np.full(20, person_r),
            share=0.5,
            obstacles=ObstacleSet.from_segments(s["segments"]),
        )

    sol = ours()
    t_ours = median_ms(ours, 500)
    print(
        f"orca_velocity, 20 neighbours + 10 segments ({sol.num_obstacle_lines} obstacle lines, "
        f"{len(sol.lines)} lines, feasible={sol.feasible}): {t_ours:.3f} ms median "
        f"(target <= {TARGET_MS} ms, {t_ours / TARGET_MS:.2f} of it)"
    )

    ctrl = OrcaController()
    state = RobotState(Pose2D(0.0, 0.0, 0.0), s["velocity"], 0.0)
    humans = [HumanState(i, s["people"][i], s["people_v"][i], 0.0, True) for i in range(20)]
    path = np.array([[0.0, 0.0], [3.0, 0.0], [10.0, 2.0]])
    t_ctrl = median_ms(lambda: ctrl.compute(state, path, humans, s["segments"], stamp=0.0), 300)
    print(f"OrcaController.compute, same scene (max_neighbors 10): {t_ctrl:.3f} ms median")

    occ = np.zeros((400, 400), dtype=np.float32)
    occ[150:250, 230:233] = 1.0  # a wall
    occ[190:200, 180:190] = 1.0  # a box
    cm = Costmap(cost=occ.copy(), origin=(-10.0, -10.0), resolution=0.05, layers={"obstacles": occ})
    t_seg = median_ms(lambda: obstacle_segments_from_costmap(cm, np.zeros(2), 3.0), 300)
    n_seg = len(obstacle_segments_from_costmap(cm, np.zeros(2), 3.0))
    print(f"obstacle_segments_from_costmap, 3 m window at 5 cm ({n_seg} segments): {t_seg:.3f} ms")

    try:
        ref = Scene(
            position=np.vstack([np.zeros((1, 2)), s["people"]]),
            velocity=np.vstack([s["velocity"][None], s["people_v"]]),
            preferred=np.vstack([s["preferred"][None], s["people_v"]]),
            radius=np.array([radius] + [person_r] * 20),
            max_speed=np.full(21, 0.8),
            obstacles=tuple(s["segments"]),
        ).rounded()

        sim, _ = build_simulator(ref)
        t_step = rvo2_step_ms(sim, ref, 500)
        print(
            f"pyrvo (RVO2, C++) doStep on the same scene, all 21 agents: {t_step:.3f} ms median "
            f"= {t_step / 21 * 1e3:.1f} us per agent velocity; ours / RVO2 per agent = "
            f"{t_ours / (t_step / 21):.0f}x"
        )
    except MissingDependency as exc:
        print(f"pyrvo not available, no reference timing: {exc}")


if __name__ == "__main__":
    main()
