"""REST API on a real database file with the nav loop running: the happy paths and every
refusal (422 with the reason, 409, 404, bad payloads)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from starlette.testclient import TestClient

from tests.app.conftest import AUTH, free_point, occupied_point, service_of, wait_for


def scenario_names(client: TestClient) -> list[str]:
    return [s["name"] for s in client.get("/api/scenarios").json()]


def test_health_reports_database_loop_and_writer(client: TestClient) -> None:
    body = client.get("/api/health").json()
    assert body["status"] == "ok" and body["database"] == "ok"
    assert body["nav"]["running"] is True
    assert body["writer"]["healthy"] is True


def test_scenarios_are_listed_and_loaded(client: TestClient) -> None:
    scenarios = client.get("/api/scenarios").json()
    assert scenarios and all(s["name"] and "description" in s for s in scenarios)
    name = scenarios[-1]["name"]
    r = client.post(
        "/api/scenarios/load",
        json={"scenario": name, "selector": "shortest", "seed": 4},
        headers=AUTH,
    )
    assert r.status_code == 200, r.text
    assert (r.json()["scenario"], r.json()["selector"], r.json()["seed"]) == (name, "shortest", 4)
    wait_for(lambda: client.get("/api/state").json()["scenario"] == name)


@pytest.mark.parametrize(
    ("body", "reason"),
    [
        ({"scenario": "no-such-place"}, "unknown scenario"),
        ({"scenario": None, "selector": "no-such-selector"}, "unknown selector"),
        ({"scenario": None, "config": {"not_a_section": {}}}, "not_a_section"),
    ],
)
def test_loading_refuses_unknown_names_with_the_reason(
    client: TestClient, body: dict[str, Any], reason: str
) -> None:
    body = {**body, "scenario": body["scenario"] or scenario_names(client)[0]}
    r = client.post("/api/scenarios/load", json=body, headers=AUTH)
    assert r.status_code == 422
    assert reason in r.json()["detail"]


def test_state_is_the_latest_tick(client: TestClient) -> None:
    first = client.get("/api/state").json()
    wait_for(lambda: client.get("/api/state").json()["seq"] > first["seq"])
    for key in ("robot", "people", "candidates", "selection", "status", "mode", "estop"):
        assert key in first


def test_goal_is_accepted_and_driven_to(client: TestClient) -> None:
    x, y = free_point(service_of(client))
    r = client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
    assert r.status_code == 200, r.text
    assert r.json()["goal"] == [x, y]
    wait_for(lambda: client.get("/api/state").json()["goal"] == [x, y])


def test_goal_outside_the_map_is_refused_with_the_reason(client: TestClient) -> None:
    r = client.post("/api/goals", json={"x": 5000.0, "y": 0.0}, headers=AUTH)
    assert r.status_code == 422
    assert "outside the map" in r.json()["detail"]


def test_goal_inside_an_obstacle_is_refused_with_the_reason(client: TestClient) -> None:
    x, y = occupied_point(service_of(client))
    r = client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
    assert r.status_code == 422
    assert "obstacle" in r.json()["detail"]


@pytest.mark.parametrize(
    "body",
    [{}, {"x": 1.0}, {"x": "a", "y": 1.0}, {"x": None, "y": 0}, [1, 2], {"x": 1e300, "y": 0}],
)
def test_bad_goal_payloads_are_422(client: TestClient, body: Any) -> None:
    assert client.post("/api/goals", json=body, headers=AUTH).status_code == 422


def test_nan_goal_is_422(client: TestClient) -> None:
    r = client.post(
        "/api/goals",
        content=b'{"x": NaN, "y": 0}',
        headers={**AUTH, "Content-Type": "application/json"},
    )
    assert r.status_code == 422


def test_estop_refuses_goals_with_409_until_resumed(client: TestClient) -> None:
    x, y = free_point(service_of(client))
    assert client.post("/api/safety/estop", headers=AUTH).json()["estop"] is True
    r = client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
    assert r.status_code == 409
    assert "e-stopped" in r.json()["detail"]
    wait_for(lambda: client.get("/api/state").json()["status"] == "estop")
    assert client.post("/api/safety/resume", headers=AUTH).status_code == 200
    assert client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH).status_code == 200


def test_mode_switch_and_pause(client: TestClient) -> None:
    r = client.post("/api/safety/mode", json={"mode": "manual"}, headers=AUTH)
    assert r.json() == {"estop": None, "paused": None, "mode": "manual", "previous": "auto"}
    wait_for(lambda: client.get("/api/state").json()["status"] == "manual")
    assert client.post("/api/safety/mode", json={"mode": "fly"}, headers=AUTH).status_code == 422
    assert client.post("/api/safety/mode", json={"mode": "auto"}, headers=AUTH).status_code == 200
    assert client.post("/api/safety/pause", headers=AUTH).json()["paused"] is True
    wait_for(lambda: client.get("/api/state").json()["status"] == "paused")
    assert client.post("/api/safety/resume", headers=AUTH).json()["paused"] is False


def test_override_needs_exactly_one_of_index_and_path(client: TestClient) -> None:
    for body in ({}, {"index": 0, "path": [[0, 0], [1, 1]]}):
        r = client.post("/api/selections/override", json=body, headers=AUTH)
        assert r.status_code == 422, body
        assert "exactly one" in r.json()["detail"]
    for body in (
        {"index": -1},
        {"path": [[0, 0]]},
        {"path": [[0, 0, 1], [1, 1, 1]]},
        {"index": 0, "hold": 0},
        {"index": "first"},
    ):
        assert client.post("/api/selections/override", json=body, headers=AUTH).status_code == 422


def test_override_without_candidates_is_409(client: TestClient) -> None:
    r = client.post("/api/selections/override", json={"index": 0}, headers=AUTH)
    assert r.status_code == 409
    assert "no candidates" in r.json()["detail"]


def test_override_by_index_and_by_path_then_release(client: TestClient) -> None:
    x, y = free_point(service_of(client))
    client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
    state = wait_for(lambda: (s := client.get("/api/state").json())["candidates"] and s)
    n = len(state["candidates"])
    r = client.post("/api/selections/override", json={"index": n + 5}, headers=AUTH)
    assert r.status_code == 422 and "does not exist" in r.json()["detail"]
    r = client.post("/api/selections/override", json={"index": n - 1, "hold": 30}, headers=AUTH)
    assert r.status_code == 200, r.text
    assert r.json()["source"] == "operator" and r.json()["label"] == n
    wait_for(lambda: client.get("/api/state").json()["override"] is True)
    path = [[0.0, 0.0], [x / 2, y / 2], [x, y]]
    r = client.post("/api/selections/override", json={"path": path}, headers=AUTH)
    assert r.status_code == 200 and r.json()["index"] == -1
    r = client.post("/api/selections/release", headers=AUTH)
    assert r.json() == {"released": True}
    wait_for(lambda: client.get("/api/state").json()["override"] is False)


def test_an_override_with_a_plan_stamp_means_the_set_the_operator_saw(
    client: TestClient,
) -> None:
    x, y = free_point(service_of(client))
    client.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
    seen = wait_for(lambda: (s := client.get("/api/state").json())["plan_stamp"] is not None and s)
    wait_for(lambda: client.get("/api/state").json()["plan_stamp"] != seen["plan_stamp"])
    index = len(seen["candidates"]) - 1
    body = {"index": index, "plan_stamp": seen["plan_stamp"]}
    r = client.post("/api/selections/override", json=body, headers=AUTH)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["index"] == index and out["plan_stamp"] == pytest.approx(seen["plan_stamp"])
    # the path is the one that set showed (the state's copy is decimated and rounded)
    shown = np.asarray(seen["candidates"][index]["points"])
    chosen = np.asarray(out["path"])
    assert np.allclose(chosen[0], shown[0], atol=2e-3)
    assert np.allclose(chosen[-1], shown[-1], atol=2e-3)
    state = wait_for(lambda: (s := client.get("/api/state").json())["override"] and s)
    assert state["selection"]["plan_stamp"] == pytest.approx(seen["plan_stamp"])
    # a set that was never planned (or is no longer kept) is a conflict, with the reason
    r = client.post(
        "/api/selections/override",
        json={"index": 0, "plan_stamp": seen["plan_stamp"] + 0.05},
        headers=AUTH,
    )
    assert r.status_code == 409 and "choose from the current candidates" in r.json()["detail"]
    r = client.post(
        "/api/selections/override",
        json={"path": [[0.0, 0.0], [x, y]], "plan_stamp": seen["plan_stamp"]},
        headers=AUTH,
    )
    assert r.status_code == 422 and "goes with a candidate index" in r.json()["detail"]
    client.post("/api/selections/release", headers=AUTH)


def test_unknown_ids_are_404(client: TestClient) -> None:
    for url in (
        "/api/trials/999",
        "/api/trials/999/samples",
        "/api/trials/999/selections",
        "/api/trials/999/export.csv",
        "/api/trials/999/export.jsonl",
        "/api/selections/999",
        "/api/selections/999/image",
    ):
        assert client.get(url).status_code == 404, url
    assert client.post("/api/trials/999/stop", headers=AUTH).status_code == 404
    assert client.get("/api/trials/0").status_code == 422


def test_camera_frame_is_a_jpeg(client: TestClient) -> None:
    r = wait_for(lambda: (r := client.get("/api/camera/latest.jpg")).status_code == 200 and r)
    assert r.headers["content-type"] == "image/jpeg"
    assert r.content[:2] == b"\xff\xd8"
    import cv2
    import numpy as np

    image = cv2.imdecode(np.frombuffer(r.content, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.ndim == 3


def test_openapi_lists_every_resource(client: TestClient) -> None:
    schema = client.get("/api/openapi.json").json()
    tags = {t for path in schema["paths"].values() for op in path.values() for t in op["tags"]}
    assert {
        "health",
        "scenarios",
        "state",
        "goals",
        "trials",
        "selections",
        "safety",
        "camera",
    } <= tags
    assert "HTTPBearer" in schema["components"]["securitySchemes"]
