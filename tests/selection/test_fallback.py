"""The fallback chain and the skip-when-nobody-is-in-view rule."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.errors import InvalidAnswer, SelectorUnavailable
from navcore.selection import (
    SELECTORS,
    FallbackSelector,
    ShortestSelector,
    SocialSelector,
    needs_selection,
    people_in_view,
    skip_selection,
)
from navcore.types import Pose2D, Selection, SelectionRequest

from .fake_server import FakeServer, Reply
from .scenes import DOWN, UP, candidates, level_camera, person, request


class Failing:
    def __init__(self, exc: Exception, name: str = "failing") -> None:
        self.exc = exc
        self.name = name
        self.calls = 0

    def select(self, request: SelectionRequest) -> Selection:
        self.calls += 1
        raise self.exc


def pair_scene():
    return request(candidates(2.3, 0.0, -2.3), [person(1, 6, 1, DOWN), person(2, 6, -1, UP)])


def test_the_primary_answers_when_it_can() -> None:
    chain = FallbackSelector(SocialSelector(), [ShortestSelector()])
    sel = chain.select(pair_scene())
    assert sel.source == "builtin" and sel.selector == "social" and sel.fallback_reason == ""
    assert chain.name == "social>shortest"


def test_vlm_unreachable_falls_back_to_social_with_the_reason(server: FakeServer) -> None:
    server.reset(Reply(status=500), Reply(status=500))
    vlm = SELECTORS.build(
        {"plugin": "vlm", "base_url": server.base_url, "retries": 1, "backoff": 0.01}
    )
    req = pair_scene()
    req = SelectionRequest(**{**req.__dict__, "image": np.zeros((48, 64, 3), np.uint8)})
    sel = FallbackSelector(vlm, [SocialSelector(), ShortestSelector()]).select(req)
    assert sel.source == "fallback" and sel.selector == "social"
    assert sel.index in (0, 2)  # social's choice, not the shortest
    assert sel.fallback_reason.startswith("vlm: SelectorUnavailable")
    assert "HTTP 500" in sel.fallback_reason
    assert sel.latency > 0


def test_an_invalid_answer_falls_back_too_and_the_chain_continues() -> None:
    first = Failing(InvalidAnswer("the chosen path 9 is not one of the 3", raw="9"), "vlm")
    second = Failing(SelectorUnavailable("no truth"), "oracle")
    sel = FallbackSelector(first, [second, ShortestSelector()]).select(pair_scene())
    assert sel.source == "fallback" and sel.selector == "shortest" and sel.index == 1
    assert "vlm: InvalidAnswer" in sel.fallback_reason
    assert "oracle: SelectorUnavailable: no truth" in sel.fallback_reason
    assert first.calls == second.calls == 1


def test_when_every_selector_fails_the_chain_is_unavailable() -> None:
    chain = FallbackSelector(Failing(SelectorUnavailable("a")), Failing(InvalidAnswer("b")))
    with pytest.raises(SelectorUnavailable, match="every selector failed"):
        chain.select(pair_scene())


def test_bugs_are_not_swallowed() -> None:
    chain = FallbackSelector(Failing(ZeroDivisionError("bug")), ShortestSelector())
    with pytest.raises(ZeroDivisionError):
        chain.select(pair_scene())
    with pytest.raises(ValueError):
        FallbackSelector(ShortestSelector(), [])


def test_people_in_view_with_a_camera() -> None:
    cam = level_camera()
    robot = Pose2D(0.0, 0.0, 0.0)
    assert not people_in_view([], cam, robot)
    assert people_in_view([person(1, 5.0, 0.5)], cam, robot)
    assert not people_in_view([person(1, -3.0, 0.0)], cam, robot)  # behind
    assert not people_in_view([person(1, 2.0, 6.0)], cam, robot)  # far to the side
    assert not people_in_view([person(1, 30.0, 0.0)], cam, robot)  # beyond range
    turned = Pose2D(0.0, 0.0, np.pi)  # the same person, now behind a robot facing -x
    assert people_in_view([person(1, -5.0, 0.5)], cam, turned)
    assert not people_in_view([person(1, 5.0, 0.5)], cam, turned)


def test_people_in_view_without_a_camera_uses_the_heading() -> None:
    robot = Pose2D(1.0, 1.0, np.pi / 2)
    assert people_in_view([person(1, 1.5, 5.0)], None, robot)
    assert not people_in_view([person(1, 5.0, 1.0)], None, robot)  # 90 deg to the right


def test_skip_the_selector_when_nobody_is_in_view() -> None:
    cands = candidates(2.0, 0.0, -2.0)
    cam = level_camera()
    nobody = request(cands, [person(1, -4.0, 0.0)], camera=cam)
    assert not needs_selection(nobody)
    sel = skip_selection(nobody)
    assert sel.index == 1 and sel.source == "builtin" and sel.selector == "shortest"
    assert "Nobody is in view" in sel.rationale
    assert needs_selection(request(cands, [person(1, 6.0, 0.0)], camera=cam))
    assert not needs_selection(request(cands[:1], [person(1, 6.0, 0.0)], camera=cam))
