"""Simulator speed: one LiDAR scan, one camera frame with depth, a whole 90 s episode.

Run: ``taskset -c 1 python -m benchmarks.bench_world``. Prints the median time of each case
against its target:

- one scan of the 16 x 1800-ray LiDAR in the queuing scene (its walls and props) with 10
  people (with the cast and the turning of ranges into noisy points apart), and the plain vectorised per-ray cast (``reference_ranges``, every ray against
  every primitive) on the same scene, with their ratio;
- one 640 x 480 frame with its depth image, in the same scene with 10 people, and in each
  shipped scenario as it starts;
- a 90 s episode at 10 Hz (LiDAR every tick, the camera at 2 Hz, people moving, the
  straight driver heading for a goal behind the far wall so the episode runs to the time
  limit), per scenario.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable

import numpy as np

from navcore.types import TruePerson
from navcore.world import Simulator, StraightDriver, scenario_names
from navcore.world.lidar import Columns, reference_ranges

SCAN_TARGET_MS = 5.0
FRAME_TARGET_MS = 5.0
EPISODE_TARGET_S = 5.0


def median_ms(fn: Callable[[], object], number: int, repeat: int = 7) -> tuple[float, float]:
    """Median over ``repeat`` runs of the mean wall and CPU time of ``number`` calls [ms]."""
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.thread_time()
        for _ in range(number):
            fn()
        wall.append((time.perf_counter() - t) / number * 1e3)
        cpu.append((time.thread_time() - c) / number * 1e3)
    return statistics.median(wall), statistics.median(cpu)


def fmt(t: tuple[float, float]) -> str:
    return f"{t[0]:7.2f} ms wall {t[1]:7.2f} ms cpu"


def ten_people(sim: Simulator, seed: int = 0) -> list[TruePerson]:
    """The scenario's people plus random standers up to 10, all in the hall."""
    rng = np.random.default_rng(seed)
    people = list(sim.people.truth())
    _, x1, y0, y1 = sim.bounds
    while len(people) < 10:
        xy = rng.uniform([1.5, y0 + 1.5], [x1 - 2.0, y1 - 1.5])
        people.append(
            TruePerson(id=100 + len(people), position=xy, velocity=np.zeros(2),
                       heading=float(rng.uniform(-math.pi, math.pi)), activity="standing")
        )  # fmt: skip
    return people


def scan_case() -> None:
    sim = Simulator("queuing", {"camera_rate": 0.0}, seed=0)
    people = ten_people(sim)
    cols = Columns(**{k: getattr(sim._static, k) for k in
                      ("segments", "segment_z", "box_center", "box_half", "box_yaw", "box_z")})  # fmt: skip
    cols.cyl_center = np.array([p.position for p in people])
    cols.cyl_radius = np.full(len(people), 0.2)
    cols.cyl_z = np.array([[p.elevation, p.elevation + p.height] for p in people])
    lidar, rng = sim.lidar, np.random.default_rng(0)
    x, y, th = sim.lidar_pose()
    local = cols.to_frame(x, y, th)
    fast = median_ms(lambda: lidar.scan(cols, x, y, th, rng), 50)
    ranges = median_ms(lambda: lidar.ranges(local), 50)
    t = lidar.ranges(local)
    points = median_ms(lambda: lidar.points(t, rng), 50)
    ref = median_ms(lambda: lidar.points(reference_ranges(lidar, local), rng), 5)
    agree = np.allclose(lidar.ranges(local), reference_ranges(lidar, local))
    print(f"lidar scan, 16 x 1800 rays, queuing + 10 people ({cols.count} primitives):")
    print(f"  shared-azimuth cast + points : {fmt(fast)}  (target {SCAN_TARGET_MS} ms)")
    print(f"    of which ranges            : {fmt(ranges)}")
    print(f"    of which points            : {fmt(points)}")
    print(f"  plain per-ray cast + points  : {fmt(ref)}  (same scan: {agree})")
    print(
        f"  ratio plain / shared         : {ref[0] / fast[0]:7.1f} x wall {ref[1] / fast[1]:5.1f} x cpu"
    )


def frame_case() -> None:
    sim = Simulator("queuing", seed=0)
    people = ten_people(sim)
    pose, r = sim.robot_pose, sim.renderer
    phases = [0.0] * len(people)
    t = median_ms(lambda: r.render(pose, people, phases), 20)
    print("camera frame 640 x 480 with depth:")
    print(f"  queuing + 10 people          : {fmt(t)}  (target {FRAME_TARGET_MS} ms)")
    for name in scenario_names():
        s = Simulator(name, seed=0)
        print(f"  {name:<28} : {fmt(median_ms(s.render_camera, 20))}")


def episode_case() -> None:
    print("90 s episode at 10 Hz, LiDAR every tick, camera at 2 Hz, straight driver:")
    for name in scenario_names():
        walls, cpus = [], []
        for _ in range(3):
            sim = Simulator(name, {"camera_rate": 2.0}, seed=0)
            driver = StraightDriver()
            t0, c0 = time.perf_counter(), time.thread_time()
            frame, _ = sim.reset(seed=0, options={"goal": (30.0, 0.0)})  # behind the far wall
            frames = 0
            truncated = False
            while not truncated:
                frame, _, _, truncated, _ = sim.step(driver(frame, sim))
                sim.episode_sample()
                frames += frame.image is not None
            walls.append(time.perf_counter() - t0)
            cpus.append(time.thread_time() - c0)
        print(
            f"  {name:<28} : {statistics.median(walls):7.2f} s wall {statistics.median(cpus):7.2f}"
            f" s cpu  (target {EPISODE_TARGET_S} s; {sim.steps} steps, {frames} frames)"
        )


def main() -> None:
    scan_case()
    frame_case()
    episode_case()


if __name__ == "__main__":
    main()
