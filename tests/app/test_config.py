from __future__ import annotations

import pytest
from pydantic import ValidationError

from app.core.config import Settings, is_loopback_host


def test_loopback_hosts_are_recognised() -> None:
    assert is_loopback_host("127.0.0.1")
    assert is_loopback_host("localhost")
    assert is_loopback_host("::1")
    assert is_loopback_host("127.5.0.1")
    assert not is_loopback_host("0.0.0.0")
    assert not is_loopback_host("192.168.1.4")
    assert not is_loopback_host("example.org")


def test_development_on_loopback_runs_without_a_token() -> None:
    s = Settings(_env_file=None)
    assert s.HOST == "127.0.0.1"
    assert s.operator_token is None


def test_non_loopback_host_without_token_is_refused() -> None:
    with pytest.raises(ValidationError, match=r"refusing to listen on 0\.0\.0\.0"):
        Settings(HOST="0.0.0.0")
    s = Settings(HOST="0.0.0.0", OPERATOR_TOKEN="a-long-random-operator-token")
    assert s.operator_token == "a-long-random-operator-token"


def test_production_refuses_missing_or_default_tokens() -> None:
    with pytest.raises(ValidationError, match="must be set outside development"):
        Settings(ENVIRONMENT="production")
    with pytest.raises(ValidationError, match="default value"):
        Settings(ENVIRONMENT="production", OPERATOR_TOKEN="changethis")
    with pytest.warns(UserWarning, match="default value"):
        Settings(OPERATOR_TOKEN="changethis")


def test_settings_come_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ETIQUETTE_TICK_RATE", "20")
    monkeypatch.setenv("ETIQUETTE_OPERATOR_TOKEN", "from-the-environment-123")
    monkeypatch.setenv("DATABASE_URL", "postgres://u:p@db:5432/etiquette")
    s = Settings()
    assert s.TICK_RATE == 20.0
    assert s.operator_token == "from-the-environment-123"
    assert s.database_url == "postgresql+psycopg://u:p@db:5432/etiquette"
    assert s.period == pytest.approx(0.05)


def test_sqlite_file_lives_in_the_data_dir(tmp_path) -> None:
    s = Settings(DATA_DIR=tmp_path)
    assert s.database_url == f"sqlite:///{tmp_path.resolve() / 'etiquette.db'}"


def test_bad_values_are_refused() -> None:
    with pytest.raises(ValidationError):
        Settings(TICK_RATE=0)
    with pytest.raises(ValidationError):
        Settings(PORT=70000)
