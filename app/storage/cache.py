"""Polled database reads, answered again from memory until something is committed.

Consoles poll the trial list and the running trial's detail several times a second. Each
poll ran the same queries, then the ORM and pydantic work around them: 6.8 and 8.4 ms of
the API process's CPU per request on the reference machine, the largest share of a REST
mix under load. ``ReadCache`` keeps the JSON of such a read with the database generation
it was read at and serves it while the generation is unchanged and the entry is younger
than ``ttl``.

The generation is a tuple of commit counts:

- ``CommitCounter`` counts the commits made through one engine: an engine ``commit``
  event bumps it before the commit and the connection's return to the pool bumps it
  again after it, so a read that ran between the two is never kept as current;
- the nav process's writer commits through its own engine in the child process: its
  count comes with every tick's mirror and every command reply (``NavProcess.db_commits``),
  so the child's rows are seen here at most one tick late, as if the read had come a
  moment earlier.

``ttl`` bounds how stale an entry can be when another process writes to the same
database (a second server, a script); 0 turns the cache off.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

from sqlalchemy import event
from sqlalchemy.engine import Engine
from starlette.concurrency import run_in_threadpool

T = TypeVar("T")


class CommitCounter:
    """Commits made through ``engine`` (this process's connections only)."""

    def __init__(self, engine: Engine) -> None:
        self.value = 0
        self._lock = threading.Lock()
        event.listen(engine, "commit", self._on_commit)
        event.listen(engine, "checkin", self._on_checkin)

    def _on_commit(self, conn: Any) -> None:
        conn.info["etiquette_committed"] = True
        with self._lock:
            self.value += 1

    def _on_checkin(self, _dbapi_conn: Any, record: Any) -> None:
        info = getattr(record, "info", None)
        if info and info.pop("etiquette_committed", False):
            with self._lock:
                self.value += 1


class ReadCache:
    """key -> value read at a database generation, while it lasts (``ttl`` seconds); a
    read that returns None is not kept."""

    def __init__(
        self, generation: Callable[[], Hashable], *, ttl: float = 1.0, size: int = 256
    ) -> None:
        self._generation = generation
        self.ttl = ttl
        self.size = size
        self._entries: OrderedDict[Hashable, tuple[Hashable, float, Any]] = OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def get(self, key: Hashable, read: Callable[[], T]) -> T:
        """The cached value of ``key``, or ``read()`` (kept when nothing was committed
        while it ran)."""
        generation, now, entry = self._lookup(key)
        if entry is not None:
            return entry  # type: ignore[no-any-return]
        value = read()
        self._keep(key, generation, now, value)
        return value

    async def aget(self, key: Hashable, read: Callable[[], T]) -> T:
        """``get`` for an ``async`` endpoint: a hit is answered on the event loop, a miss
        runs ``read`` (blocking database work) in the thread pool. Under load every hop to
        the pool waits for a worker thread to be scheduled; a hit makes none."""
        generation, now, entry = self._lookup(key)
        if entry is not None:
            return entry  # type: ignore[no-any-return]
        value = await run_in_threadpool(read)
        self._keep(key, generation, now, value)
        return value

    def _lookup(self, key: Hashable) -> tuple[Hashable, float, Any]:
        generation = self._generation()
        now = time.monotonic()
        if self.ttl <= 0:
            return generation, now, None
        with self._lock:
            entry = self._entries.get(key)
            if entry is not None and entry[0] == generation and now - entry[1] < self.ttl:
                self.hits += 1
                return generation, now, entry[2]
            self.misses += 1
        return generation, now, None

    def _keep(self, key: Hashable, generation: Hashable, now: float, value: Any) -> None:
        if self.ttl <= 0 or value is None or self._generation() != generation:
            return
        with self._lock:
            self._entries[key] = (generation, now, value)
            self._entries.move_to_end(key)
            while len(self._entries) > self.size:
                self._entries.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()
