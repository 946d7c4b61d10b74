"""Constant-velocity predictor: shapes, seeds, noise around the straight line, pseudo-static people."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.errors import ConfigError
from navcore.prediction import PREDICTORS, AgentState, ConstantVelocityPredictor, Predictor
from navcore.types import HumanState


def walker(pid: int, xy: tuple[float, float], v: tuple[float, float]) -> HumanState:
    return HumanState(id=pid, position=np.array(xy), velocity=np.array(v), stamp=1.0, dynamic=True)


def standing(pid: int, xy: tuple[float, float]) -> HumanState:
    return HumanState(id=pid, position=np.array(xy), velocity=np.zeros(2), stamp=1.0, dynamic=False)


PEOPLE = [walker(3, (0, 0), (1.0, 0.0)), standing(5, (2, 1)), walker(8, (-1, 2), (0.0, -0.6))]


def test_shapes_and_ids() -> None:
    p = PREDICTORS.build("constant_velocity")
    assert isinstance(p, Predictor)
    pred = p.predict(PEOPLE, robot=AgentState(np.array([1.0, 0.0]), np.zeros(2)), stamp=2.0)
    assert pred.samples.shape == (3, 20, 6, 2) and pred.samples.dtype == np.float32
    assert pred.ids == (3, 5, 8) and pred.dt == 0.4 and pred.horizon == pytest.approx(2.4)
    assert pred.stamp == 2.0
    np.testing.assert_allclose(pred.current, [[0, 0], [2, 1], [-1, 2]])
    assert np.isfinite(pred.samples).all()


def test_no_people_gives_empty_samples() -> None:
    pred = PREDICTORS.build("constant_velocity").predict([])
    assert pred.samples.shape == (0, 20, 6, 2) and pred.ids == ()


def test_same_seed_same_samples_other_seed_other_samples() -> None:
    a = PREDICTORS.build({"plugin": "constant_velocity", "seed": 4})
    b = PREDICTORS.build({"plugin": "constant_velocity", "seed": 4})
    c = PREDICTORS.build({"plugin": "constant_velocity", "seed": 5})
    first = a.predict(PEOPLE).samples
    np.testing.assert_array_equal(first, b.predict(PEOPLE).samples)
    assert not np.array_equal(first, c.predict(PEOPLE).samples)
    # Calls draw fresh noise; reset replays the sequence.
    assert not np.array_equal(first, a.predict(PEOPLE).samples)
    assert isinstance(a, ConstantVelocityPredictor)
    a.reset()
    np.testing.assert_array_equal(first, a.predict(PEOPLE).samples)


def test_pseudo_static_people_stay_where_they_are() -> None:
    moving_flagged_static = HumanState(
        id=1, position=np.array([4.0, 4.0]), velocity=np.array([1.0, 0.0]), stamp=0.0, dynamic=False
    )
    pred = PREDICTORS.build("constant_velocity").predict(
        [standing(2, (2, 1)), moving_flagged_static]
    )
    np.testing.assert_array_equal(pred.samples[0], np.broadcast_to([2.0, 1.0], (20, 6, 2)))
    np.testing.assert_array_equal(pred.samples[1], np.broadcast_to([4.0, 4.0], (20, 6, 2)))


def test_samples_scatter_around_the_straight_line() -> None:
    p = PREDICTORS.build({"plugin": "constant_velocity", "num_samples": 4000, "seed": 1})
    s = p.predict([walker(1, (1.0, -1.0), (0.0, 1.2))]).samples[0]  # walking +y
    t = 0.4 * np.arange(1, 7)
    mean = s.mean(axis=0)
    np.testing.assert_allclose(mean[:, 0], 1.0, atol=0.05)
    # E[speed * cos(heading noise)] is a little below the speed.
    np.testing.assert_allclose(mean[:, 1], -1.0 + 1.2 * np.exp(-(0.3**2) / 2) * t, atol=0.05)
    # Each sample is a straight line from the current position at constant speed.
    d = np.diff(np.concatenate([np.broadcast_to([1.0, -1.0], (4000, 1, 2)), s], axis=1), axis=1)
    np.testing.assert_allclose(d, np.broadcast_to(d[:, :1], d.shape), atol=1e-5)
    assert s[:, -1].std(axis=0).min() > 0.1  # the noise is there


def test_horizon_option_sets_the_steps_and_refuses_fractions() -> None:
    pred = PREDICTORS.build({"plugin": "constant_velocity", "horizon": 1.2}).predict(PEOPLE)
    assert pred.samples.shape == (3, 20, 3, 2)
    with pytest.raises(ConfigError):
        PREDICTORS.build({"plugin": "constant_velocity", "horizon": 1.0, "dt": 0.3})
    with pytest.raises(ConfigError):
        PREDICTORS.build({"plugin": "constant_velocity", "num_samples": 0})
