"""The nav service: one thread that owns the backend and the NavStack and paces the loop.

Loop (fixed rate, ``period`` = 1 / (TICK_RATE * SPEED) of wall time): wait for the next
slot while applying queued commands -> ``backend.sense()`` -> ``stack.tick(frame)`` ->
choose the command (the stack's; zero when e-stopped; the operator's in manual mode, zero
when the dead-man timer ran out) -> ``backend.command`` -> trial sample and records ->
snapshot to the sinks. A tick that starts more than ``late_tolerance`` periods after its
slot is late; when the loop falls more than a period behind it skips the missed slots and
counts them as late.

The thread is the only one touching the stack and the backend. Handlers submit commands
(``submit``) and await the returned future. An e-stop is applied at once: the thread
wakes, runs a tick with a zero command and keeps commanding zero until resumed.
"""

from __future__ import annotations

import contextlib
import logging
import math
import queue
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from concurrent.futures import Future, InvalidStateError
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

import numpy as np

from app.nav import commands as c
from app.nav.factory import NavFactory
from app.nav.snapshot import Snapshot, TickSink, build_snapshot, publish_to
from app.nav.trial import TrialRun
from app.storage.records import (
    EventRecord,
    NullSink,
    RecordSink,
    SelectionRecord,
    TrialUpdate,
    round_points,
)
from navcore import pipeline_types as st
from navcore.errors import GoalOccupied, GoalOutOfBounds, StaleCandidates
from navcore.metrics.episode import header_to_dict
from navcore.pipeline_types import TickResult
from navcore.types import Selection, SensorFrame, VelocityCommand

log = logging.getLogger(__name__)

GOAL_CLEARANCE = 0.3
"""a goal closer than this to a wall or prop is refused [m] (about the robot's half width)"""


@dataclass(frozen=True)
class ServiceOptions:
    scenario: str | None = None
    """loaded at start; None = the first listed"""
    selector: str | None = None
    config: Mapping[str, Any] | None = None
    seed: int = 0
    tick_rate: float = 10.0
    """[Hz] of simulated time"""
    speed: float = 1.0
    """simulated seconds per wall second"""
    late_tolerance: float = 0.1
    """[periods]"""
    deadman: float = 0.5
    """[s] wall time"""
    max_speed: float = 0.8
    """manual driving limit [m/s]"""
    max_yaw_rate: float = 1.0
    """manual driving limit [rad/s]"""

    @property
    def period(self) -> float:
        return 1.0 / (self.tick_rate * self.speed)


@dataclass(frozen=True)
class LoopStats:
    ticks: int
    late: int
    skipped: int
    late_ratio: float
    delay_p50_ms: float
    delay_p99_ms: float
    tick_p50_ms: float
    tick_p99_ms: float

    def as_dict(self) -> dict[str, Any]:
        return {k: round(v, 4) if isinstance(v, float) else v for k, v in self.__dict__.items()}


