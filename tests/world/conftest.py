"""Shared helpers for the simulator tests: small scenario documents built in code."""

from __future__ import annotations

from typing import Any

import pytest


def corridor(**extra: Any) -> dict[str, Any]:
    """A minimal valid scenario document: a 20 m x 8 m hall, nobody in it."""
    doc: dict[str, Any] = {
        "name": "test-hall",
        "description": "An empty hall for tests.",
        "robot": {"start": [0.0, 0.0, 0.0], "goal": [12.0, 0.0]},
        "walls": [
            {"from": [-3.0, 4.0], "to": [17.0, 4.0], "height": 3.0},
            {"from": [-3.0, -4.0], "to": [17.0, -4.0], "height": 3.0},
            {"from": [-3.0, -4.0], "to": [-3.0, 4.0], "height": 3.0},
            {"from": [17.0, -4.0], "to": [17.0, 4.0], "height": 3.0},
        ],
    }
    doc.update(extra)
    return doc


@pytest.fixture
def hall() -> dict[str, Any]:
    return corridor()
