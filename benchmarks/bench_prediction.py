"""Speed of the predictors (issue 3 target: the learned model for 10 people <= 15 ms).

    taskset -c 1 python -m benchmarks.bench_prediction

Ten people with 3 s tracks at 10 Hz and the robot, 20 samples over 2.4 s, through the
public ``predict`` (track resampling, features, network, frame changes included), with
one torch thread as the predictor sets by default. The constant-velocity baseline is
measured in the same run as the plain reference.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from navcore.prediction import PREDICTORS
from navcore.prediction.evaluation import people_at
from navcore.world.crowd import CrowdOptions, generate_episode


def median_ms(fn: Callable[[], object], repeat: int = 200, warmup: int = 20) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def main() -> int:
    ep = generate_episode(
        123, CrowdOptions(walkers=(10, 10), groups=(0, 0), waiters=(0, 0), robot_prob=1.0)
    )
    people, robot = people_at(ep, 150)
    assert len(people) == 10
    cv = PREDICTORS.build("constant_velocity")
    learned = PREDICTORS.build("learned")
    many = [
        p
        for e in range(3)
        for p in people_at(
            generate_episode(
                200 + e, CrowdOptions(walkers=(10, 10), groups=(0, 0), waiters=(0, 0))
            ),
            150,
        )[0]
    ]
    print("prediction benchmarks (median of 200 runs; shared 2-core machine, timings are noisy)")
    ref = median_ms(lambda: cv.predict(people, robot=robot))
    print(f"{'constant velocity, 10 people x 20 samples x 6 steps':56s} {ref:7.3f} ms")
    for name, crowd, target in (
        ("learned, 1 person x 20 x 6", people[:1], None),
        ("learned, 10 people x 20 x 6 (+ robot)", people, 15.0),
        ("learned, 30 people x 20 x 6 (+ robot)", many, None),
    ):
        ms = median_ms(lambda crowd=crowd: learned.predict(crowd, robot=robot))
        line = f"{name:56s} {ms:7.3f} ms"
        if target is not None:
            line += f"   target <= {target:.0f} ms {'OK' if ms <= target else 'MISSED'}"
            line += f"   ({ms / ref:.1f}x constant velocity)"
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
