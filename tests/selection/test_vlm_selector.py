"""The "vlm" selector end to end against the loopback server."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from navcore.errors import InvalidAnswer, SelectorUnavailable
from navcore.selection import (
    SELECTORS,
    VLMSelector,
    decode_data_url,
    decode_jpeg,
    draw_candidates,
    render_prompt,
)
from navcore.types import Pose2D

from .fake_server import FakeServer, Reply
from .scenes import candidates, level_camera, person, request

ANSWER = (
    "{'Descriptions for each path': 'Path 1: left of the pair. Path 2: between them. "
    "Path 3: right of the pair.', 'Chosen Path': 3, "
    "'Analysis and reason to choose': 'Path 3 does not interrupt the conversation.'}"
)


def vlm(server: FakeServer, **kw) -> VLMSelector:
    cfg = {
        "plugin": "vlm",
        "base_url": server.base_url,
        "model": "m",
        "timeout": 2,
        "backoff": 0.01,
        **kw,
    }
    sel = SELECTORS.build(cfg)
    assert isinstance(sel, VLMSelector)
    return sel


def scene(**kw):
    cam = level_camera()
    raw = np.full((480, 640, 3), 128, dtype=np.uint8)
    cands = candidates(2.3, 0.0, -2.3)
    annotated, uv = draw_candidates(raw, cands, cam, Pose2D(0, 0, 0).matrix4())
    people = [person(1, 6.0, 1.0, -np.pi / 2), person(2, 6.0, -1.0, np.pi / 2)]
    fields = {"image": annotated, "raw_image": raw, "uv": tuple(uv), "camera": cam, **kw}
    return request(cands, people, **fields), annotated


def sent_image(server: FakeServer) -> np.ndarray:
    url = server.received[-1].body["messages"][0]["content"][0]["image_url"]["url"]
    return decode_jpeg(decode_data_url(url))


def test_vlm_selection_from_a_model_answer(server: FakeServer) -> None:
    server.reset(Reply(ANSWER))
    req, annotated = scene()
    sel = vlm(server).select(req)
    assert sel.index == 2 and sel.source == "model" and sel.selector == "vlm"
    assert np.array_equal(sel.path, req.candidates[2].points)
    assert sel.rationale == "Path 3 does not interrupt the conversation."
    assert sel.descriptions == ("left of the pair.", "between them.", "right of the pair.")
    assert sel.raw == ANSWER and sel.latency > 0 and sel.num_candidates == 3
    body = server.received[0].body
    assert body["messages"][0]["content"][1]["text"] == render_prompt("inference", 3)
    img = sent_image(server)
    assert img.shape == annotated.shape
    assert np.abs(img.astype(int) - annotated.astype(int)).mean() < 3


def test_the_selector_draws_when_given_only_the_raw_image(server: FakeServer) -> None:
    server.reset(Reply(ANSWER))
    req, annotated = scene(image=None)
    vlm(server).select(req)
    assert np.abs(sent_image(server).astype(int) - annotated.astype(int)).mean() < 3
    req, _ = scene(image=None, raw_image=None)
    with pytest.raises(SelectorUnavailable, match="needs an image"):
        vlm(server).select(req)


def test_teacher_prompt_with_depth_side_by_side(server: FakeServer) -> None:
    server.reset(Reply(ANSWER))
    depth = np.full((480, 640), 5.0, dtype=np.float32)
    req, _ = scene(depth=depth)
    vlm(server, prompt="teacher", depth="side", image_width=640).select(req)
    body = server.received[0].body
    assert body["messages"][0]["content"][1]["text"] == render_prompt("teacher", 3)
    assert sent_image(server).shape == (240, 640, 3)  # two 640-wide views, resized to 640


def test_vlm_errors_reach_the_caller(server: FakeServer) -> None:
    req, _ = scene()
    server.reset(Reply('{"Chosen Path": 4}'))
    with pytest.raises(InvalidAnswer):
        vlm(server).select(req)
    server.reset(Reply(status=503), Reply(status=503))
    with pytest.raises(SelectorUnavailable):
        vlm(server, retries=1).select(req)


def test_select_works_from_inside_a_running_event_loop(server: FakeServer) -> None:
    server.reset(Reply(ANSWER), Reply(ANSWER))
    req, _ = scene()
    selector = vlm(server)

    async def main() -> tuple[int, int]:
        blocking = selector.select(req)  # a loop is running in this thread
        awaited = await selector.aselect(req)
        return blocking.index, awaited.index

    assert asyncio.run(main()) == (2, 2)


def test_bad_options_fail_at_construction() -> None:
    with pytest.raises(ValueError, match="depth"):
        VLMSelector(type(VLMSelector().options)(depth="under"))
    with pytest.raises(Exception, match="no prompt"):
        SELECTORS.build({"plugin": "vlm", "prompt": "/nonexistent/prompt.txt"})
