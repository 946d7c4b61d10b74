"""``etiquette sim``: run a scenario with a simulator driver (no navigation stack).

``--driver straight`` is the no-social-awareness baseline: it drives straight at the goal
and only brakes for what is in its way. The metrics are printed as a table, or as one
JSON object with ``--json``; ``--out DIR`` writes ``episode.jsonl`` (the episode log),
``metrics.json`` and the camera frames at 1 Hz (``frames/t000.png``...).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sim",
        help="run a scenario with a simple driver and print its social metrics",
        description="Run one simulated episode with a driver that needs no navigation "
        "stack (straight: heads for the goal, brakes rather than collides).",
    )
    p.add_argument("--scenario", required=True, help="scenario name or YAML file")
    p.add_argument("--driver", default="straight", help="driver name (default: straight)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="write the episode log, metrics and 1 Hz camera frames here")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.set_defaults(func=main)


class _FrameSaver:
    """Saves one camera frame per second of simulated time as PNG."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.next_t = 0.0
        self.count = 0
        folder.mkdir(parents=True, exist_ok=True)

    def __call__(self, frame: Any, info: dict[str, Any]) -> None:
        import cv2

        if frame.image is None or frame.image_stamp is None:
            return
        if frame.image_stamp + 1e-6 < self.next_t:
            return
        name = self.folder / f"t{round(frame.image_stamp):03d}.png"
        cv2.imwrite(str(name), cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR))
        self.count += 1
        self.next_t = round(frame.image_stamp) + 1.0


def main(args: argparse.Namespace) -> int:
    from app.commands.common import fail, print_metrics
    from navcore.errors import NavError
    from navcore.metrics import compute_metrics
    from navcore.world import DRIVERS, SimConfig, Simulator, load_scenario, run_episode

    out = Path(args.out) if args.out else None
    try:
        scenario = load_scenario(args.scenario)
        # The camera is only needed for the saved frames (at 1 Hz).
        sim = Simulator(scenario, SimConfig(camera_rate=1.0 if out else 0.0), seed=args.seed)
        driver = DRIVERS.build(args.driver)
        saver = _FrameSaver(out / "frames") if out else None
        result = run_episode(sim, driver, seed=args.seed, on_step=saver)
    except NavError as exc:
        return fail(exc)
    metrics = compute_metrics(result.log).as_dict()
    if out is not None:
        result.log.write(out / "episode.jsonl")
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if args.json:
        print(json.dumps(metrics))
    else:
        print(
            f"{scenario.name} / {args.driver} / seed {args.seed}: "
            f"{result.steps} steps, {result.wall_time:.1f} s wall"
        )
        print_metrics(metrics)
        if out is not None:
            n = saver.count if saver else 0
            print(f"wrote {out}/episode.jsonl, metrics.json and {n} frames in {out}/frames")
    sys.stdout.flush()
    return 0
