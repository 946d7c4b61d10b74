"""The console's own endpoints: its settings, the static map of a scenario (the loaded one
and any listed one), and the sign-in check of the operator token."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from starlette.testclient import TestClient

from app.core.config import Settings
from app.main import create_app
from tests.app.conftest import AUTH, LOOPBACK, TOKEN, service_of


def test_config_says_a_token_is_needed_and_gives_the_limits(
    client: TestClient, settings: Settings
) -> None:
    r = client.get("/api/console/config")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["token_required"] is True
    assert body["selectors"] == service_of(client).factory.selectors()
    assert "social" in body["selectors"]
    viewer = getattr(client.app.state, "viewer", None)  # type: ignore[attr-defined]
    assert body["viser_port"] == (viewer.port if viewer is not None else None)
    assert body["deadman"] == settings.DEADMAN_TIMEOUT
    assert (body["max_speed"], body["max_yaw_rate"]) == (
        settings.MANUAL_MAX_SPEED,
        settings.MANUAL_MAX_YAW_RATE,
    )


def test_config_without_a_token_or_a_3d_view(
    make_settings: Callable[..., Settings], nav_factory: Any
) -> None:
    settings = make_settings(OPERATOR_TOKEN=None, VISER_ENABLED=False)
    app = create_app(settings, factory=nav_factory, web_dir=None)
    with TestClient(app, client=LOOPBACK) as c:
        body = c.get("/api/console/config").json()
        assert body["token_required"] is False
        assert body["viser_port"] is None
        # and a loopback client may write: the session says so, as 'local'
        r = c.get("/api/console/session")
        assert r.status_code == 200, r.text
        assert r.json() == {"operator": "local", "write": True}


def test_map_of_the_loaded_scenario_is_the_running_simulator(client: TestClient) -> None:
    service = service_of(client)
    r = client.get("/api/console/map")
    assert r.status_code == 200, r.text
    world = r.json()
    sim = service.backend.sim
    assert world["scenario"] == service.scenario
    assert world["bounds"] == [round(float(v), 3) for v in sim.bounds]
    assert world["walls"] and all(len(w["a"]) == 2 and len(w["b"]) == 2 for w in world["walls"])
    assert world["robot"]["length"] == sim.config.robot.length
    assert len(world["goal"]) == 2
    # naming the loaded scenario gives the same document
    assert client.get(f"/api/console/map?scenario={service.scenario}").json() == world


def test_map_of_another_scenario_and_of_an_unknown_one(client: TestClient) -> None:
    names = [s["name"] for s in client.get("/api/scenarios").json()]
    other = next(n for n in names if n != service_of(client).scenario)
    r = client.get("/api/console/map", params={"scenario": other})
    assert r.status_code == 200, r.text
    world = r.json()
    assert world["scenario"] == other
    x0, x1, y0, y1 = world["bounds"]
    assert x0 < x1 and y0 < y1
    for prop in world["props"]:
        assert len(prop["polygon"]) >= 3
    r = client.get("/api/console/map", params={"scenario": "no-such-place"})
    assert r.status_code == 404
    assert "no-such-place" in r.json()["detail"] and other in r.json()["detail"]
    r = client.get("/api/console/map", params={"scenario": "x" * 101})
    assert r.status_code == 422


def test_session_checks_the_operator_token(client: TestClient) -> None:
    r = client.get("/api/console/session")
    assert r.status_code == 401
    assert r.headers["www-authenticate"] == "Bearer"
    r = client.get("/api/console/session", headers={"Authorization": "Bearer wrong"})
    assert r.status_code == 403
    assert "invalid" in r.json()["detail"]
    r = client.get("/api/console/session", headers=AUTH)
    assert r.status_code == 200
    assert r.json() == {"operator": "operator", "write": True}
    r = client.get("/api/console/session", headers={**AUTH, "X-Operator": "ada"})
    assert r.json()["operator"] == "ada"


def test_a_remote_client_needs_the_token_to_read_the_console(app: Any) -> None:
    with TestClient(app, client=("192.0.2.7", 50000)) as c:
        assert c.get("/api/console/config").status_code == 401
        assert c.get("/api/console/map").status_code == 401
        r = c.get("/api/console/config", headers={"Authorization": f"Bearer {TOKEN}"})
        assert r.status_code == 200
