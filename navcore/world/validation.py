"""Typed field access for data files: every failure names the file, the field path
(``people[2].waypoints[0]``) and what is wrong, as a ``ScenarioError``."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from navcore.errors import ScenarioError
from navcore.geometry import signed_area


class Reader:
    """Typed field access that reports the file and the field path on failure."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> ScenarioError:
        return ScenarioError(message, source=self.source, field=path)

    def mapping(self, value: Any, path: str, allowed: set[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path, f"expected a mapping, got {type(value).__name__}")
        unknown = sorted(str(k) for k in value if k not in allowed)
        if unknown:
            raise self.fail(path, f"unknown key(s) {unknown}; allowed: {sorted(allowed)}")
        return value

    def require(self, d: Mapping[str, Any], key: str, path: str) -> Any:
        if key not in d or d[key] is None:
            raise self.fail(f"{path}.{key}" if path else key, "missing required field")
        return d[key]

    def number(
        self, value: Any, path: str, *, positive: bool = False, nonneg: bool = False
    ) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(path, f"expected a number, got {value!r}")
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(path, f"expected a finite number, got {value!r}")
        if positive and x <= 0:
            raise self.fail(path, f"must be > 0, got {value!r}")
        if nonneg and x < 0:
            raise self.fail(path, f"must be >= 0, got {value!r}")
        return x

    def text(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f"expected a non-empty string, got {value!r}")
        return value.strip()

    def choice(self, value: Any, path: str, options: tuple[str, ...]) -> str:
        s = self.text(value, path)
        if s not in options:
            raise self.fail(path, f"unknown value '{s}'; expected one of {list(options)}")
        return s

    def boolean(self, value: Any, path: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(path, f"expected true or false, got {value!r}")
        return value

    def vector(self, value: Any, path: str, n: int) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise self.fail(path, f"expected a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{path}[{i}]") for i, v in enumerate(value))

    def point(self, value: Any, path: str) -> tuple[float, float]:
        x, y = self.vector(value, path, 2)
        return (x, y)

    def items(self, value: Any, path: str) -> list[Any]:
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.fail(path, f"expected a list, got {type(value).__name__}")
        return value

    def points(self, value: Any, path: str, *, min_len: int = 1) -> tuple[tuple[float, float], ...]:
        pts = tuple(self.point(v, f"{path}[{i}]") for i, v in enumerate(self.items(value, path)))
        if len(pts) < min_len:
            raise self.fail(path, f"needs at least {min_len} point(s), got {len(pts)}")
        return pts

    def color(self, value: Any, path: str) -> tuple[int, int, int]:
        rgb = self.vector(value, path, 3)
        if any(c < 0 or c > 255 for c in rgb):
            raise self.fail(path, f"RGB components must be in 0..255, got {value!r}")
        return (int(rgb[0]), int(rgb[1]), int(rgb[2]))

    def polygon(self, value: Any, path: str) -> np.ndarray:
        pts = np.array(self.points(value, path, min_len=3), dtype=np.float64)
        area = signed_area(pts)
        if abs(area) < 1e-6:
            raise self.fail(path, "bad polygon: zero area (collinear or repeated vertices)")
        if self_intersects(pts):
            raise self.fail(path, "bad polygon: edges cross each other (not a simple polygon)")
        return pts if area > 0 else pts[::-1].copy()


def segments_cross(p1: np.ndarray, p2: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> bool:
    def orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
        return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def self_intersects(poly: np.ndarray) -> bool:
    n = len(poly)
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # adjacent through the closing edge
            if segments_cross(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]):
                return True
    return False
