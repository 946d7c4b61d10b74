"""The nav side of the server: the database writer, the nav service and the 3D view.

``NavHost`` starts and stops the three together. The server runs it either in its own
process (``app.nav.process``, the default: the loop's CPU work then never holds the API's
interpreter lock) or, for tests that reach into the service, in the API process.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable

from sqlalchemy.engine import Engine

from app.core.config import Settings
from app.nav.factory import NavFactory, SimFactory
from app.nav.service import NavService, ServiceOptions
from app.nav.snapshot import TickSink
from app.storage.images import ImageStore
from app.storage.writer import DbWriter
from app.viewer import ViewerOptions, ViserView

log = logging.getLogger(__name__)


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


class NavHost:
    """Writer + nav service (+ 3D view) on one database engine."""

    def __init__(
        self, settings: Settings, engine: Engine, factory: NavFactory | None = None
    ) -> None:
        self.settings = settings
        self.images = ImageStore(settings.DATA_DIR / "images")
        self.writer = DbWriter(
            engine,
            self.images,
            interval=settings.WRITER_INTERVAL,
            retry=settings.WRITER_RETRY,
            max_pending=settings.WRITER_MAX_PENDING,
        )
        self.service = NavService(
            factory or SimFactory(settings.NAV_CONFIG),
            service_options(settings),
            records=self.writer,
        )
        self.view: ViserView | None = None

    def start(self, sinks: Iterable[TickSink] = ()) -> None:
        """Start the writer, then the loop (returns after its first tick), then the view;
        ``sinks`` receive every tick from the first one on."""
        self.writer.start()
        for sink in sinks:
            self.service.add_sink(sink)
        try:
            self.service.start()
        except BaseException:
            self.writer.stop()
            raise
        self.view = start_viewer(self.service, self.settings)

    def stop(self) -> None:
        """View, loop (a running trial ends as aborted), then the writer (flushes)."""
        stop_viewer(self.service, self.view)
        self.view = None
        self.service.stop()
        self.writer.stop()
