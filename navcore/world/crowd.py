"""Crowd trajectories for training and evaluating trajectory predictors.

A small social-force crowd (Helbing & Molnár, "Social force model for pedestrian
dynamics", Phys. Rev. E 1995, with the anisotropic exponential repulsion of Helbing et al.
2000 and the side-by-side group slots of Moussaïd et al. 2010) in an open square:

- walkers head for goals, pick a new one on arrival (turns), sometimes switch goals midway,
  and sometimes stop for a few seconds;
- groups of two or three walk side by side: a leader with a goal, companions keeping a slot
  beside the leader;
- people wait in place and, now and then, set off;
- a robot agent drives between goals without yielding, and people keep a wider, stronger
  berth from it than from each other.

Each episode is drawn from ``np.random.default_rng(seed)`` only, so a seed gives the same
episode; the scene is rotated by a random angle at the end so that no map direction is
special. This module is independent of the scenario simulator: it only makes data.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from navcore.types import FloatArray

WALKER, COMPANION, WAITER = 0, 1, 2
"""roles of the people in an episode"""


@dataclass(frozen=True)
class CrowdOptions:
    """Parameters of a crowd episode (ranges are inclusive [lo, hi])."""

    duration: float = 30.0
    """[s]"""
    dt: float = 0.1
    """simulation and recording step [s]"""
    half_extent: float = 7.0
    """goals lie in the square [-e, e]^2 [m]"""
    walkers: tuple[int, int] = (2, 8)
    groups: tuple[int, int] = (0, 2)
    group_size: tuple[int, int] = (2, 3)
    waiters: tuple[int, int] = (0, 2)
    speed: tuple[float, float] = (0.6, 1.6)
    """preferred walking speeds [m/s]"""
    stop_rate: float = 0.05
    """chance per second that a walking leader stops [1/s]"""
    stop_duration: tuple[float, float] = (1.0, 5.0)
    """[s]"""
    switch_rate: float = 0.03
    """chance per second of turning toward a new goal midway [1/s]"""
    leave_rate: float = 0.04
    """chance per second that a waiting person sets off [1/s]"""
    robot_prob: float = 0.8
    """share of episodes with a robot"""
    robot_speed: tuple[float, float] = (0.3, 0.8)
    """[m/s]"""
    tau: float = 0.5
    """relaxation time toward the desired velocity [s]"""
    person_force: tuple[float, float] = (2.0, 0.3)
    """strength [m/s^2] and range [m] of person-person repulsion"""
    robot_force: tuple[float, float] = (4.0, 0.6)
    """strength [m/s^2] and range [m] of the robot's repulsion on people"""
    radius: float = 0.25
    """person radius [m]"""
    robot_radius: float = 0.6
    """[m]"""
    slot_offset: float = 0.75
    """lateral spacing of group members [m]"""


@dataclass(frozen=True)
class CrowdEpisode:
    """Recorded trajectories of one episode; every person is present throughout."""

    dt: float
    """[s]"""
    positions: FloatArray
    """(T, P, 2) people's positions [m]"""
    velocities: FloatArray
    """(T, P, 2) [m/s]"""
    robot_positions: FloatArray | None
    """(T, 2) [m], None when the episode has no robot"""
    robot_velocities: FloatArray | None
    """(T, 2) [m/s]"""
    roles: tuple[int, ...]
    """WALKER, COMPANION or WAITER per person"""
    groups: tuple[int, ...]
    """group number per person, -1 when alone"""
    seed: int

    @property
    def num_steps(self) -> int:
        return int(self.positions.shape[0])


def _new_goals(rng: np.random.Generator, pos: FloatArray, e: float) -> FloatArray:
    """(P, 2) goals at least 3 m from ``pos`` (P, 2), in the square."""
    goals = rng.uniform(-e, e, pos.shape)
    for _ in range(8):
        near = np.hypot(*(goals - pos).T) < 3.0
        if not near.any():
            break
        goals[near] = rng.uniform(-e, e, (int(near.sum()), 2))
    return goals