class NavService:
    def __init__(
        self,
        factory: NavFactory,
        options: ServiceOptions | None = None,
        *,
        records: RecordSink | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.factory = factory
        self.options = options or ServiceOptions()
        self.records: RecordSink = records or NullSink()
        self._clock = clock
        self._queue: queue.Queue[c.Command] = queue.Queue()
        self._sinks: list[TickSink] = []
        self._thread: threading.Thread | None = None
        self._stopping = threading.Event()
        self._ready: Future[None] = Future()
        # state owned by the nav thread (read-only elsewhere)
        self.backend: Any = None
        self.stack: Any = None
        self.scenario: str | None = None
        self.selector: str | None = None
        self.seed = self.options.seed
        self.config: Mapping[str, Any] | None = self.options.config
        self.mode: c.Mode = "auto"
        self.estopped = False
        self.paused = False
        self.trial: TrialRun | None = None
        self.latest: Snapshot | None = None
        self._manual = (0.0, 0.0, -math.inf)  # v, w, received (monotonic)
        self._manual_clients = 0
        self._last_result: TickResult | None = None
        self._last_frame: SensorFrame | None = None
        self._last_selection: Any = None
        self._requests: dict[float, Any] = {}
        self._image: tuple[int, np.ndarray] | None = None
        self._image_obj: Any = None
        self._jpeg: tuple[int, bytes] | None = None
        self._jpeg_lock = threading.Lock()
        self._map: tuple[Any, dict[str, Any] | None] | None = None
        self._seq = 0
        self._tick_now = False
        self._ticks = 0
        self._late = 0
        self._skipped = 0
        self._delays: deque[float] = deque(maxlen=5000)
        self._durations: deque[float] = deque(maxlen=5000)

    # ------------------------------------------------------------------ lifecycle
    def add_sink(self, sink: TickSink) -> None:
        self._sinks = [*self._sinks, sink]

    def remove_sink(self, sink: TickSink) -> None:
        self._sinks = [s for s in self._sinks if s is not sink]

    def start(self, timeout: float = 120.0) -> None:
        """Start the thread; returns after the first tick (raises the load's error)."""
        if self._thread is not None:
            return
        self._thread = threading.Thread(target=self._run, name="nav-service", daemon=True)
        self._thread.start()
        self._ready.result(timeout)

    def stop(self, timeout: float = 10.0) -> None:
        """Stop the loop; a running trial ends as aborted; the robot is stopped."""
        if self._thread is None:
            return
        self._stopping.set()
        self._queue.put(c.Shutdown())
        self._thread.join(timeout)
        if self._thread.is_alive():
            log.error("nav thread did not stop within %.1f s", timeout)
        self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def submit(self, command: c.Command) -> Future[Any]:
        if not self.running:
            command.future.set_exception(c.ServiceUnavailable("the nav service is not running"))
            return command.future
        self._queue.put(command)
        return command.future

    # ------------------------------------------------------------------ read side
    def stats(self) -> LoopStats:
        delays = np.array(self._delays) if self._delays else np.zeros(1)
        durations = np.array(self._durations) if self._durations else np.zeros(1)
        total = self._ticks + self._skipped
        return LoopStats(
            ticks=self._ticks,
            late=self._late,
            skipped=self._skipped,
            late_ratio=(self._late + self._skipped) / total if total else 0.0,
            delay_p50_ms=float(np.percentile(delays, 50) * 1e3),
            delay_p99_ms=float(np.percentile(delays, 99) * 1e3),
            tick_p50_ms=float(np.percentile(durations, 50) * 1e3),
            tick_p99_ms=float(np.percentile(durations, 99) * 1e3),
        )

    def counts(self) -> tuple[int, int, int]:
        """(ticks, late ticks, skipped slots) so far."""
        return self._ticks, self._late, self._skipped

    def reset_stats(self) -> None:
        self._ticks = self._late = self._skipped = 0
        self._delays.clear()
        self._durations.clear()

    def latest_image(self) -> tuple[int, np.ndarray] | None:
        """(version, (H, W, 3) RGB) of the newest annotated (else raw) camera image."""
        return self._image

    def latest_jpeg(self) -> tuple[int, bytes] | None:
        """(version, JPEG bytes) of ``latest_image``, encoded once per new image."""
        latest = self._image
        if latest is None:
            return None
        version, image = latest
        with self._jpeg_lock:
            if self._jpeg is None or self._jpeg[0] != version:
                import cv2

                bgr = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR)
                ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, 85])
                if not ok:
                    raise ValueError("JPEG encoding failed")
                self._jpeg = (version, buf.tobytes())
            return self._jpeg

    def loaded_map(self) -> dict[str, Any] | None:
        """The loaded simulator's map (walls, props, bounds, robot size); None without one."""
        backend, cached = self.backend, self._map
        if cached is None or cached[0] is not backend:
            from app.viewer.world import backend_map

            cached = (backend, None if backend is None else backend_map(backend))
            self._map = cached
        return cached[1]

    @property
    def trial_id(self) -> int | None:
        trial = self.trial
        return trial.trial_id if trial is not None else None

    def live_metrics(self, trial_id: int) -> dict[str, Any] | None:
        trial = self.trial
        if trial is None or trial.trial_id != trial_id:
            return None
        return {**trial.latest, "duration": trial.elapsed()}

    # ------------------------------------------------------------------ the thread
    def _run(self) -> None:
        try:
            names = [n for n, _ in self.factory.scenarios()]
            scenario = self.options.scenario or (names[0] if names else None)
            if scenario is None:
                raise c.NotFound("no scenarios are available")
            self._load(scenario, self.options.selector, self.options.config, self.seed)
        except BaseException as exc:
            self._ready.set_exception(exc)
            return
        try:
            self._loop()
        except Exception as exc:
            log.exception("nav thread failed; stopping the robot")
            _resolve(self._ready, error=exc)
        finally:
            _resolve(self._ready, error=c.ServiceUnavailable("the nav service stopped"))
            self._shutdown()

    def _loop(self) -> None:
        period = self.options.period
        next_slot = self._clock()
        while not self._stopping.is_set():
            self._drain(next_slot)
            if self._stopping.is_set():
                break
            start = self._clock()
            if self._tick_now:  # an e-stop: tick at once and restart the schedule
                self._tick_now = False
                next_slot = start
            delay = max(0.0, start - next_slot)
            self._delays.append(delay)
            if delay > self.options.late_tolerance * period:
                self._late += 1
            self._ticks += 1
            self._tick()
            end = self._clock()
            self._durations.append(end - start)
            next_slot += period
            if end > next_slot + period:
                missed = int((end - next_slot) / period)
                next_slot += missed * period
                self._skipped += missed

    def _drain(self, deadline: float) -> None:
        """Apply queued commands until ``deadline`` (or an e-stop asks for a tick)."""
        while True:
            timeout = deadline - self._clock()
            try:
                cmd = (
                    self._queue.get(timeout=max(timeout, 0.0))
                    if timeout > 0
                    else (self._queue.get_nowait())
                )
            except queue.Empty:
                return
            if isinstance(cmd, c.Shutdown):
                self._stopping.set()
                _resolve(cmd.future, None)
                return
            self._apply(cmd)
            if self._tick_now or self._stopping.is_set():
                return

    def _apply(self, cmd: c.Command) -> None:
        try:
            handler = getattr(self, f"_do_{type(cmd).__name__}")
            result = handler(cmd)
        except c.CommandError as exc:
            _resolve(cmd.future, error=exc)
        except Exception as exc:  # a bug or a navcore failure: report, keep the loop alive
            log.exception("command %s failed", type(cmd).__name__)
            _resolve(cmd.future, error=c.CommandError(f"{type(exc).__name__}: {exc}"))
        else:
            _resolve(cmd.future, result)

    def _tick(self) -> None:
        if self.paused:
            if self._last_result is not None:
                self._publish(self._last_result, self._last_frame, st.PAUSED, VelocityCommand())
            return
        frame = self.backend.sense()
        result: TickResult = self.stack.tick(frame)
        command, status = result.command, result.status
        if self.estopped:
            command, status = VelocityCommand.stop(), st.ESTOP
        elif self.mode == "manual":
            v, w, received = self._manual
            fresh = self._clock() - received <= self.options.deadman
            command = VelocityCommand(v, w) if fresh else VelocityCommand.stop()
            status = st.MANUAL
        self.backend.command(command)
        self._record(result, status)
        self._last_result, self._last_frame = result, frame
        self._publish(result, frame, status, command)

    def _publish(
        self, result: TickResult, frame: SensorFrame | None, status: str, command: VelocityCommand
    ) -> None:
        image = result.annotated_image
        if image is None and frame is not None:
            image = frame.image
        if image is not None and image is not self._image_obj:
            self._image_obj = image
            self._image = ((self._image[0] + 1) if self._image else 1, image)
        self._seq += 1
        snap = build_snapshot(
            self._seq, result, frame, status=status, command=command, context=self._context()
        )
        self.latest = snap
        if not self._ready.done():  # start() returns once there is a first state to read
            _resolve(self._ready, None)
        publish_to(self._sinks, snap)

    def _context(self) -> dict[str, Any]:
        trial = self.trial
        return {
            "scenario": self.scenario,
            "selector": self.selector,
            "seed": self.seed,
            "mode": self.mode,
            "estop": self.estopped,
            "paused": self.paused,
            "override": bool(getattr(self.stack, "override_active", False)),
            "manual_clients": self._manual_clients,
            "trial": None
            if trial is None
            else {
                "id": trial.trial_id,
                "method": trial.method,
                "t": round(trial.elapsed(), 3),
                "metrics": trial.latest,
            },
            "loop": {"ticks": self._ticks, "late": self._late + self._skipped},
        }

    # ------------------------------------------------------------------ records
    def _sim_time(self) -> float | None:
        sim = getattr(self.backend, "sim", None)
        return float(sim.time) if sim is not None else None

    def _event(self, kind: str, who: str, **payload: Any) -> None:
        self.records.put(EventRecord(self.trial_id, self._sim_time(), kind, dict(payload), who=who))

    def _record(self, result: TickResult, status: str) -> None:
        if result.request is not None:
            self._requests[float(result.request.stamp)] = result.request
            while len(self._requests) > 8:
                self._requests.pop(next(iter(self._requests)))
        sel = result.selection
        if sel is not None and sel is not self._last_selection:
            self._last_selection = sel
            self._record_selection(sel, result)
        trial = self.trial
        sim = getattr(self.backend, "sim", None)
        if trial is None or sim is None:
            return
        self.records.put(trial.add(sim.episode_sample(), status))
        if trial.done:
            success = bool(trial.latest.get("success"))
            self._finish_trial("completed", "goal reached" if success else "time limit reached")

    def _record_selection(self, sel: Selection, result: TickResult) -> None:
        request = self._requests.pop(float(sel.stamp), None)
        candidates = request.candidates if request is not None else result.candidates
        if request is None and sel.plan_stamp is not None:
            # a choice made without a request (an operator's, the built-in shortest's):
            # store the set it was made on
            with contextlib.suppress(StaleCandidates):
                candidates = self.stack.candidates_at(sel.plan_stamp)
        image = request.image if request is not None else None
        self.records.put(
            SelectionRecord(
                trial_id=self.trial_id,
                t=float(result.stamp),
                stamp=float(sel.stamp),
                chosen=int(sel.index),
                source=str(sel.source),
                selector=str(sel.selector),
                rationale=str(sel.rationale),
                descriptions=[str(d) for d in sel.descriptions],
                candidates=[round_points(cand.points) for cand in candidates],
                path=round_points(sel.path),
                latency=float(sel.latency),
                fallback_reason=str(getattr(sel, "fallback_reason", "")),
                image=image,
            )
        )

    def _finish_trial(self, status: str, outcome: str) -> dict[str, Any]:
        trial = self.trial
        assert trial is not None
        self.trial = None
        metrics = trial.final_metrics()
        values = {
            "status": status,
            "outcome": outcome,
            "ended_at": datetime.now(UTC),
            "duration": round(trial.elapsed(), 6),
            **metrics,
        }
        self.records.put(TrialUpdate(trial.trial_id, values))
        log.info("trial %d %s: %s", trial.trial_id, status, outcome)
        return values

    # ------------------------------------------------------------------ loading
    def _load(
        self,
        scenario: str,
        selector: str | None,
        config: Mapping[str, Any] | None,
        seed: int,
    ) -> None:
        backend = self.factory.backend(scenario, seed)
        try:
            stack = self.factory.stack(config, selector)
        except BaseException:
            backend.stop()
            raise
        self._close_current()
        self.backend, self.stack = backend, stack
        self.scenario, self.seed, self.config = scenario, seed, config
        self.selector = getattr(stack, "selector_name", selector)
        self._last_selection = None
        self._requests.clear()
        self._last_result = None
        self._image_obj = None

    def _close_current(self) -> None:
        if self.stack is not None:
            try:
                self.stack.close()
            except Exception:
                log.exception("closing the stack failed")
        if self.backend is not None:
            try:
                self.backend.stop()
            except Exception:
                log.exception("stopping the backend failed")
        self.stack = self.backend = None

    def _shutdown(self) -> None:
        if self.trial is not None:
            self._finish_trial("aborted", "the server shut down during the trial")
        if self.backend is not None:
            try:
                self.backend.command(VelocityCommand.stop())
            except Exception:
                log.exception("final stop command failed")
        self._close_current()
        while True:  # fail whatever is still queued
            try:
                cmd = self._queue.get_nowait()
            except queue.Empty:
                break
            _resolve(cmd.future, error=c.ServiceUnavailable("the nav service stopped"))

    # ------------------------------------------------------------------ command handlers
    def _do_SetGoal(self, cmd: c.SetGoal) -> dict[str, Any]:
        if self.estopped:
            raise c.Conflict("the robot is e-stopped; resume before setting a goal")
        xy = np.array([cmd.x, cmd.y], dtype=np.float64)
        sim = getattr(self.backend, "sim", None)
        if sim is not None:
            x0, x1, y0, y1 = (float(v) for v in sim.bounds)
            if not (x0 <= xy[0] <= x1 and y0 <= xy[1] <= y1):
                raise c.InvalidCommand(
                    f"goal ({xy[0]:.2f}, {xy[1]:.2f}) is outside the map "
                    f"[{x0:.1f}, {x1:.1f}] x [{y0:.1f}, {y1:.1f}]"
                )
            if not sim.is_free(xy, GOAL_CLEARANCE):
                raise c.InvalidCommand(
                    f"goal ({xy[0]:.2f}, {xy[1]:.2f}) is inside an obstacle "
                    f"(or within {GOAL_CLEARANCE} m of one)"
                )
        try:
            self.stack.set_goal(xy, check=sim is None)
        except (GoalOccupied, GoalOutOfBounds) as exc:
            raise c.InvalidCommand(str(exc)) from None
        if sim is not None and hasattr(sim, "set_goal"):
            sim.set_goal(xy)
        self._event("goal", cmd.who, x=float(xy[0]), y=float(xy[1]))
        return {"goal": xy.tolist()}

    def _do_Override(self, cmd: c.Override) -> dict[str, Any]:
        if (cmd.index is None) == (cmd.path is None):
            raise c.InvalidCommand("give exactly one of a candidate index or a path")
        if cmd.index is not None and not self.stack.candidates:
            raise c.Conflict("there are no candidates to choose from (no goal, or no path)")
        try:
            sel = self.stack.override(
                index=cmd.index,
                path=None if cmd.path is None else np.asarray(cmd.path, dtype=np.float64),
                hold=cmd.hold,
                plan_stamp=cmd.plan_stamp,
            )
        except StaleCandidates as exc:
            raise c.Conflict(str(exc)) from None
        except (IndexError, ValueError) as exc:
            raise c.InvalidCommand(str(exc)) from None
        self._event(
            "override",
            cmd.who,
            index=cmd.index,
            path=cmd.path,
            hold=cmd.hold,
            plan_stamp=cmd.plan_stamp,
        )
        return {
            "index": int(sel.index),
            "label": int(sel.index) + 1,
            "source": sel.source,
            "hold": cmd.hold,
            "plan_stamp": sel.plan_stamp,
            "path": round_points(sel.path),
        }

    def _do_Release(self, cmd: c.Release) -> dict[str, Any]:
        active = bool(getattr(self.stack, "override_active", False))
        self.stack.release_override()
        self._event("release", cmd.who, was_active=active)
        return {"released": active}

    def _do_EStop(self, cmd: c.EStop) -> dict[str, Any]:
        was = self.estopped
        self.estopped = True
        self._tick_now = True
        self._event("estop", cmd.who)
        # ``tick``: ticks run before the e-stop; every later tick commands zero
        return {"estop": True, "was": was, "tick": self._ticks}

    def _do_Resume(self, cmd: c.Resume) -> dict[str, Any]:
        was_estop, was_paused = self.estopped, self.paused
        self.estopped = self.paused = False
        self._event("resume", cmd.who, estop=was_estop, paused=was_paused)
        return {"estop": False, "paused": False}

    def _do_Pause(self, cmd: c.Pause) -> dict[str, Any]:
        self.paused = True
        if not hasattr(self.backend, "sim"):
            # a simulator simply stops stepping; a real robot must be told to stand still
            self.backend.command(VelocityCommand.stop())
        self._event("pause", cmd.who)
        return {"paused": True}

    def _do_SetMode(self, cmd: c.SetMode) -> dict[str, Any]:
        if cmd.mode not in ("auto", "manual"):
            raise c.InvalidCommand(f"mode must be 'auto' or 'manual', not {cmd.mode!r}")
        previous = self.mode
        self.mode = cmd.mode
        self._manual = (0.0, 0.0, -math.inf)
        self._event("mode", cmd.who, mode=cmd.mode, previous=previous)
        return {"mode": cmd.mode, "previous": previous}

    def _do_ManualVelocity(self, cmd: c.ManualVelocity) -> dict[str, Any]:
        if self.mode != "manual":
            raise c.Conflict("switch to manual mode before driving")
        o = self.options
        if not (math.isfinite(cmd.v) and math.isfinite(cmd.w)):
            raise c.InvalidCommand("v and w must be finite numbers")
        if abs(cmd.v) > o.max_speed or abs(cmd.w) > o.max_yaw_rate:
            raise c.InvalidCommand(
                f"|v| <= {o.max_speed} m/s and |w| <= {o.max_yaw_rate} rad/s "
                f"(got v={cmd.v}, w={cmd.w})"
            )
        self._manual = (float(cmd.v), float(cmd.w), cmd.received or self._clock())
        return {"v": cmd.v, "w": cmd.w}

    def _do_ManualSession(self, cmd: c.ManualSession) -> dict[str, Any]:
        self._manual_clients = max(0, self._manual_clients + (1 if cmd.connected else -1))
        if not cmd.connected:
            self._manual = (0.0, 0.0, -math.inf)  # the driver left: stop at once
        self._event("manual", cmd.who, connected=cmd.connected)
        return {"clients": self._manual_clients}

    def _do_LoadScenario(self, cmd: c.LoadScenario) -> dict[str, Any]:
        if self.trial is not None:
            raise c.Conflict(f"trial {self.trial.trial_id} is running; stop it first")
        seed = self.seed if cmd.seed is None else cmd.seed
        self._load(cmd.scenario, cmd.selector, cmd.config, seed)
        self._event("load", cmd.who, scenario=cmd.scenario, selector=self.selector, seed=seed)
        return self.describe()

    def _do_StartTrial(self, cmd: c.StartTrial) -> dict[str, Any]:
        if self.trial is not None:
            raise c.Conflict(f"trial {self.trial.trial_id} is running; stop it first")
        if self.estopped:
            raise c.Conflict("the robot is e-stopped; resume before starting a trial")
        self._load(cmd.scenario, cmd.selector, cmd.config, cmd.seed)
        sim = self.backend.sim
        goal = np.asarray(sim.goal, dtype=np.float64)
        self.stack.set_goal(goal, check=False)
        self.mode, self.paused = "auto", False
        header = sim.episode_header(method=cmd.method)
        self.trial = TrialRun(cmd.trial_id, cmd.method, header, float(sim.time))
        self.records.put(TrialUpdate(cmd.trial_id, {"header": header_to_dict(header)}))
        self._event("goal", cmd.who, x=float(goal[0]), y=float(goal[1]), trial_start=True)
        self.records.put(self.trial.add(sim.episode_sample(), st.NAVIGATING))
        return {**self.describe(), "goal": goal.tolist()}

    def _do_StopTrial(self, cmd: c.StopTrial) -> dict[str, Any]:
        if self.trial is None or self.trial.trial_id != cmd.trial_id:
            raise c.Conflict(f"trial {cmd.trial_id} is not the running trial")
        return self._finish_trial("stopped", f"stopped by {cmd.who}")

    def describe(self) -> dict[str, Any]:
        """Scenario, selector, seed and mode flags (for command replies)."""
        return {
            "scenario": self.scenario,
            "selector": self.selector,
            "seed": self.seed,
            "mode": self.mode,
            "estop": self.estopped,
            "paused": self.paused,
            "trial_id": self.trial_id,
        }


def _resolve(future: Future[Any], result: Any = None, error: BaseException | None = None) -> None:
    """Answer a command unless its requester gave up (cancelled) meanwhile."""
    if future.done():
        return
    with contextlib.suppress(InvalidStateError):
        if error is not None:
            future.set_exception(error)
        else:
            future.set_result(result)
