"""Server settings, read from the environment (full-stack-fastapi-template style).

Every field is read from ``ETIQUETTE_<FIELD>`` (``ETIQUETTE_OPERATOR_TOKEN``,
``ETIQUETTE_DATA_DIR``, ...), except the database URL, which is ``DATABASE_URL`` (the
prefixed name works too). ``etiquette serve`` flags override the environment. Outside
development the validators refuse a missing or default operator token, and any
environment refuses to listen on a non-loopback address without one.
"""

from __future__ import annotations

import ipaddress
import warnings
from pathlib import Path
from typing import Literal

from pydantic import AliasChoices, Field, SecretStr, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

DEFAULT_SECRETS = frozenset({"changethis", "changeme", "secret", "token", ""})


def is_loopback_host(host: str) -> bool:
    """True for ``localhost`` and loopback addresses (127.0.0.0/8, ::1)."""
    if host.strip().lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


class Settings(BaseSettings):
    model_config = SettingsConfigDict(
        env_prefix="ETIQUETTE_", env_ignore_empty=True, extra="ignore", frozen=True
    )

    ENVIRONMENT: Literal["development", "production"] = "development"
    OPERATOR_TOKEN: SecretStr | None = None
    """bearer token for writing endpoints; unset in development = loopback clients may write"""

    HOST: str = "127.0.0.1"
    PORT: int = Field(default=8000, ge=0, le=65535)
    VISER_PORT: int = Field(default=8080, ge=0, le=65535)
    """port of the 3D view (viser, on HOST); 0 = any free port; a busy one moves up"""
    VISER_ENABLED: bool = True
    """start the 3D view with the server"""
    VISER_RATE: float = Field(default=10.0, ge=5.0, le=60.0)
    """most 3D scene updates per second [Hz, wall time]"""

    DATA_DIR: Path = Path("data")
    """SQLite file, selection images (by content hash)"""
    DATABASE_URL: str | None = Field(
        default=None, validation_alias=AliasChoices("DATABASE_URL", "ETIQUETTE_DATABASE_URL")
    )
    """SQLAlchemy URL; ``postgresql://`` URLs use psycopg 3; unset = SQLite in DATA_DIR"""
    SQLITE_BUSY_TIMEOUT_MS: int = Field(default=5000, ge=0)
    MIGRATE_ON_START: bool = True
    """run ``alembic upgrade head`` in the lifespan"""

    NAV_PROCESS: bool = True
    """run the nav loop, the writer and the 3D view in a child process (false: in the API's
    process, where the loop's CPU work delays requests under load)"""
    GC_FREEZE: bool = True
    """after start, exclude the start-up heap from the garbage collector's full passes
    (``app.core.runtime``; each took 70-100 ms, a stall of every request in flight)"""
    SCENARIO: str | None = None
    """scenario loaded at start; unset = the first one listed"""
    SELECTOR: str | None = None
    """selector override (vlm, social, shortest, oracle); unset = the config's"""
    NAV_CONFIG: Path | None = None
    """navigation stack config file (YAML, merged over navcore's defaults)"""
    SEED: int = 0

    TICK_RATE: float = Field(default=10.0, gt=0.0, le=1000.0)
    """control rate [Hz]"""
    SPEED: float = Field(default=1.0, gt=0.0, le=1000.0)
    """simulated seconds per wall second (tests run the simulator faster than real time)"""
    LATE_TOLERANCE: float = Field(default=0.1, ge=0.0, le=10.0)
    """a tick that starts more than this fraction of a period after its slot is late"""
    DEADMAN_TIMEOUT: float = Field(default=0.5, gt=0.0)
    """manual driving: no command for this long [s, wall time] and the robot stops"""
    MANUAL_MAX_SPEED: float = Field(default=0.8, gt=0.0)
    """[m/s]"""
    MANUAL_MAX_YAW_RATE: float = Field(default=1.0, gt=0.0)
    """[rad/s]"""
    STREAM_QUEUE: int = Field(default=4, ge=1, le=1000)
    """frames buffered per live client; older ones are dropped"""
    COMMAND_TIMEOUT: float = Field(default=30.0, gt=0.0)
    """how long a request waits for the nav thread to apply its command [s]"""

    READ_CACHE_TTL: float = Field(default=1.0, ge=0.0, le=3600.0)
    """polled reads (trial list, one trial) are answered from memory until the next commit,
    for at most this long [s] (another process writing to the same database); 0 = off"""

    WRITER_INTERVAL: float = Field(default=0.25, gt=0.0)
    """the database writer flushes at least this often [s]"""
    WRITER_RETRY: float = Field(default=0.5, gt=0.0)
    """wait before retrying after the database failed [s]"""
    WRITER_MAX_PENDING: int = Field(default=100_000, ge=10)
    """samples kept in memory while the database is away; older ones are then dropped"""

    @property
    def database_url(self) -> str:
        """The SQLAlchemy URL in use (psycopg 3 driver for PostgreSQL)."""
        if self.DATABASE_URL:
            url = self.DATABASE_URL
            for prefix in ("postgres://", "postgresql://"):
                if url.startswith(prefix):
                    return "postgresql+psycopg://" + url[len(prefix) :]
            return url
        return f"sqlite:///{(self.DATA_DIR / 'etiquette.db').resolve()}"

    @property
    def operator_token(self) -> str | None:
        return self.OPERATOR_TOKEN.get_secret_value() if self.OPERATOR_TOKEN else None

    @property
    def period(self) -> float:
        """Wall-clock period of one tick [s]."""
        return 1.0 / (self.TICK_RATE * self.SPEED)

    @model_validator(mode="after")
    def _check_secrets(self) -> Settings:
        token = self.operator_token
        weak = token is None or token.strip().lower() in DEFAULT_SECRETS
        if weak and token is not None:
            message = "ETIQUETTE_OPERATOR_TOKEN is a default value; set a long random token"
            if self.ENVIRONMENT != "development":
                raise ValueError(message)
            warnings.warn(message, stacklevel=2)
        if token is None and self.ENVIRONMENT != "development":
            raise ValueError("ETIQUETTE_OPERATOR_TOKEN must be set outside development")
        if token is None and not is_loopback_host(self.HOST):
            raise ValueError(
                f"refusing to listen on {self.HOST} without ETIQUETTE_OPERATOR_TOKEN "
                "(only loopback addresses may run without a token)"
            )
        return self
