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
preempts long calls; ``90s cpu`` is the same estimate from CPU time.

Predictions and the full costmap are made on planning ticks and at the planning rate (see
``navcore.pipeline``); ``--predict-every-tick`` makes them on every tick, as before.

The learned predictor runs its numpy back end (the default: torch is never imported);
``--predictor-backend torch`` runs the same network under torch, whose import (about 2 s)
then becomes most of the first scenario's set-up. Run each in a fresh process: once
imported, torch costs nothing more.
"""

from __future__ import annotations

import argparse
import statistics
import time

from navcore.runner import run_trial
from navcore.world import scenario_names

TICK_TARGET_MS = 20.0
REPLAN_TARGET_MS = 40.0
TRIAL_TARGET_S = 10.0
STAGES = ("perception", "prediction", "costmap", "control")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="*", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--predict-every-tick", action="store_true")
    ap.add_argument("--predictor-backend", choices=("numpy", "torch"), default="numpy")
    args = ap.parse_args(argv)
    config = {"prediction": {"plugin": "learned", "backend": args.predictor_backend}}
    names = args.scenarios or scenario_names()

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
        plain: list[float] = []
        replan: list[float] = []
        last_stamp = [0.0]
        first_tick = [0.0]
        first_cpu = [0.0]

        def on_tick(
            tick: object,
            plain: list[float] = plain,
            replan: list[float] = replan,
            last_stamp: list[float] = last_stamp,
            first_tick: list[float] = first_tick,
            first_cpu: list[float] = first_cpu,
        ) -> None:
            if not first_tick[0]:
                first_tick[0] = time.perf_counter()
                first_cpu[0] = time.process_time()
            t = tick.timings  # type: ignore[attr-defined]
            base = sum(t.get(s, 0.0) for s in STAGES)
            for s in stage_ms:
                if s in t:
                    stage_ms[s].append(t[s])
            if tick.replanned:  # type: ignore[attr-defined]
                replan.append(base + t.get("planning", 0.0))
            else:
                plain.append(base)
            last_stamp[0] = tick.stamp  # type: ignore[attr-defined]

        wall0, cpu0 = time.perf_counter(), time.process_time()
        result = run_trial(
            name,
            "social",
            seed=args.seed,
            config=config,
            on_tick=on_tick,
            predict_every_tick=args.predict_every_tick,
        )
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        sim_s = max(last_stamp[0], 1e-6)
        setup = first_tick[0] - wall0
        per90 = setup + (wall - setup) * 90.0 / sim_s
        setup_cpu = first_cpu[0] - cpu0
        per90_cpu = setup_cpu + (cpu - setup_cpu) * 90.0 / sim_s
        scaled.append(per90)
        scaled_cpu.append(per90_cpu)
        all_plain += plain
        all_replan += replan
        print(
            f"{name:<14} {result.ticks:>5} {statistics.median(plain):>8.2f} "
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
