"""The FastAPI application: API under /api, the console (web/) at /, the nav service.

The lifespan applies the migrations, marks trials a crashed server left running as
aborted (scoring what they logged), then starts the nav side: the database writer, the
nav loop and the viser 3D view (its own port, ``app.state.viewer``; a view that fails to
start is logged and the server runs without it). By default they run in a child process
(``app.nav.process``; ``app.state.service`` is then a ``NavProcess`` standing in for the
service) so that the loop's CPU work never delays a request; with a ``NavFactory`` given
(tests) or ``ETIQUETTE_NAV_PROCESS=false`` they run in this process. Everything stops on
shutdown. ``etiquette serve`` runs the app under uvicorn.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator, Callable, Hashable
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles
from sqlalchemy.engine import Engine
from starlette.concurrency import run_in_threadpool

from app.api.main import api_router, install_error_handlers
from app.core.config import Settings
from app.core.db import REPO_ROOT, abort_stale_trials, make_engine, run_migrations
from app.core.runtime import freeze_heap
from app.nav.factory import NavFactory
from app.nav.host import NavHost
from app.nav.hub import StreamHub
from app.nav.process import NavProcess
from app.storage.cache import CommitCounter, ReadCache
from app.storage.images import ImageStore

log = logging.getLogger(__name__)

WEB_DIR = REPO_ROOT / "web"


def create_app(
    settings: Settings | None = None,
    *,
    factory: NavFactory | None = None,
    web_dir: Path | None = WEB_DIR,
) -> FastAPI:
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        engine = make_engine(settings)
        if settings.MIGRATE_ON_START:
            await run_in_threadpool(run_migrations, engine)
        await run_in_threadpool(abort_stale_trials, engine)
        hub = StreamHub(settings.STREAM_QUEUE)
        app.state.engine, app.state.hub = engine, hub
        app.state.images = ImageStore(settings.DATA_DIR / "images")
        commits = CommitCounter(engine)  # before the writer's first commit
        in_process = factory is not None or not settings.NAV_PROCESS
        try:
            if in_process:
                stop = await _start_in_process(app, settings, engine, hub, factory)
                generation = _own_commits(commits)  # the writer commits here too
            else:
                stop = await _start_nav_process(app, settings, engine, hub)
                generation = _with_child_commits(commits, app.state.service)
        except BaseException:
            engine.dispose()
            raise
        app.state.read_cache = ReadCache(generation, ttl=settings.READ_CACHE_TTL)
        if settings.operator_token is None:
            log.warning("no ETIQUETTE_OPERATOR_TOKEN: loopback clients may write")
        app.state.gc_frozen = freeze_heap() if settings.GC_FREEZE else 0
        try:
            yield
        finally:
            app.state.service = app.state.viewer = None
            await run_in_threadpool(stop)
            engine.dispose()

    app = FastAPI(
        title="Etiquette",
        summary="Social robot navigation server: the nav loop, trials, live state.",
        version="0.1.0",
        lifespan=lifespan,
        openapi_url="/api/openapi.json",
        docs_url="/api/docs",
        redoc_url=None,
    )
    app.state.settings = settings
    app.state.service = None
    app.state.viewer = None
    install_error_handlers(app)
    app.include_router(api_router, prefix="/api")
    if web_dir is not None and (web_dir / "index.html").is_file():
        app.mount("/", StaticFiles(directory=web_dir, html=True), name="web")
    return app


def _own_commits(commits: CommitCounter) -> Callable[[], Hashable]:
    """The read cache's generation when the writer shares this process's engine."""
    return lambda: commits.value


def _with_child_commits(commits: CommitCounter, nav: NavProcess) -> Callable[[], Hashable]:
    """The read cache's generation with the nav process's writer in its own process."""
    return lambda: (commits.value, nav.db_commits)


async def _start_in_process(
    app: FastAPI, settings: Settings, engine: Engine, hub: StreamHub, factory: NavFactory | None
) -> Callable[[], None]:
    """The writer, nav thread and 3D view in this process (tests that reach into them)."""
    host = NavHost(settings, engine, factory)
    await run_in_threadpool(host.start, [hub])
    app.state.service, app.state.writer, app.state.viewer = host.service, host.writer, host.view
    return host.stop


async def _start_nav_process(
    app: FastAPI, settings: Settings, engine: Engine, hub: StreamHub
) -> Callable[[], None]:
    """The writer, nav service and 3D view in a child process (``app.nav.process``)."""

    def on_exit(code: int | None) -> None:  # it died: score and close the trial it left
        aborted = abort_stale_trials(engine)
        log.error("nav process exit %s: trials %s marked aborted", code, aborted or "none")

    nav = NavProcess(settings, on_exit=on_exit)
    nav.add_sink(hub)
    nav.spawn()  # on this (the lifespan's) thread: the child's death signal is tied to it
    await run_in_threadpool(nav.wait_ready)
    app.state.service, app.state.writer, app.state.viewer = nav, nav.writer, nav.viewer
    return nav.stop
