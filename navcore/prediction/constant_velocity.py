"""Constant-velocity prediction with sampled speed and heading noise.

The baseline every learned model must beat (Schöller et al., "What the constant velocity
model can teach us about pedestrian motion prediction", RA-L 2020): each sample keeps one
velocity for the whole horizon, the person's estimated speed plus Gaussian noise (clipped
at zero) along the estimated heading plus Gaussian noise. People slower than
``stationary_speed`` and pseudo-static people stay where they are.

The default noise (0.4 m/s, 0.3 rad) is the best best-of-20 ADE + FDE of a grid search
(speed 0.1..0.8 m/s, heading 0.2..0.7 rad) on the crowd training seeds 0..49, so the
learned model is compared with a tuned baseline.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from navcore.prediction.base import (
    HORIZON,
    NUM_SAMPLES,
    PREDICTORS,
    STEP,
    AgentState,
    current_positions,
    num_steps,
    stay_in_place,
)
from navcore.types import HumanState, Predictions


@dataclass(frozen=True)
class ConstantVelocityOptions:
    """Parameters of the constant-velocity predictor."""

    num_samples: int = NUM_SAMPLES
    horizon: float = HORIZON
    """[s]"""
    dt: float = STEP
    """[s]"""
    speed_std: float = 0.4
    """standard deviation of the sampled speed [m/s]"""
    heading_std: float = 0.3
    """standard deviation of the sampled heading [rad]"""
    stationary_speed: float = 0.05
    """people slower than this are predicted to stay [m/s]"""
    seed: int = 0
    """seed of the sampling; the same seed gives the same sequence of predictions"""

    def __post_init__(self) -> None:
        if self.num_samples < 1:
            raise ValueError(f"num_samples must be >= 1, got {self.num_samples}")
        num_steps(self.horizon, self.dt)
        if self.speed_std < 0.0 or self.heading_std < 0.0 or self.stationary_speed < 0.0:
            raise ValueError("noise levels and stationary_speed must be >= 0")


class ConstantVelocityPredictor:
    """Samples straight-line futures around each person's current velocity."""

    def __init__(self, options: ConstantVelocityOptions | None = None) -> None:
        self.options = options or ConstantVelocityOptions()
        self.steps = num_steps(self.options.horizon, self.options.dt)
        self._rng = np.random.default_rng(self.options.seed)

    def reset(self, seed: int | None = None) -> None:
        """Restart the random sequence (from ``seed``, else the configured one)."""
        self._rng = np.random.default_rng(self.options.seed if seed is None else seed)

    def skip(self, people: Sequence[HumanState]) -> None:
        """Draw and drop the noise ``predict(people)`` would draw (see the learned
        predictor's ``skip``)."""
        n, s = len(people), self.options.num_samples
        if n:
            self._rng.normal(0.0, self.options.speed_std, (n, s))
            self._rng.normal(0.0, self.options.heading_std, (n, s))

    def predict(
        self,
        people: Sequence[HumanState],
        *,
        robot: AgentState | None = None,
        stamp: float = 0.0,
    ) -> Predictions:
        """See ``Predictor.predict``; ``robot`` is not used by this model."""
        o = self.options
        current = current_positions(people)
        n, s, t = len(people), o.num_samples, self.steps
        samples = stay_in_place(current, s, t)
        if n:
            vel = np.stack([np.asarray(p.velocity, dtype=np.float64)[:2] for p in people])
            speed = np.hypot(vel[:, 0], vel[:, 1])
            dynamic = np.array([p.dynamic for p in people]) & (speed >= o.stationary_speed)
            # Draw for everyone so one person's status does not shift the others' noise.
            ds = self._rng.normal(0.0, o.speed_std, (n, s))
            dh = self._rng.normal(0.0, o.heading_std, (n, s))
            if dynamic.any():
                sp = np.maximum(speed[:, None] + ds, 0.0)
                hd = np.arctan2(vel[:, 1], vel[:, 0])[:, None] + dh
                v = np.stack([sp * np.cos(hd), sp * np.sin(hd)], axis=-1)  # (N, S, 2)
                times = o.dt * np.arange(1, t + 1)
                futures = current[:, None, None, :] + v[:, :, None, :] * times[None, None, :, None]
                samples[dynamic] = futures[dynamic].astype(np.float32)
        return Predictions(
            ids=tuple(int(p.id) for p in people),
            samples=samples,
            dt=o.dt,
            current=current,
            stamp=stamp,
        )


@PREDICTORS.register("constant_velocity", options=ConstantVelocityOptions)
def _build_constant_velocity(options: ConstantVelocityOptions) -> ConstantVelocityPredictor:
    return ConstantVelocityPredictor(options)
