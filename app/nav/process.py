"""The nav side in its own process, and the API process's handle on it.

Why: the loop (simulator, perception, costmap, planner, controller) is CPU work in Python
and numpy. In the API's process it holds the interpreter lock most of the time, and
every request that drops the lock for a database call or a socket waits for the loop to
give it back. Under REST load that queueing shows as tail latency (p99 in the hundreds of
ms with 100 requests/s). In its own process the loop has its own lock and core.

The child (``child_main``) runs a ``NavHost``: the database writer, the nav service and
the 3D view, all as before. The parent (``NavProcess``) stands in for the service towards
the API: ``submit`` pickles the command over a pipe and returns a future that the child's
reply resolves; every tick the child sends the snapshot's JSON and a small mirror of the
service state (mode, trial, live metrics, loop and writer figures, the count of database
commits its engine made), so reads never wait for the child. The commit count (also in
every reply) tells the API's read cache (``app.storage.cache``) that the child wrote. Messages, parent -> child:

    ("cmd", id, Command)         apply between ticks; answered by
                                 ("reply", id, ok, value, commits)
    ("flush", id, timeout)       wait until the writer wrote everything queued; reply
    ("stop",)                    shut down (a running trial ends as aborted)

child -> parent: ("ready", info) or ("failed", error) once; ("snap", seq, text, mirror)
every tick; ("jpeg", version, bytes) per new camera image; ("map", dict) per load;
("reply", ...); ("stopped",) last.

The child never blocks on a slow parent: snapshots go through a one-slot outbox whose
older entry is overwritten, replies and images queue. It dies with the parent
(``PR_SET_PDEATHSIG`` on Linux; elsewhere when the pipe closes). When it dies on its own
the parent fails the waiting commands, reports the loop as stopped in health, and calls
``on_exit`` (the server marks the trial it left running as aborted).
"""

from __future__ import annotations

import contextlib
import ctypes
import itertools
import json
import logging
import os
import pickle
import signal
import socket
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from multiprocessing.connection import Connection
from typing import Any

from app.core.config import Settings
from app.core.db import REPO_ROOT
from app.core.runtime import freeze_heap
from app.nav import commands as c
from app.nav.service import LoopStats, _resolve
from app.nav.snapshot import Snapshot, TickSink, publish_to
from app.storage.cache import CommitCounter
from app.storage.writer import WriterStats

log = logging.getLogger(__name__)

SLOW_MIRROR_PERIOD = 1.0
"""[s] between the loop's percentiles and the writer's figures in the mirror"""
STOP_TIMEOUT = 30.0
"""[s] the parent waits for the child to shut down before killing it"""


# ---------------------------------------------------------------------------------- child
class _Outbox:
    """The child's sender thread: a one-slot snapshot box plus a queue of other messages."""

    def __init__(self, conn: Connection) -> None:
        self._conn = conn
        self._cv = threading.Condition()
        self._snap: tuple[Any, ...] | None = None
        self._queue: deque[tuple[Any, ...]] = deque()
        self._jpeg: Callable[[], Any] | None = None
        self._closing = False
        self.broken = False
        self._thread = threading.Thread(target=self._run, name="nav-outbox", daemon=True)
        self._thread.start()

    def snapshot(self, message: tuple[Any, ...]) -> None:
        with self._cv:
            self._snap = message  # an older, unsent snapshot is dropped
            self._cv.notify()

    def put(self, message: tuple[Any, ...]) -> None:
        with self._cv:
            self._queue.append(message)
            self._cv.notify()

    def jpeg(self, encode: Callable[[], Any]) -> None:
        """Encode (on this thread, not the loop's) and send the newest camera image."""
        with self._cv:
            self._jpeg = encode
            self._cv.notify()

    def close(self, timeout: float = 5.0) -> None:
        """Send what is queued, then stop."""
        with self._cv:
            self._closing = True
            self._cv.notify()
        self._thread.join(timeout)

    def _next(self) -> tuple[Any, ...] | Callable[[], Any] | None:
        with self._cv:
            while not (self._queue or self._snap or self._jpeg or self._closing):
                self._cv.wait()
            if self._queue:
                return self._queue.popleft()
            if self._jpeg is not None:
                encode, self._jpeg = self._jpeg, None
                return encode
            if self._snap is not None:
                snap, self._snap = self._snap, None
                return snap
            return None  # closing and nothing left

    def _run(self) -> None:
        while True:
            item = self._next()
            if item is None:
                return
            try:
                message = item() if callable(item) else item
                if message is not None:
                    self._send(message)
            except (OSError, EOFError):
                self.broken = True  # the parent is gone; the receiver sees it too
                return
            except Exception:
                log.exception("nav process: preparing a message failed")

    def _send(self, message: tuple[Any, ...]) -> None:
        try:
            self._conn.send(message)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            if message[0] != "reply":
                raise
            ident = message[1]
            error = c.CommandError(f"the reply could not be sent: {type(exc).__name__}: {exc}")
            self._conn.send(("reply", ident, False, error, message[4]))


