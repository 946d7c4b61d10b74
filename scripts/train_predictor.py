"""Train the learned trajectory predictor on simulated crowds and ship its weights.

    python scripts/train_predictor.py            # defaults: about 10-15 min on 2 CPU cores

Data: ``navcore.world.crowd`` episodes from seeds 0..N-1 (walkers with goals, groups
side by side, stops, waiting, turns, a robot people make room for), cut into windows of
8 observed and 6 future positions at 0.4 s. Loss: the variety (best-of-K) loss of Social
GAN, the mean displacement of the best of K latent samples plus half its final
displacement. Everything is seeded; a rerun gives the same weights up to floating-point
non-determinism of multi-threaded kernels.

Writes ``navcore/prediction/weights/learned_predictor.pt`` and, beside it,
``learned_predictor.json`` with the settings, the training time and the held-out
best-of-20 ADE/FDE of the model and of constant velocity (seeds disjoint from training).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import torch

from navcore.prediction import PREDICTORS, LearnedOptions, LearnedPredictor
from navcore.prediction.dataset import WindowSet, episode_windows
from navcore.prediction.evaluation import evaluate
from navcore.prediction.features import EGO_DIM, NEIGHBOUR_DIM
from navcore.prediction.learned import DEFAULT_WEIGHTS, save_checkpoint
from navcore.prediction.model import ModelConfig, TrajectoryModel
from navcore.world.crowd import CrowdOptions, generate_episodes

HELD_OUT_SEED0 = 500_000
"""held-out episodes for the metrics in the JSON (eval_predictor uses 700_000+, tests 900_000+)"""


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--episodes", type=int, default=800, help="training episodes (seeds 0..N-1)")
    ap.add_argument("--held-out", type=int, default=40, help="held-out episodes for the metrics")
    ap.add_argument("--steps", type=int, default=20000, help="optimiser steps")
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--k", type=int, default=20, help="samples per window in the variety loss")
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--hidden", type=int, default=64)
    ap.add_argument("--latent", type=int, default=16)
    ap.add_argument("--short-track-prob", type=float, default=0.2)
    ap.add_argument("--noise-std", type=float, default=0.03, help="max observation noise [m]")
    ap.add_argument(
        "--mean-weight",
        type=float,
        default=0.0,
        help="weight of the all-samples error beside the best-of-K one (gathers samples)",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", type=Path, default=DEFAULT_WEIGHTS)
    return ap.parse_args(argv)


def build_windows(args: argparse.Namespace) -> WindowSet:
    rng = np.random.default_rng(args.seed)
    parts = []
    for ep in generate_episodes(range(args.episodes), CrowdOptions()):
        parts.append(
            episode_windows(
                ep,
                rng=rng,
                short_track_prob=args.short_track_prob,
                noise_std=float(rng.uniform(0.0, args.noise_std)),
            )
        )
    return WindowSet.concat(parts)


def variety_loss(pred: torch.Tensor, truth: torch.Tensor, mean_weight: float = 0.0) -> torch.Tensor:
    """Best-of-K loss (+ ``mean_weight`` x the error of all K): pred (B, K, T, 2), truth (B, T, 2)."""
    err = torch.linalg.vector_norm(pred - truth[:, None], dim=-1)  # (B, K, T)
    per_sample = err.mean(dim=-1) + 0.5 * err[..., -1]
    loss = per_sample.min(dim=1).values.mean()
    if mean_weight > 0.0:
        loss = loss + mean_weight * per_sample.mean()
    return loss


def train(args: argparse.Namespace, data: WindowSet) -> tuple[TrajectoryModel, list[float]]:
    torch.manual_seed(args.seed)
    cfg = ModelConfig(
        ego_dim=EGO_DIM,
        neighbour_dim=NEIGHBOUR_DIM,
        pred_len=int(data.future.shape[1]),
        hidden=args.hidden,
        latent=args.latent,
    )
    model = TrajectoryModel(cfg)
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda s: 0.05 + 0.95 * 0.5 * (1.0 + math.cos(math.pi * min(1.0, s / args.steps)))
    )
    ego = torch.from_numpy(data.ego)
    nb = torch.from_numpy(data.neighbours)
    mask = torch.from_numpy(data.neighbour_mask)
    speed = torch.from_numpy(data.speed)
    fut = torch.from_numpy(data.future)
    gen = torch.Generator().manual_seed(args.seed)
    losses: list[float] = []
    running = 0.0
    t0 = time.perf_counter()
    for step in range(1, args.steps + 1):
        idx = torch.randint(len(data), (args.batch,), generator=gen)
        z = torch.randn((args.batch, args.k, cfg.latent), generator=gen)
        pred = model(ego[idx], nb[idx], mask[idx], speed[idx], z)
        loss = variety_loss(pred, fut[idx], args.mean_weight)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
        opt.step()
        sched.step()
        running += float(loss)
        if step % 250 == 0:
            losses.append(running / 250)
            print(
                f"step {step:6d}  loss {running / 250:.4f}  {time.perf_counter() - t0:6.0f} s",
                file=sys.stderr,
                flush=True,
            )
            running = 0.0
    model.eval()
    return model, losses


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    t_start = time.perf_counter()
    data = build_windows(args)
    t_data = time.perf_counter() - t_start
    print(f"{len(data)} windows from {args.episodes} episodes in {t_data:.0f} s", file=sys.stderr)
    model, losses = train(args, data)
    t_train = time.perf_counter() - t_start - t_data
    args.out.parent.mkdir(parents=True, exist_ok=True)
    settings = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()}
    save_checkpoint(model, args.out, extra={"settings": settings})

    held_out = generate_episodes(range(HELD_OUT_SEED0, HELD_OUT_SEED0 + args.held_out))
    learned = evaluate(LearnedPredictor(LearnedOptions(weights=str(args.out))), held_out)
    cv = evaluate(PREDICTORS.build("constant_velocity"), held_out)
    learned_noisy = evaluate(
        LearnedPredictor(LearnedOptions(weights=str(args.out))), held_out, noise_std=0.05
    )
    cv_noisy = evaluate(PREDICTORS.build("constant_velocity"), held_out, noise_std=0.05)
    report = {
        "weights": args.out.name,
        "weights_bytes": args.out.stat().st_size,
        "parameters": sum(p.numel() for p in model.parameters()),
        "model": model.config.to_dict(),
        "crowd": dataclasses.asdict(CrowdOptions()),
        "settings": settings,
        "windows": len(data),
        "data_seconds": round(t_data, 1),
        "train_seconds": round(t_train, 1),
        "torch": torch.__version__,
        "loss_every_250_steps": [round(x, 4) for x in losses],
        "held_out": {
            "seeds": [HELD_OUT_SEED0, HELD_OUT_SEED0 + args.held_out - 1],
            "metric": "best-of-20 ADE/FDE [m], every person every 1.0 s, horizon 2.4 s",
            "learned": learned.as_dict(),
            "constant_velocity": cv.as_dict(),
            "learned_noise_0.05": learned_noisy.as_dict(),
            "constant_velocity_noise_0.05": cv_noisy.as_dict(),
        },
    }
    args.out.with_suffix(".json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report["held_out"], indent=2))
    print(f"training {t_train:.0f} s, data {t_data:.0f} s, weights {report['weights_bytes']} bytes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
