"""Browser fixtures: the real server (uvicorn on loopback, the console in web/, the
simulator sped up, a throw-away data dir), Debian's chromium through Playwright (one
browser for the module), a page per test whose console errors and uncaught exceptions
are collected and must stay empty, and a screenshot folder.

Screenshots go to $ETIQUETTE_SCREENSHOTS, else tests/web/screenshots/ (git-ignored);
the path is printed in the summary.
"""

from __future__ import annotations

import os
import shutil
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = Path(os.environ.get("ETIQUETTE_CHROMIUM") or "/usr/bin/chromium")
"""Debian's chromium (never a downloaded browser)"""
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]
SCREENSHOTS = Path(
    os.environ.get("ETIQUETTE_SCREENSHOTS") or Path(__file__).parent / "screenshots"
).resolve()
TOKEN_KEY = "etiquette.operatorToken"
"""the sessionStorage key web/js/api.js keeps the token under"""


def _skip_reason() -> str | None:
    if not CHROMIUM.is_file():
        return f"{CHROMIUM} is missing (apt-get install chromium); the browser tests need it"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install playwright; no browser download needed)"
    return None


REASON = _skip_reason()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    here = Path(__file__).parent
    for item in items:
        if here in Path(str(item.fspath)).parents:
            item.add_marker(pytest.mark.browser)
            if REASON:
                item.add_marker(pytest.mark.skip(reason=REASON))


_taken: list[Path] = []


def pytest_terminal_summary(terminalreporter: Any) -> None:
    if _taken:
        terminalreporter.write_line(f"browser screenshots ({len(_taken)}): {SCREENSHOTS}")


@dataclass
class Server:
    app: Any
    base: str
    token: str
    _sim: Any = None

    @property
    def service(self) -> Any:
        """The server's ``NavProcess`` (the loop runs in its child process)."""
        return self.app.state.service

    @property
    def sim(self) -> Any:
        """A simulator of the loaded scenario in this process, for its static map."""
        from navcore.world import Simulator

        scenario = self.service.scenario
        if self._sim is None or self._sim.scenario.name != scenario:
            self._sim = Simulator(scenario, seed=0)
        return self._sim

    @property
    def auth(self) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.token}"}

    def get(self, path: str, **kw: Any) -> Any:
        import httpx

        r = httpx.get(self.base + path, timeout=20, **kw)
        r.raise_for_status()
        return r.json()

    def post(self, path: str, body: Any = None) -> Any:
        import httpx

        return httpx.post(self.base + path, json=body, headers=self.auth, timeout=30)

    def state(self) -> dict[str, Any]:
        return self.get("/api/state")


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    warnings.filterwarnings("ignore", message=".*httpx.*starlette.testclient.*")
    from app.core.config import Settings
    from app.main import WEB_DIR, create_app
    from tests.app.conftest import TOKEN, serve_on_loopback

    settings = Settings(
        DATA_DIR=tmp_path_factory.mktemp("console-data"),
        OPERATOR_TOKEN=TOKEN,
        SPEED=4.0,
        SELECTOR="social",
        WRITER_INTERVAL=0.05,
        WRITER_RETRY=0.1,
        COMMAND_TIMEOUT=20.0,
        VISER_ENABLED=False,
    )
    app = create_app(settings, web_dir=WEB_DIR)
    with serve_on_loopback(app, timeout=60) as port:
        yield Server(app=app, base=f"http://127.0.0.1:{port}", token=TOKEN)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture(scope="module")
def shots() -> Callable[[Any, str], Path]:
    """shots(page, name): a full-page screenshot saved as <name>.png."""
    shutil.rmtree(SCREENSHOTS, ignore_errors=True)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)

    def take(page: Any, name: str) -> Path:
        path = SCREENSHOTS / f"{name}.png"
        page.screenshot(path=str(path), full_page=True)
        _taken.append(path)
        return path

    return take


@dataclass
class PageLog:
    """Console errors and uncaught exceptions of a page.

    The browser reports every HTTP error status as a console error "Failed to load
    resource"; a test that provokes one on purpose names the path with ``allow``."""

    errors: list[str] = field(default_factory=list)
    allowed: set[str] = field(default_factory=set)

    def allow(self, path: str) -> None:
        self.allowed.add(path)

    def on_console(self, msg: Any) -> None:
        if msg.type != "error":
            return
        url = (msg.location or {}).get("url", "")
        if msg.text.startswith("Failed to load resource") and any(p in url for p in self.allowed):
            return
        self.errors.append(f"console error: {msg.text} ({url})")

    def on_pageerror(self, exc: Any) -> None:
        self.errors.append(f"uncaught exception: {exc}")


def open_page(browser: Any, server: Server, *, signed_in: bool, log: PageLog) -> Any:
    context = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    if signed_in:
        context.add_init_script(f"sessionStorage.setItem({TOKEN_KEY!r}, {server.token!r})")
    page = context.new_page()
    page.set_default_timeout(15_000)
    page.on("console", log.on_console)
    page.on("pageerror", log.on_pageerror)
    return page


@pytest.fixture
def page_log() -> PageLog:
    return PageLog()


@pytest.fixture
def make_page(browser: Any, server: Server, page_log: PageLog) -> Iterator[Callable[..., Any]]:
    """make_page(path, signed_in=True): a fresh page (own session storage) at ``path``;
    on teardown there must be no JavaScript errors in its console."""
    pages: list[Any] = []

    def make(path: str = "/", *, signed_in: bool = True) -> Any:
        page = open_page(browser, server, signed_in=signed_in, log=page_log)
        pages.append(page)
        page.goto(server.base + path)
        return page

    yield make
    for page in pages:
        page.context.close()
    assert page_log.errors == [], "JavaScript errors in the page console"


@pytest.fixture
def ready(server: Server) -> Server:
    """The server in auto mode, not e-stopped, with no trial running."""
    for path, body in [("/api/safety/resume", None), ("/api/safety/mode", {"mode": "auto"})]:
        r = server.post(path, body)
        assert r.status_code == 200, r.text
    trial = server.state().get("trial")
    if trial:
        server.post(f"/api/trials/{trial['id']}/stop")
    return server
