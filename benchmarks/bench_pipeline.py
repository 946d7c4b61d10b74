"""NavStack speed in the simulator: per-tick stage times and whole trials (issue 8).

Run: ``taskset -c 1 python -m benchmarks.bench_pipeline [--scenarios ...] [--seed 0]``.

For each scenario one trial runs with the ``social`` selector from simulated sensors
(perception, learned prediction, fused costmap, multi-path planning at 2 Hz, ORCA). Per
tick the stack's own stage timings are split into

- ticks without a replan: perception + prediction + costmap + control (target <= 20 ms
  median);
- ticks with a replan: the same plus planning (target <= 40 ms median);

the selector's own time is left out (it runs asynchronously for a VLM). A whole trial is
timed with the simulator included: the set-up (building the stack: the learned model's
weights, the first tick's imports) and the loop from the first tick to the goal apart; the
loop is also scaled to 90 s of simulated time (a trial that reaches its goal earlier is
shorter), and set-up plus that is compared with the target of 10 s on one core.
CPU time (``time.process_time``) is printed beside wall time because a shared machine
preempts long calls; ``90s cpu`` is the same estimate from CPU time. The host itself runs
at varying speed (the same code 30-50 % slower at times): the run prints how long
``sum(range(10**7))`` takes at its start and end, and ``--repeat N`` runs each scenario N
times and counts the fastest loop (with the set-up of the first trial, which holds the
imports in a fresh process).

Predictions and the full costmap are made on planning ticks and at the planning rate (see
``navcore.pipeline``); ``--predict-every-tick`` makes them on every tick, as before.

The learned predictor runs its numpy back end (the default: torch is never imported);
``--predictor-backend torch`` runs the same network under torch, whose import (about 2 s)
then becomes most of the first scenario's set-up. Run each in a fresh process: once
imported, torch costs nothing more.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from typing import Any

from navcore.runner import run_trial
from navcore.world import scenario_names

TICK_TARGET_MS = 20.0
REPLAN_TARGET_MS = 40.0
TRIAL_TARGET_S = 10.0
STAGES = ("perception", "prediction", "costmap", "control")


def host_speed() -> float:
    """Seconds for ``sum(range(10**7))``, best of 3: how fast the host runs right now."""
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        sum(range(10**7))
        best = min(best, time.perf_counter() - t0)
    return best


def one_trial(
    name: str, args: argparse.Namespace, config: dict, stage_ms: dict[str, list[float]]
) -> dict[str, float | list[float]]:
    """One trial with the stack's stage timings split into plain and replanning ticks."""
    plain: list[float] = []
    replan: list[float] = []
    last_stamp = [0.0]
    first = [0.0, 0.0]

    def on_tick(tick: Any) -> None:
        if not first[0]:
            first[0], first[1] = time.perf_counter(), time.process_time()
        t = tick.timings
        base = sum(t.get(s, 0.0) for s in STAGES)
        for s in stage_ms:
            if s in t:
                stage_ms[s].append(t[s])
        if tick.replanned:
            replan.append(base + t.get("planning", 0.0))
        else:
            plain.append(base)
        last_stamp[0] = tick.stamp

    wall0, cpu0 = time.perf_counter(), time.process_time()
    result = run_trial(
        name,
        "social",
        seed=args.seed,
        config=config,
        on_tick=on_tick,
        predict_every_tick=args.predict_every_tick,
    )
    return {
        "ticks": result.ticks,
        "plain": plain,
        "replan": replan,
        "sim": max(last_stamp[0], 1e-6),
        "wall": time.perf_counter() - wall0,
        "cpu": time.process_time() - cpu0,
        "setup": first[0] - wall0,
        "setup_cpu": first[1] - cpu0,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="*", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--predict-every-tick", action="store_true")
    ap.add_argument("--predictor-backend", choices=("numpy", "torch"), default="numpy")
    ap.add_argument(
        "--repeat", type=int, default=1, help="trials per scenario; the fastest loop counts"
    )
    args = ap.parse_args(argv)
    config = {"prediction": {"plugin": "learned", "backend": args.predictor_backend}}
    names = args.scenarios or scenario_names()

    host0 = host_speed()
    print(f"host: sum(range(10**7)) takes {host0:.3f} s now")
    print(
        f"{'scenario':<14} {'ticks':>5} {'tick ms':>8} {'replan ms':>9} "
        f"{'sim s':>6} {'wall s':>7} {'cpu s':>6} {'setup s':>7} {'90s est':>7} {'90s cpu':>7}"
    )
    all_plain: list[float] = []
    all_replan: list[float] = []
    scaled: list[float] = []
    scaled_cpu: list[float] = []
    stage_ms: dict[str, list[float]] = {s: [] for s in (*STAGES, "planning", "selection")}
    for name in names:
        runs = [one_trial(name, args, config, stage_ms) for _ in range(max(args.repeat, 1))]
        # The set-up of the scenario's first trial (in a fresh process it holds the
        # imports), the loop of the fastest one.
        setup, setup_cpu = float(runs[0]["setup"]), float(runs[0]["setup_cpu"])
        r = min(runs, key=lambda r: float(r["wall"]) - float(r["setup"]))
        wall, cpu, sim_s = float(r["wall"]), float(r["cpu"]), float(r["sim"])
        loop, loop_cpu = wall - float(r["setup"]), cpu - float(r["setup_cpu"])
        per90 = setup + loop * 90.0 / sim_s
        per90_cpu = setup_cpu + loop_cpu * 90.0 / sim_s
        scaled.append(per90)
        scaled_cpu.append(per90_cpu)
        plain, replan = list(r["plain"]), list(r["replan"])  # type: ignore[arg-type]
        all_plain += plain
        all_replan += replan
        print(
            f"{name:<14} {r['ticks']:>5} {statistics.median(plain):>8.2f} "
            f"{statistics.median(replan) if replan else float('nan'):>9.2f} "
            f"{sim_s:>6.1f} {wall:>7.2f} {cpu:>6.2f} {setup:>7.2f} {per90:>7.2f} "
            f"{per90_cpu:>7.2f}",
            flush=True,
        )

    med_plain = statistics.median(all_plain)
    med_replan = statistics.median(all_replan) if all_replan else float("nan")
    worst = max(scaled)
    print()
    print(
        "median stage times over all ticks [ms]: "
        + ", ".join(f"{s} {statistics.median(v):.2f}" for s, v in stage_ms.items() if v)
    )
    print(
        f"tick without replan: median {med_plain:.2f} ms  (target <= {TICK_TARGET_MS:.0f}; "
        f"{med_plain / TICK_TARGET_MS:.2f} of target)"
    )
    print(
        f"tick with replan:    median {med_replan:.2f} ms  (target <= {REPLAN_TARGET_MS:.0f}; "
        f"{med_replan / REPLAN_TARGET_MS:.2f} of target)"
    )
    print(
        f"90 s trial, slowest scenario: {worst:.2f} s wall  (target <= {TRIAL_TARGET_S:.0f}; "
        f"{worst / TRIAL_TARGET_S:.2f} of target); from CPU time {max(scaled_cpu):.2f} s"
    )
    host1 = host_speed()
    print(
        f"host: sum(range(10**7)) takes {host1:.3f} s now ({host0:.3f} s at the start); "
        "the same code runs slower in proportion when the host is busy"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
