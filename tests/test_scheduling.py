"""The asynchronous selection scheduler: one request in flight, answers applied on time."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from navcore.errors import SelectorUnavailable
from navcore.scheduling import SelectionScheduler
from navcore.types import Candidate, Pose2D, Selection, SelectionRequest


def _request(stamp: float) -> SelectionRequest:
    pts = np.array([[0.0, 0.0], [1.0, 0.0]])
    return SelectionRequest(
        stamp=stamp,
        candidates=(Candidate(0, pts, 1.0),),
        robot=Pose2D(0, 0, 0),
        goal=np.array([1.0, 0.0]),
    )


def _answer(req: SelectionRequest) -> Selection:
    return Selection(0, req.candidates[0].points, "builtin", "test")


def test_inline_answer_applied_after_simulated_latency():
    s = SelectionScheduler(_answer, clock="simulated", extra_latency=1.5, inline=True)
    assert s.submit(_request(10.0))
    assert not s.submit(_request(10.1)), "a second request while one is in flight is refused"
    assert s.poll(10.0) is None
    assert s.poll(11.4) is None
    ans = s.poll(11.5)
    assert ans is not None and ans.selection is not None
    assert ans.selection.latency == pytest.approx(1.5)
    assert ans.selection.stamp == 10.0
    assert s.poll(12.0) is None, "an answer is delivered once"
    assert s.submit(_request(12.0))


def test_threaded_answer_in_simulated_time_waits_for_wall_clock():
    release = threading.Event()

    def slow(req):
        release.wait(2.0)
        return _answer(req)

    s = SelectionScheduler(slow, clock="simulated")
    s.submit(_request(0.0))
    # The simulation runs far ahead of wall time; poll cannot know the answer yet.
    assert s.poll(0.5) is None
    threading.Timer(0.2, release.set).start()
    t0 = time.perf_counter()
    s.wait_for(5.0)  # blocks until the selector is done (0.2 s), not 5 s
    waited = time.perf_counter() - t0
    assert waited < 2.0
    ans = s.poll(5.0)
    assert ans is not None and ans.selection is not None
    assert ans.apply_at == pytest.approx(ans.selection.latency)
    s.close()


def test_errors_come_back_as_answers():
    def broken(req):
        raise SelectorUnavailable("no server")

    s = SelectionScheduler(broken, clock="simulated", inline=True)
    s.submit(_request(1.0))
    ans = s.poll(1.0)
    assert ans is not None and ans.selection is None
    assert isinstance(ans.error, SelectorUnavailable)
    assert not s.busy


def test_cancel_drops_the_request():
    s = SelectionScheduler(_answer, clock="realtime", inline=True)
    s.submit(_request(0.0))
    s.cancel()
    assert s.poll(100.0) is None
    assert not s.busy


def test_bad_clock_is_refused():
    with pytest.raises(ValueError, match="clock"):
        SelectionScheduler(_answer, clock="lunar")
