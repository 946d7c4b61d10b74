"""Run every benchmark in turn: ``python -m benchmarks [NAME ...]`` (``make bench``).

Each ``bench_<topic>`` module prints its figures against its targets and a reference
measured in the same run. Names select modules (``world``, ``pipeline``...); without names
all run, the server load benchmark last (it starts its own server process). Pin to one core
for comparable figures: ``taskset -c 1 python -m benchmarks``.
"""

from __future__ import annotations

import subprocess
import sys
import time

ORDER = (
    "world",
    "costmap",
    "prediction",
    "planning",
    "control",
    "perception",
    "selection",
    "pipeline",
    "server",
)


def main(argv: list[str]) -> int:
    names = argv or list(ORDER)
    unknown = [n for n in names if n not in ORDER]
    if unknown:
        print(f"unknown benchmark(s): {', '.join(unknown)} (known: {', '.join(ORDER)})")
        return 2
    failed = []
    for name in names:
        print(f"\n=== bench_{name} ===", flush=True)
        t0 = time.perf_counter()
        # one process per benchmark: no warm caches or threads carried from the previous one
        rc = subprocess.call([sys.executable, "-m", f"benchmarks.bench_{name}"])
        print(f"=== bench_{name}: {time.perf_counter() - t0:.1f} s, exit {rc} ===", flush=True)
        if rc:
            failed.append(name)
    if failed:
        print(f"failed: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
