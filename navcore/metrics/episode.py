"""Episode logs: time-stamped robot pose, people and social zones, as JSON Lines.

The first line is a header (``{"type": "header", ...}``: scenario, method, dt, goal and
the footprint); each further line is one sample (``{"type": "sample", ...}``). Reading a
file back gives the same ``EpisodeLog``; the metrics are computed from this structure
only, so a log from the simulator, a bag replay or a real robot is scored the same way.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from navcore.errors import ConfigError
from navcore.geometry import SPOT_LENGTH, SPOT_WIDTH
from navcore.types import FloatArray, SocialZone

LOG_VERSION = 1


@dataclass(frozen=True)
class EpisodeHeader:
    scenario: str
    goal: tuple[float, float]
    """goal position in the map frame [m]"""
    dt: float = 0.1
    """sample period [s]"""
    method: str = ""
    seed: int | None = None
    goal_tolerance: float = 0.5
    """[m]"""
    time_limit: float = 90.0
    """[s]"""
    footprint_length: float = SPOT_LENGTH
    footprint_width: float = SPOT_WIDTH
    person_radius: float = 0.2
    settings: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class EpisodeSample:
    t: float
    """time since the start [s]"""
    robot: tuple[float, float, float]
    """(x [m], y [m], theta [rad]) in the map frame"""
    velocity: tuple[float, float] = (0.0, 0.0)
    """(v [m/s], w [rad/s])"""
    people_ids: tuple[int, ...] = ()
    people: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    """(N, 2) positions [m]"""
    people_velocity: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    """(N, 2) velocities [m/s]"""
    zones: tuple[SocialZone, ...] = ()
    collision: bool = False
    """the simulator detected contact with a wall, prop or person at this sample"""


@dataclass
class EpisodeLog:
    header: EpisodeHeader
    samples: list[EpisodeSample] = field(default_factory=list)

    def append(self, sample: EpisodeSample) -> None:
        self.samples.append(sample)

    def write(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", encoding="utf-8") as fh:
            write_jsonl(self, fh)
        return path

    @staticmethod
    def read(path: str | Path) -> EpisodeLog:
        path = Path(path)
        with path.open("r", encoding="utf-8") as fh:
            return read_jsonl(fh, source=str(path))


def header_to_dict(h: EpisodeHeader) -> dict[str, Any]:
    return {
        "type": "header",
        "version": LOG_VERSION,
        "scenario": h.scenario,
        "goal": list(h.goal),
        "dt": h.dt,
        "method": h.method,
        "seed": h.seed,
        "goal_tolerance": h.goal_tolerance,
        "time_limit": h.time_limit,
        "footprint_length": h.footprint_length,
        "footprint_width": h.footprint_width,
        "person_radius": h.person_radius,
        "settings": h.settings,
    }


def sample_to_dict(s: EpisodeSample) -> dict[str, Any]:
    return {
        "type": "sample",
        "t": round(s.t, 6),
        "robot": [round(float(v), 6) for v in s.robot],
        "velocity": [round(float(v), 6) for v in s.velocity],
        "people": [
            {
                "id": int(i),
                "xy": [round(float(v), 5) for v in s.people[k]],
                "v": [round(float(v), 5) for v in s.people_velocity[k]]
                if len(s.people_velocity)
                else [0.0, 0.0],
            }
            for k, i in enumerate(s.people_ids)
        ],
        "zones": [
            {"id": z.id, "kind": z.kind, "polygon": np.round(z.polygon, 5).tolist()}
            for z in s.zones
        ],
        "collision": bool(s.collision),
    }


def write_jsonl(log: EpisodeLog, fh: IO[str]) -> None:
    fh.write(json.dumps(header_to_dict(log.header)) + "\n")
    for s in log.samples:
        fh.write(json.dumps(sample_to_dict(s)) + "\n")


def _sample_from_dict(d: dict[str, Any]) -> EpisodeSample:
    people = d.get("people", [])
    return EpisodeSample(
        t=float(d["t"]),
        robot=tuple(float(v) for v in d["robot"]),  # type: ignore[arg-type]
        velocity=tuple(float(v) for v in d.get("velocity", (0.0, 0.0))),  # type: ignore[arg-type]
        people_ids=tuple(int(p["id"]) for p in people),
        people=np.array([p["xy"] for p in people], dtype=np.float64).reshape(-1, 2),
        people_velocity=np.array(
            [p.get("v", [0.0, 0.0]) for p in people], dtype=np.float64
        ).reshape(-1, 2),
        zones=tuple(
            SocialZone(id=str(z["id"]), kind=str(z["kind"]), polygon=np.array(z["polygon"], float))
            for z in d.get("zones", [])
        ),
        collision=bool(d.get("collision", False)),
    )


def iter_jsonl(lines: Iterable[str], *, source: str = "<log>") -> Iterator[dict[str, Any]]:
    for n, line in enumerate(lines, start=1):
        line = line.strip()
        if not line:
            continue
        try:
            yield json.loads(line)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"line {n} is not JSON ({exc.msg})", source=source) from None


def read_jsonl(lines: Iterable[str], *, source: str = "<log>") -> EpisodeLog:
    it = iter_jsonl(lines, source=source)
    try:
        head = next(it)
    except StopIteration:
        raise ConfigError("empty episode log", source=source) from None
    if head.get("type") != "header":
        raise ConfigError("first line must be the header", source=source, field="type")
    header = EpisodeHeader(
        scenario=str(head["scenario"]),
        goal=tuple(float(v) for v in head["goal"]),  # type: ignore[arg-type]
        dt=float(head.get("dt", 0.1)),
        method=str(head.get("method", "")),
        seed=head.get("seed"),
        goal_tolerance=float(head.get("goal_tolerance", 0.5)),
        time_limit=float(head.get("time_limit", 90.0)),
        footprint_length=float(head.get("footprint_length", SPOT_LENGTH)),
        footprint_width=float(head.get("footprint_width", SPOT_WIDTH)),
        person_radius=float(head.get("person_radius", 0.2)),
        settings=dict(head.get("settings", {})),
    )
    log = EpisodeLog(header)
    for n, d in enumerate(it, start=2):
        if d.get("type") != "sample":
            continue
        try:
            log.append(_sample_from_dict(d))
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"line {n}: bad sample ({exc})", source=source) from None
    return log
