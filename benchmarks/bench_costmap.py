"""Speed of the costmap stage (issue 3 targets).

    taskset -c 1 python -m benchmarks.bench_costmap

Cases: 30k LiDAR-like points to the obstacle grid (<= 3 ms); the fused costmap for 10
people x 20 samples x 6 steps on a 200 x 200 grid (<= 3 ms; no cloud, so this is the
prediction layer, the inflation of an empty grid and the fusion); the whole build with
both. Plain references measured in the same run: scipy.ndimage's exact distance transform
for the inflation and scipy.ndimage.gaussian_filter for the smoothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy import ndimage

from navcore.costmap import FusedCostmap, distance_to_obstacles, inflation_cost, obstacle_grid
from navcore.costmap.prediction_layer import prediction_layer
from navcore.types import Pose2D, Predictions


def median_ms(fn: Callable[[], object], repeat: int = 300, warmup: int = 20) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def lidar_like_cloud(n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 3) points in a LiDAR frame 0.5 m up: floor rings, walls, people, a ceiling."""
    k = n // 4
    r = rng.uniform(0.5, 12.0, k)
    a = rng.uniform(-np.pi, np.pi, k)
    floor = np.c_[r * np.cos(a), r * np.sin(a), np.full(k, -0.5) + rng.normal(0, 0.01, k)]
    wy = rng.choice([-4.0, 4.0], k)
    walls = np.c_[rng.uniform(-10, 10, k), wy, rng.uniform(-0.5, 2.0, k)]
    centres = rng.uniform(-8, 8, (10, 2))
    pid = rng.integers(0, 10, k)
    b = rng.uniform(-np.pi, np.pi, k)
    people = np.c_[centres[pid] + 0.2 * np.c_[np.cos(b), np.sin(b)], rng.uniform(-0.5, 1.2, k)]
    m = n - 3 * k
    ceiling = np.c_[rng.uniform(-10, 10, (m, 2)), np.full(m, 2.5)]
    return np.vstack([floor, walls, people, ceiling]).astype(np.float32)


def crowd_predictions(rng: np.random.Generator) -> Predictions:
    current = rng.uniform(-6, 6, (10, 2))
    vel = rng.normal(0, 0.8, (10, 1, 1, 2)) + rng.normal(0, 0.2, (10, 20, 1, 2))
    t = 0.4 * np.arange(1, 7)[None, None, :, None]
    samples = (current[:, None, None, :] + vel * t).astype(np.float32)
    return Predictions(ids=tuple(range(10)), samples=samples, dt=0.4, current=current)


def main() -> int:
    rng = np.random.default_rng(0)
    pts = lidar_like_cloud(30_000, rng)
    T = Pose2D(1.0, 0.5, 0.3).matrix4()
    T[2, 3] = 0.5
    robot = Pose2D(1.0, 0.5, 0.3)
    builder = FusedCostmap()
    spec = builder.grid_spec(robot)
    pred = crowd_predictions(rng)
    empty = np.zeros((0, 3), dtype=np.float32)
    occ = obstacle_grid(pts, T, spec)

    def reference_prediction_layer() -> np.ndarray:
        s = pred.samples.reshape(-1, 2)
        w = np.broadcast_to(np.linspace(0.8, 0.1, 6) / 20, pred.samples.shape[:3]).ravel()
        rc = np.floor((s - np.array(spec.origin)) / 0.1).astype(int)
        grid = np.zeros(spec.shape)
        np.add.at(grid, (rc[:, 1], rc[:, 0]), w)
        return ndimage.gaussian_filter(grid, 3.0, mode="constant")

    cases = [
        ("obstacle grid, 30k points, 200x200", lambda: obstacle_grid(pts, T, spec), 3.0, None),
        (
            "inflation (distance transform + cost), 200x200",
            lambda: inflation_cost(distance_to_obstacles(occ, 0.1)),
            None,
            lambda: inflation_cost(ndimage.distance_transform_edt(~occ) * 0.1),
        ),
        (
            "prediction layer, 10 people x 20 x 6 steps, 200x200",
            lambda: prediction_layer(pred, spec),
            None,
            reference_prediction_layer,
        ),
        (
            "fused costmap, 10 x 20 x 6, 200x200 (no cloud)",
            lambda: builder.build(empty, T, robot=robot, predictions=pred),
            3.0,
            None,
        ),
        (
            "fused costmap, 30k points + 10 x 20 x 6, 200x200",
            lambda: builder.build(pts, T, robot=robot, predictions=pred),
            6.0,
            None,
        ),
    ]
    print("costmap benchmarks (median of 300 runs; shared 2-core machine, timings are noisy)")
    for name, fn, target, reference in cases:
        ms = median_ms(fn)
        line = f"{name:54s} {ms:7.3f} ms"
        line += (
            f"   target <= {target:.0f} ms {'OK' if ms <= target else 'MISSED'}" if target else ""
        )
        if reference is not None:
            ref = median_ms(reference, repeat=50, warmup=3)
            line += f"   reference {ref:7.3f} ms ({ref / ms:5.1f}x)"
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
