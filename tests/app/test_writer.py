"""The database writer on SQLite and PostgreSQL: batches, outages, the bound, duplicates."""

from __future__ import annotations

import logging
import sqlite3
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest
from sqlmodel import Session, func, select

from app.core.db import make_engine, run_migrations
from app.models import OperatorEvent, Sample, SelectionEntry, Trial
from app.storage.images import ImageStore
from app.storage.records import EventRecord, SampleRecord, SelectionRecord, TrialUpdate
from app.storage.writer import DbWriter
from tests.app.conftest import wait_for


def sample(trial_id: int, seq: int) -> SampleRecord:
    return SampleRecord(
        trial_id=trial_id,
        seq=seq,
        t=seq * 0.1,
        x=seq * 0.05,
        y=0.0,
        theta=0.0,
        v=0.5,
        w=0.0,
        status="navigating",
        collision=False,
        people=[{"id": 1, "xy": [3.0, 1.0], "v": [0.0, 0.0]}],
    )


@pytest.fixture
def db(make_settings: Callable[..., Any], database_url: str | None) -> Iterator[Any]:
    settings = make_settings(DATABASE_URL=database_url, SQLITE_BUSY_TIMEOUT_MS=50)
    engine = make_engine(settings)
    run_migrations(engine)
    with Session(engine) as session:
        trial = Trial(scenario="s", method="m", selector="social", seed=0)
        session.add(trial)
        session.commit()
        session.refresh(trial)
    yield engine, trial.id, settings, database_url
    engine.dispose()


@pytest.fixture
def writer(db: Any, tmp_path: Any) -> Iterator[DbWriter]:
    engine = db[0]
    w = DbWriter(
        engine, ImageStore(tmp_path / "images"), interval=0.02, retry=0.05, max_pending=1000
    )
    w.start()
    yield w
    w.stop(timeout=2.0)


def count(engine: Any, table: type, **where: Any) -> int:
    with Session(engine) as session:
        q = select(func.count()).select_from(table)
        for k, v in where.items():
            q = q.where(getattr(table, k) == v)
        return int(session.exec(q).one())


def seqs(engine: Any, trial_id: int) -> list[int]:
    with Session(engine) as session:
        return list(
            session.exec(
                select(Sample.seq).where(Sample.trial_id == trial_id).order_by(Sample.seq)
            ).all()
        )


def test_records_are_batched_into_the_tables(db: Any, writer: DbWriter, tmp_path: Any) -> None:
    engine, tid, *_ = db
    image = np.zeros((8, 8, 3), np.uint8)
    image[2:5, 2:5] = (255, 0, 0)
    for i in range(300):
        writer.put(sample(tid, i))
    for _ in range(2):  # the same image twice is one file
        writer.put(
            SelectionRecord(
                trial_id=tid,
                t=1.0,
                stamp=0.9,
                chosen=1,
                source="builtin",
                selector="social",
                rationale="keeps clear",
                descriptions=[],
                candidates=[[[0, 0], [1, 1]]],
                path=[[0, 0], [1, 1]],
                latency=0.1,
                image=image,
            )
        )
    writer.put(EventRecord(trial_id=tid, t=1.0, kind="goal", payload={"x": 1.0}, who="eve"))
    writer.put(TrialUpdate(tid, {"status": "stopped", "nt": 12.5}))
    assert writer.wait_idle(10)
    assert seqs(engine, tid) == list(range(300))
    assert count(engine, SelectionEntry, trial_id=tid) == 2
    assert count(engine, OperatorEvent, trial_id=tid) == 1
    with Session(engine) as session:
        trial = session.get(Trial, tid)
        assert (trial.status, trial.nt) == ("stopped", 12.5)
        hashes = {s.image_hash for s in session.exec(select(SelectionEntry)).all()}
    assert len(hashes) == 1
    (digest,) = hashes
    assert writer.images.path(digest).is_file()
    assert len(list((tmp_path / "images").rglob("*.png"))) == 1
    assert writer.stats().written_samples == 300


