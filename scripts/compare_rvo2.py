"""Compare navcore's ORCA (plain 1/2 rule) with the reference RVO2 (pyrvo) on random scenes.

Usage: ``python scripts/compare_rvo2.py [--scenes 1000] [--seed 0] [--tol 1e-3]``

Every agent of every scene is compared (each agent in turn is "the robot"). Prints the
largest ORCA-line difference, the largest new-velocity difference (overall and on feasible
LPs), how many scenes agree within the tolerance on every agent, and each disagreement
with its classification (see ``navcore.control.reference.AgentComparison``). Exit status
1 when a disagreement is not an ill-conditioned infeasible case.
"""

from __future__ import annotations

import argparse
import sys

from navcore.control.reference import compare_random_scenes


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tol", type=float, default=1e-3, help="agreement tolerance [m/s]")
    args = ap.parse_args(argv)

    results = compare_random_scenes(args.scenes, seed=args.seed)
    flat = [a for scene in results for a in scene]
    agree = sum(all(a.error <= args.tol for a in scene) for scene in results)
    feasible = [a.error for a in flat if a.feasible]
    print(f"scenes: {len(results)}, agent velocities compared: {len(flat)}")
    print(f"max ORCA line difference: {max(a.line_error for a in flat):.3g}")
    print(f"max |v_ours - v_rvo2|, feasible LPs ({len(feasible)}): {max(feasible):.3g} m/s")
    print(f"max |v_ours - v_rvo2|, all: {max(a.error for a in flat):.3g} m/s")
    print(f"scenes agreeing within {args.tol:g} m/s on every agent: {agree} / {len(results)}")
    bad = [(k, a) for k, scene in enumerate(results) for a in scene if a.error > args.tol]
    unexplained = 0
    for k, a in bad:
        kind = "ill-conditioned 3-D fallback" if a.roundoff_case else "UNEXPLAINED"
        unexplained += not a.roundoff_case
        print(
            f"  scene {k}: error {a.error:.4f} m/s, {kind}; largest violation ours "
            f"{a.our_violation:.6f} vs RVO2 {a.rvo2_violation:.6f}, RVO2 beyond its speed "
            f"limit by {a.rvo2_speed_excess:+.2e} m/s"
        )
    return 1 if unexplained else 0


if __name__ == "__main__":
    sys.exit(main())
