"""``etiquette table``: the paper's Table I in simulation.

For every scenario and method, runs ``--trials`` seeded trials (in parallel processes) and
reports NT, PSV, TFP, SIT and Max SIR averaged over them (NT is 90 s when the goal is not
reached), with the success rate and collisions, as a Markdown table and a CSV file.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from navcore.runner import METHODS

TABLE_KEYS = ("nt", "psv", "tfp", "sit", "max_sir")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "table",
        help="reproduce the paper's Table I in simulation",
        description="Run every scenario x method for several seeds and tabulate the metrics.",
    )
    p.add_argument("--scenarios", nargs="+", default=None, help="default: all four")
    p.add_argument(
        "--selectors",
        "--methods",
        dest="methods",
        nargs="+",
        default=["straight", "shortest", "social", "oracle"],
        choices=METHODS,
        help="methods to compare (straight = the straight driver)",
    )
    p.add_argument("--trials", type=int, default=3)
    p.add_argument("--jobs", type=int, default=None, help="parallel processes (default: CPUs)")
    p.add_argument("--config", help="navigation config YAML for the stack methods")
    p.add_argument("--out", default="table", help="folder for table.md, table.csv, trials.csv")
    p.set_defaults(func=main)


def _one(job: tuple[str, str, int, str | None]) -> dict[str, Any]:
    from navcore.runner import run_trial

    scenario, method, seed, config = job
    try:
        return run_trial(scenario, method, seed=seed, config=config).summary()
    except Exception as exc:  # reported in the table, the other trials go on
        return {"scenario": scenario, "method": method, "seed": seed, "error": repr(exc)}


def _progress(done: int, total: int, label: str, t0: float) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    eta = (time.perf_counter() - t0) / max(done, 1) * (total - done)
    bar = "#" * filled + "." * (width - filled)
    sys.stderr.write(f"\r[{bar}] {done}/{total} {label:<32} eta {eta:5.0f} s")
    sys.stderr.flush()


def aggregate(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["method"]), []).append(r)
    out = []
    for (scenario, method), rs in groups.items():
        ok = [r for r in rs if "error" not in r]
        agg: dict[str, Any] = {"scenario": scenario, "method": method, "trials": len(ok)}
        for k in TABLE_KEYS:
            agg[k] = sum(float(r[k]) for r in ok) / len(ok) if ok else float("nan")
        agg["success"] = sum(bool(r["success"]) for r in ok) / len(ok) if ok else 0.0
        agg["collisions"] = sum(int(r["collisions"]) for r in ok)
        agg["errors"] = len(rs) - len(ok)
        out.append(agg)
    return out


def markdown(agg: list[dict[str, Any]], scenarios: list[str], methods: list[str]) -> str:
    lines = []
    head = (
        "| method | " + " | ".join(f"{s} NT / PSV / TFP / SIT / Max SIR" for s in scenarios) + " |"
    )
    lines.append(head)
    lines.append("|" + "---|" * (len(scenarios) + 1))
    index = {(a["scenario"], a["method"]): a for a in agg}
    for m in methods:
        cells = []
        for s in scenarios:
            a = index.get((s, m))
            if a is None or not a["trials"]:
                cells.append("failed")
                continue
            cell = " / ".join(f"{a[k]:.2f}" for k in TABLE_KEYS)
            if a["success"] < 1.0:
                cell += f" ({a['success'] * 100:.0f}% success)"
            if a["collisions"]:
                cell += f" [{a['collisions']} coll.]"
            cells.append(cell)
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(args: argparse.Namespace) -> int:
    from navcore.world import list_scenarios

    scenarios = args.scenarios or [name for name, _ in list_scenarios()]
    jobs = [
        (s, m, seed, args.config)
        for s in scenarios
        for m in args.methods
        for seed in range(args.trials)
    ]
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(_one, j): j for j in jobs}
        for n, fut in enumerate(as_completed(futures), start=1):
            rows.append(fut.result())
            s, m, seed, _ = futures[fut]
            _progress(n, len(jobs), f"{s}/{m}/{seed}", t0)
    sys.stderr.write("\n")
    agg = aggregate(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    md = markdown(agg, scenarios, args.methods)
    (out / "table.md").write_text(md)
    with (out / "table.csv").open("w", newline="") as fh:
        w = csv.DictWriter(
            fh,
            fieldnames=[
                "scenario",
                "method",
                "trials",
                *TABLE_KEYS,
                "success",
                "collisions",
                "errors",
            ],
        )
        w.writeheader()
        w.writerows(agg)
    keys = sorted({k for r in rows for k in r})
    with (out / "trials.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(sorted(rows, key=lambda r: (r["scenario"], r["method"], r["seed"])))
    print(md)
    for r in rows:
        if "error" in r:
            print(
                f"error in {r['scenario']}/{r['method']}/{r['seed']}: {r['error']}", file=sys.stderr
            )
    print(f"wrote {out}/table.md, table.csv, trials.csv ({time.perf_counter() - t0:.0f} s)")
    return 0
