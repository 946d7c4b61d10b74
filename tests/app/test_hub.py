"""The live fan-out: bounded per-client queues that drop old frames, a non-blocking publish."""

from __future__ import annotations

import asyncio
import threading

from app.nav.hub import StreamHub
from app.nav.snapshot import Snapshot


def snap(seq: int) -> Snapshot:
    return Snapshot(seq=seq, data={"seq": seq}, text=f'{{"seq":{seq}}}')


def test_a_slow_subscriber_misses_old_frames_and_keeps_the_newest() -> None:
    async def scenario() -> tuple[list[str], int, int]:
        hub = StreamHub(maxlen=2)
        sub = hub.subscribe()
        fast = hub.subscribe()
        publisher = threading.Thread(target=lambda: [hub.publish(snap(i)) for i in range(10)])
        publisher.start()
        publisher.join()
        got = [await sub.next(), await sub.next()]
        hub.unsubscribe(sub)
        hub.unsubscribe(fast)
        return got, sub.dropped, hub.subscribers

    got, dropped, left = asyncio.run(scenario())
    assert got == ['{"seq":8}', '{"seq":9}']
    assert dropped == 8
    assert left == 0


def test_a_waiting_subscriber_is_woken_by_a_publish_from_another_thread() -> None:
    async def scenario() -> str:
        hub = StreamHub(maxlen=4)
        sub = hub.subscribe()
        loop = asyncio.get_running_loop()
        loop.call_later(0.05, lambda: threading.Thread(target=hub.publish, args=(snap(1),)).start())
        return await asyncio.wait_for(sub.next(), 5.0)

    assert asyncio.run(scenario()) == '{"seq":1}'


def test_publishing_to_a_closed_loop_does_not_raise() -> None:
    hub = StreamHub()
    loop = asyncio.new_event_loop()
    hub.subscribe(loop)
    loop.close()
    hub.publish(snap(1))
    assert hub.published == 1
