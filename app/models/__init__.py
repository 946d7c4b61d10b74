"""Database tables and API models (SQLModel families: Base -> Create / table / Public).

Importing this package registers every table on ``SQLModel.metadata`` (alembic's
``env.py`` and the tests rely on it).
"""

from app.models.event import EventPublic, OperatorEvent
from app.models.sample import Sample, SamplePublic, SamplesPublic
from app.models.selection import SelectionEntry, SelectionPublic, SelectionsPublic
from app.models.trial import (
    METRIC_FIELDS,
    Trial,
    TrialCreate,
    TrialDetail,
    TrialPublic,
    TrialsPublic,
    TrialStatus,
)

__all__ = [
    "METRIC_FIELDS",
    "EventPublic",
    "OperatorEvent",
    "Sample",
    "SamplePublic",
    "SamplesPublic",
    "SelectionEntry",
    "SelectionPublic",
    "SelectionsPublic",
    "Trial",
    "TrialCreate",
    "TrialDetail",
    "TrialPublic",
    "TrialStatus",
    "TrialsPublic",
]
