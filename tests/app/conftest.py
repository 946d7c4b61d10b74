"""Server test fixtures: settings on a throw-away data dir, the app with its lifespan,
a TestClient from loopback, the operator token, and a private PostgreSQL cluster."""

from __future__ import annotations

import socket
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

warnings.filterwarnings("ignore", message=".*httpx.*starlette.testclient.*")

from starlette.testclient import TestClient  # noqa: E402

from app.core.config import Settings  # noqa: E402
from app.main import create_app  # noqa: E402
from app.nav.factory import SimFactory  # noqa: E402
from navcore.backends.sim import SimBackend  # noqa: E402
from navcore.types import VelocityCommand  # noqa: E402
from tests.app import pg  # noqa: E402

TOKEN = "test-operator-token-0123456789abcdef"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
LOOPBACK = ("127.0.0.1", 50000)


def wait_for(predicate: Callable[[], Any], timeout: float = 10.0, step: float = 0.02) -> Any:
    """Poll until ``predicate()`` is truthy; returns its value (fails the test on timeout)."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            pytest.fail(f"condition not met within {timeout} s")
        time.sleep(step)


@contextmanager
def serve_on_loopback(
    app: Any, *, sndbuf: int | None = None, timeout: float = 30.0
) -> Iterator[int]:
    """Run ``app`` under a real uvicorn server on a free loopback port (in a thread) and
    yield the port; ``sndbuf`` sets the kernel send buffer that accepted sockets inherit."""
    import uvicorn

    listener = socket.socket()
    if sndbuf is not None:
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, sndbuf)
    listener.bind(("127.0.0.1", 0))
    srv = uvicorn.Server(uvicorn.Config(app, log_level="warning", ws="websockets-sansio"))
    thread = threading.Thread(target=srv.run, kwargs={"sockets": [listener]}, daemon=True)
    thread.start()
    wait_for(lambda: srv.started, timeout=timeout)
    try:
        yield listener.getsockname()[1]
    finally:
        srv.should_exit = True
        thread.join(timeout / 2)
        listener.close()


@pytest.fixture(scope="session")
def pg_cluster() -> Iterator[pg.PgCluster]:
    reason = pg.skip_reason()
    if reason:
        pytest.skip(reason)
    cluster = pg.PgCluster()
    try:
        yield cluster
    finally:
        cluster.destroy()


@pytest.fixture(params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def database_url(request: pytest.FixtureRequest) -> str | None:
    """None (SQLite in the data dir) or a fresh PostgreSQL database."""
    if request.param == "sqlite":
        return None
    cluster: pg.PgCluster = request.getfixturevalue("pg_cluster")
    return cluster.create_db()


class RecordingBackend(SimBackend):
    """The simulator backend, remembering every command it was given."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.commands: list[VelocityCommand] = []

    def command(self, cmd: VelocityCommand) -> None:
        self.commands.append(cmd)
        super().command(cmd)


class RecordingSimFactory(SimFactory):
    """The real simulator and NavStack; remembers the backends it built."""

    def __init__(self) -> None:
        super().__init__()
        self.backends: list[RecordingBackend] = []

    def backend(self, scenario: str, seed: int) -> RecordingBackend:
        self.check_scenario(scenario)
        self.backends.append(RecordingBackend(scenario, seed=seed, sim_config=self.sim_config))
        return self.backends[-1]


@pytest.fixture(scope="session")
def nav_factory() -> Any:
    """The real simulator and stack (shared: building it loads the predictor once)."""
    return RecordingSimFactory()


@pytest.fixture
def make_settings(tmp_path: Path) -> Callable[..., Settings]:
    def make(**overrides: Any) -> Settings:
        values: dict[str, Any] = {
            "DATA_DIR": tmp_path / "data",
            "OPERATOR_TOKEN": TOKEN,
            "SPEED": 5.0,
            "WRITER_INTERVAL": 0.05,
            "WRITER_RETRY": 0.1,
            "COMMAND_TIMEOUT": 20.0,
            # the 3D view has its own tests (test_viewer.py); elsewhere it would only take
            # a port and CPU
            "VISER_ENABLED": False,
        }
        values.update(overrides)
        return Settings(**values)

    return make


@pytest.fixture
def settings(make_settings: Callable[..., Settings]) -> Settings:
    return make_settings()


@pytest.fixture
def app(settings: Settings, nav_factory: Any) -> Any:
    return create_app(settings, factory=nav_factory, web_dir=None)


@pytest.fixture
def client(app: Any) -> Iterator[TestClient]:
    with TestClient(app, client=LOOPBACK) as c:
        yield c


def service_of(client: TestClient) -> Any:
    return client.app.state.service  # type: ignore[attr-defined]


def flush(client: TestClient) -> None:
    """Wait until the writer has written everything queued so far."""
    assert client.app.state.writer.wait_idle(10.0)  # type: ignore[attr-defined]


def _sim(of: Any) -> Any:
    """The simulator of an in-process service, or ``of`` itself (a Simulator)."""
    backend = getattr(of, "backend", None)
    return backend.sim if backend is not None else of


def occupied_point(service: Any) -> tuple[float, float]:
    """A point of the map inside an obstacle (searched on a grid of the map's bounds);
    ``service``: an in-process service or a Simulator of the loaded scenario."""
    sim = _sim(service)
    x0, x1, y0, y1 = (float(v) for v in sim.bounds)
    for x in [x0 + (x1 - x0) * i / 60 for i in range(1, 60)]:
        for y in [y0 + (y1 - y0) * j / 60 for j in range(1, 60)]:
            if not sim.is_free((x, y), 0.0):
                return (round(x, 3), round(y, 3))
    pytest.fail("the scenario has no obstacle to aim at")


def free_point(service: Any) -> tuple[float, float]:
    """A free point of the map a few metres ahead of the robot (``service`` as above)."""
    sim = _sim(service)
    for x, y in [(4.0, 0.0), (3.0, 1.0), (3.0, -1.0), (2.0, 0.0), (5.0, 0.5)]:
        if sim.is_free((x, y), 0.6):
            return (x, y)
    pytest.fail("no free goal found near the start")
