"""The database engine, migrations and crash recovery.

SQLite (the default, a file in DATA_DIR) runs in WAL mode with a busy timeout so that the
writer thread and the API's readers do not block each other; PostgreSQL is reached
through psycopg 3 with pre-ping, so a restarted server is reconnected transparently.
Migrations are alembic's (``migrations/``, ``alembic.ini`` at the repository root) and
are applied programmatically at start.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from sqlalchemy import event
from sqlalchemy.engine import Engine
from sqlmodel import Session, create_engine, select

from app.core.config import Settings
from app.models import Trial, TrialStatus
from app.models.common import utcnow
from app.storage.exports import episode_log
from app.storage.records import finite_or_none

log = logging.getLogger(__name__)

REPO_ROOT = Path(__file__).resolve().parents[2]
ALEMBIC_INI = REPO_ROOT / "alembic.ini"
MIGRATIONS_DIR = REPO_ROOT / "migrations"


def make_engine(settings: Settings) -> Engine:
    """An engine for ``settings.database_url`` (SQLite: WAL + busy timeout + FKs)."""
    url = settings.database_url
    if url.startswith("sqlite"):
        settings.DATA_DIR.mkdir(parents=True, exist_ok=True)
        engine = create_engine(
            url,
            connect_args={
                "check_same_thread": False,
                "timeout": settings.SQLITE_BUSY_TIMEOUT_MS / 1000.0,
            },
        )
        busy = int(settings.SQLITE_BUSY_TIMEOUT_MS)

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_conn: Any, _record: Any) -> None:
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute(f"PRAGMA busy_timeout={busy}")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        return engine
    return create_engine(
        url,
        pool_pre_ping=True,
        pool_size=5,
        max_overflow=10,
        connect_args={"connect_timeout": 5},
    )


def alembic_config(url: str) -> Any:
    from alembic.config import Config

    cfg = Config(str(ALEMBIC_INI)) if ALEMBIC_INI.exists() else Config()
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return cfg


def run_migrations(engine: Engine) -> None:
    """``alembic upgrade head`` on this engine's database."""
    from alembic import command

    cfg = alembic_config(engine.url.render_as_string(hide_password=False))
    with engine.begin() as conn:
        cfg.attributes["connection"] = conn
        command.upgrade(cfg, "head")


def abort_stale_trials(engine: Engine) -> list[int]:
    """Mark trials left 'running' by a crash as 'aborted' and score what they logged.

    Returns their ids. The metrics come from the samples that reached the database, with
    the episode header stored at the trial's start.
    """
    with Session(engine) as session:
        stale = session.exec(select(Trial).where(Trial.status == TrialStatus.running)).all()
        for trial in stale:
            trial.status = TrialStatus.aborted
            trial.ended_at = utcnow()
            trial.outcome = "the server stopped before the trial ended"
            try:
                log_ = episode_log(engine, trial)
                if log_ is not None and log_.samples:
                    from navcore.metrics import compute_metrics

                    for key, value in compute_metrics(log_).as_dict().items():
                        setattr(trial, key, finite_or_none(value))
                    trial.duration = float(log_.samples[-1].t)
            except Exception:  # scoring is a courtesy; never keep the server from starting
                log.exception("could not score aborted trial %s", trial.id)
            session.add(trial)
        session.commit()
        ids = [int(t.id) for t in stale if t.id is not None]
    if ids:
        log.warning("marked trials %s aborted (left running by an earlier server)", ids)
    return ids
