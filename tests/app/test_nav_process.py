"""The nav loop in its own process (the server's default): the API reaches it only
through the pipe, so every answer here crossed the process boundary. The child's death
mid-trial: commands get 503, health says so, the trial is aborted and scored, reads go on.
"""

from __future__ import annotations

import json
import os
import pickle
import signal
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from starlette.testclient import TestClient

from app.core.config import Settings
from app.main import create_app
from app.nav import commands as c
from app.nav.process import NavProcess
from tests.app.conftest import AUTH, LOOPBACK, TOKEN, wait_for


def process_settings(data_dir: Path, **overrides: Any) -> Settings:
    values: dict[str, Any] = {
        "DATA_DIR": data_dir,
        "OPERATOR_TOKEN": TOKEN,
        "SPEED": 3.0,
        "WRITER_INTERVAL": 0.05,
        "WRITER_RETRY": 0.1,
        "COMMAND_TIMEOUT": 20.0,
        "VISER_ENABLED": False,
        "SCENARIO": "walking-talk",
        "NAV_PROCESS": True,
        **overrides,
    }
    return Settings(**values)


@pytest.fixture(scope="module")
def proc_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(process_settings(tmp_path_factory.mktemp("navproc")), web_dir=None)
    with TestClient(app, client=LOOPBACK) as client:
        yield client


def nav_of(client: TestClient) -> NavProcess:
    nav = client.app.state.service  # type: ignore[attr-defined]
    assert isinstance(nav, NavProcess)
    return nav


def prop_centre(client: TestClient) -> tuple[float, float]:
    props = client.get("/api/console/map").json()["props"]
    assert props, "the scenario has props"
    x, y = props[0]["center"][:2]
    return float(x), float(y)


def test_commands_pickle_without_their_future_and_get_a_fresh_one() -> None:
    cmd = c.Override(index=2, hold=1.5, who="ana")
    cmd.future.set_result("done here")
    copy = pickle.loads(pickle.dumps(cmd))
    assert (copy.index, copy.hold, copy.who) == (2, 1.5, "ana")
    assert not copy.future.done()


def test_the_loop_runs_in_another_process_and_its_state_is_mirrored(
    proc_client: TestClient,
) -> None:
    nav = nav_of(proc_client)
    health = proc_client.get("/api/health").json()
    assert health["nav"]["running"] is True
    assert health["nav"]["pid"] == nav.pid and nav.pid != os.getpid()
    assert health["nav"]["scenario"] == "walking-talk"
    first = proc_client.get("/api/state").json()["seq"]
    wait_for(lambda: proc_client.get("/api/state").json()["seq"] > first + 5)
    wait_for(lambda: proc_client.get("/api/health").json()["nav"]["ticks"] > 5)
    assert [n for n, _ in nav.factory.scenarios()] == [
        s["name"] for s in proc_client.get("/api/scenarios").json()
    ]
    assert "walking-talk" in [n for n, _ in nav.factory.scenarios()]
    assert "social" in nav.factory.selectors()


def test_goal_refusals_and_the_e_stop_cross_the_pipe(proc_client: TestClient) -> None:
    r = proc_client.post("/api/goals", json={"x": 100.0, "y": 0.0}, headers=AUTH)
    assert r.status_code == 422 and "outside the map" in r.json()["detail"]
    x, y = prop_centre(proc_client)
    r = proc_client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
    assert r.status_code == 422 and "obstacle" in r.json()["detail"]
    assert proc_client.post("/api/safety/estop", headers=AUTH).status_code == 200
    wait_for(lambda: proc_client.get("/api/state").json()["status"] == "estop")
    r = proc_client.post("/api/goals", json={"x": 4.0, "y": 0.0}, headers=AUTH)
    assert r.status_code == 409 and "e-stopped" in r.json()["detail"]
    assert proc_client.post("/api/safety/resume", headers=AUTH).status_code == 200
    r = proc_client.post("/api/goals", json={"x": 4.0, "y": 0.0}, headers=AUTH)
    assert r.status_code == 200, r.text
    wait_for(lambda: proc_client.get("/api/state").json()["goal"] == [4.0, 0.0])


