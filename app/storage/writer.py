"""The single database writer: batches the nav service's records, survives outages.

The nav thread calls ``put`` (a deque append under a lock) and never waits for the disk.
The writer thread flushes every ``interval`` seconds in one transaction per batch. When
the database is unreachable the batch goes back to the front of the queue and is retried
every ``retry`` seconds, so rows are written in order once the database returns. Samples
are bounded (``max_pending``): beyond it the oldest are dropped, counted and logged;
selections, events and trial updates are few and always kept.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from dataclasses import asdict, dataclass
from typing import Any

from sqlalchemy import insert, update
from sqlalchemy.engine import Engine
from sqlalchemy.exc import IntegrityError, SQLAlchemyError

from app.models import OperatorEvent, Sample, SelectionEntry, Trial
from app.models.common import utcnow
from app.storage.images import ImageStore
from app.storage.records import EventRecord, Record, SampleRecord, SelectionRecord, TrialUpdate

log = logging.getLogger(__name__)

BATCH = 2000
"""most records per transaction"""


@dataclass(frozen=True)
class WriterStats:
    healthy: bool
    pending_samples: int
    pending_other: int
    written_samples: int
    dropped_samples: int
    failures: int
    last_error: str | None


class DbWriter:
    """One thread that owns every insert of trial data."""

    def __init__(
        self,
        engine: Engine,
        images: ImageStore,
        *,
        interval: float = 0.25,
        retry: float = 0.5,
        max_pending: int = 100_000,
    ) -> None:
        self.engine = engine
        self.images = images
        self.interval = interval
        self.retry = retry
        self.max_pending = max_pending
        self._samples: deque[SampleRecord] = deque()
        self._other: deque[Record] = deque()
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._idle = threading.Condition(self._lock)
        self._busy = False
        self._in_flight = (0, 0)
        """(others, samples) of the batch being written: pending until committed"""
        self._thread: threading.Thread | None = None
        self._healthy = True
        self._written = 0
        self._dropped = 0
        self._failures = 0
        self._last_error: str | None = None
        self._last_drop_warning = 0.0

    # ------------------------------------------------------------------ producer side
    def put(self, record: Record) -> None:
        with self._lock:
            if isinstance(record, SampleRecord):
                self._samples.append(record)
                self._enforce_bound()
            else:
                self._other.append(record)

    def _enforce_bound(self) -> None:
        excess = len(self._samples) - self.max_pending
        if excess <= 0:
            return
        for _ in range(excess):
            self._samples.popleft()
        self._dropped += excess
        now = time.monotonic()
        if now - self._last_drop_warning > 5.0:
            self._last_drop_warning = now
            log.warning(
                "database unavailable: %d pending samples (bound %d); %d oldest dropped so far",
                len(self._samples),
                self.max_pending,
                self._dropped,
            )

    def stats(self) -> WriterStats:
        with self._lock:
            return WriterStats(
                healthy=self._healthy,
                pending_samples=len(self._samples) + self._in_flight[1],
                pending_other=len(self._other) + self._in_flight[0],
                written_samples=self._written,
                dropped_samples=self._dropped,
                failures=self._failures,
                last_error=self._last_error,
            )

    # ------------------------------------------------------------------ thread
    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="db-writer", daemon=True)
            self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Flush what is queued (retrying up to ``timeout``) and stop the thread."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout + 1.0)
            self._thread = None
        deadline = time.monotonic() + timeout
        while self._pending() and time.monotonic() < deadline:
            if not self.flush():
                time.sleep(min(self.retry, 0.2))
        left = self._pending()
        if left:
            log.error("database writer stopped with %d records unwritten", left)

    def _pending(self) -> int:
        with self._lock:
            return len(self._samples) + len(self._other)

    def wait_idle(self, timeout: float = 5.0) -> bool:
        """Block until everything queued so far is written (tests, shutdown)."""
        deadline = time.monotonic() + timeout
        self._wake.set()
        with self._idle:
            while self._samples or self._other or self._busy:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._idle.wait(min(left, 0.05))
                self._wake.set()
        return True

    def _run(self) -> None:
        while not self._stop.is_set():
            self._wake.wait(self.interval)
            self._wake.clear()
            if self._stop.is_set():
                break
            while self._pending() and not self._stop.is_set():
                if not self.flush():
                    self._stop.wait(self.retry)
                    break

    # ------------------------------------------------------------------ writing
    def flush(self) -> bool:
        """Write one batch; False when the database failed (the batch is kept)."""
        with self._lock:
            if self._busy:
                return True
            others = [self._other.popleft() for _ in range(min(len(self._other), BATCH))]
            samples = [self._samples.popleft() for _ in range(min(len(self._samples), BATCH))]
            self._busy = True
            self._in_flight = (len(others), len(samples))
        try:
            if not others and not samples:
                return True
            try:
                self._write(others, samples)
            except IntegrityError:
                # A batch that was committed although its acknowledgement was lost: write
                # row by row and skip what is already there.
                self._write_one_by_one(others, samples)
            with self._lock:
                self._written += len(samples)
                self._in_flight = (0, 0)
                if not self._healthy:
                    log.warning("database is back; writing the queued records")
                self._healthy = True
                self._last_error = None
            return True
        except SQLAlchemyError as exc:
            with self._lock:
                self._other.extendleft(reversed(others))
                self._samples.extendleft(reversed(samples))
                self._in_flight = (0, 0)
                self._enforce_bound()
                if self._healthy:
                    log.warning("database write failed, queueing in memory: %s", exc)
                self._healthy = False
                self._failures += 1
                self._last_error = f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
            return False
        finally:
            with self._lock:
                self._busy = False
                self._in_flight = (0, 0)
                self._idle.notify_all()

    def _write(self, others: list[Record], samples: list[SampleRecord]) -> None:
        with self.engine.begin() as conn:
            for rec in others:
                self._write_other(conn, rec)
            if samples:
                conn.execute(insert(Sample), [asdict(s) for s in samples])

    def _write_one_by_one(self, others: list[Record], samples: list[SampleRecord]) -> None:
        for rec in [*others, *samples]:
            try:
                with self.engine.begin() as conn:
                    if isinstance(rec, SampleRecord):
                        conn.execute(insert(Sample), [asdict(rec)])
                    else:
                        self._write_other(conn, rec)
            except IntegrityError as exc:
                log.warning("skipping a record already written: %s", str(exc).splitlines()[0])

    def _write_other(self, conn: Any, rec: Record) -> None:
        if isinstance(rec, SelectionRecord):
            if rec.image is not None and rec.image_hash is None:
                try:
                    rec.image_hash = self.images.put(rec.image)
                except (OSError, ValueError) as exc:
                    log.warning("could not store a selection image: %s", exc)
                rec.image = None
            row = asdict(rec)
            row.pop("image")
            row["created_at"] = utcnow()
            conn.execute(insert(SelectionEntry), [row])
        elif isinstance(rec, EventRecord):
            conn.execute(insert(OperatorEvent), [{**asdict(rec), "created_at": utcnow()}])
        elif isinstance(rec, TrialUpdate):
            conn.execute(update(Trial).where(Trial.id == rec.trial_id).values(**rec.values))
        else:
            raise TypeError(f"unknown record {type(rec).__name__}")
