"""The learned predictor: the trained ``TrajectoryModel`` behind the ``Predictor`` protocol.

Weights are trained by ``scripts/train_predictor.py`` on ``navcore.world.crowd`` episodes
and shipped as ``navcore/prediction/weights/learned_predictor.pt`` (with a JSON of the
training settings and held-out metrics beside it). The model is loaded once per file and
cached. Pseudo-static people (``dynamic`` False) are not passed through the network: they
stay where they are.

Two back ends run the same network on the CPU (``LearnedOptions.backend``):

- ``numpy`` (default): the network in numpy float32 (``numpy_model``), its weights read
  from the checkpoint without torch, the latent samples from numpy's generator. torch is
  never imported, which saves about 2 s of set-up in every process that navigates (the
  import alone; a 90 s trial's whole budget is 10 s).
- ``torch``: the ``TrajectoryModel`` module under ``torch.inference_mode`` and torch's
  generator (training uses torch too). Table I was first published with it; the numpy
  back end's samples once boxed ``shortest`` in at queuing seed 1, which exposed two holes
  in the controller's footprint guard (fixed: see ``navcore.control.safety``).

For the same seed the two draw different latent samples, so their predictions differ as
two seeds do; given the same samples they agree to float32 rounding.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from navcore.errors import ConfigError, MissingDependency
from navcore.prediction.base import (
    HORIZON,
    NUM_SAMPLES,
    PREDICTORS,
    AgentState,
    current_positions,
    num_steps,
    stay_in_place,
)
from navcore.prediction.features import (
    EGO_DIM,
    MAX_NEIGHBOURS,
    NEIGHBOUR_DIM,
    NEIGHBOUR_RADIUS,
    OBS_LEN,
    POS_SCALE,
    resample_track,
    scene_features,
)
from navcore.prediction.model_config import ModelConfig
from navcore.prediction.numpy_model import NumpyTrajectoryModel, read_checkpoint
from navcore.types import HumanState, Predictions

if TYPE_CHECKING:
    from navcore.prediction.model import TrajectoryModel

WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"
DEFAULT_WEIGHTS = WEIGHTS_DIR / "learned_predictor.pt"
CHECKPOINT_FORMAT = "etiquette-trajectory-v1"
BACKENDS = ("numpy", "torch")


def feature_signature() -> dict[str, float | int]:
    """The feature encoding a checkpoint must have been trained with."""
    return {
        "obs_len": OBS_LEN,
        "ego_dim": EGO_DIM,
        "neighbour_dim": NEIGHBOUR_DIM,
        "max_neighbours": MAX_NEIGHBOURS,
        "neighbour_radius": NEIGHBOUR_RADIUS,
        "pos_scale": POS_SCALE,
    }


def save_checkpoint(
    model: TrajectoryModel, path: Path, extra: dict[str, Any] | None = None
) -> None:
    """Write the weights with everything ``load_model`` checks."""
    import torch

    state = {k: v.detach().cpu() for k, v in model.state_dict().items()}
    torch.save(
        {
            "format": CHECKPOINT_FORMAT,
            "config": model.config.to_dict(),
            "features": feature_signature(),
            "state_dict": state,
            "extra": extra or {},
        },
        path,
    )


def _check_checkpoint(ckpt: Any, path: str) -> None:
    if not isinstance(ckpt, dict) or ckpt.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError(
            f"not a learned-predictor checkpoint (expected format {CHECKPOINT_FORMAT!r})",
            source=path,
        )
    if ckpt.get("features") != feature_signature():
        raise ConfigError(
            f"weights were trained with features {ckpt.get('features')}, this code uses "
            f"{feature_signature()}; retrain with scripts/train_predictor.py",
            source=path,
        )


@functools.lru_cache(maxsize=4)
def _load_cached(path: str, mtime_ns: int, size: int) -> TrajectoryModel:
    del mtime_ns, size  # cache keys only: a rewritten file is loaded again
    import torch

    from navcore.prediction.model import TrajectoryModel

    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a bad file
        raise ConfigError(f"cannot read predictor weights: {exc}", source=path) from exc
    _check_checkpoint(ckpt, path)
    try:
        model = TrajectoryModel(ModelConfig(**ckpt["config"]))
        model.load_state_dict(ckpt["state_dict"], strict=True)
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise ConfigError(f"incompatible predictor weights: {exc}", source=path) from exc
    model.eval()
    return model


@functools.lru_cache(maxsize=4)
def _load_numpy_cached(path: str, mtime_ns: int, size: int) -> NumpyTrajectoryModel:
    del mtime_ns, size  # cache keys only: a rewritten file is loaded again
    try:
        ckpt = read_checkpoint(path)
    except Exception as exc:  # a damaged archive or pickle raises many kinds
        raise ConfigError(f"cannot read predictor weights: {exc}", source=path) from exc
    _check_checkpoint(ckpt, path)
    try:
        return NumpyTrajectoryModel(ModelConfig(**ckpt["config"]), dict(ckpt["state_dict"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"incompatible predictor weights: {exc}", source=path) from exc


def _weights_file(path: str | Path | None) -> tuple[str, int, int]:
    p = Path(path) if path else DEFAULT_WEIGHTS
    p = p.expanduser().resolve()
    if not p.is_file():
        raise MissingDependency(
            f"{p}: learned predictor weights not found; train them with "
            "`python scripts/train_predictor.py` or set predictor.weights"
        )
    st = p.stat()
    return str(p), st.st_mtime_ns, st.st_size


def load_model(path: str | Path | None = None) -> TrajectoryModel:
    """The torch model stored at ``path`` (default: the shipped weights), loaded once
    per file.

    Raises:
        MissingDependency: the file does not exist (the message names it).
        ConfigError: the file is not a compatible checkpoint (``source`` names it).
    """
    return _load_cached(*_weights_file(path))


def load_numpy_model(path: str | Path | None = None) -> NumpyTrajectoryModel:
    """As ``load_model``, the network for the numpy back end (torch is not imported)."""
    return _load_numpy_cached(*_weights_file(path))


@dataclass(frozen=True)
class LearnedOptions:
    """Parameters of the learned predictor."""

    weights: str = ""
    """checkpoint path; empty = the shipped weights"""
    num_samples: int = NUM_SAMPLES
    horizon: float = HORIZON
    """[s]; up to the horizon the model was trained for, in whole steps"""
    seed: int = 0
    """seed of the latent samples; the same seed gives the same sequence of predictions"""
    num_threads: int = 1
    """torch back end: intra-op threads (process-wide; 1 is fastest for this small model;
    0 = leave)"""
    backend: str = "numpy"
    """numpy (the network in numpy, torch never imported) | torch (module docstring)"""

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, not {self.backend!r}")
        if self.num_samples < 1:
            raise ValueError(f"num_samples must be >= 1, got {self.num_samples}")
        if self.num_threads < 0:
            raise ValueError(f"num_threads must be >= 0, got {self.num_threads}")


class LearnedPredictor:
    """Samples futures from the trained network; robot-aware through its attention."""

    def __init__(self, options: LearnedOptions | None = None) -> None:
        self.options = o = options or LearnedOptions()
        self.model: Any
        if o.backend == "torch":
            import torch

            self.model = load_model(o.weights or None)
            if o.num_threads > 0 and torch.get_num_threads() != o.num_threads:
                torch.set_num_threads(o.num_threads)
        else:
            self.model = load_numpy_model(o.weights or None)
        cfg = self.model.config
        self.dt = float(cfg.step)
        self.steps = num_steps(o.horizon, self.dt)
        if self.steps > cfg.pred_len:
            raise ConfigError(
                f"horizon {o.horizon} s exceeds the model's {cfg.pred_len * cfg.step:.1f} s",
                field="predictor.learned.horizon",
            )
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Restart the latent sample sequence (from ``seed``, else the configured one)."""
        seed = self.options.seed if seed is None else seed
        if self.options.backend == "torch":
            import torch

            self._gen: Any = torch.Generator().manual_seed(seed)
        else:
            self._gen = np.random.default_rng(seed)

    def _latent(self, n: int) -> Any:
        """(n, num_samples, latent) standard normal samples (a torch tensor for torch)."""
        shape = (n, self.options.num_samples, self.model.config.latent)
        if self.options.backend == "torch":
            import torch

            return torch.randn(shape, generator=self._gen)
        return self._gen.standard_normal(shape, dtype=np.float32)

    def skip(self, people: Sequence[HumanState]) -> None:
        """Draw and drop the latent samples ``predict(people)`` would draw, so that a
        caller predicting only on some ticks gets, on those, exactly the predictions of
        predicting on every tick."""
        n = sum(1 for p in people if p.dynamic)
        if n:
            self._latent(n)

    def predict(
        self,
        people: Sequence[HumanState],
        *,
        robot: AgentState | None = None,
        stamp: float = 0.0,
    ) -> Predictions:
        """See ``Predictor.predict``."""
        o = self.options
        current = current_positions(people)
        samples = stay_in_place(current, o.num_samples, self.steps)
        dynamic = np.array([p.dynamic for p in people], dtype=np.bool_)
        if dynamic.any():
            tracks = np.empty((len(people), OBS_LEN, 2))
            valid = np.empty((len(people), OBS_LEN), dtype=np.bool_)
            for i, person in enumerate(people):
                tracks[i], valid[i] = resample_track(person, step=self.dt)
            feats = scene_features(
                tracks,
                valid,
                robot_position=None if robot is None else robot.position,
                robot_velocity=None if robot is None else robot.velocity,
                step=self.dt,
            )
            idx = np.flatnonzero(dynamic)
            if o.backend == "torch":
                import torch

                with torch.inference_mode():
                    own = self.model(
                        torch.from_numpy(feats.ego[idx]),
                        torch.from_numpy(feats.neighbours[idx]),
                        torch.from_numpy(feats.neighbour_mask[idx]),
                        torch.from_numpy(feats.speed[idx]),
                        self._latent(len(idx)),
                    )[:, :, : self.steps].numpy()
            else:
                own = self.model(
                    feats.ego[idx],
                    feats.neighbours[idx],
                    feats.neighbour_mask[idx],
                    feats.speed[idx],
                    self._latent(len(idx)),
                )[:, :, : self.steps]
            rot = feats.rotation[idx]  # own -> map
            fut = np.einsum("nij,nstj->nsti", rot, own) + feats.origin[idx][:, None, None, :]
            samples[idx] = fut.astype(np.float32)
        return Predictions(
            ids=tuple(int(p.id) for p in people),
            samples=samples,
            dt=self.dt,
            current=current,
            stamp=stamp,
        )


@PREDICTORS.register("learned", options=LearnedOptions)
def _build_learned(options: LearnedOptions) -> LearnedPredictor:
    return LearnedPredictor(options)
