"""Trials through the API on SQLite and PostgreSQL: start, stop, list, detail, samples,
selections, exports, an outage mid-trial, and recovery after a crash."""

from __future__ import annotations

import csv
import io
import json
import sqlite3
from collections.abc import Callable, Iterator
from typing import Any

import pytest
from sqlmodel import Session
from starlette.testclient import TestClient

from app.main import create_app
from app.models import Sample, Trial
from navcore.metrics import compute_metrics
from navcore.metrics.episode import read_jsonl
from tests.app.conftest import AUTH, LOOPBACK, flush, service_of, wait_for


@pytest.fixture
def make_client(
    make_settings: Callable[..., Any], nav_factory: Any, database_url: str | None
) -> Iterator[Callable[..., TestClient]]:
    opened: list[TestClient] = []

    def make(**overrides: Any) -> TestClient:
        settings = make_settings(DATABASE_URL=database_url, **overrides)
        client = TestClient(
            create_app(settings, factory=nav_factory, web_dir=None), client=LOOPBACK
        )
        client.__enter__()
        opened.append(client)
        return client

    yield make
    for c in reversed(opened):
        c.__exit__(None, None, None)


@pytest.fixture
def db_client(make_client: Callable[..., TestClient]) -> TestClient:
    return make_client()


def first_scenario(client: TestClient) -> str:
    return client.get("/api/scenarios").json()[0]["name"]


def start(client: TestClient, **body: Any) -> dict[str, Any]:
    payload = {"scenario": first_scenario(client), "method": "social", "seed": 1, **body}
    r = client.post("/api/trials", json=payload, headers=AUTH)
    assert r.status_code == 201, r.text
    return r.json()


def samples_of(client: TestClient, tid: int) -> int:
    return client.get(f"/api/trials/{tid}").json()["samples"]


def test_a_trial_runs_stops_and_exports(db_client: TestClient) -> None:
    client = db_client
    trial = start(client, notes="first try")
    tid = trial["id"]
    assert trial["status"] == "running" and trial["selector"] == "social"
    r = client.post(
        "/api/trials", json={"scenario": trial["scenario"], "method": "x"}, headers=AUTH
    )
    assert r.status_code == 409
    wait_for(lambda: samples_of(client, tid) > 15)
    detail = client.get(f"/api/trials/{tid}").json()
    assert detail["live"] is True and detail["nt"] is not None
    assert detail["events"][0]["kind"] == "goal"
    stopped = client.post(f"/api/trials/{tid}/stop", headers={**AUTH, "X-Operator": "dana"})
    assert stopped.status_code == 200, stopped.text
    body = stopped.json()
    assert body["status"] == "stopped" and body["outcome"] == "stopped by dana"
    assert client.post(f"/api/trials/{tid}/stop", headers=AUTH).status_code == 409
    flush(client)
    detail = client.get(f"/api/trials/{tid}").json()
    assert detail["live"] is False and detail["status"] == "stopped"
    assert detail["ended_at"] and detail["duration"] > 0
    n = detail["samples"]
    page = client.get(f"/api/trials/{tid}/samples", params={"offset": 2, "limit": 5}).json()
    assert page["count"] == n and [s["seq"] for s in page["data"]] == [2, 3, 4, 5, 6]

    sels = client.get(f"/api/trials/{tid}/selections").json()
    assert sels["count"] >= 1
    sel = sels["data"][0]
    assert sel["source"] in {"model", "builtin", "operator", "fallback"}
    assert sel["candidates"] and sel["chosen"] >= -1
    if sel["image_hash"]:
        image = client.get(f"/api/selections/{sel['id']}/image")
        assert image.status_code == 200 and image.content[:4] == b"\x89PNG"

    rows = list(csv.DictReader(io.StringIO(client.get(f"/api/trials/{tid}/export.csv").text)))
    assert len(rows) == n and rows[0]["seq"] == "0"
    assert json.loads(rows[1]["people"]) is not None

    text = client.get(f"/api/trials/{tid}/export.jsonl").text
    lines = [json.loads(x) for x in text.splitlines()]
    assert lines[0]["type"] == "header" and lines[0]["trial_id"] == tid
    assert sum(1 for x in lines if x["type"] == "sample") == n
    assert any(x["type"] == "event" for x in lines)
    # the export is navcore's episode format: scoring it gives the stored metrics
    metrics = compute_metrics(read_jsonl(text.splitlines())).as_dict()
    for key, value in metrics.items():
        assert detail[key] == pytest.approx(value), key


def test_trials_are_listed_newest_first_with_filters_and_pages(db_client: TestClient) -> None:
    client = db_client
    ids = []
    for method in ("social", "shortest", "social"):
        ids.append(start(client, method=method)["id"])
        client.post(f"/api/trials/{ids[-1]}/stop", headers=AUTH)
    flush(client)
    all_ = client.get("/api/trials").json()
    assert all_["count"] == 3 and [t["id"] for t in all_["data"]] == ids[::-1]
    social = client.get("/api/trials", params={"method": "social"}).json()
    assert social["count"] == 2 and {t["method"] for t in social["data"]} == {"social"}
    page = client.get("/api/trials", params={"limit": 1, "offset": 1}).json()
    assert page["count"] == 3 and [t["id"] for t in page["data"]] == [ids[1]]
    assert client.get("/api/trials", params={"scenario": "elsewhere"}).json()["count"] == 0
    assert client.get("/api/trials", params={"status": "stopped"}).json()["count"] == 3
    assert client.get("/api/trials", params={"status": "lost"}).status_code == 422
    assert client.get("/api/trials", params={"limit": 0}).status_code == 422