def test_a_trial_is_written_by_the_childs_writer_and_read_here(proc_client: TestClient) -> None:
    r = proc_client.post(
        "/api/trials", json={"scenario": "walking-talk", "method": "social"}, headers=AUTH
    )
    assert r.status_code == 201, r.text
    tid = r.json()["id"]
    wait_for(lambda: proc_client.get(f"/api/trials/{tid}").json()["samples"] > 10, timeout=30)
    detail = proc_client.get(f"/api/trials/{tid}").json()
    assert detail["live"] is True and detail["status"] == "running"
    assert detail["duration"] > 0
    r = proc_client.post(f"/api/trials/{tid}/stop", headers=AUTH)
    assert r.status_code == 200 and r.json()["status"] == "stopped"
    assert proc_client.app.state.writer.wait_idle(10.0)  # type: ignore[attr-defined]
    detail = proc_client.get(f"/api/trials/{tid}").json()
    assert detail["status"] == "stopped" and detail["live"] is False
    seqs = [s["seq"] for s in proc_client.get(f"/api/trials/{tid}/samples").json()["data"]]
    assert seqs == list(range(len(seqs))) and len(seqs) == detail["samples"]
    assert [e["kind"] for e in detail["events"]][:1] == ["goal"]
    writer = proc_client.get("/api/health").json()["writer"]
    wait_for(lambda: proc_client.get("/api/health").json()["writer"]["written_samples"] > 0)
    assert writer["healthy"] is True
    r = proc_client.post(f"/api/trials/{tid}/stop", headers=AUTH)
    assert r.status_code == 409


def test_the_live_stream_and_the_camera_come_from_the_child(proc_client: TestClient) -> None:
    with proc_client.websocket_connect("/api/live") as ws:
        frames = [json.loads(ws.receive_text()) for _ in range(6)]
    seqs = [f["seq"] for f in frames]
    assert seqs == sorted(seqs) and len(set(seqs)) == 6
    assert all(f["scenario"] == "walking-talk" and f["robot"] for f in frames)
    r = wait_for(lambda: (r := proc_client.get("/api/camera/latest.jpg")).status_code == 200 and r)
    assert r.content[:3] == b"\xff\xd8\xff" and int(r.headers["X-Image-Version"]) >= 1


def test_the_childs_death_fails_commands_and_aborts_the_trial(tmp_path: Path) -> None:
    app = create_app(process_settings(tmp_path), web_dir=None)
    with TestClient(app, client=LOOPBACK) as client:
        nav = nav_of(client)
        r = client.post(
            "/api/trials", json={"scenario": "walking-talk", "method": "social"}, headers=AUTH
        )
        tid = r.json()["id"]
        wait_for(lambda: client.get(f"/api/trials/{tid}").json()["samples"] > 5, timeout=30)
        assert nav.pid is not None
        os.kill(nav.pid, signal.SIGKILL)
        health = wait_for(lambda: (h := client.get("/api/health").json())["nav"]["exitcode"] and h)
        assert health["nav"]["running"] is False
        assert health["nav"]["exitcode"] == -signal.SIGKILL
        r = client.post("/api/goals", json={"x": 4.0, "y": 0.0}, headers=AUTH)
        assert r.status_code == 503 and "exited" in r.json()["detail"]
        trial = wait_for(
            lambda: (t := client.get(f"/api/trials/{tid}").json())["status"] == "aborted" and t
        )
        assert trial["samples"] > 5 and trial["nt"] is not None
        assert client.get("/api/trials").json()["count"] >= 1  # reads go on
        started = time.monotonic()
    assert time.monotonic() - started < 10.0  # shutting down with a dead child is quick


def test_a_child_that_cannot_start_fails_the_server_start(tmp_path: Path) -> None:
    app = create_app(process_settings(tmp_path, SCENARIO="no-such-scenario"), web_dir=None)
    with pytest.raises(c.CommandError, match="no-such-scenario"), TestClient(app, client=LOOPBACK):
        pass
