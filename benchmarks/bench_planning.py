"""Speed of the multi-path planner (issue 4 targets).

    taskset -c 1 python -m benchmarks.bench_planning

A whole candidate set (40 anchors, smoothing and clustering included) on a 20 m rolling
window centred on the robot, with obstacles and two people, the goal 12 m ahead (beyond the
window, so planned to its edge): 200 x 200 cells (0.1 m) <= 10 ms median, 400 x 400 cells
(0.05 m) <= 25 ms median, one core. The plain reference, measured in the same run, is the
same planner with ``search="astar"``: a textbook heapq A* from the start to each anchor and
from each anchor to the goal. Its raw path costs must equal the fast planner's (both are
optimal). Reported per case: wall-clock and CPU-time medians (the CPU time is the steadier
figure on a shared machine), the time of the two cost-to-go fields alone, and the ratio.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, before numpy loads its BLAS

import math  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from navcore.planning import MultiPathOptions, MultiPathPlanner  # noqa: E402
from navcore.planning.synthetic import Person, Scene  # noqa: E402
from navcore.types import Costmap, Pose2D  # noqa: E402

TARGETS = {0.1: 10.0, 0.05: 25.0}  # resolution [m] -> median target [ms]
START = Pose2D(0.0, 0.0, 0.0)
GOAL = np.array([12.0, 0.0])


def scene(resolution: float) -> Costmap:
    """A 20 m window round the robot: furniture, a wall stub and two people."""
    return Scene(
        x_range=(-10.0, 10.0),
        y_range=(-10.0, 10.0),
        resolution=resolution,
        discs=[(3.5, 1.2, 0.5), (6.5, -1.5, 0.6), (-3.0, 2.0, 1.0)],
        boxes=[(2.0, -3.5, 3.0, -2.0), (8.0, 2.5, 9.0, 6.0)],
        people=[Person(5.0, 0.3, heading=math.pi), Person(7.5, 1.5, heading=-math.pi / 2)],
    ).costmap()


def medians(fn: Callable[[], object], repeat: int, warmup: int = 3) -> tuple[float, float]:
    """(wall, cpu) median [ms] of ``repeat`` calls."""
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return 1e3 * float(np.median(wall)), 1e3 * float(np.median(cpu))


def pin_one_core() -> str:
    try:
        cores = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cores[-1]})
        return f"pinned to core {cores[-1]} of {len(cores)}"
    except (AttributeError, OSError):
        return "not pinned"


def main() -> None:
    print(f"bench_planning ({pin_one_core()}; timings on a shared machine are noisy)")
    header = (
        f"{'grid':>9} {'anchors':>7} {'cands':>5} {'wall ms':>8} {'cpu ms':>7} {'target':>6} "
        f"{'ok':>3} {'fields':>7} {'A* ms':>8} {'ratio':>6} {'max |dcost|':>11}"
    )
    print(header)
    for res, target in TARGETS.items():
        cm = scene(res)
        fast = MultiPathPlanner(MultiPathOptions(max_anchors=40))
        slow = MultiPathPlanner(MultiPathOptions(max_anchors=40, search="astar"))
        result = fast.plan_detailed(cm, START, GOAL)
        wall, cpu = medians(lambda cm=cm, p=fast: p.plan(cm, START, GOAL), repeat=41)
        s, g, anchors = result.start.cell, result.goal.cell, cm.world_to_cell(result.anchors)
        fields_wall, _ = medians(
            lambda cm=cm, p=fast, s=s, g=g, a=anchors: p.raw_paths(cm, s, g, a), repeat=41
        )
        reference = slow.plan_detailed(cm, START, GOAL)
        slow_wall, _ = medians(lambda cm=cm, p=slow: p.plan(cm, START, GOAL), repeat=2, warmup=0)
        if not np.array_equal(result.raw.anchor, reference.raw.anchor):
            raise SystemExit("fast and textbook planners kept different anchors")
        gap = float(np.max(np.abs(result.raw.costs - reference.raw.costs)))
        if gap > 1e-9 * float(result.raw.costs.max()):
            raise SystemExit(f"fast and textbook path costs differ by {gap} m")
        ok = "yes" if wall <= target else "NO"
        print(
            f"{cm.shape[0]:>4}x{cm.shape[1]:<4} {len(result.anchors):>7} "
            f"{len(result.candidates):>5} {wall:>8.2f} {cpu:>7.2f} {target:>6.0f} {ok:>3} "
            f"{fields_wall:>7.2f} {slow_wall:>8.0f} {slow_wall / wall:>5.0f}x {gap:>11.1e}"
        )
    print(
        "wall/cpu ms: median whole candidate set; fields: median of the raw-path search "
        "alone (graph, two Dijkstra fields, tracing); A* ms: the same set with textbook A* "
        "per anchor (2 runs); ratio = A* / fast; max |dcost|: largest difference of the raw "
        "path costs [m]"
    )


if __name__ == "__main__":
    main()