@pytest.mark.parametrize(
    ("body", "status", "reason"),
    [
        ({"scenario": "no-such-place", "method": "social"}, 422, "unknown scenario"),
        ({"method": "my-method"}, 201, None),  # a method that is not a selector: keep current
        ({"method": "m", "selector": "no-such-selector"}, 422, "unknown selector"),
        ({"method": ""}, 422, None),
        ({"method": "social", "seed": -1}, 422, None),
        ({"method": "social", "config": {"no_section": {}}}, 422, "no_section"),
    ],
)
def test_bad_trial_requests_are_refused(
    db_client: TestClient, body: dict[str, Any], status: int, reason: str | None
) -> None:
    payload = {"scenario": first_scenario(db_client), **body}
    r = db_client.post("/api/trials", json=payload, headers=AUTH)
    assert r.status_code == status, r.text
    if reason:
        assert reason in r.json()["detail"]
    if status != 201:  # a refused trial leaves no row behind
        assert db_client.get("/api/trials").json()["count"] == 0


def test_an_estopped_robot_cannot_start_a_trial(db_client: TestClient) -> None:
    db_client.post("/api/safety/estop", headers=AUTH)
    r = db_client.post(
        "/api/trials",
        json={"scenario": first_scenario(db_client), "method": "social"},
        headers=AUTH,
    )
    assert r.status_code == 409 and "e-stopped" in r.json()["detail"]


class DatabaseOutage:
    """An exclusive lock on the SQLite file, or a stopped PostgreSQL server."""

    def __init__(self, client: TestClient, request: pytest.FixtureRequest, url: str | None):
        self.settings = client.app.state.settings  # type: ignore[attr-defined]
        self.request, self.url = request, url
        self._lock: sqlite3.Connection | None = None

    def __enter__(self) -> DatabaseOutage:
        if self.url is None:
            self._lock = sqlite3.connect(
                self.settings.DATA_DIR / "etiquette.db", isolation_level=None
            )
            self._lock.execute("BEGIN EXCLUSIVE")
        else:
            self.request.getfixturevalue("pg_cluster").stop()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._lock is not None:
            self._lock.execute("ROLLBACK")
            self._lock.close()
        else:
            self.request.getfixturevalue("pg_cluster").start()


def test_the_database_goes_away_mid_trial_and_every_sample_is_written(
    make_client: Callable[..., TestClient],
    request: pytest.FixtureRequest,
    database_url: str | None,
) -> None:
    client = make_client(SQLITE_BUSY_TIMEOUT_MS=100)
    tid = start(client)["id"]
    wait_for(lambda: samples_of(client, tid) > 5)
    service = service_of(client)
    writer = client.app.state.writer  # type: ignore[attr-defined]
    with DatabaseOutage(client, request, database_url):
        wait_for(lambda: not writer.stats().healthy, timeout=15)
        during = service.trial.seq
        wait_for(lambda: service.trial.seq > during + 20)  # the loop keeps ticking
        health = client.get("/api/health").json()
        assert health["status"] == "degraded" and health["writer"]["pending_samples"] > 0
        if database_url is not None:
            r = client.get("/api/trials")
            assert r.status_code == 503 and "database unavailable" in r.json()["detail"]
    wait_for(lambda: writer.stats().healthy, timeout=20)
    r = client.post(f"/api/trials/{tid}/stop", headers=AUTH)
    assert r.status_code == 200, r.text
    recorded = service.stats() and writer.stats()
    flush(client)
    page = client.get(f"/api/trials/{tid}/samples", params={"limit": 10_000}).json()
    seqs = [s["seq"] for s in page["data"]]
    assert seqs == list(range(len(seqs)))
    assert len(seqs) == client.get(f"/api/trials/{tid}").json()["samples"]
    assert recorded.dropped_samples == 0
    assert len(seqs) > during + 20


def test_a_trial_left_running_by_a_crash_is_aborted_and_scored_at_the_next_start(
    make_client: Callable[..., TestClient],
) -> None:
    client = make_client()
    tid = start(client)["id"]
    wait_for(lambda: samples_of(client, tid) > 10)
    flush(client)
    engine = client.app.state.engine  # type: ignore[attr-defined]
    # What a crash leaves behind: the trial still 'running', the samples written so far.
    with Session(engine) as session:
        crashed = Trial.model_validate(session.get(Trial, tid).model_dump())
        crashed.id = None
        session.add(crashed)
        session.commit()
        session.refresh(crashed)
        for s in client.get(f"/api/trials/{tid}/samples").json()["data"]:
            session.add(Sample.model_validate({**s, "trial_id": crashed.id}))
        session.commit()
        crashed_id = crashed.id
    again = make_client()
    trial = again.get(f"/api/trials/{crashed_id}").json()
    assert trial["status"] == "aborted"
    assert "stopped before the trial ended" in trial["outcome"]
    assert trial["nt"] is not None and trial["path_length"] > 0
    assert trial["samples"] > 10
