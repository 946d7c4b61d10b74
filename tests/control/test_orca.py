"""ORCA half-planes and linear programs: properties and small simulations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from navcore.control import ObstacleSet, orca_velocity
from navcore.control.linear_program import solve_velocity, violation
from navcore.control.orca import agent_lines

coord = st.floats(-4.0, 4.0, allow_nan=False)
vel = st.floats(-1.5, 1.5, allow_nan=False)


@st.composite
def scenes(draw, max_people: int = 8, max_segments: int = 4):
    n = draw(st.integers(0, max_people))
    k = draw(st.integers(0, max_segments))
    return dict(
        velocity=draw(hnp.arrays(float, 2, elements=vel)),
        preferred=draw(hnp.arrays(float, 2, elements=vel)),
        max_speed=draw(st.floats(0.2, 1.5)),
        others_position=draw(hnp.arrays(float, (n, 2), elements=coord)),
        others_velocity=draw(hnp.arrays(float, (n, 2), elements=vel)),
        others_radius=np.full(n, draw(st.floats(0.1, 0.5))),
        share=draw(st.floats(0.5, 1.0)),
        segments=draw(hnp.arrays(float, (k, 2, 2), elements=coord)),
    )


def solve(scene: dict, radius: float = 0.4):
    segs = scene["segments"]
    return orca_velocity(
        np.zeros(2),
        scene["velocity"],
        radius,
        scene["preferred"],
        scene["max_speed"],
        others_position=scene["others_position"],
        others_velocity=scene["others_velocity"],
        others_radius=scene["others_radius"],
        share=scene["share"],
        obstacles=ObstacleSet.from_segments(segs) if len(segs) else None,
    )


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_speed_never_exceeds_the_maximum(scene):
    sol = solve(scene)
    assert np.all(np.isfinite(sol.velocity))
    assert np.linalg.norm(sol.velocity) <= scene["max_speed"] * (1 + 1e-9) + 1e-12


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_feasible_solution_satisfies_every_half_plane(scene):
    sol = solve(scene)
    if sol.feasible:
        assert all(violation(line, *sol.velocity) <= 1e-9 for line in sol.lines)


@settings(max_examples=150, deadline=None)
@given(scenes(max_segments=0))
def test_feasible_solution_is_the_closest_permitted_velocity(scene):
    sol = solve(scene)
    if not sol.feasible:
        return
    rng = np.random.default_rng(0)
    r = scene["max_speed"] * np.sqrt(rng.random(3000))
    a = rng.uniform(0, 2 * math.pi, 3000)
    cand = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    ok = np.ones(len(cand), dtype=bool)
    for px, py, dx, dy in sol.lines:
        ok &= dx * (py - cand[:, 1]) - dy * (px - cand[:, 0]) <= 0.0
    best = np.linalg.norm(sol.velocity - scene["preferred"])
    if ok.any():
        assert np.linalg.norm(cand[ok] - scene["preferred"], axis=1).min() >= best - 1e-9


@given(hnp.arrays(float, 2, elements=vel), st.floats(0.2, 1.5))
def test_nobody_around_gives_the_preferred_velocity(pref, max_speed):
    sol = orca_velocity(
        np.zeros(2),
        np.zeros(2),
        0.4,
        pref,
        max_speed,
        others_position=np.zeros((0, 2)),
        others_velocity=np.zeros((0, 2)),
        others_radius=np.zeros(0),
    )
    n = np.linalg.norm(pref)
    expected = pref if n <= max_speed else pref / n * max_speed
    assert sol.feasible and sol.lines == ()
    np.testing.assert_allclose(sol.velocity, expected, atol=1e-12)


def test_far_neighbour_leaves_the_preferred_velocity_alone():
    sol = orca_velocity(
        np.zeros(2), np.array([0.8, 0]), 0.4, np.array([0.8, 0.0]), 0.8,
        others_position=np.array([[0.0, 20.0]]), others_velocity=np.zeros((1, 2)),
        others_radius=np.array([0.3]),
    )  # fmt: skip
    np.testing.assert_allclose(sol.velocity, [0.8, 0.0], atol=1e-12)


def test_infeasible_constraints_fall_back_to_least_violation():
    # two parallel lines facing away from each other: v_x >= 0.5 and v_x <= -0.5
    lines = [(0.5, 0.0, 0.0, -1.0), (-0.5, 0.0, 0.0, 1.0)]
    assert violation(lines[0], 1.0, 0.0) < 0 and violation(lines[1], -1.0, 0.0) < 0
    vx, vy, feasible = solve_velocity(lines, 0, 1.0, (0.3, 0.2))
    assert not feasible
    assert abs(vx) == pytest.approx(0.0, abs=1e-9)  # both violated by 0.5: the best possible
    assert max(violation(ln, vx, vy) for ln in lines) == pytest.approx(0.5)


def test_hard_lines_stay_hard_when_infeasible():
    hard = [(0.0, 0.0, 0.0, -1.0)]  # v_x >= 0 (say, a wall behind on the left)
    soft = [(0.5, 0.0, 0.0, 1.0), (0.0, 0.5, 1.0, 0.0)]  # v_x <= 0.5.. contradictory set:
    soft.append((0.9, 0.0, 0.0, -1.0))  # v_x >= 0.9 and v_x <= 0.5
    vx, vy, feasible = solve_velocity(hard + soft, 1, 1.0, (-1.0, 0.0))
    assert not feasible
    assert violation(hard[0], vx, vy) <= 1e-9


def test_agent_line_share_moves_the_half_plane():
    p, v = np.array([[2.0, 0.0]]), np.array([[-1.0, 0.0]])
    kw = dict(time_horizon=2.0, time_step=0.1)
    half, d1 = agent_lines(np.zeros(2), np.zeros(2), 0.5, p, v, np.array([0.5]), [0.5], **kw)
    full, d2 = agent_lines(np.zeros(2), np.zeros(2), 0.5, p, v, np.array([0.5]), [1.0], **kw)
    np.testing.assert_allclose(d1, d2)
    np.testing.assert_allclose(full, 2 * half)  # the point is v + share * u with v = 0


def simulate(agents: list[dict], steps: int, dt: float = 0.1, share_of=None):
    """Integrate holonomic ORCA agents; returns positions (T, N, 2)."""
    pos = np.array([a["start"] for a in agents], float)
    vel = np.zeros_like(pos)
    radius = np.array([a["radius"] for a in agents], float)
    out = [pos.copy()]
    for _ in range(steps):
        new = np.zeros_like(vel)
        for i, a in enumerate(agents):
            if a.get("walker") is not None:  # a person who does not react
                new[i] = a["walker"]
                continue
            goal = np.asarray(a["goal"], float)
            d = goal - pos[i]
            pref = d / max(np.linalg.norm(d), 1e-9) * min(a["speed"], np.linalg.norm(d) / dt)
            others = [j for j in range(len(agents)) if j != i]
            share = 0.5 if share_of is None else share_of(pos[i], vel[i], pos[others], vel[others])
            new[i] = orca_velocity(
                pos[i], vel[i], radius[i], pref, a["speed"],
                others_position=pos[others], others_velocity=vel[others],
                others_radius=radius[others], share=share, time_horizon=3.0, time_step=dt,
            ).velocity  # fmt: skip
        vel = new
        pos = pos + vel * dt
        out.append(pos.copy())
    return np.array(out)


def min_separation(traj: np.ndarray, i: int = 0, j: int = 1) -> float:
    return float(np.linalg.norm(traj[:, i] - traj[:, j], axis=1).min())


def test_head_on_pair_swaps_without_touching():
    # 5 cm off the common line: an exactly mirror-symmetric pair is ORCA's known deadlock
    agents = [
        dict(start=(-4.0, 0.0), goal=(4.0, 0.0), radius=0.4, speed=1.0),
        dict(start=(4.0, 0.05), goal=(-4.0, 0.05), radius=0.4, speed=1.0),
    ]
    traj = simulate(agents, 150)
    assert min_separation(traj) >= 0.8 - 1e-6
    assert np.abs(traj[:, :, 1]).max() > 0.2  # they did step aside
    np.testing.assert_allclose(traj[-1], [[4.0, 0.0], [-4.0, 0.05]], atol=0.05)


def test_crossing_pair_passes_without_touching():
    # 5 cm off the diagonal: an exactly mirror-symmetric crossing is a deadlock too, which
    # one CPU's rounding breaks and another's does not
    agents = [
        dict(start=(-4.0, 0.0), goal=(4.0, 0.0), radius=0.4, speed=1.0),
        dict(start=(0.05, -4.0), goal=(0.05, 4.0), radius=0.4, speed=1.0),
    ]
    traj = simulate(agents, 150)
    assert min_separation(traj) >= 0.8 - 1e-6
    np.testing.assert_allclose(traj[-1], [[4.0, 0.0], [0.05, 4.0]], atol=0.05)


def test_agent_stays_on_its_side_of_a_wall():
    wall = np.array([[[1.0, -3.0], [1.0, 3.0]]])
    obstacles = ObstacleSet.from_segments(wall)
    pos, v = np.zeros(2), np.zeros(2)
    closest = math.inf
    for _ in range(100):
        v = orca_velocity(
            pos, v, 0.3, np.array([1.0, 0.2]), 1.0, others_position=np.zeros((0, 2)),
            others_velocity=np.zeros((0, 2)), others_radius=np.zeros(0), obstacles=obstacles,
            time_horizon_obst=2.0,
        ).velocity  # fmt: skip
        pos = pos + 0.1 * v
        closest = min(closest, 1.0 - pos[0])
    assert closest >= 0.3 - 1e-6  # never closer than its radius
    assert pos[1] > 1.0  # slid along the wall towards its preferred direction
