"""The viser 3D view: a tick sink that mirrors the nav stack's state into a viser scene.

``publish`` (nav thread) only stores the newest snapshot and wakes the view's own thread,
so the loop never waits on the view. That thread redraws at most ``rate`` times a second,
each redraw one ``server.atomic()`` batch: robot, people (cylinders with IDs and velocity
arrows), predicted samples (faint lines), candidates (numbered; the chosen one thick and
orange, the followed one green), goal, and the costmap as a colour-mapped ground image
(the rolling window laid onto one still image over the map's bounds, downsized, sent only
when its cells changed and at most ``costmap_rate`` a second). Walls and props are drawn
once per scenario. Nodes that change every update (arrows, samples, the costmap image) are
made once and then only get new data. With no browser connected nothing is redrawn.

A click on the ground sets the goal: the click's ray is intersected with z = 0 and a
``SetGoal`` command goes to the nav service; its refusal is shown in that browser's panel.
viser callbacks never touch the stack.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any, Protocol

import cv2
import numpy as np

from app.nav import commands as c
from app.nav.snapshot import Snapshot
from app.viewer import geometry as g
from app.viewer.panel import ClientControls, selection_markdown, status_markdown
from app.viewer.world import backend_map, wall_box

log = logging.getLogger(__name__)

LAYERS = ("fused", "obstacles", "predictions", "inflation")

CANDIDATE = (70, 110, 230)
CHOSEN = (255, 140, 0)
FOLLOWED = (20, 170, 60)
PERSON = (60, 90, 200)
PREDICTION = (150, 150, 230)


class NavPort(Protocol):
    """What the view needs of the nav service."""

    backend: Any

    def submit(self, command: c.Command) -> Future[Any]: ...

    def latest_image(self) -> tuple[int, np.ndarray] | None: ...


@dataclass(frozen=True)
class ViewerOptions:
    host: str = "127.0.0.1"
    port: int = 8080
    """0 = any free port; a busy port moves to the next free one (``ViserView.port``)"""
    rate: float = 10.0
    """most scene updates per second [Hz, wall time]"""
    costmap_rate: float = 2.0
    """most costmap image updates per second [Hz]"""
    costmap_max_side: int = 100
    """[cells] of the sent costmap image (block maximum of the full grid)"""
    image_rate: float = 2.0
    """most camera image updates per second [Hz]"""
    image_width: int = 320
    """[px] of the camera image in the panel"""
    layer: str = "fused"
    token: str | None = None
    """operator token a browser must type before it may send commands; None = open"""
    command_timeout: float = 10.0
    """[s] a control waits for the nav thread's answer"""


