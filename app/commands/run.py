"""``etiquette run``: one trial of the navigation stack in the simulator."""

from __future__ import annotations

import argparse
import json
import sys

from navcore.runner import SELECTOR_METHODS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="run one trial of the navigation stack in the simulator",
        description="Run one trial of the full stack (perception, prediction, costmap, "
        "multi-path planning, selection, ORCA) and print its metrics.",
    )
    p.add_argument("--scenario", required=True, help="scenario name or YAML file")
    p.add_argument("--selector", default="social", choices=SELECTOR_METHODS)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--config", help="navigation config YAML (merged over the defaults)")
    p.add_argument("--out", help="write the episode log, selections and annotated images here")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from app.commands.common import fail, print_metrics
    from navcore.errors import NavError
    from navcore.runner import run_trial

    try:
        result = run_trial(
            args.scenario, args.selector, seed=args.seed, config=args.config, out_dir=args.out
        )
    except (NavError, ValueError) as exc:
        return fail(exc)
    metrics = result.metrics.as_dict()
    if args.json:
        print(json.dumps(metrics))
    else:
        print(
            f"{result.scenario} / {result.method} / seed {result.seed}: "
            f"{len(result.selections)} selections, {result.wall_time:.1f} s wall"
        )
        print_metrics(metrics)
        if args.out:
            print(f"wrote {args.out}/episode.jsonl, selections.jsonl, selections/*.jpg")
    sys.stdout.flush()
    return 0
