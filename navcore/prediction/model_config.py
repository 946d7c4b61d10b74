"""The learned predictor's network shape (stored with its weights); torch-free."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class ModelConfig:
    """Network shape; stored with the weights."""

    ego_dim: int
    neighbour_dim: int
    pred_len: int = 6
    step: float = 0.4
    """[s]"""
    hidden: int = 64
    heads: int = 4
    latent: int = 16
    decoder_hidden: int = 128

    def to_dict(self) -> dict[str, float | int]:
        return asdict(self)
