"""Fan-out of tick snapshots to WebSocket clients, never slowing the nav loop.

``StreamHub`` is a tick sink. ``publish`` (nav thread) appends the serialised snapshot
to each subscriber's bounded deque, which drops the oldest frame when full, and wakes
the subscribers' event loops with one ``call_soon_threadsafe`` per loop. A slow client
therefore misses frames; it never blocks the publisher.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections import deque

from app.nav.snapshot import Snapshot


class Subscriber:
    def __init__(self, loop: asyncio.AbstractEventLoop, maxlen: int) -> None:
        self.loop = loop
        self.frames: deque[str] = deque(maxlen=maxlen)
        self.event = asyncio.Event()
        self.dropped = 0
        """frames this client missed because it was slow"""

    async def next(self) -> str:
        """The oldest frame not yet taken (waits for one)."""
        while True:
            if self.frames:
                return self.frames.popleft()
            self.event.clear()
            if self.frames:
                continue
            await self.event.wait()


class StreamHub:
    def __init__(self, maxlen: int = 4) -> None:
        self.maxlen = maxlen
        self._subs: list[Subscriber] = []
        self._lock = threading.Lock()
        self.published = 0

    def subscribe(self, loop: asyncio.AbstractEventLoop | None = None) -> Subscriber:
        sub = Subscriber(loop or asyncio.get_running_loop(), self.maxlen)
        with self._lock:
            self._subs = [*self._subs, sub]
        return sub

    def unsubscribe(self, sub: Subscriber) -> None:
        with self._lock:
            self._subs = [s for s in self._subs if s is not sub]

    @property
    def subscribers(self) -> int:
        return len(self._subs)

    def publish(self, snapshot: Snapshot) -> None:
        subs = self._subs  # copy-on-write list: no lock on the hot path
        self.published += 1
        by_loop: dict[asyncio.AbstractEventLoop, list[Subscriber]] = {}
        for sub in subs:
            if len(sub.frames) == self.maxlen:
                sub.dropped += 1
            sub.frames.append(snapshot.text)
            by_loop.setdefault(sub.loop, []).append(sub)
        for loop, group in by_loop.items():
            if loop.is_closed():
                continue
            with contextlib.suppress(RuntimeError):  # closed between the check and the call
                loop.call_soon_threadsafe(_wake, group)


def _wake(group: list[Subscriber]) -> None:
    for sub in group:
        sub.event.set()
