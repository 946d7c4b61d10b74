"""Asynchronous selection: at most one request in flight, answers applied on time.

The selector (a VLM over the network, or a built-in one) must never block control. A
request is handed to a worker thread; its answer is applied at ``request stamp +
latency`` in the stack's clock, so a trial in simulated time sees the answer exactly when
a real robot would.

Clock modes:

- ``"simulated"``: stamps come from a simulator that may run faster than real time. An
  answer that took L seconds of wall time (plus any configured extra latency) is applied
  at ``stamp + L``. While a request is in flight, the stack's clock is kept from running
  ahead of wall time (``wait_for``): the answer cannot be known earlier than it exists.
  Built-in selectors that answer within microseconds are run inline, which keeps batch
  runs deterministic; their configured ``simulated_latency`` is then the latency.
- ``"realtime"``: stamps are wall-clock; an answer is applied when it arrives.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace

from navcore.errors import SelectorError
from navcore.types import Selection, SelectionRequest

log = logging.getLogger(__name__)

SelectFn = Callable[[SelectionRequest], Selection]


@dataclass
class _Pending:
    request: SelectionRequest
    future: Future[Selection]
    wall_start: float
    inline: bool


@dataclass(frozen=True)
class Answer:
    """A finished request: the selection or the error that ended it."""

    request: SelectionRequest
    selection: Selection | None
    error: BaseException | None
    apply_at: float
    """stamp at which the answer takes effect [s]"""


class SelectionScheduler:
    def __init__(
        self,
        select: SelectFn,
        *,
        clock: str = "simulated",
        extra_latency: float = 0.0,
        inline: bool = False,
    ) -> None:
        if clock not in ("simulated", "realtime"):
            raise ValueError(f"clock must be 'simulated' or 'realtime', not {clock!r}")
        self._select = select
        self.clock = clock
        self.extra_latency = float(extra_latency)
        self.inline = inline
        self._pending: _Pending | None = None
        self._ready: Answer | None = None
        self._executor: ThreadPoolExecutor | None = None
        self._lock = threading.Lock()

    @property
    def busy(self) -> bool:
        """A request is in flight or its answer waits to be applied."""
        return self._pending is not None or self._ready is not None

    def submit(self, request: SelectionRequest) -> bool:
        """Hand a request to the selector; False (and nothing done) when one is in flight."""
        with self._lock:
            if self.busy:
                return False
            wall = time.perf_counter()
            if self.inline:
                fut: Future[Selection] = Future()
                try:
                    fut.set_result(self._select(request))
                except BaseException as exc:  # handed to the caller through poll()
                    fut.set_exception(exc)
            else:
                if self._executor is None:
                    self._executor = ThreadPoolExecutor(1, thread_name_prefix="selector")
                fut = self._executor.submit(self._select, request)
            self._pending = _Pending(request, fut, wall, self.inline)
            return True

    def _finish(self) -> None:
        p = self._pending
        if p is None or not p.future.done():
            return
        wall_latency = time.perf_counter() - p.wall_start
        sel: Selection | None = None
        err: BaseException | None = None
        try:
            sel = p.future.result()
        except BaseException as exc:
            err = exc
        if p.inline:
            latency = self.extra_latency
        else:
            latency = wall_latency + self.extra_latency
        if sel is not None:
            sel = replace(
                sel, latency=latency, stamp=p.request.stamp, plan_stamp=p.request.plan_stamp
            )
        self._ready = Answer(p.request, sel, err, p.request.stamp + latency)
        self._pending = None

    def wait_for(self, stamp: float) -> None:
        """In simulated time, block until wall time has caught up with ``stamp``."""
        p = self._pending
        if self.clock != "simulated" or p is None or p.inline:
            return
        ahead = (stamp - p.request.stamp) - (time.perf_counter() - p.wall_start)
        if ahead > 0:
            # An error is collected by poll(); here we only wait.
            with contextlib.suppress(Exception):
                p.future.result(timeout=ahead)

    def poll(self, stamp: float) -> Answer | None:
        """The answer due at ``stamp``, once; None while pending or not yet due."""
        with self._lock:
            self._finish()
            ans = self._ready
            if ans is None:
                return None
            if self.clock == "simulated" and stamp + 1e-9 < ans.apply_at:
                return None
            self._ready = None
            return ans

    def cancel(self) -> None:
        """Forget the request in flight (its answer, when it comes, is dropped)."""
        with self._lock:
            if self._pending is not None:
                self._pending.future.cancel()
            self._pending = None
            self._ready = None

    def close(self) -> None:
        self.cancel()
        if self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None


def describe_error(exc: BaseException) -> str:
    if isinstance(exc, SelectorError):
        return f"{type(exc).__name__}: {exc}"
    return f"{type(exc).__name__}: {exc!s}"
