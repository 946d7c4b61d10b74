"""The live stream through a real uvicorn server and TCP sockets: a client that stops
reading misses frames while the loop keeps its pace, and a dropped connection is cleaned up."""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Iterator
from typing import Any

import pytest
from websockets.sync.client import connect

from app.main import create_app
from tests.app.conftest import serve_on_loopback, wait_for


@pytest.fixture
def server(settings: Any, nav_factory: Any) -> Iterator[tuple[Any, int]]:
    app = create_app(settings, factory=nav_factory, web_dir=None)
    # a small kernel send buffer (inherited by accepted sockets) so that a client that
    # stops reading applies back-pressure after a few frames rather than megabytes
    with serve_on_loopback(app, sndbuf=4096) as port:
        yield app, port


def tiny_socket(port: int) -> socket.socket:
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
    sock.connect(("127.0.0.1", port))
    return sock


def test_a_client_that_stops_reading_misses_frames_and_the_loop_keeps_its_pace(
    server: tuple[Any, int],
) -> None:
    app, port = server
    hub, service = app.state.hub, app.state.service
    sock = tiny_socket(port)
    ws = connect(
        f"ws://127.0.0.1:{port}/api/live", sock=sock, max_size=None, max_queue=1, compression=None
    )
    assert "seq" in json.loads(ws.recv(timeout=10))
    sub = wait_for(lambda: hub._subs and hub._subs[0])
    ticks, t0 = service.stats().ticks, time.monotonic()
    wait_for(lambda: sub.dropped > 20, timeout=30)  # we do not read: frames are dropped
    elapsed = time.monotonic() - t0
    # meanwhile the loop ran about as many ticks as the time allowed (period 10 ms)
    assert service.stats().ticks - ticks >= 0.5 * elapsed / service.options.period
    assert len(sub.frames) <= hub.maxlen
    # the client comes back to reading and still gets fresh frames
    latest = service.latest.seq
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if json.loads(ws.recv(timeout=10))["seq"] > latest:
            break
    else:
        pytest.fail("no fresh frame after reading again")
    ws.close()
    wait_for(lambda: hub.subscribers == 0)


def test_a_connection_cut_without_a_close_frame_is_cleaned_up(server: tuple[Any, int]) -> None:
    app, port = server
    hub = app.state.hub
    socks = []
    for _ in range(3):
        sock = socket.create_connection(("127.0.0.1", port))
        ws = connect(f"ws://127.0.0.1:{port}/api/live", sock=sock)
        ws.recv(timeout=10)
        socks.append(sock)
    wait_for(lambda: hub.subscribers == 3)
    for sock in socks:
        sock.shutdown(socket.SHUT_RDWR)
        sock.close()
    wait_for(lambda: hub.subscribers == 0, timeout=20)
    assert app.state.service.running
