"""Schemathesis over the app's OpenAPI schema, with the nav loop running: no 500s.

Every operation gets a bounded, derandomised set of generated requests (valid and
invalid), sent with the operator token so that the writing endpoints are exercised too.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from starlette.testclient import TestClient

from app.core.config import Settings
from app.main import create_app
from app.nav.factory import SimFactory
from tests.app.conftest import AUTH, LOOPBACK, TOKEN

MAX_EXAMPLES = 40

DATA_DIR = Path(tempfile.mkdtemp(prefix="etiquette-fuzz-"))
APP = create_app(
    Settings(
        DATA_DIR=DATA_DIR,
        OPERATOR_TOKEN=TOKEN,
        SPEED=5.0,
        WRITER_INTERVAL=0.05,
        COMMAND_TIMEOUT=20.0,
    ),
    factory=SimFactory(),
    web_dir=None,
)
schema = schemathesis.openapi.from_asgi("/api/openapi.json", APP)


@pytest.fixture(scope="module", autouse=True)
def running_app() -> Iterator[Any]:
    """The lifespan (database, writer, nav thread) around the whole fuzz run."""
    try:
        with TestClient(APP, client=LOOPBACK):
            yield APP
    finally:
        shutil.rmtree(DATA_DIR, ignore_errors=True)


@schema.parametrize()
@settings(
    max_examples=MAX_EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=list(HealthCheck),
)
def test_no_request_makes_a_server_error(case: Any) -> None:
    case.call_and_validate(headers=AUTH, checks=[not_a_server_error])
