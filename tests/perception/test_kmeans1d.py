from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navcore.perception.kmeans1d import kmeans_1d, merge_close


def test_three_separate_groups_give_their_means():
    rng = np.random.default_rng(0)
    x = np.concatenate(
        [rng.normal(2.0, 0.05, 80), rng.normal(4.0, 0.05, 30), rng.normal(9.0, 0.1, 10)]
    )
    rng.shuffle(x)
    km = kmeans_1d(x, 3)
    assert km.counts.tolist() == [80, 30, 10]
    assert np.allclose(km.centers, [x[x < 3].mean(), x[(x > 3) & (x < 6)].mean(), x[x > 6].mean()])
    labels = km.labels(x)
    assert np.bincount(labels, minlength=3).tolist() == [80, 30, 10]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0, 20, allow_nan=False), min_size=3, max_size=40))
def test_result_is_a_lloyd_fixed_point(values):
    x = np.array(values)
    km = kmeans_1d(x, 3)
    labels = km.labels(x)
    d = np.abs(x[:, None] - km.centers[None, :])
    assert np.all(d[np.arange(len(x)), labels] <= d.min(axis=1) + 1e-9)
    assert km.counts.sum() == len(x)
    for j in range(len(km.centers)):
        if km.counts[j]:
            assert np.isclose(km.centers[j], x[labels == j].mean())


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.integers(1, 50), min_size=3, max_size=3),
    st.lists(st.floats(0.0, 0.5), min_size=3, max_size=3),
    st.integers(0, 2**16),
)
def test_groups_separated_by_wide_gaps_are_recovered(sizes, spreads, seed):
    rng = np.random.default_rng(seed)
    groups = [
        rng.uniform(0, s, n) + 3.0 * i for i, (n, s) in enumerate(zip(sizes, spreads, strict=True))
    ]
    x = np.concatenate(groups)
    rng.shuffle(x)
    km = kmeans_1d(x, 3)
    assert km.counts.tolist() == sizes
    assert np.allclose(km.centers, [g.mean() for g in groups])


def test_fewer_values_than_clusters_and_errors():
    km = kmeans_1d(np.array([1.0, 5.0]), 3)
    assert len(km.centers) == 2 and km.counts.tolist() == [1, 1]
    with pytest.raises(ValueError):
        kmeans_1d(np.array([]), 3)
    with pytest.raises(ValueError):
        kmeans_1d(np.array([1.0, np.inf]), 3)


def test_merge_close_joins_a_split_surface():
    rng = np.random.default_rng(1)
    person = rng.normal(3.0, 0.08, 60)  # one surface, split by k = 3
    wall = rng.normal(4.0, 0.02, 40)
    x = np.concatenate([person, wall])
    km = kmeans_1d(x, 3)
    assert km.counts.max() < 60  # without merging the person loses its majority
    group, centers, counts = merge_close(km, 0.35)
    assert counts.tolist() == [60, 40]
    assert abs(centers[0] - person.mean()) < 1e-9
    assert (group[km.labels(person)] == 0).all()


def test_many_at_once_equals_one_by_one() -> None:
    """``kmeans_1d_many`` (one padded set-up for all boxes) gives each box's own result."""
    from navcore.perception.kmeans1d import kmeans_1d_many

    rng = np.random.default_rng(3)
    xs = []
    for n in (3, 4, 7, 20, 150, 600):
        for _ in range(5):
            centres = rng.uniform(1.0, 12.0, 3)
            xs.append(rng.normal(centres[rng.integers(0, 3, n)], rng.uniform(0.01, 0.5)))
    xs.append(np.array([2.0, 2.0, 2.0, 5.0]))  # ties
    many = kmeans_1d_many(xs, 3)
    assert len(many) == len(xs)
    for x, m in zip(xs, many, strict=True):
        one = kmeans_1d(x, 3)
        np.testing.assert_array_equal(m.centers, one.centers)
        np.testing.assert_array_equal(m.counts, one.counts)
        np.testing.assert_array_equal(m.bounds, one.bounds)
        np.testing.assert_array_equal(m.labels(x), one.labels(x))
