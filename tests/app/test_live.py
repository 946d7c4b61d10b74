"""WebSockets: the live stream (fan-out, disconnects, auth) and manual driving."""

from __future__ import annotations

import json
import time
from typing import Any

import pytest
from starlette.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from navcore.types import VelocityCommand
from tests.app.conftest import AUTH, TOKEN, service_of, wait_for


def test_the_stream_sends_each_tick_in_order(client: TestClient) -> None:
    with client.websocket_connect("/api/live") as ws:
        frames = [json.loads(ws.receive_text()) for _ in range(8)]
    seqs = [f["seq"] for f in frames]
    assert seqs == sorted(seqs) and len(set(seqs)) == 8
    assert all(f["robot"] and "candidates" in f and "selection" in f for f in frames)


def test_a_client_that_leaves_mid_stream_is_forgotten_and_the_loop_goes_on(
    client: TestClient,
) -> None:
    hub = client.app.state.hub  # type: ignore[attr-defined]
    with client.websocket_connect("/api/live") as a, client.websocket_connect("/api/live") as b:
        a.receive_text()
        b.receive_text()
        assert hub.subscribers == 2
        a.close()
        wait_for(lambda: hub.subscribers == 1)
        seq = json.loads(b.receive_text())["seq"]
        assert json.loads(b.receive_text())["seq"] > seq
    wait_for(lambda: hub.subscribers == 0)
    ticks = service_of(client).stats().ticks
    wait_for(lambda: service_of(client).stats().ticks > ticks + 5)


def test_remote_stream_clients_need_the_token(app: Any) -> None:
    with TestClient(app, client=("198.51.100.4", 1)) as remote:
        with remote.websocket_connect("/api/live") as ws:
            ws.send_text(json.dumps({"hello": 1}))
            assert ws.receive_json()["status"] == 401
            with pytest.raises(WebSocketDisconnect) as closed:
                ws.receive_text()
            assert closed.value.code == 4401
        with remote.websocket_connect(f"/api/live?token={TOKEN}") as ws:
            assert "seq" in json.loads(ws.receive_text())


def drive(client: TestClient) -> None:
    assert client.post("/api/safety/mode", json={"mode": "manual"}, headers=AUTH).status_code == 200


def last_command(client: TestClient) -> Any:
    return client.get("/api/state").json()["command"]


def test_manual_driving_needs_the_token(client: TestClient) -> None:
    with client.websocket_connect("/api/safety/manual") as ws:
        ws.send_text(json.dumps({"token": "wrong"}))
        assert ws.receive_json()["status"] == 403
        with pytest.raises(WebSocketDisconnect) as closed:
            ws.receive_text()
        assert closed.value.code == 4403
    with client.websocket_connect("/api/safety/manual") as ws:
        ws.send_text(json.dumps({"v": 0.2}))  # a command before the token
        assert ws.receive_json()["status"] == 401
    with client.websocket_connect("/api/safety/manual") as ws:
        ws.send_text(json.dumps({"token": TOKEN}))
        assert ws.receive_json()["type"] == "ready"
    with client.websocket_connect("/api/safety/manual", headers=AUTH) as ws:
        assert ws.receive_json()["type"] == "ready"


def test_manual_driving_with_the_dead_man_rule(client: TestClient) -> None:
    drive(client)
    with client.websocket_connect(f"/api/safety/manual?token={TOKEN}") as ws:
        ready = ws.receive_json()
        assert ready == {"type": "ready", "deadman": 0.5, "mode": "manual"}
        ws.send_text(json.dumps({"v": 5.0, "w": 0.0}))
        assert ws.receive_json()["status"] == 422  # beyond the robot's limits
        ws.send_text("not json")
        assert ws.receive_json()["status"] == 422
        ws.send_text(json.dumps({"v": 0.3, "w": 0.1, "extra": 1}))
        assert ws.receive_json()["status"] == 422
        sent = 0.0
        for _ in range(5):
            ws.send_text(json.dumps({"v": 0.3, "w": 0.1}))
            sent = time.monotonic()
            time.sleep(0.05)
        wait_for(lambda: last_command(client) == {"v": 0.3, "w": 0.1})
        # stop sending: the robot stops once the dead-man time has run out
        wait_for(lambda: last_command(client) == {"v": 0.0, "w": 0.0}, timeout=3)
        assert time.monotonic() - sent >= 0.5
        ws.send_text(json.dumps({"v": 0.2, "w": 0.0}))
        wait_for(lambda: last_command(client)["v"] == 0.2)
    # the driver left: stopped at once
    wait_for(lambda: last_command(client) == {"v": 0.0, "w": 0.0}, timeout=0.45)
    commands = (
        service_of(client).backend.commands
        if hasattr(service_of(client).backend, "commands")
        else []
    )
    assert all(isinstance(c, VelocityCommand) for c in commands)


def test_manual_commands_in_auto_mode_are_refused(client: TestClient) -> None:
    with client.websocket_connect(f"/api/safety/manual?token={TOKEN}") as ws:
        assert ws.receive_json()["mode"] == "auto"
        ws.send_text(json.dumps({"v": 0.2, "w": 0.0}))
        error = ws.receive_json()
        assert error["status"] == 409 and "manual mode" in error["detail"]
