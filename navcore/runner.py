"""Run whole trials in the simulator: one method on one scenario with one seed.

A method is either a selector name (``shortest``, ``social``, ``oracle``, ``vlm``: the full
navigation stack with that selector) or ``straight`` (the simulator's straight driver, the
no-social-awareness baseline). The trial ends when the goal is reached or at the
scenario's time limit; its metrics come from the episode log alone.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from navcore.metrics import EpisodeLog, EpisodeMetrics, compute_metrics
from navcore.types import Selection

log = logging.getLogger(__name__)

DRIVERS = ("straight",)
SELECTOR_METHODS = ("shortest", "social", "oracle", "vlm")
METHODS = (*DRIVERS, *SELECTOR_METHODS)


@dataclass
class TrialResult:
    scenario: str
    method: str
    seed: int
    metrics: EpisodeMetrics
    log: EpisodeLog
    selections: list[Selection] = field(default_factory=list)
    wall_time: float = 0.0
    """[s]"""
    ticks: int = 0
    tick_ms: list[float] = field(default_factory=list)
    """total stack time of each tick, selector excluded [ms]"""
    statuses: dict[str, int] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "method": self.method,
            "seed": self.seed,
            **self.metrics.as_dict(),
            "selections": len(self.selections),
            "wall_time": round(self.wall_time, 3),
        }


def selection_record(sel: Selection, image: str | None = None) -> dict[str, Any]:
    return {
        "stamp": round(sel.stamp, 3),
        "index": sel.index,
        "label": sel.index + 1,
        "source": sel.source,
        "selector": sel.selector,
        "rationale": sel.rationale,
        "descriptions": list(sel.descriptions),
        "latency": round(sel.latency, 4),
        "num_candidates": sel.num_candidates,
        "path": np.round(np.asarray(sel.path), 3).tolist(),
        "image": image,
    }


def run_trial(
    scenario: str,
    method: str,
    *,
    seed: int = 0,
    config: str | Path | Mapping[str, Any] | None = None,
    out_dir: str | Path | None = None,
    sim_config: Any = None,
    on_tick: Callable[[Any], None] | None = None,
    predict_every_tick: bool = False,
) -> TrialResult:
    """Run one trial to the goal or the time limit (``predict_every_tick``: see NavStack)."""
    from navcore.backends.sim import SimBackend
    from navcore.world import load_scenario

    if method not in METHODS:
        raise ValueError(f"unknown method '{method}' (known: {', '.join(METHODS)})")
    scen = load_scenario(scenario)
    backend = SimBackend(scen, seed=seed, sim_config=sim_config)
    sim = backend.sim
    episode = EpisodeLog(sim.episode_header(method=method))
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        (out / "selections").mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    result = TrialResult(scen.name, method, seed, metrics=None, log=episode)  # type: ignore[arg-type]
    episode.append(sim.episode_sample())
    try:
        if method in DRIVERS:
            _run_driver(backend, method, episode, result)
        else:
            _run_stack(backend, method, config, episode, result, out, on_tick, predict_every_tick)
    finally:
        backend.stop()
    result.wall_time = time.perf_counter() - wall0
    result.metrics = compute_metrics(episode)
    if out is not None:
        episode.write(out / "episode.jsonl")
        with (out / "selections.jsonl").open("w", encoding="utf-8") as fh:
            for rec in getattr(result, "_records", []):
                fh.write(json.dumps(rec) + "\n")
        (out / "metrics.json").write_text(json.dumps(result.summary(), indent=2))
    return result


def _run_driver(backend: Any, method: str, episode: EpisodeLog, result: TrialResult) -> None:
    from navcore.world.drivers import StraightDriver

    driver = StraightDriver()
    sim = backend.sim
    while not (backend.terminated or backend.truncated):
        cmd = driver(backend.sense(), sim)
        backend.command(cmd)
        episode.append(sim.episode_sample())
        result.ticks += 1


def _run_stack(
    backend: Any,
    method: str,
    config: str | Path | Mapping[str, Any] | None,
    episode: EpisodeLog,
    result: TrialResult,
    out: Path | None,
    on_tick: Callable[[Any], None] | None,
    predict_every_tick: bool = False,
) -> None:
    from navcore.pipeline import NavStack
    from navcore.pipeline_types import GOAL_REACHED

    sim = backend.sim
    # The annotated images are saved with --out; without it nothing reads them.
    stack = NavStack.from_config(
        config, selector=method, predict_every_tick=predict_every_tick, annotate=out is not None
    )
    stack.set_goal(sim.goal, check=False)
    images: dict[float, Any] = {}
    records: list[dict[str, Any]] = []
    try:
        while not (backend.terminated or backend.truncated):
            frame = backend.sense()
            tick = stack.tick(frame)
            backend.command(tick.command)
            episode.append(sim.episode_sample())
            result.ticks += 1
            result.tick_ms.append(tick.timings.get("total", 0.0))
            result.statuses[tick.status] = result.statuses.get(tick.status, 0) + 1
            if tick.request is not None and tick.request.image is not None:
                images[tick.request.stamp] = tick.request.image
            sel = tick.new_selection
            if sel is not None:
                result.selections.append(sel)
                name = None
                img = images.pop(sel.stamp, None)
                if out is not None and img is not None:
                    import cv2

                    name = f"selections/{len(records):03d}_t{sel.stamp:06.2f}.jpg"
                    cv2.imwrite(str(out / name), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
                records.append(selection_record(sel, name))
            if on_tick is not None:
                on_tick(tick)
            if tick.status == GOAL_REACHED:
                break
    finally:
        stack.close()
    result._records = records  # type: ignore[attr-defined]
