from __future__ import annotations

from typing import Any

import pytest
from starlette.testclient import TestClient

from app.core import security
from app.main import create_app
from tests.app.conftest import AUTH, TOKEN


def test_writes_need_the_token(client: TestClient) -> None:
    r = client.post("/api/safety/estop")
    assert r.status_code == 401
    assert r.headers["www-authenticate"] == "Bearer"
    r = client.post("/api/safety/estop", headers={"Authorization": "Bearer wrong-token"})
    assert r.status_code == 403
    r = client.post("/api/safety/estop", headers={"Authorization": "Basic dXNlcjpwYXNz"})
    assert r.status_code == 401
    assert client.post("/api/safety/estop", headers=AUTH).status_code == 200


def test_reads_are_open_on_loopback_only(app: Any) -> None:
    with TestClient(app, client=("127.0.0.1", 1234)) as local:
        assert local.get("/api/state").status_code == 200
        assert local.get("/api/trials").status_code == 200
        with TestClient(app, client=("10.1.2.3", 1234)) as remote:
            assert remote.get("/api/state").status_code == 401
            assert remote.get("/api/trials").status_code == 401
            assert (
                remote.get("/api/state", headers={"Authorization": "Bearer nope"}).status_code
                == 403
            )
            assert remote.get("/api/state", headers=AUTH).status_code == 200


def test_tokens_are_compared_in_constant_time(
    client: TestClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[tuple[bytes, bytes]] = []
    real = security.hmac.compare_digest

    def spy(a: bytes, b: bytes) -> bool:
        calls.append((a, b))
        return real(a, b)

    monkeypatch.setattr(security.hmac, "compare_digest", spy)
    assert client.post("/api/safety/resume", headers=AUTH).status_code == 200
    assert calls and all(c == (TOKEN.encode(), TOKEN.encode()) for c in calls)


def test_without_a_token_loopback_may_write_and_others_may_not(
    make_settings: Any, nav_factory: Any
) -> None:
    app = create_app(make_settings(OPERATOR_TOKEN=None), factory=nav_factory, web_dir=None)
    with TestClient(app, client=("127.0.0.1", 1)) as local:
        assert local.post("/api/safety/estop").status_code == 200
        events = local.app.state.service  # the event names the local operator
        assert events.estopped
        with TestClient(app, client=("192.0.2.7", 1)) as remote:
            assert remote.post("/api/safety/resume").status_code == 403
            assert remote.get("/api/state").status_code == 403


def test_health_is_open_to_everyone(app: Any) -> None:
    with TestClient(app, client=("203.0.113.9", 1)) as remote:
        r = remote.get("/api/health")
        assert r.status_code == 200
        assert r.json()["database"] == "ok"
