"""Run a driver through a whole simulated episode and record its log.

The log gets the simulator's header and one ``EpisodeSample`` at the start and after
every step, until the goal is reached (terminated) or the time limit (truncated); the
social metrics are then computed from the log alone (``navcore.metrics``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from navcore.metrics.episode import EpisodeLog
from navcore.types import SensorFrame
from navcore.world.base import Driver
from navcore.world.simulator import Simulator

StepCallback = Callable[[SensorFrame, dict[str, Any]], None]


@dataclass
class EpisodeResult:
    log: EpisodeLog
    steps: int
    reached: bool
    collisions: int
    wall_time: float
    """[s]"""


def run_episode(
    sim: Simulator,
    driver: Driver,
    *,
    seed: int | None = None,
    method: str | None = None,
    on_step: StepCallback | None = None,
) -> EpisodeResult:
    """Reset ``sim`` (with ``seed``), drive until terminated or truncated, log every step.

    ``on_step(frame, info)`` is called with the reset frame and after every step (for
    saving camera frames, live display...).
    """
    t0 = time.perf_counter()
    frame, info = sim.reset(seed=seed)
    driver.reset()
    log = EpisodeLog(sim.episode_header(method=method or driver.name))
    log.append(sim.episode_sample())
    if on_step is not None:
        on_step(frame, info)
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        frame, _reward, terminated, truncated, info = sim.step(driver(frame, sim))
        log.append(sim.episode_sample())
        steps += 1
        if on_step is not None:
            on_step(frame, info)
    return EpisodeResult(
        log=log,
        steps=steps,
        reached=bool(info["reached"]),
        collisions=int(info["collisions"]),
        wall_time=time.perf_counter() - t0,
    )