class ViserView:
    def __init__(self, service: NavPort, options: ViewerOptions | None = None) -> None:
        self.service = service
        self.options = options or ViewerOptions()
        if self.options.layer not in LAYERS:
            raise ValueError(f"layer must be one of {LAYERS}, not {self.options.layer!r}")
        self.layer = self.options.layer
        self.server: Any = None
        self.updates = 0
        """scene updates sent so far"""
        self.costmap_updates = 0
        self.controls: dict[int, ClientControls] = {}
        self._controls_lock = threading.Lock()
        self._latest: Snapshot | None = None
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._map_scenario: str | None = None
        self._people: set[int] = set()
        self._candidate_names: set[str] = set()
        self._costmap_at = -np.inf
        self._costmap_dirty = True
        self._costmap_seen: Any = None
        """the Costmap object last looked at (held, so its identity means "unchanged")"""
        self._costmap_key: Any = None
        self._costmap_image: Any = None
        self._bounds: tuple[float, float, float, float] | None = None
        """(x0, x1, y0, y1) of the drawn map [m]; the costmap image covers them"""
        """layer, extent and downsized cells of the image last sent"""
        self._image_version = 0
        self._image_at = -np.inf
        self._texts: dict[str, str] = {}
        self._candidates_key: Any = None
        self._map_handles: list[Any] = []
        self._robot: Any = None
        self._goal: Any = None
        self._person_handles: dict[int, Any] = {}
        self._segment_handles: dict[str, Any] = {}
        """the velocity arrows and the predicted samples, by node name"""

    # ------------------------------------------------------------------ lifecycle
    @property
    def port(self) -> int:
        return int(self.server.get_port()) if self.server is not None else 0

    def start(self) -> None:
        import viser

        o = self.options
        self.server = viser.ViserServer(host=o.host, port=o.port, verbose=False)
        server = self.server
        server.scene.set_up_direction("+z")
        server.scene.add_grid(
            "/grid", width=40.0, height=40.0, cell_size=1.0, position=(7, 0, -0.01)
        )
        gui = server.gui
        self.status = gui.add_markdown("waiting for the first tick", order=0)
        self.selection = gui.add_markdown("**Selection**: none yet.", order=10)
        self.camera = gui.add_image(np.zeros((240, 320, 3), np.uint8), label="camera", order=20)
        self.layer_menu = gui.add_dropdown(
            "Costmap layer", LAYERS, initial_value=self.layer, order=30
        )
        self.layer_menu.on_update(lambda _e: self._set_layer(self.layer_menu.value))
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)
        server.scene.on_click()(self.handle_click)
        self._thread = threading.Thread(target=self._run, name="viser-view", daemon=True)
        self._thread.start()
        log.info("3D view on http://%s:%d", o.host, self.port)

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(5.0)
            self._thread = None
        with self._controls_lock:
            for controls in self.controls.values():
                controls.closed = True
            self.controls.clear()
        if self.server is not None:
            self.server.stop()
            self.server = None

    # ------------------------------------------------------------------ sink (nav thread)
    def publish(self, snapshot: Snapshot) -> None:
        self._latest = snapshot
        self._wake.set()

    # ------------------------------------------------------------------ clients
    def _connect(self, client: Any) -> None:
        o = self.options
        controls = ClientControls(
            client, self.service.submit, token=o.token, timeout=o.command_timeout
        )
        latest = self._latest
        if latest is not None:
            controls.show_candidates(
                len(latest.data.get("candidates") or ()), latest.data.get("plan_stamp")
            )
        with self._controls_lock:
            self.controls[client.client_id] = controls
        self._wake.set()
        client.camera.position = (-6.0, -9.0, 11.0)
        client.camera.look_at = (5.0, 0.0, 0.0)
        client.camera.up_direction = (0.0, 0.0, 1.0)

    def _disconnect(self, client: Any) -> None:
        with self._controls_lock:
            controls = self.controls.pop(client.client_id, None)
        if controls is not None:
            controls.closed = True

    def handle_click(self, event: Any) -> Any:
        """A click in the scene: its ray meets the floor there, which becomes the goal."""
        with self._controls_lock:
            controls = self.controls.get(event.client_id)
        if controls is None:
            return None
        try:
            xy = g.ray_floor(event.ray_origin, event.ray_direction)
        except g.NoFloorHit as exc:
            controls.say(f"**Refused** (goal): {exc}")
            return None
        return controls.send(c.SetGoal(x=float(xy[0]), y=float(xy[1]), who="viser"), "goal")

    def _set_layer(self, layer: str) -> None:
        self.layer = layer
        self._costmap_dirty = True
        self._wake.set()

    # ------------------------------------------------------------------ the thread
    def _run(self) -> None:
        period = 1.0 / self.options.rate
        last = -np.inf
        seen = -1
        failed = ""
        while not self._stop.is_set():
            self._wake.wait(period)
            self._wake.clear()
            wait = last + period - time.monotonic()
            if wait > 0 and self._stop.wait(wait):
                break
            snap = self._latest
            if snap is None or (snap.seq == seen and not self._costmap_dirty):
                continue
            with self._controls_lock:
                watched = bool(self.controls)
            if not watched:
                # Nobody looks: skip the work; the next browser gets the persistent scene
                # and, within one period, the fresh state.
                continue
            started = time.monotonic()  # the period runs from start to start
            try:
                self.update(snap)
                failed = ""
            except Exception as exc:
                if repr(exc) != failed:  # once per distinct error, not at the update rate
                    log.exception("3D view update failed")
                failed = repr(exc)
            seen, last = snap.seq, started

    def update(self, snap: Snapshot) -> None:
        """Redraw from one snapshot, as one atomic batch."""
        server = self.server
        if server is None:
            return
        data, result = snap.data, snap.result
        with server.atomic():
            if data.get("scenario") != self._map_scenario:
                self._draw_map(data.get("scenario"))
            self._draw_robot(data)
            self._draw_people(data)
            self._draw_predictions(result)
            self._draw_candidates(data)
            self._draw_goal(data)
            self._draw_costmap(result)
            self._text("status", self.status, status_markdown(data))
            self._text("selection", self.selection, selection_markdown(data))
            self._draw_camera()
        count = len(data.get("candidates") or ())
        with self._controls_lock:
            controls = list(self.controls.values())
        for ctl in controls:
            ctl.show_candidates(count, data.get("plan_stamp"))
        self.updates += 1

    # ------------------------------------------------------------------ drawing
    def _text(self, key: str, handle: Any, text: str) -> None:
        if self._texts.get(key) != text:
            self._texts[key] = text
            handle.content = text

    def _draw_map(self, scenario: str | None) -> None:
        world = backend_map(self.service.backend)
        if world is None or world["scenario"] != scenario:
            return  # a scenario is loading: try again on the next snapshot
        for handle in self._map_handles:
            handle.remove()
        scene = self.server.scene
        handles: list[Any] = []
        for i, wall in enumerate(world["walls"]):
            centre, dims, yaw = wall_box(wall)
            handles.append(
                scene.add_box(
                    f"/map/walls/{i}",
                    color=(150, 200, 230) if wall["glass"] else (185, 185, 185),
                    dimensions=dims,
                    opacity=0.35 if wall["glass"] else None,
                    position=centre,
                    wxyz=g.yaw_wxyz(yaw),
                )
            )
        for prop in world["props"]:
            depth, width, height = prop["size"]
            colour = tuple(prop["color"]) if prop["color"] else (160, 120, 80)
            handles.append(
                scene.add_box(
                    f"/map/props/{prop['id']}",
                    color=colour,
                    dimensions=(depth, width, height),
                    position=(*prop["center"], prop["elevation"] + height / 2.0),
                    wxyz=g.yaw_wxyz(prop["yaw"]),
                )
            )
            top = prop["elevation"] + height + 0.15
            handles.append(
                scene.add_label(
                    f"/map/labels/{prop['id']}",
                    prop["kind"],
                    position=(*prop["center"], top),
                    font_screen_scale=0.7,
                    anchor="bottom-center",
                )
            )
        x0, x1, y0, y1 = world["bounds"]
        outline = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        handles.append(
            scene.add_line_segments(
                "/map/bounds", g.closed_segments(outline, 0.01), (120, 120, 120), thickness=0.03
            )
        )
        robot = world["robot"]
        self._robot = scene.add_frame("/robot", show_axes=False)
        handles.append(self._robot)
        handles.append(
            scene.add_box(
                "/robot/body",
                color=(240, 200, 40),
                dimensions=(robot["length"], robot["width"], 0.5),
                position=(0.0, 0.0, 0.25),
                opacity=0.85,
            )
        )
        handles.append(
            scene.add_arrows(
                "/robot/heading",
                np.array([[[0.0, 0.0, 0.55], [robot["length"] / 2 + 0.35, 0.0, 0.55]]]),
                (200, 60, 20),
                shaft_radius=0.03,
                head_radius=0.08,
                head_length=0.15,
            )
        )
        self._map_handles = handles
        self._map_scenario = scenario
        self._bounds = (float(x0), float(x1), float(y0), float(y1))
        self._costmap_dirty = True
        log.info("3D view: drew the map of %s", scenario)

    def _draw_robot(self, data: dict[str, Any]) -> None:
        if self._robot is None:
            return
        r = data["robot"]
        self._robot.position = (r["x"] or 0.0, r["y"] or 0.0, 0.0)
        self._robot.wxyz = g.yaw_wxyz(r["theta"] or 0.0)

    def _draw_people(self, data: dict[str, Any]) -> None:
        scene = self.server.scene
        people = data.get("people") or []
        ids = {int(p["id"]) for p in people}
        for pid in self._people - ids:
            self._person_handles.pop(pid).remove()
        for p in people:
            pid = int(p["id"])
            frame = self._person_handles.get(pid)
            if frame is None:
                frame = scene.add_frame(f"/people/{pid}", show_axes=False)
                scene.add_cylinder(
                    f"/people/{pid}/body",
                    radius=0.2,
                    height=1.7,
                    color=PERSON,
                    position=(0.0, 0.0, 0.85),
                )
                scene.add_label(
                    f"/people/{pid}/id",
                    f"ID {pid}",
                    position=(0.0, 0.0, 1.95),
                    anchor="bottom-center",
                )
                self._person_handles[pid] = frame
            frame.position = (p["xy"][0], p["xy"][1], 0.0)
        self._people = ids
        arrows = [
            [[p["xy"][0], p["xy"][1], 1.0], [p["xy"][0] + p["v"][0], p["xy"][1] + p["v"][1], 1.0]]
            for p in people
            if np.hypot(p["v"][0], p["v"][1]) > 0.05
        ]
        self._show_segments(
            "/velocities",
            np.asarray(arrows, dtype=np.float32).reshape(-1, 2, 3),
            lambda seg: scene.add_arrows(
                "/velocities",
                seg,
                (230, 60, 60),
                shaft_radius=0.025,
                head_radius=0.07,
                head_length=0.15,
            ),
        )

    def _draw_predictions(self, result: Any) -> None:
        pred = getattr(result, "predictions", None)
        seg = (
            g.sample_segments(pred.samples, pred.current)
            if pred is not None
            else np.zeros((0, 2, 3), np.float32)
        )
        scene = self.server.scene
        self._show_segments(
            "/predictions",
            seg,
            lambda seg: scene.add_line_segments("/predictions", seg, PREDICTION, thickness=0.015),
        )

    def _show_segments(self, name: str, seg: np.ndarray, make: Any) -> None:
        """Show (N, 2, 3) segments on the node ``name``: made once, then only its points
        change (making a viser handle costs far more than assigning its points)."""
        handle = self._segment_handles.get(name)
        if not len(seg):
            if handle is not None and handle.visible:
                handle.visible = False
            return
        if handle is None:
            self._segment_handles[name] = make(seg)
            return
        handle.points = seg
        handle.visible = True

    def _draw_candidates(self, data: dict[str, Any]) -> None:
        cands = data.get("candidates") or []
        sel = data.get("selection")
        chosen = sel["index"] if sel else None
        followed = data.get("followed")
        key = (
            tuple((c_["index"], tuple(map(tuple, c_["points"]))) for c_ in cands),
            chosen,
            followed,
        )
        if key == self._candidates_key:
            return
        self._candidates_key = key
        scene = self.server.scene
        names: set[str] = set()
        for cand in cands:
            k = int(cand["index"])
            pts = np.asarray(cand["points"], dtype=np.float64)
            if len(pts) < 2:
                continue
            colour, thick, z = CANDIDATE, 0.04, 0.05
            if k == followed:
                colour, thick, z = FOLLOWED, 0.08, 0.07
            if k == chosen:
                colour, thick = CHOSEN, 0.1
            name = f"/candidates/{k}"
            scene.add_line_segments(name, g.polyline_segments(pts, z), colour, thickness=thick)
            at = pts[min(len(pts) - 1, max(1, len(pts) * 2 // 5))]
            scene.add_label(
                f"{name}/label",
                str(cand["label"]),
                position=(float(at[0]), float(at[1]), 0.3),
                anchor="center-center",
                font_screen_scale=1.3,
            )
            names.add(name)
        for stale in self._candidate_names - names:
            scene.remove_by_name(stale)
        self._candidate_names = names

    def _draw_goal(self, data: dict[str, Any]) -> None:
        goal = data.get("goal")
        scene = self.server.scene
        if goal is None:
            if self._goal is not None:
                self._goal.visible = False
            return
        if self._goal is None:
            self._goal = scene.add_cylinder(
                "/goal",
                radius=0.25,
                height=0.05,
                color=(220, 30, 120),
            )
        self._goal.position = (goal[0], goal[1], 0.03)
        self._goal.visible = True

    def _draw_costmap(self, result: Any) -> None:
        costmap = getattr(result, "costmap", None)
        if costmap is None:
            return
        if costmap is self._costmap_seen and not self._costmap_dirty:
            return
        now = time.monotonic()
        if now - self._costmap_at < 1.0 / self.options.costmap_rate:
            self._costmap_dirty = True  # drawn by a later update, even if no tick follows
            return
        layer = costmap.layers.get(self.layer)
        if layer is None:
            layer = costmap.cost
        if self._bounds is not None:
            # A still image over the whole map: the rolling window's cells are laid onto it,
            # so a browser that shows an older picture shows it in the right place.
            bx0, bx1, by0, by1 = self._bounds
            cell = max(
                costmap.resolution, max(bx1 - bx0, by1 - by0) / self.options.costmap_max_side
            )
            shape = (math.ceil((by1 - by0) / cell - 1e-9), math.ceil((bx1 - bx0) / cell - 1e-9))
            small = g.paste_max(layer, costmap.origin, costmap.resolution, (bx0, by0), cell, shape)
            x0, y0, size = bx0, by0, (shape[1] * cell, shape[0] * cell)
        else:  # no map: the window itself, wherever it is
            small = g.downsize(layer, self.options.costmap_max_side)
            x0, x1, y0, y1 = costmap.extent
            size = (x1 - x0, y1 - y0)
        key = (self.layer, x0, y0, size, small.shape, small.tobytes())
        self._costmap_seen, self._costmap_dirty = costmap, False
        if key == self._costmap_key:
            return  # rebuilt but the same picture (a still scene, a paused robot)
        rgba = g.colorize(small)
        centre = (x0 + size[0] / 2.0, y0 + size[1] / 2.0, 0.005)
        handle = self._costmap_image
        if handle is not None and (handle.render_width, handle.render_height) == size:
            handle.image = rgba  # new cells on the same node: no blank ground while it loads
            handle.position = centre
        else:
            self._costmap_image = self.server.scene.add_image(
                "/costmap",
                rgba,
                render_width=size[0],
                render_height=size[1],
                format="png",
                position=centre,
                cast_shadow=False,
                receive_shadow=False,
            )
        self._costmap_at, self._costmap_key = now, key
        self.costmap_updates += 1

    def _draw_camera(self) -> None:
        latest = self.service.latest_image()
        now = time.monotonic()
        if latest is None or latest[0] == self._image_version:
            return
        if now - self._image_at < 1.0 / self.options.image_rate:
            return
        version, image = latest
        h, w = image.shape[:2]
        width = min(self.options.image_width, w)
        small = cv2.resize(
            image, (width, max(1, round(h * width / w))), interpolation=cv2.INTER_AREA
        )
        self.camera.image = small
        self._image_version, self._image_at = version, now