class _PipeSink:
    """Tick sink of the child's service: snapshot + mirror into the outbox."""

    def __init__(self, host: Any, outbox: _Outbox, commits: CommitCounter) -> None:
        self.host = host
        self.outbox = outbox
        self.commits = commits
        self._slow_at = -float("inf")
        self._backend: Any = object()
        self._image_version: int | None = None

    def publish(self, snapshot: Snapshot) -> None:
        service = self.host.service
        if service.backend is not self._backend:
            self._backend = service.backend
            self.outbox.put(("map", service.loaded_map()))
        trial = service.trial
        mirror: dict[str, Any] = {
            "describe": service.describe(),
            "live": None
            if trial is None
            else {"trial_id": trial.trial_id, "metrics": dict(trial.latest), "t": trial.elapsed()},
            "counts": service.counts(),
            "db_commits": self.commits.value,
        }
        now = time.monotonic()
        if now - self._slow_at >= SLOW_MIRROR_PERIOD:
            self._slow_at = now
            mirror["stats"] = service.stats().as_dict()
            mirror["writer"] = dict(self.host.writer.stats().__dict__)
        self.outbox.snapshot(("snap", snapshot.seq, snapshot.text, mirror))
        image = service.latest_image()
        if image is not None and image[0] != self._image_version:
            self._image_version = image[0]
            self.outbox.jpeg(self._encode)

    def _encode(self) -> tuple[Any, ...] | None:
        jpeg = self.host.service.latest_jpeg()
        return None if jpeg is None else ("jpeg", jpeg[0], jpeg[1])


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent dies (a crashed server must not
    leave a loop writing to the database)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(Exception):
        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL))


def child_main(conn: Connection, settings: Settings, log_level: int = logging.INFO) -> None:
    """The nav process: a NavHost serving the parent's commands until told to stop or
    until the parent goes away."""
    _die_with_parent()
    # Ctrl-C and a service manager's SIGTERM reach the whole process group; the server
    # then stops this process in order (trial aborted, writer flushed) or its death kills it
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    logging.basicConfig(level=log_level, format="%(levelname)s:     [nav] %(name)s: %(message)s")
    from app.core.db import make_engine
    from app.nav.host import NavHost

    outbox = _Outbox(conn)
    engine = make_engine(settings)
    commits = CommitCounter(engine)
    host = NavHost(settings, engine)
    try:
        host.start(sinks=[_PipeSink(host, outbox, commits)])
    except BaseException as exc:
        outbox.put(("failed", _picklable(exc)))
        outbox.close()
        engine.dispose()
        return
    view = host.view
    frozen = freeze_heap() if settings.GC_FREEZE else 0
    outbox.put(
        (
            "ready",
            {
                "scenarios": host.service.factory.scenarios(),
                "selectors": host.service.factory.selectors(),
                "viewer_port": None if view is None else view.port,
                "gc_frozen": frozen,
            },
        )
    )
    try:
        _serve(conn, host, outbox, commits)
    finally:
        host.stop()
        engine.dispose()
        outbox.put(("stopped",))
        outbox.close()
        conn.close()


