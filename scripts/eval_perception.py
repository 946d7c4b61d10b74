"""Accuracy of the "sensors" perception in the four paper scenarios (issue 6).

    python scripts/eval_perception.py [--seeds 3] [--time 30] [--scenarios a b ...]

For each scenario and seed the simulator runs with its default sensor noise while the
robot follows the straight driver (``navcore.world.drivers.StraightDriver`` when present,
else a plain go-to-goal law) or, with ``--driver weave``, a fixed swinging route; the
"sensors" estimator (sim detector, ByteTrack, LiDAR
registration) runs on every tick. At every tick its states are matched to the true people
(Hungarian on planar distance, gate ``--gate`` m). Reported, per scenario:

- position RMSE of matched people whose true distance to the robot is <= 8 m, in the map
  frame (odometry error included) and with each person placed relative to the odometry
  pose instead (perception error alone);
- velocity RMSE of matched walkers (true speed > 0.3 m/s) with a dynamic state;
- ID switches per episode (a true person's matched track id changes, CLEAR-MOT style);
- coverage: the share of true people within 8 m whom the camera really sees (in the
  image and not hidden, at the latest camera frame) that have a matched state; false tracks: unmatched states per tick;
- the mean registered height of people on the floor and of raised ones (on a ladder).

Prints a Markdown table (and writes it with ``--out``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from navcore.perception import PERCEPTION
from navcore.perception.camera import invert_transform
from navcore.perception.detect_sim import SimDetector, SimDetectorOptions
from navcore.types import GroundTruth, HumanState, Pose2D, VelocityCommand, wrap_angle

NEAR = 8.0  # [m]
WALKER_SPEED = 0.3  # [m/s]


@dataclass
class Stats:
    pos_sq: list[float] = field(default_factory=list)
    rel_sq: list[float] = field(default_factory=list)
    vel_sq: list[float] = field(default_factory=list)
    z_floor: list[float] = field(default_factory=list)
    z_raised: list[float] = field(default_factory=list)
    facing_err: list[float] = field(default_factory=list)
    switches: int = 0
    episodes: int = 0
    ticks: int = 0
    visible: int = 0
    covered: int = 0
    false_tracks: int = 0
    walker_pseudo_static: int = 0
    ms: list[float] = field(default_factory=list)

    def add(self, other: Stats) -> None:
        for name in ("pos_sq", "rel_sq", "vel_sq", "z_floor", "z_raised", "facing_err", "ms"):
            getattr(self, name).extend(getattr(other, name))
        for name in ("switches", "episodes", "ticks", "visible", "covered", "false_tracks"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.walker_pseudo_static += other.walker_pseudo_static


def straight_command(sim: object) -> VelocityCommand:
    """Go to the goal: turn toward it, drive at 0.6 m/s when roughly facing it."""
    pose = sim.robot_pose  # type: ignore[attr-defined]
    goal = np.asarray(sim.goal)  # type: ignore[attr-defined]
    dx, dy = goal[0] - pose.x, goal[1] - pose.y
    if math.hypot(dx, dy) < 0.4:
        return VelocityCommand.stop()
    err = wrap_angle(math.atan2(dy, dx) - pose.theta)
    return VelocityCommand(v=0.6 if abs(err) < 0.6 else 0.0, w=float(np.clip(1.5 * err, -1, 1)))


def weave_command(sim: object) -> VelocityCommand:
    """A fixed open-loop route: 0.6 m/s with the heading swinging +-0.6 rad/s (6 s period),
    to load the tracker with ego-rotation."""
    t = float(sim.time)  # type: ignore[attr-defined]
    return VelocityCommand(v=0.6, w=0.6 * math.sin(2 * math.pi * t / 6.0))


def make_driver(kind: str = "straight"):
    if kind == "weave":
        return lambda frame, sim: weave_command(sim)
    try:
        from navcore.world.drivers import StraightDriver
    except ImportError:
        return lambda frame, sim: straight_command(sim)
    return StraightDriver()


def visible_ids(frame) -> set[int]:
    """Ids of the people the camera really sees in a camera frame (in the image, not hidden
    by nearer people or props: the noise-free "sim" detector's test)."""
    det = SimDetector(SimDetectorOptions(miss_rate=0.0, false_positive_rate=0.0))
    cam = frame.camera
    T_cam_map = invert_transform(frame.truth.robot.matrix4() @ cam.T_robot_camera)
    return {p.id for p, _, _ in det.visible_boxes(frame.truth.people, cam, T_cam_map, frame.depth)}


def score_tick(
    states: tuple[HumanState, ...],
    truth: GroundTruth,
    odom: Pose2D,
    visible: set[int],
    last_id: dict[int, int],
    stats: Stats,
    gate: float,
) -> None:
    people = truth.people
    robot = truth.robot
    stats.ticks += 1
    matched: dict[int, HumanState] = {}
    if states and people:
        d = np.array([[np.hypot(*(s.position - p.position)) for p in people] for s in states])
        rows, cols = linear_sum_assignment(np.where(d <= gate, d, 1e6))
        for r, c in zip(rows, cols, strict=True):
            if d[r, c] <= gate:
                matched[people[c].id] = states[r]
    stats.false_tracks += len(states) - len(matched)
    for p in people:
        near = robot.distance_to(p.position) <= NEAR
        s = matched.get(p.id)
        if near and p.id in visible:
            stats.visible += 1
            stats.covered += s is not None
        if s is None:
            continue
        if p.id in last_id and last_id[p.id] != s.id:
            stats.switches += 1
        last_id[p.id] = s.id
        if not near:
            continue
        stats.pos_sq.append(float(np.sum((s.position - p.position) ** 2)))
        # The same person placed relative to the odometry pose: perception error alone.
        rel = odom.transform_points(robot.inverse_transform_points(p.position[None]))[0]
        stats.rel_sq.append(float(np.sum((s.position - rel) ** 2)))
        (stats.z_raised if p.elevation > 0.2 else stats.z_floor).append(s.z)
        if s.facing is not None:
            stats.facing_err.append(abs(wrap_angle(s.facing - p.heading)))
        if float(np.hypot(*p.velocity)) > WALKER_SPEED:
            if s.dynamic:
                stats.vel_sq.append(float(np.sum((s.velocity - p.velocity) ** 2)))
            else:
                stats.walker_pseudo_static += 1


def run_episode(
    name: str, seed: int, max_time: float, gate: float, driver_kind: str = "straight"
) -> Stats:
    from navcore.world import Simulator, load_scenario

    sim = Simulator(load_scenario(name), seed=seed)
    frame, info = sim.reset(seed=seed)
    estimator = PERCEPTION.build({"plugin": "sensors"}, seed=seed)
    driver = make_driver(driver_kind)
    stats = Stats(episodes=1)
    last_id: dict[int, int] = {}
    visible: set[int] = set()
    while True:
        t0 = time.perf_counter()
        states = estimator.update(frame)
        stats.ms.append(1e3 * (time.perf_counter() - t0))
        if frame.camera is not None and frame.image is not None:
            visible = visible_ids(frame)
        truth = frame.truth if frame.truth is not None else info["truth"]
        score_tick(states, truth, frame.odom, visible, last_id, stats, gate)
        frame, _, terminated, truncated, info = sim.step(driver(frame, sim))
        if terminated or truncated or info["time"] >= max_time:
            break
    return stats


def rmse(values: list[float]) -> float:
    return math.sqrt(float(np.mean(values))) if values else float("nan")


def table(rows: list[tuple[str, Stats]]) -> str:
    head = (
        "| scenario | episodes | ticks | position RMSE <= 8 m [m] | same, odometry error removed "
        "[m] | velocity RMSE walkers [m/s] "
        "| ID switches / episode | coverage <= 8 m, seen | false tracks / tick "
        "| mean z floor / raised [m] | facing error median [deg] | perception ms / tick |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for name, s in rows:
        cov = s.covered / s.visible if s.visible else float("nan")
        zf = f"{np.mean(s.z_floor):.2f}" if s.z_floor else "-"
        zr = f"{np.mean(s.z_raised):.2f}" if s.z_raised else "-"
        fe = math.degrees(float(np.median(s.facing_err))) if s.facing_err else float("nan")
        lines.append(
            f"| {name} | {s.episodes} | {s.ticks} | {rmse(s.pos_sq):.3f} (n={len(s.pos_sq)}) "
            f"| {rmse(s.rel_sq):.3f} "
            f"| {rmse(s.vel_sq):.3f} (n={len(s.vel_sq)}) | {s.switches / max(s.episodes, 1):.2f} "
            f"| {100 * cov:.0f} % | {s.false_tracks / max(s.ticks, 1):.2f} | {zf} / {zr} | {fe:.0f} "
            f"| {float(np.median(s.ms)):.1f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from navcore.world import list_scenarios

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenarios", nargs="*", default=None)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=30.0, help="episode length cap [s]")
    ap.add_argument("--gate", type=float, default=1.0, help="matching gate [m]")
    ap.add_argument("--driver", choices=("straight", "weave"), default="straight")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    names = args.scenarios or [n for n, _ in list_scenarios()]
    rows = []
    total = Stats()
    for name in names:
        s = Stats()
        for seed in range(args.seeds):
            s.add(run_episode(name, seed, args.time, args.gate, args.driver))
        rows.append((name, s))
        total.add(s)
        print(f"{name}: done", file=sys.stderr)
    rows.append(("all", total))
    text = table(rows)
    print(text)
    if args.out is not None:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
