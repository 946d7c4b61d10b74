from __future__ import annotations

from typing import Any

import pytest

from app.cli import build_parser, main


def test_serve_flags_become_settings(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    import uvicorn

    seen: dict[str, Any] = {}

    def fake_run(app: Any, *, host: str, port: int, **_kw: Any) -> None:
        seen.update(app=app, host=host, port=port)

    monkeypatch.setattr(uvicorn, "run", fake_run)
    monkeypatch.setenv("ETIQUETTE_DATA_DIR", str(tmp_path))
    monkeypatch.setenv("ETIQUETTE_OPERATOR_TOKEN", "a-long-random-operator-token")
    code = main(
        [
            "serve",
            "--scenario",
            "x",
            "--selector",
            "social",
            "--host",
            "0.0.0.0",
            "--port",
            "8123",
            "--viser-port",
            "8124",
        ]
    )
    assert code == 0
    settings = seen["app"].state.settings
    assert (seen["host"], seen["port"]) == ("0.0.0.0", 8123)
    assert settings.SCENARIO == "x"
    assert settings.SELECTOR == "social"
    assert settings.VISER_PORT == 8124


def test_serve_refuses_a_public_address_without_a_token(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("ETIQUETTE_OPERATOR_TOKEN", raising=False)
    import uvicorn

    monkeypatch.setattr(uvicorn, "run", lambda *a, **k: pytest.fail("must not start"))
    assert main(["serve", "--host", "0.0.0.0"]) == 2
    assert "without ETIQUETTE_OPERATOR_TOKEN" in capsys.readouterr().err


def test_serve_is_registered_with_its_flags() -> None:
    args = build_parser().parse_args(["serve", "--config", "nav.yaml", "--port", "9000"])
    assert args.command == "serve"
    assert args.config == "nav.yaml"
    assert args.port == 9000
    assert callable(args.func)
