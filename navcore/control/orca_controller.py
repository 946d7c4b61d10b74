"""The "orca" controller: sub-goal on the followed path, ORCA among people with
velocity-guided responsibility, static obstacles as hard constraints, then (v, w).

One step: project the robot onto the path and take the sub-goal ``lookahead`` metres
further (``subgoal.py``); the preferred velocity points at it at full speed, slowing near
the path's end; ORCA (``orca.py``) turns it into the closest velocity that keeps clear of
the nearest people (their current velocities, the robot's share from
``responsibility.py``) and of the obstacle segments; the drive conversion (``drive.py``)
makes it a command the robot can execute; the progress monitor (``recovery.py``) replaces
the command by wait / rotate / back up when the robot has stopped making progress.

The robot is a disc for ORCA of ``radius`` = 0.61 m, just over the circumscribed radius
of the 0.5 m x 1.1 m Spot footprint (0.604 m), so a collision-free ORCA velocity keeps the
whole footprint, nose and corners included, clear of people's discs and of walls, also
while rotating in place. The price: ORCA refuses gaps narrower than about 1.2 m (with both
jambs within the radius, no forward velocity is permitted). ``obstacle_radius`` (default:
the same 0.61 m) may be set lower for narrow passages, relying on the planner's clearance;
below 0.55 m the nose can touch a wall the robot drives straight at.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from navcore.control.base import (
    ARRIVED,
    BLOCKED,
    CONTROLLERS,
    FOLLOWING,
    RECOVERING,
    ROTATING,
    ControlOutput,
    RobotState,
)
from navcore.control.drive import DriveLimits, limit_unicycle, to_holonomic, to_unicycle
from navcore.control.footprint import neighbour_extent
from navcore.control.obstacles import ObstacleSet
from navcore.control.orca import OrcaSolution, orca_velocity
from navcore.control.recovery import Recovery, RecoveryOptions
from navcore.control.responsibility import make_rule
from navcore.control.safety import FootprintGuard
from navcore.control.subgoal import lookahead_point, preferred_velocity
from navcore.control.vec import clamp, row_norm
from navcore.geometry import point_segment_distance
from navcore.types import FloatArray, HumanState, VelocityCommand, wrap_angle


@dataclass(frozen=True)
class OrcaOptions:
    # robot
    max_speed: float = 0.8  # [m/s]
    max_yaw_rate: float = 1.0  # [rad/s]
    max_accel: float = 1.0  # [m/s^2]
    max_yaw_accel: float = 2.0  # [rad/s^2]
    max_reverse: float = 0.3  # [m/s]
    holonomic: bool = False
    radius: float = 0.61  # [m] disc against people (circumscribes the footprint)
    footprint: bool = True  # against people use the footprint's extent toward each one
    half_length: float = 0.55  # [m] footprint, along the heading
    half_width: float = 0.25  # [m] footprint, across the heading
    footprint_margin: float = 0.35  # [rad] bearing margin of the extent (footprint.py)
    footprint_obstacles: bool = True  # also against obstacles (passes narrow gaps; the
    # footprint guard keeps turns in place from touching what is beside the robot)
    guard: bool = True  # roll each command out and weaken it if the footprint would touch
    obstacle_margin: float = 0.05  # [m] added to the footprint's extent toward obstacles
    obstacle_radius: float = 0.61  # [m] disc against static obstacles
    # ORCA
    time_horizon: float = 2.5  # [s] against people
    time_horizon_obst: float = 1.0  # [s] against static obstacles
    time_step: float = 0.1  # [s] control period (overlap cut-off, acceleration limits)
    person_radius: float = 0.2  # [m]
    safety_margin: float = 0.05  # [m] added to every person's radius
    neighbor_dist: float = 5.0  # [m] people farther than this are ignored
    max_neighbors: int = 10
    responsibility: str = "velocity_guided"  # or "half" (plain ORCA)
    max_share: float = 1.0  # robot's share when a person comes straight at it
    # path following
    lookahead: float = 1.5  # [m] sub-goal distance along the path
    goal_tolerance: float = 0.2  # [m] stop this close to the path's end
    slow_radius: float = 1.0  # [m] slow down linearly inside this distance to the end
    rotate_threshold: float = 1.0  # [rad] rotate in place above this heading error
    reverse_threshold: float = 0.6  # [rad] back up along an ORCA velocity this close to
    # straight behind instead of turning round (drive.py; 0 = never)
    heading_gain: float = 2.0  # [1/s] yaw rate per heading error
    # progress and recovery
    recovery: bool = True
    progress_window: float = 5.0  # [s]
    min_progress: float = 0.3  # [m]
    wait_time: float = 2.0  # [s]
    rotate_angle: float = math.pi / 2  # [rad]
    rotate_speed: float = 0.6  # [rad/s]
    backup_distance: float = 0.3  # [m]
    backup_speed: float = 0.15  # [m/s]
    max_recovery_cycles: int = 0  # 0 = never give up (FailedToMakeProgress otherwise)

    def __post_init__(self) -> None:
        positive = ("max_speed", "radius", "time_horizon", "time_horizon_obst", "time_step")
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ValueError(f"{name} must be > 0")
        if self.lookahead <= 0.0 or self.max_neighbors < 0:
            raise ValueError("lookahead must be > 0 and max_neighbors >= 0")
        make_rule(self.responsibility, max_share=self.max_share)  # validates both


@CONTROLLERS.register("orca", options=OrcaOptions)
class OrcaController:
    """Path following with ORCA collision avoidance (module docstring)."""

    def __init__(self, options: OrcaOptions | None = None) -> None:
        self.options = o = options or OrcaOptions()
        self.limits = DriveLimits(
            o.max_speed, o.max_reverse, o.max_yaw_rate, o.max_accel, o.max_yaw_accel
        )
        self.rule = make_rule(o.responsibility, max_share=o.max_share)
        # People's discs carry the safety margin here too: perceived positions are a few
        # centimetres off, and a footprint swung to within the bare margin of a perceived
        # disc can touch the person.
        self._guard = FootprintGuard(
            o.half_length,
            o.half_width,
            dt=o.time_step,
            person_radius=o.person_radius + o.safety_margin,
            max_speed=max(o.max_speed, o.max_reverse),
        )
        self.recovery = Recovery(
            RecoveryOptions(
                o.progress_window,
                o.min_progress,
                o.wait_time,
                o.rotate_angle,
                o.rotate_speed,
                o.backup_distance,
                o.backup_speed,
                o.max_recovery_cycles,
            )
        )

    def reset(self) -> None:
        self.recovery.reset()

    @property
    def obstacle_range(self) -> float:
        """[m] the farthest an obstacle segment can be from the robot's centre and still
        change a command: ORCA's obstacle neighbours (``time_horizon_obst * max_speed`` +
        the largest edge radius, at most ``obstacle_radius``), the footprint guard's reach
        and the back-up check's swept line. Segments beyond it may be left out."""
        o = self.options
        orca = o.time_horizon_obst * o.max_speed + o.obstacle_radius
        back_up = o.radius + o.backup_distance + o.obstacle_radius
        return max(orca, self._guard.reach(), back_up)

    def compute(
        self,
        state: RobotState,
        path: FloatArray,
        people: Sequence[HumanState],
        obstacles: FloatArray,
        *,
        stamp: float,
    ) -> ControlOutput:
        o = self.options
        pos = state.position
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        subgoal, _ = lookahead_point(path, pos, o.lookahead)
        goal = path[-1]
        pref = preferred_velocity(
            pos,
            subgoal,
            goal,
            max_speed=o.max_speed,
            slow_radius=o.slow_radius,
            goal_tolerance=o.goal_tolerance,
        )
        if float(np.linalg.norm(goal - pos)) <= o.goal_tolerance:
            self.recovery.reset()
            cmd = self._stop(state)
            return ControlOutput(cmd, subgoal, pref, np.zeros(2), ARRIVED)

        segs = np.asarray(obstacles, dtype=np.float64).reshape(-1, 2, 2)
        sol = self._avoid(state, pref, people, segs)
        face = math.atan2(subgoal[1] - pos[1], subgoal[0] - pos[0])
        cmd, rotating = self._drive(state, sol.velocity, face)
        status = ROTATING if rotating else FOLLOWING

        behaviour = None
        if o.recovery:
            hint = wrap_angle(face - state.pose.theta)
            behaviour = self.recovery.update(stamp, pos, turn_hint=hint)
        if behaviour is not None:
            cmd, blocked = self._recover(state, behaviour, people, segs)
            status = BLOCKED if blocked else RECOVERING
        if o.guard:
            pp = np.array([p.position for p in people], dtype=np.float64).reshape(-1, 2)
            cmd, _weakened = self._guard.check(state.pose, cmd, segs, pp, self._limiter(state))
        return ControlOutput(cmd, subgoal, pref, sol.velocity, status, behaviour, sol.feasible)

    # ------------------------------------------------------------------ steps
    def _avoid(
        self,
        state: RobotState,
        pref: FloatArray,
        people: Sequence[HumanState],
        segments: FloatArray,
    ) -> OrcaSolution:
        o = self.options
        pos, vel = state.position, np.asarray(state.velocity, dtype=np.float64)
        if people:
            pp = np.array([p.position for p in people], dtype=np.float64).reshape(-1, 2)
            pv = np.array([p.velocity for p in people], dtype=np.float64).reshape(-1, 2)
            d = row_norm(pp - pos)
            keep = np.flatnonzero(d < o.neighbor_dist)
            keep = keep[np.argsort(d[keep], kind="stable")][: o.max_neighbors]
            pp, pv = pp[keep], pv[keep]
        else:
            pp, pv = np.zeros((0, 2)), np.zeros((0, 2))
        share = self.rule(pp - pos, vel - pv) if len(pp) else np.zeros(0)
        obstacles = ObstacleSet.from_segments(segments) if len(segments) else None
        others_radius = np.full(len(pp), o.person_radius + o.safety_margin)
        own_radius = o.radius
        if o.footprint and len(pp):
            rel = state.pose.inverse_transform_points(pp)
            # Whether a person will be passed is judged on the robot's intent (the
            # preferred velocity), so a robot at rest in a gap can start through it.
            extent = neighbour_extent(
                rel,
                self._to_robot(state, pref[None, :] - pv),
                o.half_length,
                o.half_width,
                clearance=o.half_width + o.person_radius + o.safety_margin,
                margin=o.footprint_margin,
            )
            others_radius = others_radius + np.minimum(extent, o.radius)
            own_radius = 0.0
        obstacle_radius: float | FloatArray = o.obstacle_radius
        if o.footprint_obstacles and obstacles is not None:
            obstacle_radius = self._edge_radii(state, obstacles, pref)
        return orca_velocity(
            pos,
            vel,
            own_radius,
            pref,
            o.max_speed,
            others_position=pp,
            others_velocity=pv,
            others_radius=others_radius,
            share=share,
            obstacles=obstacles,
            obstacle_radius=obstacle_radius,
            time_horizon=o.time_horizon,
            time_horizon_obst=o.time_horizon_obst,
            time_step=o.time_step,
        )

    def _edge_radii(
        self, state: RobotState, obstacles: ObstacleSet, pref: FloatArray
    ) -> FloatArray:
        """(V,) the footprint's extent toward each edge (footprint.py: toward the point
        the robot will pass when it goes past the edge's nearest point at its preferred
        velocity, else along the bearing), capped by ``obstacle_radius``."""
        o = self.options
        a = obstacles.points
        b = obstacles.points[obstacles.next]
        ab = b - a
        rel = state.position - a
        t = clamp(np.sum(rel * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0, 1)
        closest = a + t[:, None] * ab
        rel_robot = state.pose.inverse_transform_points(closest)
        pref_robot = self._to_robot(state, np.asarray(pref, dtype=np.float64)[None, :])
        extent = neighbour_extent(
            rel_robot,
            np.broadcast_to(pref_robot, rel_robot.shape),
            o.half_length,
            o.half_width,
            clearance=o.half_width + o.obstacle_margin,
            margin=o.footprint_margin,
        )
        return np.minimum(extent + o.obstacle_margin, o.obstacle_radius)

    def _limiter(self, state: RobotState) -> Callable[[VelocityCommand], VelocityCommand]:
        o = self.options
        if o.holonomic:
            bx, by = state.body_velocity

            def holonomic(cmd: VelocityCommand) -> VelocityCommand:
                c, s = math.cos(state.pose.theta), math.sin(state.pose.theta)
                v_map = np.array([c * cmd.v - s * cmd.vy, s * cmd.v + c * cmd.vy])
                return to_holonomic(
                    v_map, state.pose.theta, (bx, by, state.yaw_rate), self.limits, dt=o.time_step
                )

            return holonomic
        current = (state.forward_speed, state.yaw_rate)
        return lambda cmd: limit_unicycle(cmd.v, cmd.w, current, self.limits, o.time_step)

    @staticmethod
    def _to_robot(state: RobotState, v_map: FloatArray) -> FloatArray:
        """(N, 2) map-frame vectors rotated into the robot frame."""
        c, s = math.cos(state.pose.theta), math.sin(state.pose.theta)
        return np.stack([c * v_map[:, 0] + s * v_map[:, 1], -s * v_map[:, 0] + c * v_map[:, 1]], 1)

    def _drive(
        self, state: RobotState, velocity: FloatArray, face: float
    ) -> tuple[VelocityCommand, bool]:
        o = self.options
        if o.holonomic:
            bx, by = state.body_velocity
            cmd = to_holonomic(
                velocity,
                state.pose.theta,
                (bx, by, state.yaw_rate),
                self.limits,
                dt=o.time_step,
                heading_gain=o.heading_gain,
            )
            return cmd, False
        return to_unicycle(
            velocity,
            state.pose.theta,
            (state.forward_speed, state.yaw_rate),
            self.limits,
            dt=o.time_step,
            rotate_threshold=o.rotate_threshold,
            heading_gain=o.heading_gain,
            face=None,
            reverse_threshold=o.reverse_threshold,
        )

    def _stop(self, state: RobotState) -> VelocityCommand:
        o = self.options
        if o.holonomic:
            bx, by = state.body_velocity
            return to_holonomic(
                np.zeros(2), state.pose.theta, (bx, by, state.yaw_rate), self.limits, dt=o.time_step
            )
        current = (state.forward_speed, state.yaw_rate)
        return limit_unicycle(0.0, 0.0, current, self.limits, o.time_step)

    def _recover(
        self,
        state: RobotState,
        behaviour: str,
        people: Sequence[HumanState],
        segments: FloatArray,
    ) -> tuple[VelocityCommand, bool]:
        o = self.options
        current = (state.forward_speed, state.yaw_rate)
        if behaviour == "rotate":
            w = self.recovery.direction * o.rotate_speed
            return limit_unicycle(0.0, w, current, self.limits, o.time_step), False
        if behaviour == "back_up" and not self._clear_behind(state, people, segments):
            return limit_unicycle(0.0, 0.0, current, self.limits, o.time_step), True
        v = -o.backup_speed if behaviour == "back_up" else 0.0
        return limit_unicycle(v, 0.0, current, self.limits, o.time_step), False

    def _clear_behind(
        self, state: RobotState, people: Sequence[HumanState], segments: FloatArray
    ) -> bool:
        """Nothing within ``obstacle_radius`` of the line swept by the robot's back end
        (from the centre back by ``radius + backup_distance``)."""
        o = self.options
        back = -np.array([math.cos(state.pose.theta), math.sin(state.pose.theta)])
        along = np.linspace(0.0, o.radius + o.backup_distance, 7)
        line = state.position + along[:, None] * back
        if len(segments) and float(point_segment_distance(line, segments).min()) < (
            o.obstacle_radius
        ):
            return False
        for p in people:
            d = np.linalg.norm(line - np.asarray(p.position, dtype=np.float64), axis=1)
            if float(d.min()) < o.obstacle_radius + o.person_radius + o.safety_margin:
                return False
        return True