class Outage:
    """Take the database away: an exclusive lock on SQLite, a stopped server on PostgreSQL."""

    def __init__(self, db: Any, request: pytest.FixtureRequest) -> None:
        self.engine, _, self.settings, self.url = db
        self.request = request
        self._lock: sqlite3.Connection | None = None

    def begin(self) -> None:
        if self.url is None:
            path = self.settings.DATA_DIR / "etiquette.db"
            self._lock = sqlite3.connect(path, timeout=0.1, isolation_level=None)
            self._lock.execute("BEGIN EXCLUSIVE")
        else:
            self.request.getfixturevalue("pg_cluster").stop()

    def end(self) -> None:
        if self._lock is not None:
            self._lock.execute("ROLLBACK")
            self._lock.close()
            self._lock = None
        else:
            self.request.getfixturevalue("pg_cluster").start()


def test_an_outage_queues_rows_and_writes_them_all_when_the_database_returns(
    db: Any, writer: DbWriter, request: pytest.FixtureRequest
) -> None:
    engine, tid, *_ = db
    for i in range(50):
        writer.put(sample(tid, i))
    assert writer.wait_idle(10)
    outage = Outage(db, request)
    outage.begin()
    try:
        for i in range(50, 200):
            writer.put(sample(tid, i))
        writer.put(EventRecord(trial_id=tid, t=5.0, kind="estop"))
        wait_for(lambda: not writer.stats().healthy)
        stats = writer.stats()
        assert stats.pending_samples > 0 and stats.last_error
    finally:
        outage.end()
    assert writer.wait_idle(20)
    assert seqs(engine, tid) == list(range(200))
    assert count(engine, OperatorEvent, trial_id=tid) == 1
    assert writer.stats().healthy and writer.stats().dropped_samples == 0


def test_beyond_the_bound_the_oldest_samples_are_dropped_and_counted(
    db: Any, tmp_path: Any, request: pytest.FixtureRequest, caplog: pytest.LogCaptureFixture
) -> None:
    engine, tid, *_ = db
    w = DbWriter(engine, ImageStore(tmp_path / "img"), interval=0.02, retry=0.05, max_pending=10)
    w.start()
    outage = Outage(db, request)
    outage.begin()
    try:
        with caplog.at_level(logging.WARNING, logger="app.storage.writer"):
            for i in range(25):
                w.put(sample(tid, i))
            wait_for(lambda: not w.stats().healthy)
        assert w.stats().dropped_samples == 15
        assert w.stats().pending_samples == 10
        assert any("dropped" in r.getMessage() for r in caplog.records)
    finally:
        outage.end()
    assert w.wait_idle(20)
    w.stop()
    assert seqs(engine, tid) == list(range(15, 25))


def test_a_sample_written_twice_is_kept_once(db: Any, writer: DbWriter) -> None:
    engine, tid, *_ = db
    writer.put(sample(tid, 0))
    assert writer.wait_idle(10)
    writer.put(sample(tid, 0))
    writer.put(sample(tid, 1))
    assert writer.wait_idle(10)
    assert seqs(engine, tid) == [0, 1]


def test_a_batch_being_written_still_counts_as_pending(db: Any, tmp_path: Any) -> None:
    """Health reads ``pending_samples`` while the writer holds a batch: the batch is not
    written until it commits, so it counts, once, whether the commit succeeds or fails."""
    from sqlalchemy.exc import OperationalError

    engine, tid, *_ = db
    w = DbWriter(engine, ImageStore(tmp_path / "img"), interval=60.0, retry=60.0)
    for i in range(30):
        w.put(sample(tid, i))
    w.put(EventRecord(trial_id=tid, t=1.0, kind="estop"))
    real_write = w._write
    seen: list[tuple[int, int]] = []

    def failing_write(others: Any, samples: Any) -> None:
        stats = w.stats()
        seen.append((stats.pending_samples, stats.pending_other))
        raise OperationalError("INSERT", {}, Exception("database is locked"))

    def write(others: Any, samples: Any) -> None:
        stats = w.stats()
        seen.append((stats.pending_samples, stats.pending_other))
        real_write(others, samples)

    w._write = failing_write  # type: ignore[method-assign]
    assert w.flush() is False
    assert (w.stats().pending_samples, w.stats().pending_other) == (30, 1)
    w._write = write  # type: ignore[method-assign]
    assert w.flush() is True
    assert seen == [(30, 1), (30, 1)]
    assert (w.stats().pending_samples, w.stats().pending_other) == (0, 0)
    assert seqs(engine, tid) == list(range(30))
