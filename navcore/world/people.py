"""People in a scenario: standing with a facing, walking along waypoints, walking side by
side in groups, and optionally reacting to the robot.

Walkers follow their waypoints at their speed (``at_end: loop`` walks back to the start
and round again, ``stop`` stays at the last one) and turn their body toward where they
walk at a bounded rate. A group's centre follows the group's waypoints and the members
keep their slots across the walking direction, so a conversation zone anchored on them
moves with them.

Reactions are checked every step by predicting the robot's footprint over a short horizon
(constant forward speed and yaw rate) against each person's intended motion; when the
predicted gap drops below ``react_gap`` a person who ``slow``s brakes to a stop (and, after
``patience`` seconds still blocked, steps aside), one who ``sidestep``s walks sideways away
from the robot's line and then carries on toward their next waypoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navcore.types import FloatArray, Pose2D, TruePerson, wrap_angle
from navcore.world.schema import Scenario

STRIDE = 1.4  # [m] length of one gait cycle (two steps), for the renderer's leg swing


@dataclass(frozen=True)
class BehaviourOptions:
    react_horizon: float = 2.0
    """how far ahead a person looks at the robot's motion [s]"""
    react_gap: float = 0.1
    """predicted footprint-to-body gap below which a person reacts [m]"""
    sidestep_speed: float = 0.5
    """sideways speed of a side-step [m/s]"""
    brake: float = 1.5
    """how quickly people slow down and speed up again [m/s^2]"""
    patience: float = 2.0
    """how long a braked person waits before stepping aside [s]"""
    turn_rate: float = 3.0
    """largest body turning rate [rad/s]"""
    arrive_tolerance: float = 1e-3
    """a waypoint is reached within this distance [m]"""


class _Mover:
    """One thing that moves on its own: a single person or a group's centre."""

    def __init__(
        self,
        start: FloatArray,
        heading: float,
        path: list[tuple[float, float]],
        speed: float,
        loop: bool,
        react: str,
    ) -> None:
        self.pos = np.array(start, dtype=np.float64)
        self.heading = heading
        self.path = [np.array(p, dtype=np.float64) for p in path]
        self.target = 0
        self.speed = speed
        self.loop = loop
        self.react = react
        self.factor = 1.0  # share of the walking speed currently used
        self.waited = 0.0
        self.vel: FloatArray = np.zeros(2)
        self.done = not self.path
        self.away = np.zeros(2)  # unit direction of the current side-step

    def preferred_velocity(self, opts: BehaviourOptions) -> FloatArray:
        """(2,) where this mover would go at full speed now [m/s]."""
        while not self.done:
            d = self.path[self.target] - self.pos
            dist = float(np.hypot(d[0], d[1]))
            if dist > opts.arrive_tolerance:
                return d / dist * self.speed
            self.target += 1
            if self.target >= len(self.path):
                if self.loop:
                    self.target = 0
                else:
                    self.done = True
        return np.zeros(2)

    def step(self, dt: float, opts: BehaviourOptions, threat_side: float | None) -> None:
        """Advance by dt; ``threat_side`` is +1/-1 (robot passes on our right/left) or None."""
        pref = self.preferred_velocity(opts)
        blocked = threat_side is not None and self.react != "none"
        self.waited = self.waited + dt if blocked else 0.0
        goal = 0.0 if blocked else 1.0
        dv = opts.brake * dt / max(self.speed, 1e-6)
        self.factor = (
            min(goal, self.factor + dv) if self.factor < goal else max(goal, self.factor - dv)
        )
        v = pref * self.factor
        side_step = blocked and (self.react == "sidestep" or self.waited > opts.patience)
        if side_step:
            v = v + self.away * opts.sidestep_speed
        if not self.done:
            d = self.path[self.target] - self.pos
            step = v * dt
            # Do not overshoot the waypoint.
            if not side_step and float(step @ step) > float(d @ d):
                step = d.copy()
            self.pos = self.pos + step
        elif side_step:
            self.pos = self.pos + v * dt
        self.vel = v
        speed = float(np.hypot(v[0], v[1]))
        if speed > 0.05 and not side_step:
            want = math.atan2(v[1], v[0])
            turn = wrap_angle(want - self.heading)
            lim = opts.turn_rate * dt
            self.heading = wrap_angle(self.heading + max(-lim, min(lim, turn)))


