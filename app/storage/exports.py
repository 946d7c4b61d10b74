"""A trial's rows as an episode log (JSON Lines, readable by navcore) or CSV.

The JSON Lines export is navcore's episode format (``navcore.metrics.episode``): a header
line, one ``sample`` line per tick, then ``selection`` and ``event`` lines, which
``EpisodeLog.read`` skips. Scoring the export with ``compute_metrics`` gives the trial's
metrics. Rows are read in pages so a long trial never sits in memory at once.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterator
from typing import Any

from sqlalchemy.engine import Engine
from sqlmodel import Session, col, select

from app.models import OperatorEvent, Sample, SelectionEntry, Trial

PAGE = 2000
CSV_COLUMNS = ("seq", "t", "x", "y", "theta", "v", "w", "status", "collision", "people")


def sample_line(s: Sample) -> dict[str, Any]:
    """One sample in navcore's episode-log format."""
    return {
        "type": "sample",
        "seq": s.seq,
        "t": s.t,
        "robot": [s.x, s.y, s.theta],
        "velocity": [s.v, s.w],
        "people": s.people,
        "zones": s.zones or [],
        "collision": s.collision,
        "status": s.status,
    }


def header_line(trial: Trial) -> dict[str, Any]:
    header = dict(trial.header or {"type": "header", "scenario": trial.scenario, "goal": [0, 0]})
    header.update(
        type="header",
        method=trial.method,
        seed=trial.seed,
        trial_id=trial.id,
        selector=trial.selector,
        status=trial.status,
        notes=trial.notes,
    )
    return header


def iter_samples(engine: Engine, trial_id: int) -> Iterator[Sample]:
    last = -1
    while True:
        with Session(engine) as session:
            rows = session.exec(
                select(Sample)
                .where(Sample.trial_id == trial_id, Sample.seq > last)
                .order_by(col(Sample.seq))
                .limit(PAGE)
            ).all()
        if not rows:
            return
        yield from rows
        last = rows[-1].seq


def iter_jsonl(engine: Engine, trial: Trial) -> Iterator[str]:
    yield json.dumps(header_line(trial), default=str) + "\n"
    assert trial.id is not None
    for s in iter_samples(engine, trial.id):
        yield json.dumps(sample_line(s)) + "\n"
    with Session(engine) as session:
        selections = session.exec(
            select(SelectionEntry)
            .where(SelectionEntry.trial_id == trial.id)
            .order_by(col(SelectionEntry.id))
        ).all()
        for sel in selections:
            row = sel.model_dump(mode="json", exclude={"candidates"})
            yield json.dumps({"type": "selection", **row}) + "\n"
        events = session.exec(
            select(OperatorEvent)
            .where(OperatorEvent.trial_id == trial.id)
            .order_by(col(OperatorEvent.id))
        ).all()
        for ev in events:
            yield json.dumps({"type": "event", **ev.model_dump(mode="json")}) + "\n"


def iter_csv(engine: Engine, trial_id: int) -> Iterator[str]:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for n, s in enumerate(iter_samples(engine, trial_id), start=1):
        writer.writerow(
            [
                s.seq,
                s.t,
                s.x,
                s.y,
                s.theta,
                s.v,
                s.w,
                s.status,
                int(s.collision),
                json.dumps(s.people, separators=(",", ":")),
            ]
        )
        if n % 500 == 0:
            yield buf.getvalue()
            buf.seek(0)
            buf.truncate()
    yield buf.getvalue()


def episode_log(engine: Engine, trial: Trial) -> Any:
    """The trial's samples as a navcore EpisodeLog (None without a stored header)."""
    if not trial.header or trial.id is None:
        return None
    from navcore.metrics.episode import read_jsonl

    lines = [json.dumps(header_line(trial), default=str)]
    lines.extend(json.dumps(sample_line(s)) for s in iter_samples(engine, trial.id))
    return read_jsonl(lines, source=f"trial {trial.id}")
