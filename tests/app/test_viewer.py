"""The viser 3D view: it starts with the app on its own port, streams the scene to a
browser, and its controls hand commands to the nav service.

The browser here is a small viser client on the websocket (``ViserBrowser``): it speaks
the wire format of viser 1.1.1 (zstd-compressed msgpack frames from the server, msgpack
messages back), sends its camera as a browser does (viser counts a client as connected
from then), keeps the scene nodes and the GUI it was sent, and clicks like a user: ground
clicks as rays, buttons by label. The app is the real simulator app (``conftest``).
"""

from __future__ import annotations

import logging
import math
import socket
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import pytest
import viser
import zstandard
from hypothesis import given, settings
from hypothesis import strategies as st
from starlette.testclient import TestClient
from viser import _messages as vm
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from app.core.config import Settings
from app.main import create_app
from app.nav import commands as c
from app.viewer import LAYERS, ViewerOptions, ViserView
from app.viewer import geometry as g
from app.viewer.world import backend_map
from tests.app.conftest import LOOPBACK, TOKEN, free_point, occupied_point, wait_for

# ---------------------------------------------------------------------------- the browser


def decode_frame(raw: bytes) -> list[dict[str, Any]]:
    """The messages of one server frame: [8 B size][8 B zstd size][zstd msgpack][buffers]."""
    size = int.from_bytes(raw[:8], "little")
    packed = int.from_bytes(raw[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(raw[16 : 16 + packed], max_output_size=size)
    return list(msgspec.msgpack.decode(inner)["messages"])


class ViserBrowser:
    """A minimal viser client: reads every frame on a thread, keeps scene and GUI state."""

    def __init__(self, port: int) -> None:
        self.ws = connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
            max_size=None,
            open_timeout=10,
        )
        self._lock = threading.Lock()
        self.counts: Counter[str] = Counter()
        """messages received, by type"""
        self.frames: list[list[dict[str, Any]]] = []
        """(type, name) summaries of the messages of each frame after the replay"""
        self.replayed = False
        self.nodes: dict[str, str] = {}
        """scene node name -> message type that created it"""
        self.positions: Counter[str] = Counter()
        """SetPositionMessage count per node"""
        self.updated: Counter[str] = Counter()
        """SceneNodeUpdateMessage count per node (new data on an existing node)"""
        self.gui: dict[str, dict[str, Any]] = {}
        """uuid -> type, label, value, visible, disabled, _markdown, ..."""
        self.closed = threading.Event()
        self._reader = threading.Thread(target=self._read, name="viser-browser", daemon=True)
        self._reader.start()
        camera = vm.ViewerCameraMessage(
            wxyz=(1.0, 0.0, 0.0, 0.0),
            position=(-6.0, -9.0, 11.0),
            fov=1.0,
            near=0.01,
            far=1000.0,
            image_height=480,
            image_width=640,
            look_at=(5.0, 0.0, 0.0),
            up_direction=(0.0, 0.0, 1.0),
        )
        self.send(camera)

    def close(self) -> None:
        self.ws.close()
        self._reader.join(5.0)

    def __enter__(self) -> ViserBrowser:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- receiving
    def _read(self) -> None:
        try:
            while True:
                raw = self.ws.recv()
                assert isinstance(raw, bytes)
                self._apply(decode_frame(raw))
        except ConnectionClosed:
            pass
        finally:
            self.closed.set()

    def _apply(self, messages: list[dict[str, Any]]) -> None:
        with self._lock:
            if self.replayed:
                self.frames.append([{"type": m["type"], "name": m.get("name")} for m in messages])
            for m in messages:
                kind = m["type"]
                self.counts[kind] += 1
                name, uuid = m.get("name"), m.get("uuid")
                if kind == "ReplayDoneMessage":
                    self.replayed = True
                elif kind == "RemoveSceneNodeMessage":
                    self.nodes = {
                        n: t
                        for n, t in self.nodes.items()
                        if n != name and not n.startswith(name + "/")
                    }
                elif kind == "SetPositionMessage":
                    self.positions[name] += 1
                elif kind == "SceneNodeUpdateMessage":
                    self.updated[name] += 1
                elif name is not None and "props" in m:
                    self.nodes[name] = kind
                if kind == "GuiUpdateMessage":
                    self.gui.setdefault(uuid, {}).update(m["updates"])
                elif kind == "GuiRemoveMessage":
                    self.gui.pop(uuid, None)
                elif kind.startswith("Gui") and uuid is not None and "props" in m:
                    self.gui[uuid] = {"type": kind, "value": m.get("value"), **m["props"]}

    def node_names(self, prefix: str = "/") -> set[str]:
        with self._lock:
            return {n for n in self.nodes if n.startswith(prefix)}

    def node_type(self, name: str) -> str | None:
        with self._lock:
            return self.nodes.get(name)

    def widget(self, label: str) -> tuple[str, dict[str, Any]]:
        with self._lock:
            found = [(u, dict(w)) for u, w in self.gui.items() if w.get("label") == label]
        assert found, f"no GUI element labelled {label!r}"
        return found[-1]

    def markdowns(self) -> dict[str, str]:
        with self._lock:
            return {u: w["_markdown"] for u, w in self.gui.items() if "_markdown" in w}

    def markdown(self, uuid: str) -> str:
        return self.markdowns().get(uuid, "")

    # --------------------------------------------------------------- sending
    def send(self, message: Any) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def click_button(self, label: str) -> None:
        uuid, _ = self.widget(label)
        self.send(vm.GuiUpdateMessage(uuid, {"value": True}))

    def type_text(self, label: str, text: str) -> None:
        uuid, _ = self.widget(label)
        self.send(vm.GuiUpdateMessage(uuid, {"value": text}))

    def click_ray(self, origin: tuple[float, ...], direction: tuple[float, ...]) -> None:
        self.send(
            vm.ScenePointerMessage(
                event_type="click",
                ray_origin=tuple(float(v) for v in origin),  # type: ignore[arg-type]
                ray_direction=tuple(float(v) for v in direction),  # type: ignore[arg-type]
                screen_pos=((0.5, 0.5),),
                modifier=None,
            )
        )

    def click_ground(self, x: float, y: float) -> None:
        """A click whose ray, from a camera above and behind, meets the floor at (x, y)."""
        origin = (x - 3.0, y - 4.0, 6.0)
        self.click_ray(origin, (3.0 / 7.81, 4.0 / 7.81, -6.0 / 7.81))


def panel_message(browser: ViserBrowser) -> str:
    """uuid of this browser's message line (it starts read-only, the app has a token)."""
    return wait_for(
        lambda: next(
            (u for u, t in browser.markdowns().items() if t.startswith("**Read-only**")), None
        )
    )


def wait_said(
    browser: ViserBrowser, uuid: str, check: Callable[[str], bool], timeout: float = 10.0
) -> str:
    """Wait until the markdown ``uuid`` passes ``check``; fails with what it says."""
    deadline = time.monotonic() + timeout
    while not check(text := browser.markdown(uuid)):
        if time.monotonic() > deadline:
            pytest.fail(f"the panel says {text!r}")
        time.sleep(0.02)
    return text


def sign_in(browser: ViserBrowser, message: str | None = None) -> str:
    """Sign in with the operator token; returns the uuid of the message line."""
    message = message or panel_message(browser)
    browser.type_text("Operator token", TOKEN)
    browser.click_button("Sign in")
    wait_said(browser, message, lambda t: t == "Signed in.")
    wait_for(lambda: not browser.widget("E-STOP")[1]["disabled"])
    return message


# ---------------------------------------------------------------------------- the app


class SubmitSpy:
    """Wraps ``service.submit``: records each command, then submits it."""

    def __init__(self, submit: Callable[[c.Command], Any]) -> None:
        self._submit = submit
        self.commands: list[c.Command] = []

    def __call__(self, command: c.Command) -> Any:
        self.commands.append(command)
        return self._submit(command)

    def sent(self, kind: type) -> list[Any]:
        return [m for m in self.commands if isinstance(m, kind) and m.who == "viser"]


def viewer_settings(data_dir: Path, **overrides: Any) -> Settings:
    values: dict[str, Any] = {
        "DATA_DIR": data_dir,
        "OPERATOR_TOKEN": TOKEN,
        "SPEED": 5.0,
        "WRITER_INTERVAL": 0.05,
        "COMMAND_TIMEOUT": 20.0,
        "VISER_PORT": 0,
    }
    values.update(overrides)
    return Settings(**values)


class Running:
    def __init__(self, client: TestClient) -> None:
        self.client = client
        self.app: Any = client.app
        self.service = self.app.state.service
        self.view: ViserView = self.app.state.viewer
        self.spy = SubmitSpy(self.service.submit)
        # The view hands a browser's commands to service.submit as it is at connect time.
        self.service.submit = self.spy

    def state(self) -> dict[str, Any]:
        return self.service.latest.data


@pytest.fixture(scope="module")
def running(tmp_path_factory: pytest.TempPathFactory, nav_factory: Any) -> Iterator[Running]:
    config = viewer_settings(tmp_path_factory.mktemp("viewer") / "data")
    app = create_app(config, factory=nav_factory, web_dir=None)
    with TestClient(app, client=LOOPBACK) as client:
        yield Running(client)


# ---------------------------------------------------------------------------- tests


def test_the_view_starts_with_the_app_and_sends_the_scene(running: Running) -> None:
    view = running.view
    assert isinstance(view, ViserView)
    assert view.port > 0 and view.port != running.app.state.settings.PORT
    with ViserBrowser(view.port) as browser:
        wait_for(lambda: browser.node_names("/map/walls/"))
        assert all(browser.node_type(n) == "BoxMessage" for n in browser.node_names("/map/walls/"))
        assert browser.node_type("/robot/body") == "BoxMessage"
        assert browser.node_type("/robot/heading") == "ArrowMessage"
        wait_for(lambda: browser.node_type("/costmap") == "ImageMessage")
        people = [p["id"] for p in running.state()["people"]]
        assert people, "the scenario has people"
        wait_for(
            lambda: all(
                browser.node_type(f"/people/{pid}/body") == "CylinderMessage" for pid in people
            )
        )
        assert all(browser.node_type(f"/people/{pid}/id") == "LabelMessage" for pid in people)
        _, layer = browser.widget("Costmap layer")
        assert layer["type"] == "GuiDropdownMessage" and layer["value"] == "fused"
        assert {"fused", "obstacles", "predictions"} <= set(layer["options"])
        images = browser.counts["ImageMessage"] + browser.updated["/costmap"]
        drawn = view.costmap_updates
        uuid, _ = browser.widget("Costmap layer")
        try:
            browser.send(vm.GuiUpdateMessage(uuid, {"value": "obstacles"}))
            wait_for(lambda: view.layer == "obstacles")
            wait_for(lambda: view.costmap_updates > drawn)
            wait_for(lambda: browser.counts["ImageMessage"] + browser.updated["/costmap"] > images)
        finally:
            browser.send(vm.GuiUpdateMessage(uuid, {"value": "fused"}))
            wait_for(lambda: view.layer == "fused")
        _, camera = browser.widget("camera")
        assert camera["type"] == "GuiImageMessage"
        scenario = running.state()["scenario"]
        wait_for(lambda: any(t.startswith(f"**{scenario}**") for t in browser.markdowns().values()))


def increases(measure: Callable[[], float]) -> None:
    start = measure()
    wait_for(lambda: measure() > start)


def test_scene_updates_keep_arriving(running: Running) -> None:
    view = running.view
    with ViserBrowser(view.port) as browser:
        wait_for(lambda: browser.replayed)
        for _ in range(3):
            increases(lambda: view.updates)
            increases(lambda: len(browser.frames))  # frames after the replay
            increases(lambda: sum(browser.positions.values()))  # people walk
            increases(lambda: browser.counts["GuiUpdateMessage"])  # status: t = ... s


def test_each_update_is_one_atomic_batch_and_an_unchanged_costmap_is_not_resent(
    running: Running,
) -> None:
    """A second view over the running service, redrawn by hand from real snapshots."""

    class Port:
        backend = running.service.backend
        submit = staticmethod(running.service.submit)

        @staticmethod
        def latest_image() -> Any:
            return running.service.latest_image()

    view = ViserView(Port(), ViewerOptions(port=0, costmap_rate=1e6))
    view.start()
    try:
        buffer = view.server._websock_server.get_message_buffer()
        pushed: list[int] = []
        push = buffer.push

        def record(message: Any) -> None:
            pushed.append(buffer.atomic_counter)
            push(message)

        buffer.push = record
        snap = running.service.latest
        view.update(snap)
        assert pushed and all(depth > 0 for depth in pushed), "messages outside server.atomic()"
        assert view.costmap_updates == 1
        view.update(snap)  # the same costmap: no image
        assert view.costmap_updates == 1
        result = snap.result
        costmap = result.costmap
        changed = np.array(costmap.layers["fused"], copy=True)
        changed[: changed.shape[0] // 2] = 1.0
        new = type(costmap)(
            cost=changed,
            origin=costmap.origin,
            resolution=costmap.resolution,
            layers={**costmap.layers, "fused": changed},
        )
        rebuilt_same = type(costmap)(
            cost=costmap.cost,
            origin=costmap.origin,
            resolution=costmap.resolution,
            layers=dict(costmap.layers),
        )
        view.update(
            type(snap)(snap.seq + 1, snap.data, snap.text, result=_with(result, rebuilt_same))
        )
        assert view.costmap_updates == 1, "a rebuilt costmap with the same cells is not resent"
        view.update(type(snap)(snap.seq + 2, snap.data, snap.text, result=_with(result, new)))
        assert view.costmap_updates == 2
    finally:
        view.stop()


def _with(result: Any, costmap: Any) -> Any:
    import dataclasses

    return dataclasses.replace(result, costmap=costmap, costmap_changed=True)


def test_a_ground_click_sets_the_goal_and_a_refusal_shows_its_reason(running: Running) -> None:
    service, spy = running.service, running.spy
    with ViserBrowser(running.view.port) as browser:
        message = panel_message(browser)
        x, y = free_point(service)
        browser.click_ground(x, y)
        wait_said(browser, message, lambda t: "sign in with the operator token first" in t)
        assert not spy.sent(c.SetGoal), "a read-only browser sends nothing"
        browser.type_text("Operator token", "not-the-token")
        browser.click_button("Sign in")
        wait_said(browser, message, lambda t: t == "**Refused**: invalid operator token.")
        assert browser.widget("E-STOP")[1]["disabled"]

        sign_in(browser, message)
        browser.click_ground(x, y)
        wait_said(browser, message, lambda t: t.startswith("Goal set to"))
        goal = spy.sent(c.SetGoal)[-1]
        assert goal.x == pytest.approx(x, abs=1e-6) and goal.y == pytest.approx(y, abs=1e-6)
        wait_for(lambda: running.state()["goal"] == pytest.approx([x, y], abs=1e-3))
        wait_for(lambda: browser.node_type("/goal") == "CylinderMessage")

        ox, oy = occupied_point(service)
        reason = service.submit(c.SetGoal(x=ox, y=oy)).exception(10.0)
        assert isinstance(reason, c.CommandError)
        browser.click_ground(ox, oy)
        wait_said(browser, message, lambda t: t == f"**Refused** (goal): {reason}")
        assert spy.sent(c.SetGoal)[-1].x == pytest.approx(ox, abs=1e-6)
        assert running.state()["goal"] == pytest.approx([x, y], abs=1e-3), "goal unchanged"

        browser.click_ray((0.0, 0.0, 2.0), (1.0, 0.0, 0.5))  # above the horizon
        wait_said(browser, message, lambda t: "points away from the floor" in t)


def planned_for(state: dict[str, Any], goal: tuple[float, float]) -> bool:
    """The snapshot has candidates planned towards ``goal``."""
    return bool(state["candidates"]) and state["goal"] == pytest.approx(list(goal), abs=1e-3)


def test_path_buttons_override_and_the_safety_buttons_reach_the_service(running: Running) -> None:
    service, spy = running.service, running.spy
    with ViserBrowser(running.view.port) as browser:
        message = sign_in(browser)
        x, y = backend_map(service.backend)["goal"]  # far enough to still be planning
        browser.click_ground(x, y)
        wait_for(lambda: planned_for(running.state(), (x, y)))
        # Paused, the stack stands still: the candidates stay as they are while we choose.
        browser.click_button("Pause")
        wait_said(browser, message, lambda t: t == "Paused.")
        wait_for(lambda: running.state()["paused"] is True)
        paused = running.state()
        n = len(paused["candidates"])

        def visible(k: int) -> bool:
            return bool(browser.widget(f"Follow path {k}")[1]["visible"])

        # one button per candidate of the paused snapshot (the view may still be showing a
        # snapshot from just before the pause, with another count, for one redraw)
        wait_for(lambda: visible(n) and (n >= 6 or not visible(n + 1)))
        # and the buttons mean the set drawn last, the paused one (a button pressed while
        # the view still showed the previous goal's paths would be refused as stale)
        wait_for(
            lambda: all(
                ctl.plan_stamp == paused["plan_stamp"] for ctl in running.view.controls.values()
            )
        )
        lines = [f"/candidates/{k}" for k in range(n)]
        wait_for(lambda: all(browser.node_type(name) == "LineSegmentsMessage" for name in lines))
        assert all(browser.node_type(f"{name}/label") == "LabelMessage" for name in lines)

        browser.click_button(f"Follow path {n}")
        wait_said(browser, message, lambda t: t == f"Following path {n} (operator override).")
        override = spy.sent(c.Override)[-1]
        assert override.index == n - 1 and override.path is None
        assert override.plan_stamp == paused["plan_stamp"]
        wait_for(lambda: running.state()["override"] is True)
        browser.click_button("Release override")
        wait_for(lambda: running.state()["override"] is False)
        assert spy.sent(c.Release)
        browser.click_button("Resume")
        wait_for(lambda: running.state()["paused"] is False)

        browser.click_button("E-STOP")
        wait_for(lambda: running.state()["estop"] is True)
        wait_said(browser, message, lambda t: "E-STOP" in t)
        reason = service.submit(c.SetGoal(x=x, y=y)).exception(10.0)
        assert isinstance(reason, c.CommandError)
        browser.click_ground(x, y)
        wait_said(browser, message, lambda t: t == f"**Refused** (goal): {reason}")
        browser.click_button("Resume")
        wait_for(lambda: running.state()["estop"] is False)
        assert spy.sent(c.EStop) and spy.sent(c.Pause) and len(spy.sent(c.Resume)) == 2


def test_the_view_stops_with_the_app_and_frees_its_port(tmp_path: Path, nav_factory: Any) -> None:
    app = create_app(viewer_settings(tmp_path / "data"), factory=nav_factory, web_dir=None)
    with TestClient(app, client=LOOPBACK):
        view = app.state.viewer
        port, thread = view.port, view._thread
        browser = ViserBrowser(port)
        panel_message(browser)  # connected, with its own controls
        assert thread is not None and thread.is_alive()
    assert app.state.viewer is None and view.server is None and view.port == 0
    assert not thread.is_alive()
    assert browser.closed.wait(10.0), "the browser's connection is closed"
    with socket.socket() as s:
        # as a server binds (closed connections may linger in TIME_WAIT): fails while
        # anything still listens on the port
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
        s.listen()


def test_viser_enabled_false_runs_the_app_without_a_view(tmp_path: Path, nav_factory: Any) -> None:
    config = viewer_settings(tmp_path / "data", VISER_ENABLED=False)
    app = create_app(config, factory=nav_factory, web_dir=None)
    with TestClient(app, client=LOOPBACK) as client:
        assert app.state.viewer is None
        assert client.get("/api/state").status_code == 200


def test_a_view_that_cannot_start_is_logged_and_the_server_runs(
    tmp_path: Path, nav_factory: Any, monkeypatch: pytest.MonkeyPatch, caplog: Any
) -> None:
    def refuse(*_a: Any, **_k: Any) -> Any:
        raise OSError("address already in use")

    monkeypatch.setattr(viser, "ViserServer", refuse)
    app = create_app(viewer_settings(tmp_path / "data"), factory=nav_factory, web_dir=None)
    with (
        caplog.at_level(logging.WARNING, logger="app.main"),
        TestClient(app, client=LOOPBACK) as client,
    ):
        assert app.state.viewer is None
        assert client.get("/api/state").status_code == 200
    assert any(
        "3D view did not start" in r.getMessage() and "address already in use" in r.getMessage()
        for r in caplog.records
    )


# ---------------------------------------------------------------------------- geometry

finite = st.floats(-50.0, 50.0, allow_nan=False)


@settings(deadline=None, max_examples=60)  # a shared 2-core machine: no deadline
@given(finite, finite, st.floats(0.1, 30.0), finite, finite, st.floats(-5.0, -0.01))
def test_the_click_ray_meets_the_floor_on_the_ray(
    ox: float, oy: float, oz: float, dx: float, dy: float, dz: float
) -> None:
    hit = g.ray_floor((ox, oy, oz), (dx, dy, dz))
    t = -oz / dz
    assert hit == pytest.approx([ox + t * dx, oy + t * dy], rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(
    ("origin", "direction"),
    [((0, 0, 2), (1, 0, 0)), ((0, 0, 2), (1, 0, 0.3)), ((0, 0, -1), (0, 0, -1))],
)
def test_a_ray_that_misses_the_floor_is_refused(
    origin: tuple[float, ...], direction: tuple[float, ...]
) -> None:
    with pytest.raises(g.NoFloorHit):
        g.ray_floor(origin, direction)


@settings(deadline=None, max_examples=60)  # a shared 2-core machine: no deadline
@given(st.integers(1, 300), st.integers(1, 300), st.integers(1, 120), st.integers(0, 2**31))
def test_downsizing_keeps_the_size_bound_and_every_lethal_cell(
    h: int, w: int, max_side: int, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    layer = (rng.random((h, w)) > 0.995).astype(np.float32)
    small = g.downsize(layer, max_side)
    assert max(small.shape) <= max_side
    assert small.max() == layer.max()
    assert small.sum() <= layer.sum()


@settings(deadline=None, max_examples=60)  # a shared 2-core machine: no deadline
@given(
    st.integers(1, 40),
    st.integers(1, 40),
    st.floats(-6.0, 6.0),
    st.floats(-6.0, 6.0),
    st.sampled_from([0.1, 0.2, 0.25]),
    st.integers(0, 2**31),
)
def test_a_window_pasted_on_the_canvas_keeps_each_cell_where_it_is(
    h: int, w: int, ox: float, oy: float, cell: float, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    layer = np.where(rng.random((h, w)) > 0.9, rng.random((h, w)), 0.0)
    resolution, canvas_origin, shape = 0.1, (-2.0, -1.5), (30, 50)
    canvas = g.paste_max(layer, (ox, oy), resolution, canvas_origin, cell, shape)
    assert canvas.shape == shape
    rows, cols = np.nonzero(layer)
    xs, ys = ox + (cols + 0.5) * resolution, oy + (rows + 0.5) * resolution
    c = np.floor((xs - canvas_origin[0]) / cell).astype(int)
    r = np.floor((ys - canvas_origin[1]) / cell).astype(int)
    inside = (r >= 0) & (r < shape[0]) & (c >= 0) & (c < shape[1])
    for i, j, v in zip(r[inside], c[inside], layer[rows, cols][inside], strict=True):
        assert canvas[i, j] >= v  # every cell lands in the canvas cell holding its centre
    assert canvas.sum() <= layer[rows, cols][inside].sum() + 1e-9  # and nowhere else


def test_colorize_leaves_free_cells_transparent_and_follows_the_cost() -> None:
    layer = np.array([[0.0, 0.5, 1.0]])
    rgba = g.colorize(layer)
    assert rgba.shape == (1, 3, 4) and rgba.dtype == np.uint8
    assert rgba[0, 0, 3] == 0 and 0 < rgba[0, 1, 3] < rgba[0, 2, 3]
    brightness = rgba[0, :, :3].astype(int).sum(axis=1)
    assert brightness[2] > brightness[1] > brightness[0]


def test_footprint_and_polylines() -> None:
    corners = g.footprint_corners(1.0, 2.0, math.pi / 2, 1.1, 0.5)
    assert np.ptp(corners[:, 1]) == pytest.approx(1.1) and np.ptp(corners[:, 0]) == pytest.approx(
        0.5
    )
    assert corners.mean(axis=0) == pytest.approx([1.0, 2.0])
    seg = g.polyline_segments([[0, 0], [1, 0], [1, 1]], z=0.1)
    assert seg.shape == (2, 2, 3) and np.all(seg[..., 2] == np.float32(0.1))
    assert g.closed_segments(corners).shape == (4, 2, 3)
    samples = np.zeros((2, 3, 4, 2))
    assert g.sample_segments(samples, np.zeros((2, 2))).shape == (2 * 3 * 4, 2, 3)


def test_layers_offer_the_issue_s_three() -> None:
    assert {"obstacles", "predictions", "fused"} <= set(LAYERS)
    with pytest.raises(ValueError):
        ViserView(object(), ViewerOptions(layer="nope"))  # type: ignore[arg-type]
