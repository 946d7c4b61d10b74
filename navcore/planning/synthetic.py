"""Hand-built costmaps for tests, benchmarks and demos of the planner.

Obstacles are lethal discs and boxes with a decaying cost ring around them (a stand-in for
inflation); a person is a lethal disc with a cost blob ahead of them (a stand-in for the
prediction layer). Cell costs are float32 in [0, 1] with ``LETHAL`` inside obstacles.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from navcore.types import LETHAL, Costmap

FloatArray = npt.NDArray[np.floating[Any]]


@dataclass(frozen=True)
class Person:
    x: float
    y: float
    heading: float = 0.0
    """facing / walking direction [rad]"""
    radius: float = 0.35
    """lethal radius [m]"""
    ahead: float = 1.0
    """distance of the cost blob's centre ahead of the person [m]"""
    spread: tuple[float, float] = (0.8, 0.5)
    """blob standard deviations along / across the heading [m]"""
    peak: float = 0.8


@dataclass(frozen=True)
class Scene:
    """A rectangular window with obstacles; ``costmap()`` renders it."""

    x_range: tuple[float, float] = (-10.0, 10.0)
    y_range: tuple[float, float] = (-10.0, 10.0)
    resolution: float = 0.1
    discs: Sequence[tuple[float, float, float]] = ()
    """(x, y, radius) [m]"""
    boxes: Sequence[tuple[float, float, float, float]] = ()
    """(x_min, y_min, x_max, y_max) [m]"""
    people: Sequence[Person] = ()
    ring: float = 0.8
    """width of the cost ring around obstacles [m]"""
    ring_peak: float = 0.9
    ring_decay: float = 0.3
    """e-folding distance of the ring cost [m]"""
    extra: dict[str, float] = field(default_factory=dict)

    def costmap(self) -> Costmap:
        res = self.resolution
        w = round((self.x_range[1] - self.x_range[0]) / res)
        h = round((self.y_range[1] - self.y_range[0]) / res)
        x = self.x_range[0] + (np.arange(w) + 0.5) * res
        y = self.y_range[0] + (np.arange(h) + 0.5) * res
        X, Y = np.meshgrid(x, y)  # (h, w): row = y, col = x
        dist = np.full((h, w), np.inf)
        for cx, cy, r in self.discs:
            dist = np.minimum(dist, np.hypot(X - cx, Y - cy) - r)
        for x0, y0, x1, y1 in self.boxes:
            dx = np.maximum(np.maximum(x0 - X, X - x1), 0.0)
            dy = np.maximum(np.maximum(y0 - Y, Y - y1), 0.0)
            inside = (x0 <= X) & (x1 >= X) & (y0 <= Y) & (y1 >= Y)
            dist = np.minimum(dist, np.where(inside, -1.0, np.hypot(dx, dy)))
        cost = np.where(
            dist <= self.ring, self.ring_peak * np.exp(-np.maximum(dist, 0) / self.ring_decay), 0
        )
        cost[dist <= 0] = LETHAL
        for p in self.people:
            c, s = np.cos(p.heading), np.sin(p.heading)
            u = (X - p.x) * c + (Y - p.y) * s - p.ahead
            v = -(X - p.x) * s + (Y - p.y) * c
            blob = p.peak * np.exp(-0.5 * ((u / p.spread[0]) ** 2 + (v / p.spread[1]) ** 2))
            cost = np.maximum(cost, blob)
            cost[np.hypot(X - p.x, Y - p.y) <= p.radius] = LETHAL
        cost = np.clip(cost, 0.0, LETHAL).astype(np.float32)
        return Costmap(
            cost=cost,
            origin=(self.x_range[0], self.y_range[0]),
            resolution=res,
            layers={"fused": cost},
        )