class People:
    """Every person of a scenario; ``step`` moves them, ``truth`` reports them."""

    def __init__(
        self,
        scenario: Scenario,
        options: BehaviourOptions | None = None,
        *,
        rng: np.random.Generator,
    ) -> None:
        self.options = options or BehaviourOptions()
        self.specs = scenario.people
        self.ids = tuple(p.id for p in self.specs)
        self._movers: list[_Mover] = []
        self._owner: list[int] = []  # per person: index of its mover
        self._slot: list[float] = []  # per person: offset to the group's left [m]
        group_mover: dict[str, int] = {}
        for g in scenario.groups:
            wps = [(float(w[0]), float(w[1])) for w in g.waypoints]
            h = math.atan2(wps[1][1] - wps[0][1], wps[1][0] - wps[0][0])
            path: list[tuple[float, float]] = wps[1:] + ([wps[0]] if g.at_end == "loop" else [])
            group_mover[g.id] = len(self._movers)
            self._movers.append(
                _Mover(np.array(wps[0]), h, path, g.speed, g.at_end == "loop", g.react)
            )
        for p in self.specs:
            if p.group is not None:
                members = scenario.members(p.group)
                k = members.index(p)
                spacing = scenario.group(p.group).spacing
                self._owner.append(group_mover[p.group])
                self._slot.append((k - (len(members) - 1) / 2.0) * spacing)
                continue
            assert p.position is not None
            start = np.array(p.position, dtype=np.float64)
            if p.jitter > 0:
                start = start + rng.normal(0.0, p.jitter, size=2)
            wps = [(float(w[0]), float(w[1])) for w in p.waypoints]
            if p.heading is not None:
                h = p.heading
            else:
                h = math.atan2(wps[0][1] - start[1], wps[0][0] - start[0])
            back = [(float(start[0]), float(start[1]))] if (p.at_end == "loop" and wps) else []
            path = wps + back
            self._owner.append(len(self._movers))
            self._slot.append(0.0)
            self._movers.append(_Mover(start, h, path, p.speed, p.at_end == "loop", p.react))
        self.phases = np.zeros(len(self.specs))
        self._update_people()

    def _update_people(self) -> None:
        n = len(self.specs)
        self.positions = np.zeros((n, 2))
        self.velocities = np.zeros((n, 2))
        self.headings = np.zeros(n)
        for i in range(n):
            m = self._movers[self._owner[i]]
            h = m.heading
            left = np.array([-math.sin(h), math.cos(h)])
            self.positions[i] = m.pos + left * self._slot[i]
            self.velocities[i] = m.vel
            self.headings[i] = h

    def _threats(self, robot: Pose2D, v: float, w: float) -> list[float | None]:
        """Per mover: which side the robot is on if it is about to come too close."""
        o = self.options
        n_steps = max(int(o.react_horizon / 0.2), 1)
        t = np.arange(n_steps + 1) * 0.2
        th = robot.theta + w * t
        # Integrate the unicycle with midpoint headings over the horizon.
        mid = np.concatenate([[robot.theta], robot.theta + w * (t[1:] - 0.1)])
        dx = np.concatenate([[0.0], np.cumsum(v * 0.2 * np.cos(mid[1:]))])
        dy = np.concatenate([[0.0], np.cumsum(v * 0.2 * np.sin(mid[1:]))])
        rx, ry = robot.x + dx, robot.y + dy
        out: list[float | None] = []
        cos_t, sin_t = np.cos(th), np.sin(th)
        for mi, m in enumerate(self._movers):
            members = [i for i, k in enumerate(self._owner) if k == mi]
            if m.react == "none" or not members:
                out.append(None)
                continue
            pref = m.preferred_velocity(o) if not m.done else np.zeros(2)
            hit_side: float | None = None
            for i in members:
                spec = self.specs[i]
                px = self.positions[i, 0] + pref[0] * t
                py = self.positions[i, 1] + pref[1] * t
                ex, ey = px - rx, py - ry
                lx = cos_t * ex + sin_t * ey
                ly = -sin_t * ex + cos_t * ey
                gx = np.maximum(np.abs(lx) - 1.1 / 2.0, 0.0)
                gy = np.maximum(np.abs(ly) - 0.5 / 2.0, 0.0)
                gap = np.hypot(gx, gy) - spec.radius
                k = int(np.argmin(gap))
                if gap[k] < o.react_gap:
                    # Step toward the side of the robot's line the person is already on.
                    side = 1.0 if ly[k] >= 0 else -1.0
                    hit_side = side
                    m.away = side * np.array([-math.sin(th[k]), math.cos(th[k])])
                    break
            out.append(hit_side)
        return out

    def step(self, dt: float, robot: Pose2D, v: float, w: float) -> None:
        """Move everyone by dt given the robot's pose and (v [m/s], w [rad/s])."""
        threats = self._threats(robot, v, w)
        for m, threat in zip(self._movers, threats, strict=True):
            m.step(dt, self.options, threat)
        self._update_people()
        speed = np.hypot(self.velocities[:, 0], self.velocities[:, 1])
        self.phases = (self.phases + 2.0 * math.pi * speed * dt / STRIDE) % (2.0 * math.pi)

    def truth(self) -> tuple[TruePerson, ...]:
        return tuple(
            TruePerson(
                id=p.id,
                position=self.positions[i].copy(),
                velocity=self.velocities[i].copy(),
                heading=float(self.headings[i]),
                activity=p.activity,
                group=p.group,
                elevation=p.elevation,
                height=p.height,
                radius=p.radius,
            )
            for i, p in enumerate(self.specs)
        )

    def heading_map(self) -> dict[int, float]:
        return {pid: float(self.headings[i]) for i, pid in enumerate(self.ids)}

    def position_map(self) -> dict[int, FloatArray]:
        return {pid: self.positions[i] for i, pid in enumerate(self.ids)}
