"""The FastAPI application: API under /api, the console (web/) at /, the nav service.

The lifespan applies the migrations, marks trials a crashed server left running as
aborted (scoring what they logged), starts the database writer, the nav service thread
and the viser 3D view (its own port, ``app.state.viewer``; a view that fails to start is
logged and the server runs without it), and stops them on shutdown. ``create_app`` takes the settings and, for tests, a
``NavFactory``; ``etiquette serve`` runs it under uvicorn.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool

from app.api.main import api_router, install_error_handlers
from app.core.config import Settings
from app.core.db import REPO_ROOT, abort_stale_trials, make_engine, run_migrations
from app.nav.factory import NavFactory, SimFactory
from app.nav.hub import StreamHub
from app.nav.service import NavService, ServiceOptions
from app.storage.images import ImageStore
from app.storage.writer import DbWriter
from app.viewer import ViewerOptions, ViserView

log = logging.getLogger(__name__)

WEB_DIR = REPO_ROOT / "web"


def service_options(settings: Settings) -> ServiceOptions:
    return ServiceOptions(
        scenario=settings.SCENARIO,
        selector=settings.SELECTOR,
        seed=settings.SEED,
        tick_rate=settings.TICK_RATE,
        speed=settings.SPEED,
        late_tolerance=settings.LATE_TOLERANCE,
        deadman=settings.DEADMAN_TIMEOUT,
        max_speed=settings.MANUAL_MAX_SPEED,
        max_yaw_rate=settings.MANUAL_MAX_YAW_RATE,
    )


def viewer_options(settings: Settings) -> ViewerOptions:
    return ViewerOptions(
        host=settings.HOST,
        port=settings.VISER_PORT,
        rate=settings.VISER_RATE,
        token=settings.operator_token,
        command_timeout=min(settings.COMMAND_TIMEOUT, 10.0),
    )


def start_viewer(service: NavService, settings: Settings) -> ViserView | None:
    """The 3D view as a sink of ``service``; None when disabled or when it cannot start."""
    if not settings.VISER_ENABLED:
        return None
    view = ViserView(service, viewer_options(settings))
    try:
        view.start()
    except Exception as exc:
        log.warning("the 3D view did not start (%s); the server runs without it", exc)
        try:
            view.stop()
        except Exception:
            log.debug("stopping a half-started 3D view failed", exc_info=True)
        return None
    service.add_sink(view)
    return view


def stop_viewer(service: NavService, view: ViserView | None) -> None:
    if view is None:
        return
    service.remove_sink(view)
    view.stop()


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
        images = ImageStore(settings.DATA_DIR / "images")
        writer = DbWriter(
            engine,
            images,
            interval=settings.WRITER_INTERVAL,
            retry=settings.WRITER_RETRY,
            max_pending=settings.WRITER_MAX_PENDING,
        )
        writer.start()
        hub = StreamHub(settings.STREAM_QUEUE)
        nav_factory = factory or SimFactory(settings.NAV_CONFIG)
        service = NavService(nav_factory, service_options(settings), records=writer)
        service.add_sink(hub)
        app.state.engine, app.state.images, app.state.writer = engine, images, writer
        app.state.hub = hub
        try:
            await run_in_threadpool(service.start)
        except BaseException:
            writer.stop()
            engine.dispose()
            raise
        app.state.service = service
        view = await run_in_threadpool(start_viewer, service, settings)
        app.state.viewer = view
        if settings.operator_token is None:
            log.warning("no ETIQUETTE_OPERATOR_TOKEN: loopback clients may write")
        try:
            yield
        finally:
            app.state.service = app.state.viewer = None
            await run_in_threadpool(stop_viewer, service, view)
            await run_in_threadpool(service.stop)
            await run_in_threadpool(writer.stop)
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