def generate_episode(seed: int, options: CrowdOptions | None = None) -> CrowdEpisode:
    """Simulate one crowd episode from ``seed``."""
    o = options or CrowdOptions()
    rng = np.random.default_rng(seed)
    e = o.half_extent

    roles: list[int] = []
    groups: list[int] = []
    leader: list[int] = []
    side: list[float] = []

    def add(r: int, g: int, lead: int | None, s: float = 0.0) -> None:
        roles.append(r)
        groups.append(g)
        leader.append(len(roles) - 1 if lead is None else lead)
        side.append(s)

    for _ in range(int(rng.integers(o.walkers[0], o.walkers[1] + 1))):
        add(WALKER, -1, None)
    for g in range(int(rng.integers(o.groups[0], o.groups[1] + 1))):
        lead = len(roles)
        add(WALKER, g, None)
        k = int(rng.integers(o.group_size[0], o.group_size[1] + 1)) - 1
        for s in (1.0, -1.0)[:k]:
            add(COMPANION, g, lead, s)
    for _ in range(int(rng.integers(o.waiters[0], o.waiters[1] + 1))):
        add(WAITER, -1, None)
    role = np.array(roles)
    lead_idx = np.array(leader)
    side_arr = np.array(side)
    group = np.array(groups)
    n = len(roles)

    pos = rng.uniform(-e, e, (n, 2))
    comp = role == COMPANION
    goal = _new_goals(rng, pos, e)
    heading0 = np.arctan2(*(goal - pos)[:, ::-1].T)
    # Companions start in their slot beside the leader.
    lh = heading0[lead_idx]
    normal = np.stack([-np.sin(lh), np.cos(lh)], axis=-1)
    pos[comp] = (pos[lead_idx] + o.slot_offset * side_arr[:, None] * normal)[comp]
    v_pref = rng.uniform(o.speed[0], o.speed[1], n)
    v_pref[comp] = v_pref[lead_idx][comp]  # a group walks at its leader's pace
    vel = np.zeros((n, 2))
    walking = role == WALKER
    vel[walking | comp] = (
        0.5 * v_pref[:, None] * np.stack([np.cos(heading0), np.sin(heading0)], axis=-1)
    )[walking | comp]
    vel[comp] = vel[lead_idx][comp]
    stop_timer = np.zeros(n)
    moving = role != WAITER  # waiters set off later

    has_robot = bool(rng.random() < o.robot_prob)
    r_pos = rng.uniform(-e, e, 2)
    r_goal = _new_goals(rng, r_pos[None], e)[0]
    r_speed = float(rng.uniform(*o.robot_speed))

    steps = round(o.duration / o.dt)
    out_p = np.zeros((steps, n, 2))
    out_v = np.zeros((steps, n, 2))
    out_rp = np.zeros((steps, 2))
    out_rv = np.zeros((steps, 2))
    dt = o.dt
    same_group = (group[:, None] == group[None, :]) & (group[:, None] >= 0)
    eye = np.eye(n, dtype=bool)

    for k in range(steps):
        # Robot: straight to its goal, new goal on arrival, no yielding.
        r_vel = np.zeros(2)
        if has_robot:
            d = r_goal - r_pos
            r_dist = float(np.hypot(*d))
            if r_dist < 0.5:
                r_goal = _new_goals(rng, r_pos[None], e)[0]
                d = r_goal - r_pos
                r_dist = float(np.hypot(*d))
            r_vel = r_speed * d / max(r_dist, 1e-9)

        # Behaviour switches (per leader / waiter).
        to_goal = goal - pos
        dist_goal = np.hypot(to_goal[:, 0], to_goal[:, 1])
        arrive = (role == WALKER) & (dist_goal < 0.6)
        switch = (role == WALKER) & (rng.random(n) < o.switch_rate * dt)
        renew = arrive | switch
        if renew.any():
            goal[renew] = _new_goals(rng, pos[renew], e)
        start_stop = (role == WALKER) & moving & (rng.random(n) < o.stop_rate * dt)
        stop_timer[start_stop] = rng.uniform(*o.stop_duration, int(start_stop.sum()))
        moving[start_stop] = False
        stop_timer = np.maximum(stop_timer - dt, 0.0)
        resume = (role == WALKER) & ~moving & (stop_timer <= 0.0)
        moving[resume] = True
        leave = (role == WAITER) & ~moving & (rng.random(n) < o.leave_rate * dt)
        if leave.any():
            moving[leave] = True
            role = role.copy()
            role[leave] = WALKER
            goal[leave] = _new_goals(rng, pos[leave], e)

        # Desired velocities.
        to_goal = goal - pos
        dist_goal = np.hypot(to_goal[:, 0], to_goal[:, 1])
        unit = to_goal / np.maximum(dist_goal, 1e-9)[:, None]
        v_des = v_pref[:, None] * unit * np.minimum(1.0, dist_goal / 1.0)[:, None]
        v_des[~moving | (role == WAITER)] = 0.0
        if comp.any():
            lv = vel[lead_idx]
            ls = np.hypot(lv[:, 0], lv[:, 1])
            lh = np.where(
                ls > 0.1,
                np.arctan2(lv[:, 1], lv[:, 0]),
                np.arctan2(unit[:, 1], unit[:, 0])[lead_idx],
            )
            normal = np.stack([-np.sin(lh), np.cos(lh)], axis=-1)
            slot = pos[lead_idx] + o.slot_offset * side_arr[:, None] * normal
            v_slot = v_des[lead_idx] + 1.2 * (slot - pos)
            sp = np.hypot(v_slot[:, 0], v_slot[:, 1])
            v_slot *= np.minimum(1.0, 1.6 * v_pref / np.maximum(sp, 1e-9))[:, None]
            v_des[comp] = v_slot[comp]

        # Social forces: anisotropic exponential repulsion between people, and from the robot.
        force = (v_des - vel) / o.tau
        diff = pos[:, None, :] - pos[None, :, :]  # i <- j
        dist = np.hypot(diff[..., 0], diff[..., 1])
        np.fill_diagonal(dist, np.inf)
        nij = diff / np.maximum(dist, 1e-9)[..., None]
        speed = np.hypot(vel[:, 0], vel[:, 1])
        e_i = vel / np.maximum(speed, 1e-9)[:, None]
        cos_phi = -np.einsum("id,ijd->ij", e_i, nij)
        aniso = 0.35 + 0.65 * (1.0 + cos_phi) / 2.0
        a, b = o.person_force
        mag = a * np.exp((2 * o.radius - dist) / b) * aniso
        mag[same_group] *= 0.3
        mag[eye] = 0.0
        force += np.einsum("ij,ijd->id", mag, nij)
        if has_robot:
            dr = pos - r_pos
            drd = np.hypot(dr[:, 0], dr[:, 1])
            nr = dr / np.maximum(drd, 1e-9)[:, None]
            ar, br = o.robot_force
            cos_r = -np.sum(e_i * nr, axis=1)
            mag_r = ar * np.exp((o.radius + o.robot_radius - drd) / br)
            mag_r *= 0.35 + 0.65 * (1.0 + cos_r) / 2.0
            # Step aside, not only back: a sideways push away from the robot's course.
            rdir = r_vel / max(float(np.hypot(*r_vel)), 1e-9)
            lateral = nr - np.sum(nr * rdir, axis=1, keepdims=True) * rdir
            force += mag_r[:, None] * (nr + 0.5 * lateral)

        vel = vel + force * dt
        sp = np.hypot(vel[:, 0], vel[:, 1])
        vmax = np.where(moving, 1.4 * v_pref + 0.2, 0.6)
        vel *= np.minimum(1.0, vmax / np.maximum(sp, 1e-9))[:, None]
        pos = pos + vel * dt
        if has_robot:
            r_pos = r_pos + r_vel * dt
        out_p[k], out_v[k], out_rp[k], out_rv[k] = pos, vel, r_pos, r_vel

    # Rotate and shift the whole scene so no map direction or place is special.
    th = rng.uniform(-np.pi, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    shift = rng.uniform(-20.0, 20.0, 2)
    out_p = out_p @ R.T + shift
    out_v = out_v @ R.T
    out_rp = out_rp @ R.T + shift
    out_rv = out_rv @ R.T
    return CrowdEpisode(
        dt=dt,
        positions=out_p,
        velocities=out_v,
        robot_positions=out_rp if has_robot else None,
        robot_velocities=out_rv if has_robot else None,
        roles=tuple(int(r) for r in roles),
        groups=tuple(int(g) for g in group),
        seed=int(seed),
    )


def generate_episodes(
    seeds: Iterable[int], options: CrowdOptions | None = None
) -> list[CrowdEpisode]:
    """One episode per seed."""
    return [generate_episode(int(s), options) for s in seeds]