def _serve(conn: Connection, host: Any, outbox: _Outbox, commits: CommitCounter) -> None:
    def reply(ident: int, future: Future[Any]) -> None:
        error = future.exception()
        if error is None:
            outbox.put(("reply", ident, True, future.result(), commits.value))
        else:
            outbox.put(("reply", ident, False, _picklable(error), commits.value))

    def flush(ident: int, timeout: float) -> None:
        done = host.writer.wait_idle(timeout)
        outbox.put(("reply", ident, True, done, commits.value))

    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            log.warning("the server went away; the nav process stops")
            return
        kind = message[0]
        if kind == "stop":
            return
        if kind == "cmd":
            ident, command = message[1], message[2]
            future = host.service.submit(command)
            future.add_done_callback(lambda f, i=ident: reply(i, f))
        elif kind == "flush":
            threading.Thread(target=flush, args=message[1:], daemon=True).start()
        else:
            log.error("nav process: unknown message %r", kind)


def _picklable(exc: BaseException) -> BaseException:
    """``exc`` if it survives pickling, else a CommandError that says what it was."""
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return c.CommandError(f"{type(exc).__name__}: {exc}")
    return exc


# --------------------------------------------------------------------------------- parent
class RemoteFactory:
    """The child's scenario and selector lists (what the API asks of a factory)."""

    def __init__(self, scenarios: list[tuple[str, str]], selectors: list[str]) -> None:
        self._scenarios = [(str(n), str(d)) for n, d in scenarios]
        self._selectors = list(selectors)

    def scenarios(self) -> list[tuple[str, str]]:
        return list(self._scenarios)

    def selectors(self) -> list[str]:
        return list(self._selectors)


class RemoteWriter:
    """The child's writer as the API sees it: its figures (mirrored) and a flush."""

    def __init__(self, nav: NavProcess) -> None:
        self._nav = nav

    def stats(self) -> WriterStats:
        values = self._nav._mirror.get("writer")
        if values is None:
            return WriterStats(True, 0, 0, 0, 0, 0, None)
        return WriterStats(**values)

    def wait_idle(self, timeout: float = 5.0) -> bool:
        """Block until the child's writer has written everything queued so far."""
        future = self._nav._request("flush", timeout)
        try:
            return bool(future.result(timeout + 5.0))
        except Exception:
            return False


class RemoteViewer:
    def __init__(self, port: int) -> None:
        self.port = port


