"""Output helpers shared by the CLI commands."""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from typing import Any

METRIC_KEYS = (
    "nt",
    "psv",
    "tfp",
    "sit",
    "max_sir",
    "success",
    "collisions",
    "path_length",
    "min_gap",
)
METRIC_LABELS = {
    "nt": "NT [s]",
    "psv": "PSV [s]",
    "tfp": "TFP [s]",
    "sit": "SIT [s]",
    "max_sir": "Max SIR [%]",
    "success": "success",
    "collisions": "collisions",
    "path_length": "path length [m]",
    "min_gap": "min gap [m]",
}


def fmt(value: Any, digits: int = 2) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        return f"{value:.{digits}f}"
    if value is None:
        return "-"
    return str(value)


def print_metrics(metrics: Mapping[str, Any]) -> None:
    width = max(len(v) for v in METRIC_LABELS.values())
    for key in METRIC_KEYS:
        if key in metrics:
            print(f"  {METRIC_LABELS[key]:<{width}}  {fmt(metrics[key])}")


def fail(exc: BaseException) -> int:
    print(f"etiquette: error: {exc}", file=sys.stderr)
    return 2
