"""The learned predictor's network: track encoder, attention over neighbours, latent decoder.

A small Social-GAN-style generator (Gupta et al., "Social GAN", CVPR 2018) without the
discriminator: an MLP encodes the person's own track, multi-head attention (Vaswani et al.
2017) pools the nearest agents, the robot among them, and a decoder turns the context plus
a Gaussian latent sample into a future. The decoder predicts per-step displacements that
are added to a constant-velocity rollout in the person's frame, so an untrained network
already predicts constant velocity. Trained with the variety (best-of-K) loss, different
latent samples spread over the plausible futures.
"""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn
from torch.nn import functional as F

from navcore.prediction.model_config import ModelConfig

__all__ = ["ModelConfig", "TrajectoryModel"]


def _run(seq: nn.Sequential, x: torch.Tensor) -> torch.Tensor:
    """``seq(x)`` for a Linear/ReLU stack, calling the functional ops directly: the same
    kernels on the same tensors, without the per-module call machinery (hooks, tracing
    checks), which costs more than the arithmetic of this small network."""
    for layer in seq:
        if isinstance(layer, nn.Linear):
            x = F.linear(x, layer.weight, layer.bias)
        else:
            x = torch.relu(x)
    return x


def _linear(layer: nn.Linear, x: torch.Tensor) -> torch.Tensor:
    return F.linear(x, layer.weight, layer.bias)


def _mlp(sizes: list[int], *, last_activation: bool = True) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(itertools.pairwise(sizes)):
        layers.append(nn.Linear(a, b))
        if last_activation or i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class TrajectoryModel(nn.Module):
    """(ego, neighbours, mask, speed, z) -> futures in the person's own frame."""

    times: torch.Tensor

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        c = self.config = config
        if c.hidden % c.heads:
            raise ValueError(f"hidden {c.hidden} is not divisible by heads {c.heads}")
        self.ego_encoder = _mlp([c.ego_dim, c.hidden, c.hidden])
        self.neighbour_encoder = _mlp([c.neighbour_dim, c.hidden, c.hidden])
        self.query = nn.Linear(c.hidden, c.hidden)
        self.key = nn.Linear(c.hidden, c.hidden)
        self.value = nn.Linear(c.hidden, c.hidden)
        # A learned "nobody" slot, so a person alone still attends to something.
        self.null_key = nn.Parameter(torch.zeros(c.hidden))
        self.null_value = nn.Parameter(torch.zeros(c.hidden))
        self.fuse = _mlp([2 * c.hidden, c.hidden])
        self.decoder = _mlp(
            [c.hidden + c.latent, c.decoder_hidden, c.decoder_hidden, 2 * c.pred_len],
            last_activation=False,
        )
        last = self.decoder[-1]
        assert isinstance(last, nn.Linear)
        nn.init.zeros_(last.weight)
        nn.init.zeros_(last.bias)
        times = torch.arange(1, c.pred_len + 1, dtype=torch.float32) * c.step
        self.register_buffer("times", times, persistent=False)

    def context(
        self, ego: torch.Tensor, neighbours: torch.Tensor, mask: torch.Tensor
    ) -> torch.Tensor:
        """(B, E), (B, M, F), (B, M) bool -> (B, hidden) scene context per person."""
        c = self.config
        b, m = mask.shape
        h = _run(self.ego_encoder, ego)
        nb = _run(self.neighbour_encoder, neighbours)
        dh = c.hidden // c.heads
        q = _linear(self.query, h).view(b, c.heads, 1, dh)
        k = torch.cat([self.null_key.expand(b, 1, -1), _linear(self.key, nb)], dim=1)
        v = torch.cat([self.null_value.expand(b, 1, -1), _linear(self.value, nb)], dim=1)
        k = k.view(b, m + 1, c.heads, dh).transpose(1, 2)
        v = v.view(b, m + 1, c.heads, dh).transpose(1, 2)
        scores = (q @ k.transpose(-1, -2)) / math.sqrt(dh)  # (B, H, 1, M + 1)
        keep = torch.cat([torch.ones(b, 1, dtype=torch.bool, device=mask.device), mask], dim=1)
        scores = scores.masked_fill(~keep[:, None, None, :], float("-inf"))
        pooled = (scores.softmax(dim=-1) @ v).reshape(b, c.hidden)
        return _run(self.fuse, torch.cat([h, pooled], dim=-1))

    def decode(self, context: torch.Tensor, speed: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """(B, hidden), (B,), (B, K, latent) -> (B, K, T, 2) positions relative to now, own frame."""
        c = self.config
        b, k = z.shape[:2]
        x = torch.cat([context[:, None, :].expand(b, k, -1), z], dim=-1)
        steps = _run(self.decoder, x).view(b, k, c.pred_len, 2)
        cv = torch.zeros(b, 1, c.pred_len, 2, dtype=steps.dtype, device=steps.device)
        cv[..., 0] = speed[:, None, None] * self.times
        return cv + torch.cumsum(steps, dim=2)

    def forward(
        self,
        ego: torch.Tensor,
        neighbours: torch.Tensor,
        mask: torch.Tensor,
        speed: torch.Tensor,
        z: torch.Tensor,
    ) -> torch.Tensor:
        return self.decode(self.context(ego, neighbours, mask), speed, z)
