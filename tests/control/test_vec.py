"""The controller's small-array helpers give numpy's values bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.control.vec import NEXT_CORNER, clamp, row_norm


@pytest.mark.parametrize("seed", range(5))
def test_row_norm_equals_linalg_norm(seed: int) -> None:
    rng = np.random.default_rng(seed)
    v = rng.normal(0.0, 1.0, (500, 2)) * 10.0 ** rng.integers(-8, 8, (500, 1))
    v[:5] = [[0.0, 0.0], [-0.0, 3.0], [np.nan, 1.0], [np.inf, 1.0], [1e-160, 1e-160]]
    np.testing.assert_array_equal(row_norm(v), np.linalg.norm(v, axis=1))
    w = v.reshape(5, 50, 2, 2)[:, :, 1, :] - v.reshape(5, 50, 2, 2)[:, :, 0, :]  # strided
    np.testing.assert_array_equal(row_norm(w), np.linalg.norm(w, axis=-1))


def test_clamp_equals_clip_and_keeps_nan() -> None:
    rng = np.random.default_rng(1)
    a = rng.normal(0.0, 2.0, 1000)
    a[:3] = [np.nan, np.inf, -np.inf]
    np.testing.assert_array_equal(clamp(a, 0.0, 1.0), np.clip(a, 0.0, 1.0))
    np.testing.assert_array_equal(clamp(a, -1, 1), np.clip(a, -1, 1))


def test_next_corner_is_roll_by_minus_one() -> None:
    x = np.arange(12.0).reshape(3, 4)
    np.testing.assert_array_equal(x[:, NEXT_CORNER], np.roll(x, -1, axis=1))
