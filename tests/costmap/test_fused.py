"""The fused costmap: prediction layer, horizon, fusion with obstacles, registry."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from navcore.costmap import (
    COSTMAPS,
    CostmapBuilder,
    FusedCostmap,
    FusedCostmapOptions,
    GridSpec,
    prediction_layer,
    temporal_weights,
)
from navcore.errors import ConfigError
from navcore.prediction import PREDICTORS
from navcore.types import LETHAL, HumanState, Pose2D, Predictions

EMPTY = np.zeros((0, 3), dtype=np.float32)
ORIGIN = Pose2D(0.0, 0.0, 0.0)


def straight_walker(speed: float = 1.0, steps: int = 6, samples: int = 20) -> Predictions:
    """A person at (0, 0) walking +x, every sample exactly on the line."""
    t = 0.4 * np.arange(1, steps + 1)
    line = np.stack([speed * t, np.zeros(steps)], axis=-1)
    s = np.broadcast_to(line, (1, samples, steps, 2)).astype(np.float32)
    return Predictions(ids=(7,), samples=s, dt=0.4, current=np.zeros((1, 2)))


def cost_at(costmap_layer: np.ndarray, builder_spec: GridSpec, x: float, y: float) -> float:
    c = int((x - builder_spec.origin[0]) / builder_spec.resolution)
    r = int((y - builder_spec.origin[1]) / builder_spec.resolution)
    return float(costmap_layer[r, c])


def test_temporal_weights_fall_linearly_from_0_8_to_0_1() -> None:
    np.testing.assert_allclose(temporal_weights(6), [0.8, 0.66, 0.52, 0.38, 0.24, 0.1], atol=1e-6)
    np.testing.assert_allclose(temporal_weights(1), [0.8])


def test_person_walking_x_leaves_cost_ahead_decaying_with_time() -> None:
    builder = FusedCostmap()
    cm = builder.build(EMPTY, np.eye(4), robot=ORIGIN, predictions=straight_walker())
    spec = builder.grid_spec(ORIGIN)
    layer = cm.layers["predictions"]
    ahead = [cost_at(layer, spec, 0.4 * k + 0.05, 0.05) for k in range(1, 7)]
    assert all(a > 0.05 for a in ahead)
    # Step 1 has a neighbouring step on one side only, so the peak is at step 1 or 2; from
    # there the cost falls with every step as the temporal weight does.
    assert max(ahead) in ahead[:2]
    assert all(b < a for a, b in itertools.pairwise(ahead[1:]))
    assert ahead[-1] < 0.5 * ahead[0]
    assert cost_at(layer, spec, -1.0, 0.05) == 0.0  # nothing behind
    assert cost_at(layer, spec, 1.2, 2.0) == 0.0  # nothing far to the side
    # The fused grid carries it (no obstacles here), scaled by the prediction weight.
    np.testing.assert_allclose(cm.cost, 0.9 * layer, rtol=1e-6)
    assert cm.cost.max() < LETHAL


def test_constant_velocity_samples_also_decay_ahead() -> None:
    person = HumanState(
        id=1, position=np.zeros(2), velocity=np.array([1.2, 0.0]), stamp=0.0, dynamic=True
    )
    pred = PREDICTORS.build("constant_velocity").predict([person])
    builder = FusedCostmap()
    spec = builder.grid_spec(ORIGIN)
    layer = builder.build(EMPTY, np.eye(4), robot=ORIGIN, predictions=pred).layers["predictions"]
    near, mid, far = (cost_at(layer, spec, x, 0.05) for x in (0.5, 1.5, 2.9))
    assert near > mid > far > 0.0


def test_horizon_zero_gives_current_positions_only() -> None:
    opts = FusedCostmapOptions(horizon=0.0, sigma=0.2)
    builder = FusedCostmap(opts)
    spec = builder.grid_spec(ORIGIN)
    pred = straight_walker(speed=1.2)
    layer = builder.build(EMPTY, np.eye(4), robot=ORIGIN, predictions=pred).layers["predictions"]
    ys, xs = np.nonzero(layer > 1e-6)
    centres = np.c_[spec.origin[0] + (xs + 0.5) * 0.1, spec.origin[1] + (ys + 0.5) * 0.1]
    assert np.hypot(*(centres - 0.05).T).max() < 1.2  # within the smoothing kernel of (0, 0)
    assert cost_at(layer, spec, 0.05, 0.05) == layer.max()
    # A short horizon keeps the early steps only.
    short = prediction_layer(pred, spec, horizon=0.8, sigma=0.2)
    assert cost_at(short, spec, 0.45, 0.05) > 0.3  # step 1 at 0.48 m, weight 0.8
    assert cost_at(short, spec, 0.95, 0.05) > 0.0  # step 2 at 0.96 m, weight 0.1
    assert cost_at(short, spec, 2.85, 0.05) == 0.0  # step 6 is beyond the horizon


def test_empty_input_gives_free_grid() -> None:
    builder = FusedCostmap()
    for pred in (None, Predictions.empty()):
        cm = builder.build(
            EMPTY, np.eye(4), robot=Pose2D(3.0, -2.0, 1.0), predictions=pred, stamp=4.5
        )
        assert cm.shape == (200, 200) and cm.resolution == 0.1 and cm.stamp == 4.5
        assert set(cm.layers) == {"obstacles", "inflation", "predictions", "fused"}
        assert not cm.cost.any() and cm.cost.dtype == np.float32
        assert cm.extent[0] < 3.0 < cm.extent[1] and cm.extent[2] < -2.0 < cm.extent[3]


def test_non_finite_samples_and_points_do_not_propagate() -> None:
    pred = straight_walker()
    s = pred.samples.copy()
    s[0, :3, 2] = np.nan
    s[0, 3, 4] = np.inf
    bad = Predictions(ids=pred.ids, samples=s, dt=0.4, current=pred.current)
    pts = np.array([[np.nan, 1, 1], [2.05, 2.05, 1.0], [np.inf, 0, 0]], dtype=np.float32)
    cm = FusedCostmap().build(pts, np.eye(4), robot=ORIGIN, predictions=bad)
    assert np.isfinite(cm.cost).all() and cm.cost.max() == LETHAL
    assert cm.layers["obstacles"].sum() == 1.0


def test_lethal_stays_lethal_and_predictions_never_forbid() -> None:
    wall = np.c_[np.full(200, 1.05), np.linspace(-2, 2, 200), np.full(200, 1.0)].astype(np.float32)
    crowd = straight_walker(speed=0.0)  # a dense pile of samples right at (0, 0)
    opts = FusedCostmapOptions(prediction_weight=1.0, prediction_gain=100.0)
    cm = FusedCostmap(opts).build(wall, np.eye(4), robot=ORIGIN, predictions=crowd)
    lethal_before = cm.layers["inflation"] >= LETHAL
    np.testing.assert_array_equal(cm.lethal, lethal_before)
    assert cm.layers["predictions"].max() < 1.0
    np.testing.assert_array_equal(
        cm.cost, np.maximum(cm.layers["inflation"], cm.layers["predictions"])
    )


def test_fixed_window_from_registry_config() -> None:
    config = {
        "plugin": "fused",
        "mode": "fixed",
        "bounds": [-2, 14, -5, 5],
        "resolution": 0.2,
        "horizon": 1.2,
    }
    builder = COSTMAPS.build(config)
    assert isinstance(builder, CostmapBuilder)
    cm = builder.build(EMPTY, np.eye(4), robot=Pose2D(40.0, 0.0, 0.0))
    assert cm.shape == (50, 80) and cm.origin == (-2.0, -5.0)
    assert cm.extent == pytest.approx((-2.0, 14.0, -5.0, 5.0))


@pytest.mark.parametrize(
    "bad",
    [
        {"mode": "fixed"},
        {"mode": "spiral"},
        {"horizon": -0.4},
        {"z_min": 1.0, "z_max": 0.5},
        {"lethal_radius": 2.0},
        {"colour": "red"},
        {"resolution": "fine"},
    ],
)
def test_bad_config_is_refused(bad: dict[str, object]) -> None:
    with pytest.raises(ConfigError):
        COSTMAPS.build({"plugin": "fused", **bad})


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.4])
def test_obstacle_map_near_the_robot_equals_the_whole_one_there(yaw: float) -> None:
    # The sensor sits ahead of the robot centre, turned with it; points everywhere,
    # some on cell boundaries.
    rng = np.random.default_rng(5)
    robot = Pose2D(1.3, -0.4, yaw)
    T = robot.matrix4()
    T_sensor = np.eye(4)
    T_sensor[:3, 3] = [0.3, 0.0, 0.5]
    T = T @ T_sensor
    pts = rng.uniform([-12, -12, -0.6], [12, 12, 2.0], (40000, 3)).astype(np.float32)
    pts[:3000, :2] = np.round(pts[:3000, :2], 1)
    builder = FusedCostmap(FusedCostmapOptions())
    whole = builder.obstacle_map(pts, T, robot=robot).layers["obstacles"]
    near = 2.0
    part = builder.obstacle_map(pts, T, robot=robot, near=near)
    got = part.layers["obstacles"]
    assert np.array_equal(part.cost, got)
    res = part.resolution
    ox, oy = part.origin
    c0 = int(np.floor((robot.x - near - ox) / res)) - 2
    c1 = int(np.ceil((robot.x + near - ox) / res)) + 2
    r0 = int(np.floor((robot.y - near - oy) / res)) - 2
    r1 = int(np.ceil((robot.y + near - oy) / res)) + 2
    window = (slice(r0, r1), slice(c0, c1))
    assert whole[window].sum() > 100
    assert np.array_equal(got[window], whole[window])
    assert got.sum() < whole.sum()  # far points were left out
