"""The prediction stage's interface: people's states in, sampled futures out.

Defaults follow the paper: 20 samples per person over a 2.4 s horizon in 0.4 s steps; the
robot is one more agent the predictor may take into account (people react to it), but it
is never predicted itself, and only people go into the costmap.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from navcore.registry import Registry
from navcore.types import FloatArray, HumanState, Predictions

NUM_SAMPLES = 20
"""samples per person (paper)"""
HORIZON = 2.4
"""prediction horizon [s] (paper)"""
STEP = 0.4
"""prediction step [s] (paper)"""


@dataclass(frozen=True)
class AgentState:
    """A non-person agent the predictor should account for (the robot)."""

    position: FloatArray = field(default_factory=lambda: np.zeros(2))
    """(2,) map frame [m]"""
    velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    """(2,) map frame [m/s]"""


@runtime_checkable
class Predictor(Protocol):
    """Samples people's future positions."""

    def predict(
        self,
        people: Sequence[HumanState],
        *,
        robot: AgentState | None = None,
        stamp: float = 0.0,
    ) -> Predictions:
        """Predictions with ``samples`` (N, S, T, 2) in the map frame, rows in input order.

        Pseudo-static people (``dynamic`` False) stay at their current position in every
        sample.
        """
        ...


PREDICTORS: Registry[Predictor] = Registry("predictor")
"""config name -> predictor ("constant_velocity", "learned")"""


def num_steps(horizon: float, dt: float) -> int:
    """Steps of ``dt`` [s] in ``horizon`` [s]; refuses a horizon that is not a multiple."""
    if not (dt > 0.0 and horizon > 0.0):
        raise ValueError(f"need horizon > 0 and dt > 0 [s], got {horizon}, {dt}")
    n = round(horizon / dt)
    if n < 1 or not math.isclose(n * dt, horizon, abs_tol=1e-6):
        raise ValueError(f"horizon {horizon} s is not a whole number of {dt} s steps")
    return n


def current_positions(people: Sequence[HumanState]) -> FloatArray:
    """(N, 2) float64 current positions [m]."""
    if not people:
        return np.zeros((0, 2))
    return np.stack([np.asarray(p.position, dtype=np.float64)[:2] for p in people])


def stay_in_place(current: FloatArray, num_samples: int, steps: int) -> FloatArray:
    """(N, S, T, 2) float32 samples that all stay at ``current`` (N, 2)."""
    c = np.asarray(current, dtype=np.float32)[:, None, None, :]
    return np.broadcast_to(c, (len(current), num_samples, steps, 2)).copy()
