"""Trials: one run of a method on a scenario, with its outcome and metrics."""

from __future__ import annotations

from datetime import datetime
from enum import StrEnum
from typing import Any

from sqlmodel import Field, SQLModel

from app.models.common import UtcDatetime, datetime_field, json_field
from app.models.event import EventPublic

METRIC_FIELDS = (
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
"""the keys of navcore's EpisodeMetrics.as_dict(), stored as columns"""


class TrialStatus(StrEnum):
    running = "running"
    completed = "completed"
    """the goal was reached or the time limit passed"""
    stopped = "stopped"
    """an operator stopped it"""
    aborted = "aborted"
    """the server stopped (or crashed) before it ended"""


class TrialBase(SQLModel):
    scenario: str = Field(min_length=1, max_length=100, index=True)
    method: str = Field(min_length=1, max_length=100, index=True)
    """what is being evaluated, e.g. a selector name"""
    seed: int = Field(default=0, ge=0, le=2_147_483_647)
    notes: str = Field(default="", max_length=10_000)


class TrialCreate(TrialBase):
    selector: str | None = Field(default=None, min_length=1, max_length=100)
    """selector to run; unset = ``method`` when it names a selector, else the loaded one"""
    config: dict[str, Any] | None = None
    """navigation config sections merged over the server's (``{"planner": {...}}``)"""


class TrialMetrics(SQLModel):
    nt: float | None = None
    """navigation time [s]"""
    psv: float | None = None
    """personal-space violation time [s]"""
    tfp: float | None = None
    """time with someone in the frontal cone [s]"""
    sit: float | None = None
    """social-zone intrusion time [s]"""
    max_sir: float | None = None
    """largest social-zone intrusion ratio [%]"""
    success: bool | None = None
    collisions: int | None = None
    path_length: float | None = None
    """[m]"""
    min_gap: float | None = None
    """smallest footprint-to-person gap [m]; null when nobody was near"""


class Trial(TrialBase, TrialMetrics, table=True):
    __tablename__ = "trials"

    id: int | None = Field(default=None, primary_key=True)
    selector: str = Field(max_length=100)
    config: dict[str, Any] | None = json_field()
    status: str = Field(default=TrialStatus.running, max_length=16, index=True)
    outcome: str | None = Field(default=None, max_length=200)
    started_at: datetime = datetime_field(nullable=False, default_now=True)
    ended_at: datetime | None = datetime_field()
    duration: float | None = None
    """simulated time from start to end [s]"""
    header: dict[str, Any] | None = json_field()
    """the episode header (goal, dt, time limit, footprint) the metrics are computed with"""


class TrialPublic(TrialBase, TrialMetrics):
    id: int
    selector: str
    config: dict[str, Any] | None = None
    status: TrialStatus
    outcome: str | None = None
    started_at: UtcDatetime
    ended_at: UtcDatetime | None = None
    duration: float | None = None


class TrialsPublic(SQLModel):
    data: list[TrialPublic]
    count: int
    """trials matching the filter (all pages)"""


class TrialDetail(TrialPublic):
    live: bool = False
    """True while the nav service runs this trial; the metrics are then running values"""
    samples: int = 0
    selections: int = 0
    events: list[EventPublic] = Field(default_factory=list)
