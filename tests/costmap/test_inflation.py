"""Inflation: lethal radius, decaying cost, and room for the robot between a person and a wall."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from navcore.costmap import GridSpec, distance_to_obstacles, inflation_cost, obstacle_grid
from navcore.types import LETHAL


def test_single_obstacle_gives_lethal_disc_and_decaying_ring() -> None:
    occ = np.zeros((41, 41), dtype=bool)
    occ[20, 20] = True
    d = distance_to_obstacles(occ, 0.1)
    assert d[20, 20] == 0.0 and d[20, 25] == pytest.approx(0.5, abs=1e-3)
    cost = inflation_cost(d, lethal_radius=0.35, inflation_radius=1.0, cost_scaling=3.0, peak=0.9)
    ring = cost[20, 20:]
    assert np.all(ring[:4] == LETHAL)  # 0.0 .. 0.3 m
    assert ring[4] == pytest.approx(0.9 * np.exp(-3.0 * 0.05), rel=1e-4)  # 0.4 m
    assert np.all(np.diff(ring[4:11]) < 0)  # decays out to 1.0 m
    assert np.all(ring[11:] == 0.0)
    assert ((d <= 0.35 + 1e-4) == (cost == LETHAL)).all()


def test_free_grid_has_no_cost() -> None:
    occ = np.zeros((10, 10), dtype=bool)
    assert np.isinf(distance_to_obstacles(occ, 0.1)).all()
    assert not inflation_cost(distance_to_obstacles(occ, 0.1)).any()


def test_robot_fits_between_a_person_and_a_wall_1_2_m_apart() -> None:
    spec = GridSpec(origin=(-1.0, -3.0), resolution=0.1, shape=(60, 40))
    wall = np.c_[np.zeros(300), np.linspace(-3, 3, 300), np.full(300, 1.0)]
    a = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    person = np.c_[1.4 + 0.2 * np.cos(a), 0.2 * np.sin(a), np.full(90, 1.0)]  # surface at 1.2 m
    occ = obstacle_grid(np.vstack([wall, person]).astype(np.float32), np.eye(4), spec)
    cost = inflation_cost(distance_to_obstacles(occ, 0.1))
    free = cost < LETHAL
    # Only the strip between the wall and the person's centre: no way round the person.
    strip = free.copy()
    strip[:, 24:] = False  # x >= 1.4 m
    labels, _ = ndimage.label(strip)
    bottom = set(labels[0][labels[0] > 0].tolist())
    top = set(labels[-1][labels[-1] > 0].tolist())
    assert bottom & top, "no non-lethal corridor through the 1.2 m gap"
    # ... and the corridor is narrower than the gap: the lethal radius is at work.
    row = free[30, 10:24]  # y = 0, x from 0 to 1.4 m
    assert 2 <= row.sum() <= 7


def test_invalid_radii_are_refused() -> None:
    d = np.zeros((2, 2), dtype=np.float32)
    with pytest.raises(ValueError):
        inflation_cost(d, lethal_radius=1.0, inflation_radius=0.5)
    with pytest.raises(ValueError):
        inflation_cost(d, peak=1.0)


def test_distance_is_the_exact_cell_centre_distance_on_every_call() -> None:
    # Every value is the float32 root of a whole number of cells squared, times the
    # resolution, and repeated calls on the same grid agree to the bit.
    rng = np.random.default_rng(1)
    occ = rng.random((120, 150)) < 0.01
    exact = ndimage.distance_transform_edt(~occ)  # float64, exact
    want = exact.astype(np.float32) * np.float32(0.1)
    first = distance_to_obstacles(occ, 0.1)
    np.testing.assert_array_equal(first, want)
    for _ in range(10):
        np.testing.assert_array_equal(distance_to_obstacles(occ.copy(), 0.1), first)
