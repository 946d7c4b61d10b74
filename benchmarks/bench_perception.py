"""Speed of the perception stage (issue 6 target: one frame with 10 people and 30k LiDAR
points through registration and tracking <= 10 ms median).

    taskset -c 1 python -m benchmarks.bench_perception

The frame is a ray-cast room (``navcore.perception.synthetic``) with 10 people 2-10 m in
front of the robot, a 16-ring LiDAR giving exactly 30 000 points and a 640 x 480 camera;
the boxes are the "sim" detector's. Cases: depth registration of the 10 boxes; one
ByteTrack update; the whole camera frame of the "sensors" estimator except detection
(tracking + registration + human states: the target); a tick without a camera image; and,
for information, the "sim" and "hog" detectors. The plain reference for the clustering is
scipy.cluster.vq.kmeans2 (k = 3) on the same boxes, measured in the same run.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np
from scipy.cluster.vq import kmeans2

from navcore.perception import ByteTracker, DepthRegistrar, SensorsEstimator
from navcore.perception.boxes import shrink_boxes
from navcore.perception.camera import PinholeCamera, project_lidar
from navcore.perception.detect_hog import HogDetector
from navcore.perception.detect_sim import SimDetector, SimDetectorOptions
from navcore.perception.kmeans1d import kmeans_1d
from navcore.perception.synthetic import SyntheticScene, Wall, lidar_mount, person
from navcore.types import PersonDetection, Pose2D, SensorFrame

TARGET_MS = 10.0
N_POINTS = 30_000


CPU_MS: list[float] = []
"""the CPU-time (this thread) median of each ``median_ms`` call, in call order"""


def median_ms(fn: Callable[[], object], repeat: int = 200, warmup: int = 20) -> float:
    """Median wall time of one call [ms]; its median CPU time (``time.thread_time``, not
    inflated by other processes on the core) goes to ``CPU_MS``."""
    for _ in range(warmup):
        fn()
    times, cpu = [], []
    for _ in range(repeat):
        c0 = time.thread_time()
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
    CPU_MS.append(1e3 * float(np.median(cpu)))
    return 1e3 * float(np.median(times))


def make_frame() -> SensorFrame:
    rng = np.random.default_rng(0)
    people = []
    for i in range(10):
        r, a = 2.0 + 0.8 * i, np.radians(-35.0 + 7.5 * i)
        people.append(person(i, r * np.cos(a), r * np.sin(a), vx=0.5, vy=0.2 * (i % 3 - 1)))
    corners = [(-12, -12), (12, -12), (12, 12), (-12, 12)]
    walls = tuple(Wall(corners[i - 1], corners[i], 6.0) for i in range(4))
    cam = PinholeCamera.from_fov(640, 480, 90.0)
    frame = SyntheticScene(tuple(people), walls).frame(
        Pose2D(0.0, 0.0, 0.0), camera=cam, T_robot_lidar=lidar_mount(0.5), rng=rng
    )
    pts = frame.points
    if len(pts) < N_POINTS:  # the few rays that miss everything
        pts = np.concatenate([pts, pts[: N_POINTS - len(pts)]])
    return dataclasses.replace(frame, points=pts[:N_POINTS])


def _cpu() -> str:
    """The latest case's CPU-time median, for printing after its wall time."""
    return f" (cpu {CPU_MS[-1]:.3f} ms)"


class FixedDetections:
    """A detector that returns the same boxes every frame (detection is not timed)."""

    def __init__(self, dets: list[PersonDetection]) -> None:
        self.dets = dets

    def detect(self, frame: SensorFrame) -> list[PersonDetection]:
        return self.dets


def main() -> None:
    frame = make_frame()
    exact = SimDetectorOptions(miss_rate=0.0, false_positive_rate=0.0)
    dets = SimDetector(exact).detect(frame)
    boxes = np.array([d.box for d in dets])
    scores = np.array([d.score for d in dets])
    T_map_robot = frame.odom.matrix4()
    cam = frame.camera
    assert cam is not None
    print(f"frame: {len(frame.points)} points, {len(dets)} person boxes, {cam.width}x{cam.height}")

    reg = DepthRegistrar()
    t_reg = median_ms(
        lambda: reg.register(frame.points, frame.T_robot_lidar, cam, boxes, T_map_robot)
    )
    print(f"registration, 10 boxes:          {t_reg:7.3f} ms{_cpu()}")

    tracker = ByteTracker()
    t_trk = median_ms(lambda: tracker.update(boxes, scores))
    print(f"ByteTrack update, 10 boxes:      {t_trk:7.3f} ms{_cpu()}")

    est = SensorsEstimator(detector=FixedDetections(dets))
    stamp = [0.0]

    def camera_tick() -> None:
        stamp[0] += 0.2
        est.update(dataclasses.replace(frame, stamp=stamp[0]))

    t_frame = median_ms(camera_tick)
    verdict = "OK" if t_frame <= TARGET_MS else "MISSED"
    print(
        f"camera frame (track+register+states): {t_frame:7.3f} ms{_cpu()}  "
        f"target <= {TARGET_MS:.0f} ms  ({t_frame / TARGET_MS:.2f} of target, {verdict})"
    )
    no_image = dataclasses.replace(frame, image=None, depth=None, camera=None)

    between = dataclasses.replace(no_image, stamp=stamp[0] + 0.1)  # propagate 10 tracks

    def plain_tick() -> None:
        assert len(est.update(between)) == len(dets)

    print(f"tick without camera image:       {median_ms(plain_tick):7.3f} ms{_cpu()}")

    # Clustering alone: our 1-D k-means against scipy's kmeans2 on the same box depths.
    _, ok, p_cam = project_lidar(cam, frame.T_robot_lidar, frame.points)
    uv = project_lidar(cam, frame.T_robot_lidar, frame.points)[0]
    sb = shrink_boxes(boxes, 0.6, 0.9)
    depths = []
    for b in sb:
        m = ok & (uv[:, 0] >= b[0]) & (uv[:, 0] <= b[2]) & (uv[:, 1] >= b[1]) & (uv[:, 1] <= b[3])
        depths.append(p_cam[m, 2])
    t_ours = median_ms(lambda: [kmeans_1d(d, 3) for d in depths if len(d) >= 3])
    cpu_ours = _cpu()

    def scipy_ref() -> None:
        for d in depths:
            if len(d) >= 3:
                kmeans2(d.reshape(-1, 1), 3, minit="++", seed=0)

    t_ref = median_ms(scipy_ref, repeat=50, warmup=5)
    print(
        f"clustering 10 boxes: kmeans_1d {t_ours:.3f} ms{cpu_ours}, scipy kmeans2 {t_ref:.3f} ms "
        f"(reference / ours = {t_ref / t_ours:.1f}x); points per box {[len(d) for d in depths]}"
    )

    sim = SimDetector()
    t_sim = median_ms(lambda: sim.detect(frame), 50, 5)
    print(f"sim detector (with depth image): {t_sim:7.3f} ms{_cpu()}")
    hog = HogDetector()
    print(
        f"hog detector, 640x480:           {median_ms(lambda: hog.detect(frame), 5, 1):7.3f} ms{_cpu()}"
    )


if __name__ == "__main__":
    main()
