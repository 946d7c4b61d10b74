"""The read cache of polled endpoints: what it keeps, and what makes it read again.

Unit level on a real SQLite file (``CommitCounter`` on the engine's events, ``ReadCache``
against it), then through the API: the trial list and one trial answer the same with
and without the cache, and every kind of write shows up in the next read: the API's own
commits, the writer's, and (after ``ttl``) another process's.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import create_engine, event, text
from sqlmodel import Session
from starlette.testclient import TestClient

from app.core.config import Settings
from app.main import create_app
from app.models import Trial
from app.storage.cache import CommitCounter, ReadCache
from tests.app.conftest import AUTH, LOOPBACK, flush, wait_for


@pytest.fixture
def engine(tmp_path: Path) -> Any:
    engine = create_engine(f"sqlite:///{tmp_path / 'cache.db'}")
    with engine.begin() as conn:
        conn.execute(text("CREATE TABLE t (v INTEGER)"))
    yield engine
    engine.dispose()


def _count_rows(engine: Any) -> Callable[[], int]:
    calls = []

    def read() -> int:
        calls.append(1)
        with engine.connect() as conn:
            return int(conn.execute(text("SELECT count(*) FROM t")).scalar_one())

    read.calls = calls  # type: ignore[attr-defined]
    return read


def test_commits_are_counted_and_plain_reads_are_not(engine: Any) -> None:
    commits = CommitCounter(engine)
    with engine.connect() as conn:
        conn.execute(text("SELECT count(*) FROM t")).scalar_one()
    assert commits.value == 0
    with engine.begin() as conn:
        conn.execute(text("INSERT INTO t VALUES (1)"))
    after_one = commits.value
    assert after_one > 0
    with engine.connect() as conn:
        conn.execute(text("INSERT INTO t VALUES (2)"))
        conn.commit()
    assert commits.value > after_one


def test_a_read_is_kept_until_a_commit(engine: Any) -> None:
    commits = CommitCounter(engine)
    cache = ReadCache(lambda: commits.value, ttl=60.0)
    read = _count_rows(engine)
    assert cache.get("n", read) == 0
    assert cache.get("n", read) == 0
    assert len(read.calls) == 1  # type: ignore[attr-defined]
    assert (cache.hits, cache.misses) == (1, 1)
    with engine.begin() as conn:
        conn.execute(text("INSERT INTO t VALUES (1)"))
    assert cache.get("n", read) == 1
    assert len(read.calls) == 2  # type: ignore[attr-defined]
    assert cache.get("other", read) == 1  # keys are separate
    assert len(read.calls) == 3  # type: ignore[attr-defined]


def test_a_read_made_while_a_commit_is_under_way_is_not_kept(engine: Any) -> None:
    """The engine's ``commit`` event comes before the commit: a read between the two sees
    the old rows under the new count. The connection's return to the pool counts again,
    so that read is not served once the commit is done."""
    commits = CommitCounter(engine)
    cache = ReadCache(lambda: commits.value, ttl=60.0)
    read = _count_rows(engine)
    seen: list[int] = []

    def read_during_commit(_conn: Any) -> None:  # after the counter's own listener
        seen.append(cache.get("n", read))

    event.listen(engine, "commit", read_during_commit)
    with engine.begin() as conn:
        conn.execute(text("INSERT INTO t VALUES (1)"))
    event.remove(engine, "commit", read_during_commit)
    assert seen == [0]  # the commit had not happened yet
    assert cache.get("n", read) == 1


def test_a_read_during_which_something_was_committed_is_not_kept(engine: Any) -> None:
    commits = CommitCounter(engine)
    cache = ReadCache(lambda: commits.value, ttl=60.0)

    def read_then_someone_writes() -> str:
        with engine.begin() as conn:
            conn.execute(text("INSERT INTO t VALUES (1)"))
        return "old"

    assert cache.get("k", read_then_someone_writes) == "old"
    assert cache.get("k", lambda: "new") == "new"


def test_entries_expire_after_ttl_and_ttl_zero_turns_the_cache_off(engine: Any) -> None:
    clock = [0.0]
    cache = ReadCache(lambda: 0, ttl=1.0)
    import app.storage.cache as module

    real = module.time.monotonic
    module.time.monotonic = lambda: clock[0]  # type: ignore[assignment]
    try:
        assert cache.get("k", lambda: "a") == "a"
        clock[0] = 0.9
        assert cache.get("k", lambda: "b") == "a"
        clock[0] = 1.1
        assert cache.get("k", lambda: "c") == "c"
    finally:
        module.time.monotonic = real  # type: ignore[assignment]
    off = ReadCache(lambda: 0, ttl=0.0)
    assert off.get("k", lambda: "a") == "a"
    assert off.get("k", lambda: "b") == "b"


def test_the_cache_holds_at_most_size_entries(engine: Any) -> None:
    cache = ReadCache(lambda: 0, ttl=60.0, size=3)
    for k in range(5):
        cache.get(k, lambda k=k: k)
    assert cache.get(0, lambda: "read again") == "read again"  # the oldest went
    assert cache.get(4, lambda: "read again") == 4


def test_an_error_is_not_kept(engine: Any) -> None:
    cache = ReadCache(lambda: 0, ttl=60.0)

    def fails() -> str:
        raise RuntimeError("database gone")

    with pytest.raises(RuntimeError):
        cache.get("k", fails)
    assert cache.get("k", lambda: "back") == "back"


# ------------------------------------------------------------------ through the API
def _start_and_stop(client: TestClient) -> int:
    r = client.post(
        "/api/trials", json={"scenario": "queuing", "method": "social", "seed": 3}, headers=AUTH
    )
    assert r.status_code == 201, r.text
    trial_id = int(r.json()["id"])
    # polled through the cache: the writer's commits show as they come
    wait_for(lambda: client.get(f"/api/trials/{trial_id}").json()["samples"] > 5)
    r = client.post(f"/api/trials/{trial_id}/stop", headers=AUTH)
    assert r.status_code == 200, r.text
    flush(client)
    return trial_id


def test_cached_answers_equal_the_uncached_ones_and_follow_every_write(
    client: TestClient, settings: Settings
) -> None:
    cache: ReadCache = client.app.state.read_cache  # type: ignore[attr-defined]
    assert cache.ttl == settings.READ_CACHE_TTL > 0
    assert client.get("/api/trials").json()["count"] == 0
    trial_id = _start_and_stop(client)  # the API's commit, then the writer's
    listed = client.get("/api/trials").json()
    assert [t["id"] for t in listed["data"]] == [trial_id]
    assert listed["data"][0]["status"] != "running"
    detail = client.get(f"/api/trials/{trial_id}").json()
    assert detail["samples"] > 5 and detail["live"] is False
    hits = cache.hits
    assert client.get(f"/api/trials/{trial_id}").json() == detail
    assert client.get("/api/trials").json() == listed
    assert cache.hits == hits + 2

    cache.ttl = 0.0  # the same reads without the cache
    assert client.get(f"/api/trials/{trial_id}").json() == detail
    assert client.get("/api/trials").json() == listed
    assert client.get("/api/trials?limit=1&method=social").json() == listed
    cache.ttl = settings.READ_CACHE_TTL

    # a trial that runs: its detail carries the running metrics and the rows written
    r = client.post(
        "/api/trials", json={"scenario": "queuing", "method": "oracle", "seed": 1}, headers=AUTH
    )
    second = int(r.json()["id"])
    assert client.get("/api/trials").json()["count"] == 2
    first_look = client.get(f"/api/trials/{second}").json()
    assert first_look["live"] is True
    wait_for(lambda: client.get(f"/api/trials/{second}").json()["samples"] > first_look["samples"])
    assert client.post("/api/safety/pause", headers=AUTH).status_code == 200
    flush(client)
    kinds = [e["kind"] for e in client.get(f"/api/trials/{second}").json()["events"]]
    assert "pause" in kinds
    client.post(f"/api/trials/{second}/stop", headers=AUTH)
    flush(client)
    ended = client.get(f"/api/trials/{second}").json()
    assert ended["status"] != "running" and ended["live"] is False


def test_another_process_writing_is_seen_after_ttl(
    make_settings: Callable[..., Settings], nav_factory: Any
) -> None:
    settings = make_settings(READ_CACHE_TTL=0.3)
    app = create_app(settings, factory=nav_factory, web_dir=None)
    with TestClient(app, client=LOOPBACK) as client:
        assert client.get("/api/trials").json()["count"] == 0
        other = create_engine(settings.database_url)  # not this server's engine
        with Session(other) as session:
            session.add(
                Trial(scenario="queuing", method="script", selector="social", status="aborted")
            )
            session.commit()
        other.dispose()
        wait_for(lambda: client.get("/api/trials").json()["count"] == 1, timeout=5.0)
        assert json.loads(client.get("/api/trials").text)["data"][0]["method"] == "script"
