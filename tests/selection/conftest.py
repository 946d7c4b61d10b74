from __future__ import annotations

from collections.abc import Iterator

import pytest

from .fake_server import FakeServer


@pytest.fixture(scope="session")
def _server() -> Iterator[FakeServer]:
    server = FakeServer().start()
    yield server
    server.stop()


@pytest.fixture
def server(_server: FakeServer) -> Iterator[FakeServer]:
    """The loopback server with an empty script and no recorded requests."""
    _server.reset()
    yield _server
    _server.reset()
