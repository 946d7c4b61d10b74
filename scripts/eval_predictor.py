"""Best-of-20 ADE/FDE of the learned predictor beside constant velocity, on held-out crowds.

    python scripts/eval_predictor.py                  # 100 episodes, seeds 700000..700099
    python scripts/eval_predictor.py --noise 0.05     # with observation noise on the tracks
    python scripts/eval_predictor.py --sweep-cv       # also CV tuned on these very episodes

Every person of every episode is predicted once per second (2.8 s of track needed, 2.4 s
of future compared) through the public ``Predictor.predict`` with ``HumanState`` tracks.
The seeds are disjoint from training (0..N-1), the training script's held-out set
(500000+) and the unit test's (900000+). ``--sweep-cv`` reports the best constant-velocity
noise setting found on the evaluation episodes themselves: an optimistic bound for CV.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from navcore.prediction import PREDICTORS
from navcore.prediction.evaluation import DisplacementErrors, evaluate
from navcore.world.crowd import generate_episodes

EVAL_SEED0 = 700_000


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed0", type=int, default=EVAL_SEED0)
    ap.add_argument("--noise", type=float, default=0.0, help="observation noise std [m]")
    ap.add_argument("--weights", type=str, default="", help="checkpoint (default: shipped)")
    ap.add_argument("--sweep-cv", action="store_true")
    ap.add_argument("--json", type=Path, default=None, help="also write the table as JSON")
    args = ap.parse_args(argv)

    episodes = generate_episodes(range(args.seed0, args.seed0 + args.episodes))
    rows: dict[str, DisplacementErrors] = {}
    timing: dict[str, float] = {}
    for name, config in (
        ("constant_velocity", {"plugin": "constant_velocity"}),
        ("learned", {"plugin": "learned", "weights": args.weights}),
    ):
        predictor = PREDICTORS.build(config)
        t0 = time.perf_counter()
        rows[name] = evaluate(predictor, episodes, noise_std=args.noise)
        timing[name] = time.perf_counter() - t0
    if args.sweep_cv:
        best: tuple[float, str, DisplacementErrors] | None = None
        for speed_std in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6):
            for heading_std in (0.1, 0.2, 0.3, 0.4, 0.5):
                cv = PREDICTORS.build(
                    {
                        "plugin": "constant_velocity",
                        "speed_std": speed_std,
                        "heading_std": heading_std,
                    }
                )
                r = evaluate(cv, episodes, noise_std=args.noise)
                if best is None or r.ade + r.fde < best[0]:
                    best = (r.ade + r.fde, f"cv_best(speed {speed_std}, heading {heading_std})", r)
        assert best is not None
        rows[best[1]] = best[2]

    print(
        f"held-out crowd episodes: seeds {args.seed0}..{args.seed0 + args.episodes - 1}, "
        f"observation noise {args.noise} m, best-of-20, horizon 2.4 s"
    )
    print(f"{'method':44s} {'minADE [m]':>10s} {'minFDE [m]':>10s} {'windows':>8s}")
    for name, r in rows.items():
        print(f"{name:44s} {r.ade:10.3f} {r.fde:10.3f} {r.count:8d}")
    for name, t in timing.items():
        print(f"# {name}: {t:.1f} s for the evaluation")
    if args.json is not None:
        args.json.write_text(json.dumps({k: v.as_dict() for k, v in rows.items()}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