class NavProcess:
    """Stands in for ``NavService`` towards the API, with the service in a child process."""

    def __init__(
        self, settings: Settings, *, on_exit: Callable[[int | None], None] | None = None
    ) -> None:
        self.settings = settings
        self.on_exit = on_exit
        self.factory = RemoteFactory([], [])
        self.writer = RemoteWriter(self)
        self.viewer: RemoteViewer | None = None
        self.latest: Snapshot | None = None
        self.exitcode: int | None = None
        self._mirror: dict[str, Any] = {}
        self.db_commits = 0
        """database commits the child has made (from its mirror and replies)"""
        self._map: dict[str, Any] | None = None
        self._info: dict[str, Any] | None = None
        self._jpeg: tuple[int, bytes] | None = None
        self._sinks: list[TickSink] = []
        self._pending: dict[int, Future[Any]] = {}
        self._ids = itertools.count(1)
        self._send_lock = threading.Lock()
        self._ready: Future[None] = Future()
        self._stopped = threading.Event()
        self._stopping = False
        self._conn: Connection | None = None
        self._proc: Any = None
        self._receiver: threading.Thread | None = None

    # ------------------------------------------------------------------ lifecycle
    def add_sink(self, sink: TickSink) -> None:
        self._sinks = [*self._sinks, sink]

    def remove_sink(self, sink: TickSink) -> None:
        self._sinks = [s for s in self._sinks if s is not sink]

    def spawn(self) -> None:
        """Start the child (call from a long-lived thread: Linux ties the child's
        death signal to the thread that created it).

        The child is a fresh ``python -m app.nav.process FD`` on one end of a socket pair
        (not ``multiprocessing``: its spawn mode re-imports the caller's main script)."""
        parent_sock, child_sock = socket.socketpair()
        with parent_sock, child_sock:
            fd = child_sock.fileno()
            env = {**os.environ, "PYTHONPATH": os.pathsep.join(_import_roots())}
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "app.nav.process", str(fd)], pass_fds=(fd,), env=env
            )
            self._conn = Connection(os.dup(parent_sock.fileno()))
        level = logging.getLogger().getEffectiveLevel()
        self._send(("init", self.settings, level))
        self._receiver = threading.Thread(target=self._receive, name="nav-receiver", daemon=True)
        self._receiver.start()

    def wait_ready(self, timeout: float = 180.0) -> None:
        """Wait for the child's first tick; raises the child's start error."""
        try:
            self._ready.result(timeout)
        except TimeoutError:
            self.stop(timeout=5.0)
            raise c.ServiceUnavailable(
                f"the nav process did not start within {timeout:.0f} s"
            ) from None

    def stop(self, timeout: float = STOP_TIMEOUT) -> None:
        """Ask the child to shut down (it ends a running trial as aborted and flushes the
        writer); kill it if it does not within ``timeout``."""
        self._stopping = True
        proc = self._proc
        if proc is None:
            return
        with contextlib.suppress(OSError, ValueError):
            self._send(("stop",))
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            log.error("the nav process did not stop within %.0f s; killing it", timeout)
            proc.kill()
            proc.wait(5.0)
        if self._receiver is not None:
            self._receiver.join(5.0)
        if self._conn is not None:
            self._conn.close()
        self._proc = None

    @property
    def running(self) -> bool:
        return (
            self._ready.done()
            and self._ready.exception() is None
            and not self._stopped.is_set()
            and self._proc is not None
            and self._proc.poll() is None
        )

    @property
    def gc_frozen(self) -> int | None:
        """objects the child excluded from garbage collection after start"""
        return None if self._info is None else self._info.get("gc_frozen")

    @property
    def pid(self) -> int | None:
        return None if self._proc is None else self._proc.pid

    # ------------------------------------------------------------------ commands
    def submit(self, command: c.Command) -> Future[Any]:
        if not self.running:
            _resolve(command.future, error=c.ServiceUnavailable(self._down_reason()))
            return command.future
        return self._request("cmd", command, future=command.future)

    def _request(self, kind: str, *args: Any, future: Future[Any] | None = None) -> Future[Any]:
        future = future or Future()
        ident = next(self._ids)
        self._pending[ident] = future
        try:
            self._send((kind, ident, *args))
        except (OSError, ValueError, pickle.PicklingError) as exc:
            self._pending.pop(ident, None)
            _resolve(future, error=c.ServiceUnavailable(f"the nav process is unreachable: {exc}"))
        return future

    def _send(self, message: tuple[Any, ...]) -> None:
        if self._conn is None:
            raise OSError("not started")
        with self._send_lock:
            self._conn.send(message)

    def _down_reason(self) -> str:
        if self.exitcode is not None and not self._stopping:
            return f"the nav process exited (code {self.exitcode})"
        return "the nav service is not running"

    # ------------------------------------------------------------------ read side
    @property
    def _describe(self) -> dict[str, Any]:
        return self._mirror.get("describe", {})

    @property
    def scenario(self) -> str | None:
        return self._describe.get("scenario")

    @property
    def selector(self) -> str | None:
        return self._describe.get("selector")

    @property
    def mode(self) -> str:
        return self._describe.get("mode", "auto")

    @property
    def trial_id(self) -> int | None:
        return self._describe.get("trial_id")

    def describe(self) -> dict[str, Any]:
        return dict(self._describe)

    def stats(self) -> LoopStats:
        """The loop's figures: counts as of the last tick, percentiles of the last second."""
        base = dict(self._mirror.get("stats") or {})
        ticks, late, skipped = self._mirror.get("counts", (0, 0, 0))
        total = ticks + skipped
        base.update(
            ticks=ticks,
            late=late,
            skipped=skipped,
            late_ratio=(late + skipped) / total if total else 0.0,
        )
        for key in ("delay_p50_ms", "delay_p99_ms", "tick_p50_ms", "tick_p99_ms"):
            base.setdefault(key, 0.0)
        return LoopStats(**base)

    def reset_stats(self) -> None:
        raise NotImplementedError("the loop's figures are reset in the nav process only")

    def live_metrics(self, trial_id: int) -> dict[str, Any] | None:
        live = self._mirror.get("live")
        if live is None or live["trial_id"] != trial_id:
            return None
        return {**live["metrics"], "duration": live["t"]}

    def loaded_map(self) -> dict[str, Any] | None:
        return self._map

    def latest_jpeg(self) -> tuple[int, bytes] | None:
        return self._jpeg

    # ------------------------------------------------------------------ receiver
    def _receive(self) -> None:
        conn = self._conn
        assert conn is not None
        while True:
            try:
                message = conn.recv()
            except (EOFError, OSError):
                break
            except Exception:
                log.exception("nav process: a message could not be read")
                continue
            try:
                if self._dispatch(message):
                    break
            except Exception:
                log.exception("nav process: handling %r failed", message[0])
        self._closed()

    def _dispatch(self, message: tuple[Any, ...]) -> bool:
        """Handle one message; True when the child said it stopped."""
        kind = message[0]
        if kind == "snap":
            _, seq, text, mirror = message
            self._mirror = {**self._mirror, **mirror}
            self.db_commits = max(self.db_commits, int(mirror.get("db_commits", 0)))
            snap = Snapshot(seq=seq, data=json.loads(text), text=text)
            self.latest = snap
            if self._info is not None:
                _resolve(self._ready, None)
            publish_to(self._sinks, snap)
        elif kind == "reply":
            _, ident, ok, value, commits = message
            self.db_commits = max(self.db_commits, int(commits))
            future = self._pending.pop(ident, None)
            if future is not None and ok:
                _resolve(future, value)
            elif future is not None:
                _resolve(future, error=value)
        elif kind == "jpeg":
            self._jpeg = (message[1], message[2])
        elif kind == "map":
            self._map = message[1]
        elif kind == "ready":
            info = self._info = message[1]
            self.factory = RemoteFactory(info["scenarios"], info["selectors"])
            port = info.get("viewer_port")
            self.viewer = None if port is None else RemoteViewer(int(port))
            if self.latest is not None:  # ready once the first tick's state is here too
                _resolve(self._ready, None)
        elif kind == "failed":
            _resolve(self._ready, error=message[1])
        elif kind == "stopped":
            return True
        else:
            log.error("nav process: unknown message %r", kind)
        return False

    def _closed(self) -> None:
        failed_start = self._ready.done() and self._ready.exception() is not None
        self._stopped.set()
        proc = self._proc
        if proc is not None:
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(5.0)
            self.exitcode = proc.returncode
        reason = self._down_reason()
        _resolve(self._ready, error=c.ServiceUnavailable(reason))
        for ident in list(self._pending):
            future = self._pending.pop(ident, None)
            if future is not None:
                _resolve(future, error=c.ServiceUnavailable(reason))
        if not (self._stopping or failed_start):
            log.error("%s; the robot is no longer driven", reason)
            if self.on_exit is not None:
                try:
                    self.on_exit(self.exitcode)
                except Exception:
                    log.exception("handling the nav process's exit failed")


def _import_roots() -> list[str]:
    """The child's import path: this checkout first, then the parent's."""
    roots = [str(REPO_ROOT), *(p for p in sys.path if p)]
    return list(dict.fromkeys(roots))


if __name__ == "__main__":
    _conn = Connection(int(sys.argv[1]))
    _kind, _settings, _level = _conn.recv()
    child_main(_conn, _settings, _level)
