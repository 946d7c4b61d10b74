"""Prediction stage: people's states -> sampled futures (registry ``PREDICTORS``).

Built in: "constant_velocity" (sampled speed and heading noise) and "learned" (a small
attention network trained on simulated crowds; weights shipped in ``weights/``; run in
numpy by default, so torch is needed only to train it).
"""

from __future__ import annotations

from navcore.prediction.base import (
    HORIZON,
    NUM_SAMPLES,
    PREDICTORS,
    STEP,
    AgentState,
    Predictor,
)
from navcore.prediction.constant_velocity import ConstantVelocityOptions, ConstantVelocityPredictor
from navcore.prediction.learned import (
    DEFAULT_WEIGHTS,
    LearnedOptions,
    LearnedPredictor,
    load_model,
    load_numpy_model,
)

__all__ = [
    "DEFAULT_WEIGHTS",
    "HORIZON",
    "NUM_SAMPLES",
    "PREDICTORS",
    "STEP",
    "AgentState",
    "ConstantVelocityOptions",
    "ConstantVelocityPredictor",
    "LearnedOptions",
    "LearnedPredictor",
    "Predictor",
    "load_model",
    "load_numpy_model",
]
