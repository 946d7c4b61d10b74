"""The learned predictor with the shipped weights: loading, outputs, seeds, and beating CV."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import torch

from navcore.errors import ConfigError, MissingDependency
from navcore.prediction import (
    DEFAULT_WEIGHTS,
    PREDICTORS,
    AgentState,
    LearnedOptions,
    LearnedPredictor,
    load_model,
)
from navcore.prediction.evaluation import evaluate, people_at
from navcore.prediction.learned import save_checkpoint
from navcore.prediction.model import ModelConfig, TrajectoryModel
from navcore.types import HumanState
from navcore.world.crowd import generate_episodes

HELD_OUT = range(900_000, 900_003)  # disjoint from training (0..) and the script's held-out sets


@pytest.fixture(scope="module")
def episodes():
    return generate_episodes(HELD_OUT)


def test_shipped_weights_exist_and_are_small() -> None:
    assert DEFAULT_WEIGHTS.is_file()
    assert DEFAULT_WEIGHTS.stat().st_size < 3_000_000
    assert DEFAULT_WEIGHTS.with_suffix(".json").is_file()


def test_predicts_finite_samples_of_the_right_shape(episodes) -> None:
    people, robot = people_at(episodes[0], 100)
    still = HumanState(
        id=99, position=np.array([1.0, 2.0]), velocity=np.zeros(2), stamp=10.0, dynamic=False
    )
    pred = PREDICTORS.build("learned").predict([*people, still], robot=robot, stamp=10.0)
    n = len(people) + 1
    assert pred.samples.shape == (n, 20, 6, 2) and pred.samples.dtype == np.float32
    assert np.isfinite(pred.samples).all()
    assert pred.ids[-1] == 99 and pred.dt == pytest.approx(0.4)
    np.testing.assert_array_equal(pred.samples[-1], np.broadcast_to([1.0, 2.0], (20, 6, 2)))
    # Futures start near the current position and the samples differ from each other.
    first = np.linalg.norm(pred.samples[:-1, :, 0] - pred.current[:-1, None], axis=-1)
    assert first.max() < 1.5
    assert pred.samples[:-1, :, -1].std(axis=1).mean() > 0.05


def test_same_seed_same_samples(episodes) -> None:
    people, robot = people_at(episodes[1], 80)
    a = PREDICTORS.build({"plugin": "learned", "seed": 2}).predict(people, robot=robot)
    b = PREDICTORS.build({"plugin": "learned", "seed": 2}).predict(people, robot=robot)
    c = PREDICTORS.build({"plugin": "learned", "seed": 3}).predict(people, robot=robot)
    np.testing.assert_array_equal(a.samples, b.samples)
    assert not np.array_equal(a.samples, c.samples)


def test_the_robot_is_one_of_the_agents_it_attends_to() -> None:
    stamps = np.arange(0.0, 3.01, 0.1)
    hist = np.c_[1.2 * stamps, np.zeros_like(stamps)]  # walking +x at 1.2 m/s
    person = HumanState(
        id=0,
        position=hist[-1],
        velocity=np.array([1.2, 0.0]),
        stamp=3.0,
        dynamic=True,
        history=hist,
        history_stamps=stamps,
    )
    p = LearnedPredictor(LearnedOptions(num_samples=200))
    alone = p.predict([person])
    p.reset()
    robot = AgentState(position=hist[-1] + [1.5, 0.0], velocity=np.array([-0.6, 0.0]))
    facing_robot = p.predict([person], robot=robot)
    # Heading into a robot coming the other way: the person's futures change.
    moved = np.abs(alone.samples.mean(axis=1) - facing_robot.samples.mean(axis=1)).max()
    assert moved > 0.05


def test_beats_constant_velocity_on_held_out_episodes(episodes) -> None:
    learned = evaluate(PREDICTORS.build("learned"), episodes)
    cv = evaluate(PREDICTORS.build("constant_velocity"), episodes)
    assert learned.count == cv.count > 200
    assert learned.ade < cv.ade and learned.fde < cv.fde


def test_shorter_horizon_and_too_long_horizon() -> None:
    p = PREDICTORS.build({"plugin": "learned", "horizon": 1.2, "num_samples": 5})
    still = HumanState(
        id=1, position=np.zeros(2), velocity=np.array([0.5, 0.0]), stamp=0.0, dynamic=True
    )
    assert p.predict([still]).samples.shape == (1, 5, 3, 2)
    with pytest.raises(ConfigError):
        PREDICTORS.build({"plugin": "learned", "horizon": 3.2})


def test_missing_weights_name_the_file(tmp_path: Path) -> None:
    missing = tmp_path / "nothing_here.pt"
    with pytest.raises(MissingDependency, match=re.escape(str(missing))):
        PREDICTORS.build({"plugin": "learned", "weights": str(missing)})


def test_incompatible_weights_name_the_file(tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match=re.escape(str(garbage))):
        load_model(garbage)
    other = tmp_path / "other.pt"
    torch.save({"state_dict": {}}, other)
    with pytest.raises(ConfigError, match=re.escape(str(other))):
        load_model(other)
    # Right format, wrong shapes: a checkpoint whose config disagrees with its tensors.
    model = TrajectoryModel(ModelConfig(ego_dim=39, neighbour_dim=7, hidden=32, heads=4))
    wrong = tmp_path / "wrong_shapes.pt"
    save_checkpoint(model, wrong)
    ckpt = torch.load(wrong, weights_only=True)
    ckpt["config"]["hidden"] = 64
    torch.save(ckpt, wrong)
    with pytest.raises(ConfigError, match=re.escape(str(wrong))):
        load_model(wrong)
    # The numpy back end's own reader refuses them alike.
    for bad in (garbage, other, wrong):
        with pytest.raises(ConfigError, match=re.escape(str(bad))):
            PREDICTORS.build({"plugin": "learned", "weights": str(bad)})


def test_forward_equals_calling_the_modules() -> None:
    # forward runs the Linear/ReLU stacks through the functional ops (no per-module call
    # overhead); it must give exactly what calling the modules themselves gives.
    model = load_model()
    c = model.config
    g = torch.Generator().manual_seed(5)
    b, m = 3, 8
    ego = torch.randn((b, c.ego_dim), generator=g)
    nb = torch.randn((b, m, c.neighbour_dim), generator=g)
    mask = torch.rand((b, m), generator=g) > 0.4
    speed = torch.rand(b, generator=g)
    z = torch.randn((b, 20, c.latent), generator=g)

    def by_modules() -> torch.Tensor:
        h = model.ego_encoder(ego)
        n = model.neighbour_encoder(nb)
        dh = c.hidden // c.heads
        q = model.query(h).view(b, c.heads, 1, dh)
        k = torch.cat([model.null_key.expand(b, 1, -1), model.key(n)], dim=1)
        v = torch.cat([model.null_value.expand(b, 1, -1), model.value(n)], dim=1)
        k = k.view(b, m + 1, c.heads, dh).transpose(1, 2)
        v = v.view(b, m + 1, c.heads, dh).transpose(1, 2)
        scores = (q @ k.transpose(-1, -2)) / math.sqrt(dh)
        keep = torch.cat([torch.ones(b, 1, dtype=torch.bool), mask], dim=1)
        scores = scores.masked_fill(~keep[:, None, None, :], float("-inf"))
        pooled = (scores.softmax(dim=-1) @ v).reshape(b, c.hidden)
        ctx = model.fuse(torch.cat([h, pooled], dim=-1))
        x = torch.cat([ctx[:, None, :].expand(b, 20, -1), z], dim=-1)
        steps = model.decoder(x).view(b, 20, c.pred_len, 2)
        cv = torch.zeros(b, 1, c.pred_len, 2)
        cv[..., 0] = speed[:, None, None] * model.times
        return cv + torch.cumsum(steps, dim=2)

    with torch.inference_mode():
        got = model(ego, nb, mask, speed, z)
        want = by_modules()
    assert got.shape == (b, 20, c.pred_len, 2)
    assert torch.equal(got, want)
    # and with autograd (training) the same values
    got_grad = model(ego, nb, mask, speed, z)
    assert torch.equal(got_grad.detach(), want)


def test_checkpoint_read_without_torch_equals_torch_load(tmp_path: Path) -> None:
    from navcore.prediction.numpy_model import read_checkpoint

    ours = read_checkpoint(DEFAULT_WEIGHTS)
    theirs = torch.load(DEFAULT_WEIGHTS, map_location="cpu", weights_only=True)
    assert {k: v for k, v in ours.items() if k != "state_dict"} == {
        k: v for k, v in theirs.items() if k != "state_dict"
    }
    assert list(ours["state_dict"]) == list(theirs["state_dict"])
    for name, t in theirs["state_dict"].items():
        a = ours["state_dict"][name]
        assert a.dtype == np.float32 and a.shape == tuple(t.shape)
        np.testing.assert_array_equal(a, t.numpy())
    # A transposed (non-contiguous) tensor comes back with its own layout.
    path = tmp_path / "strided.pt"
    w = torch.arange(12, dtype=torch.float32).reshape(3, 4)
    torch.save({"w": w.t(), "n": [1, 2.5, "x"]}, path)
    back = read_checkpoint(path)
    np.testing.assert_array_equal(back["w"], w.t().numpy())
    assert back["n"] == [1, 2.5, "x"]


def test_numpy_network_equals_the_torch_module_to_float32_rounding() -> None:
    from navcore.prediction import load_numpy_model

    model, net = load_model(), load_numpy_model()
    c = model.config
    b, m = 7, 8
    g = torch.Generator().manual_seed(11)
    ego = torch.randn((b, c.ego_dim), generator=g)
    nb = torch.randn((b, m, c.neighbour_dim), generator=g)
    mask = torch.rand((b, m), generator=g) > 0.4
    mask[0] = False  # someone alone: only the null slot
    speed = torch.rand(b, generator=g)
    z = torch.randn((b, 20, c.latent), generator=g)
    with torch.inference_mode():
        want = model(ego, nb, mask, speed, z).numpy()
    got = net(ego.numpy(), nb.numpy(), mask.numpy(), speed.numpy(), z.numpy())
    assert got.dtype == np.float32 and got.shape == want.shape
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)


def test_both_back_ends_predict_alike_given_the_same_latent_samples(episodes) -> None:
    people, robot = people_at(episodes[0], 100)
    a = LearnedPredictor(LearnedOptions(backend="numpy", seed=4))
    b = LearnedPredictor(LearnedOptions(backend="torch", seed=4))
    z = b._latent(sum(p.dynamic for p in people))
    b.reset()
    a._latent = lambda n: z.numpy()  # type: ignore[method-assign]
    pa, pb = a.predict(people, robot=robot), b.predict(people, robot=robot)
    np.testing.assert_allclose(pa.samples, pb.samples, atol=1e-4)


def test_the_numpy_back_end_never_imports_torch() -> None:
    import subprocess
    import sys

    code = (
        "import sys, numpy as np\n"
        "from navcore.prediction import PREDICTORS\n"
        "from navcore.types import HumanState\n"
        "p = PREDICTORS.build({'plugin': 'learned', 'backend': 'numpy'})\n"
        "h = HumanState(id=1, position=np.zeros(2), velocity=np.array([0.5, 0.0]),"
        " stamp=0.0, dynamic=True)\n"
        "assert p.predict([h]).samples.shape == (1, 20, 6, 2)\n"
        "print('torch' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_unknown_back_end_is_refused() -> None:
    with pytest.raises((ConfigError, ValueError)):
        PREDICTORS.build({"plugin": "learned", "backend": "jax"})
