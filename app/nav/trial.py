"""A trial in progress on the nav thread: its episode log, running metrics and records.

Samples are the simulator's ground truth (``sim.episode_sample()``), the first one at the
start and one after every command, as in ``navcore.runner``; the metrics are navcore's
(``RunningMetrics`` live, ``compute_metrics`` on the whole log at the end), so a trial
scored by the server equals the same episode scored offline.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any

from app.storage.records import SampleRecord, finite_or_none, round_points
from navcore.metrics import EpisodeLog, EpisodeSample, RunningMetrics, compute_metrics
from navcore.metrics.episode import EpisodeHeader

log = logging.getLogger(__name__)


def metrics_dict(metrics: Any) -> dict[str, Any]:
    """EpisodeMetrics -> JSON/SQL-safe dict (infinities become None)."""
    return {k: finite_or_none(v) for k, v in metrics.as_dict().items()}


@dataclass
class TrialRun:
    trial_id: int
    method: str
    header: EpisodeHeader
    start_time: float
    """simulator time at the start [s]"""
    log: EpisodeLog = field(init=False)
    running: RunningMetrics = field(init=False)
    seq: int = 0
    latest: dict[str, Any] = field(default_factory=dict)
    """the running metrics after the latest sample"""

    def __post_init__(self) -> None:
        self.log = EpisodeLog(self.header)
        self.running = RunningMetrics(self.header)

    @property
    def done(self) -> bool:
        return self.running.done

    def add(self, sample: EpisodeSample, status: str) -> SampleRecord:
        """Score one sample and return its database record."""
        self.log.append(sample)
        self.latest = metrics_dict(self.running.update(sample))
        rec = SampleRecord(
            trial_id=self.trial_id,
            seq=self.seq,
            t=round(float(sample.t), 6),
            x=float(sample.robot[0]),
            y=float(sample.robot[1]),
            theta=float(sample.robot[2]),
            v=float(sample.velocity[0]),
            w=float(sample.velocity[1]),
            status=status,
            collision=bool(sample.collision),
            people=[
                {
                    "id": int(pid),
                    "xy": round_points(sample.people[k], 5)[0],
                    "v": round_points(sample.people_velocity[k], 5)[0]
                    if len(sample.people_velocity)
                    else [0.0, 0.0],
                }
                for k, pid in enumerate(sample.people_ids)
            ],
            zones=[
                {"id": z.id, "kind": z.kind, "polygon": round_points(z.polygon, 5)}
                for z in sample.zones
            ]
            or None,
        )
        self.seq += 1
        return rec

    def final_metrics(self) -> dict[str, Any]:
        if not self.log.samples:
            return {}
        return metrics_dict(compute_metrics(self.log))

    def elapsed(self) -> float:
        return float(self.log.samples[-1].t) if self.log.samples else 0.0
