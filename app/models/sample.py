"""Samples: the robot and the people at every tick of a trial (simulator ground truth)."""

from __future__ import annotations

from typing import Any

from sqlalchemy import UniqueConstraint
from sqlmodel import Field, SQLModel

from app.models.common import json_field


class SampleBase(SQLModel):
    seq: int
    """0-based sample number within the trial"""
    t: float
    """time since the trial started [s]"""
    x: float
    """[m]"""
    y: float
    """[m]"""
    theta: float
    """[rad]"""
    v: float = 0.0
    """[m/s]"""
    w: float = 0.0
    """[rad/s]"""
    status: str = Field(default="", max_length=32)
    collision: bool = False
    people: list[dict[str, Any]] = json_field(nullable=False, default=list)
    """[{"id", "xy": [x, y], "v": [vx, vy]}]"""
    zones: list[dict[str, Any]] | None = json_field()
    """social zones [{"id", "kind", "polygon": [[x, y], ...]}]"""


class Sample(SampleBase, table=True):
    __tablename__ = "samples"
    __table_args__ = (UniqueConstraint("trial_id", "seq", name="uq_samples_trial_seq"),)

    id: int | None = Field(default=None, primary_key=True)
    trial_id: int = Field(foreign_key="trials.id")
    """indexed by the (trial_id, seq) unique constraint"""


class SamplePublic(SampleBase):
    trial_id: int


class SamplesPublic(SQLModel):
    data: list[SamplePublic]
    count: int
