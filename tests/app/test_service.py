"""The nav service thread: commands between ticks, e-stop, dead-man, pause, trials."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from typing import Any

import pytest

from app.nav import commands as c
from app.nav.service import NavService, ServiceOptions
from app.storage.records import (
    EventRecord,
    SampleRecord,
    SelectionRecord,
    TrialUpdate,
    round_points,
)
from navcore.types import VelocityCommand
from tests.app.conftest import free_point, wait_for


class ListSink:
    def __init__(self) -> None:
        self.records: list[Any] = []

    def put(self, record: Any) -> None:
        self.records.append(record)

    def of(self, kind: type) -> list[Any]:
        return [r for r in list(self.records) if isinstance(r, kind)]


@pytest.fixture
def factory(nav_factory: Any) -> Any:
    return nav_factory


SCENARIO = "walking-talk"


@pytest.fixture
def records() -> ListSink:
    return ListSink()


@pytest.fixture
def service(factory: Any, records: ListSink) -> Iterator[NavService]:
    svc = NavService(factory, ServiceOptions(scenario=SCENARIO, speed=5.0), records=records)
    svc.start()
    yield svc
    svc.stop()


def run(svc: NavService, cmd: c.Command) -> Any:
    return svc.submit(cmd).result(timeout=20)


def commands(svc: NavService) -> list[VelocityCommand]:
    return list(svc.backend.commands)


def goal_ahead(svc: NavService) -> tuple[float, float]:
    return free_point(svc)


def test_estop_commands_zero_at_once_and_refuses_goals(service: NavService) -> None:
    run(service, c.SetGoal(*goal_ahead(service)))
    wait_for(lambda: any(cmd.v > 0 for cmd in commands(service)))
    ticks_before = service.stats().ticks
    # one tick per command since the start (no pause here): the e-stop's answer says how
    # many ran before it was applied, so a tick in progress when it was sent is not counted
    n = run(service, c.EStop())["tick"]
    assert n >= ticks_before
    # the very next command after the e-stop is zero, and so is every later one
    wait_for(lambda: len(commands(service)) > n + 5)
    assert any(cmd.v > 0 for cmd in commands(service)[:n])
    assert all(cmd == VelocityCommand.stop() for cmd in commands(service)[n:])
    assert service.stats().ticks > ticks_before  # the stack keeps perceiving while stopped
    wait_for(lambda: service.latest.data["status"] == "estop")
    with pytest.raises(c.Conflict, match="e-stopped"):
        run(service, c.SetGoal(*goal_ahead(service)))
    run(service, c.Resume())
    run(service, c.SetGoal(*goal_ahead(service)))
    wait_for(lambda: commands(service)[-1].v > 0)


def test_manual_driving_stops_when_the_dead_man_timer_runs_out(service: NavService) -> None:
    with pytest.raises(c.Conflict, match="manual mode"):
        run(service, c.ManualVelocity(0.3, 0.0, received=time.monotonic()))
    run(service, c.SetMode("manual"))
    with pytest.raises(c.InvalidCommand, match="m/s"):
        run(service, c.ManualVelocity(5.0, 0.0, received=time.monotonic()))
    sent = time.monotonic()
    run(service, c.ManualVelocity(0.3, 0.2, received=sent))
    wait_for(lambda: commands(service)[-1] == VelocityCommand(0.3, 0.2))
    wait_for(lambda: service.latest.data["status"] == "manual")
    # no further message: zero once 0.5 s have passed since the last one
    wait_for(lambda: commands(service)[-1] == VelocityCommand.stop(), timeout=3.0)
    assert time.monotonic() - sent >= 0.5


def test_a_leaving_driver_stops_the_robot_at_once(service: NavService) -> None:
    run(service, c.SetMode("manual"))
    run(service, c.ManualSession(connected=True))
    run(service, c.ManualVelocity(0.4, 0.0, received=time.monotonic()))
    wait_for(lambda: commands(service)[-1].v == 0.4)
    left = time.monotonic()
    run(service, c.ManualSession(connected=False))
    wait_for(lambda: commands(service)[-1] == VelocityCommand.stop())
    assert time.monotonic() - left < 0.5


def test_pause_freezes_the_simulation(service: NavService) -> None:
    run(service, c.Pause())
    t0 = service.backend.sim.time
    time.sleep(0.2)
    assert service.backend.sim.time == t0
    wait_for(lambda: service.latest.data["status"] == "paused")
    run(service, c.Resume())
    wait_for(lambda: service.backend.sim.time > t0)


def test_trial_records_every_sample_and_its_end(service: NavService, records: ListSink) -> None:
    run(
        service,
        c.StartTrial(trial_id=7, scenario=SCENARIO, method="social", selector="social", seed=3),
    )
    assert service.trial_id == 7
    with pytest.raises(c.Conflict, match="running"):
        run(service, c.LoadScenario(scenario="queuing"))
    with pytest.raises(c.Conflict, match="running"):
        run(
            service,
            c.StartTrial(trial_id=8, scenario=SCENARIO, method="x", selector="social", seed=0),
        )
    wait_for(lambda: len(records.of(SampleRecord)) > 20)
    with pytest.raises(c.Conflict, match="not the running trial"):
        run(service, c.StopTrial(trial_id=99))
    values = run(service, c.StopTrial(trial_id=7, who="alice"))
    assert values["status"] == "stopped" and values["outcome"] == "stopped by alice"
    samples = records.of(SampleRecord)
    assert [s.seq for s in samples] == list(range(len(samples)))
    assert {s.trial_id for s in samples} == {7}
    updates = records.of(TrialUpdate)
    assert "header" in updates[0].values
    assert updates[-1].values["status"] == "stopped"
    for key in ("nt", "psv", "tfp", "sit", "max_sir", "success", "collisions"):
        assert key in updates[-1].values
    assert any(isinstance(r, SelectionRecord) and r.trial_id == 7 for r in records.records)
    assert service.trial is None


def test_a_trial_completes_at_the_goal(factory: Any, records: ListSink) -> None:
    svc = NavService(factory, ServiceOptions(scenario=SCENARIO, speed=1000.0), records=records)
    svc.start()
    try:
        run(
            svc,
            c.StartTrial(trial_id=1, scenario=SCENARIO, method="m", selector="social", seed=0),
        )
        wait_for(lambda: svc.trial is None, timeout=90)
    finally:
        svc.stop()
    end = records.of(TrialUpdate)[-1].values
    assert end["status"] == "completed"
    assert end["outcome"] == "goal reached"
    assert end["success"] is True


def test_stopping_the_server_aborts_the_running_trial(factory: Any, records: ListSink) -> None:
    svc = NavService(factory, ServiceOptions(scenario=SCENARIO, speed=5.0), records=records)
    svc.start()
    run(svc, c.StartTrial(trial_id=3, scenario=SCENARIO, method="m", selector="social", seed=0))
    backend = svc.backend
    svc.stop()
    assert records.of(TrialUpdate)[-1].values["status"] == "aborted"
    assert backend.stopped and backend.commands[-1] == VelocityCommand.stop()
    with pytest.raises(c.ServiceUnavailable):
        svc.submit(c.EStop()).result(timeout=1)


def test_bad_commands_are_refused_with_reasons(service: NavService) -> None:
    with pytest.raises(c.InvalidCommand, match="unknown scenario"):
        run(service, c.LoadScenario(scenario="nowhere"))
    with pytest.raises(c.InvalidCommand, match="bogus"):
        run(service, c.LoadScenario(scenario="queuing", config={"bogus": {}}))
    with pytest.raises(c.InvalidCommand, match="unknown selector"):
        run(service, c.LoadScenario(scenario="queuing", selector="coin-toss"))
    assert service.scenario == SCENARIO  # a failed load keeps the current one
    with pytest.raises(c.InvalidCommand, match="exactly one"):
        run(service, c.Override())
    with pytest.raises(c.Conflict, match="no candidates"):
        run(service, c.Override(index=0))
    run(service, c.SetGoal(*goal_ahead(service)))
    wait_for(lambda: service.stack.candidates)
    with pytest.raises(c.InvalidCommand, match="does not exist"):
        run(service, c.Override(index=99))
    last = len(service.stack.candidates) - 1
    out = run(service, c.Override(index=last, hold=5.0))
    assert out["label"] == last + 1 and out["source"] == "operator"
    with pytest.raises(c.InvalidCommand, match="two finite points"):
        run(service, c.Override(path=[[0.0, 0.0]]))


def test_an_override_on_an_older_set_is_stored_with_that_set(
    service: NavService, records: ListSink
) -> None:
    run(service, c.SetGoal(*goal_ahead(service)))
    seen = wait_for(lambda: service.stack.plan_stamp)
    kept = service.stack.candidates
    wait_for(lambda: service.stack.plan_stamp != seen)  # replanned since
    out = run(service, c.Override(index=0, plan_stamp=seen, who="ana"))
    assert out["plan_stamp"] == seen and out["label"] == 1
    stored = wait_for(lambda: [r for r in records.of(SelectionRecord) if r.source == "operator"])
    assert stored[-1].chosen == 0 and stored[-1].stamp != seen
    assert stored[-1].candidates == [round_points(cand.points) for cand in kept]
    event = [e for e in records.of(EventRecord) if e.kind == "override"][-1]
    assert event.payload["plan_stamp"] == seen and event.who == "ana"


def test_operator_events_are_recorded(service: NavService, records: ListSink) -> None:
    run(service, c.SetGoal(*goal_ahead(service), who="bob"))
    run(service, c.EStop(who="bob"))
    run(service, c.Resume(who="bob"))
    run(service, c.SetMode("manual", who="bob"))
    kinds = [(e.kind, e.who) for e in records.of(EventRecord)]
    assert kinds == [("goal", "bob"), ("estop", "bob"), ("resume", "bob"), ("mode", "bob")]


def test_snapshots_are_strict_json_and_a_failing_sink_is_isolated(service: NavService) -> None:
    got: list[Any] = []

    class Broken:
        def publish(self, snapshot: Any) -> None:
            raise RuntimeError("boom")

    class Keep:
        def publish(self, snapshot: Any) -> None:
            got.append(snapshot)

    service.add_sink(Broken())
    service.add_sink(Keep())
    run(service, c.SetGoal(*goal_ahead(service)))
    wait_for(lambda: len(got) > 5)
    snap = got[-1]
    assert json.loads(snap.text) == snap.data
    for key in ("robot", "people", "candidates", "selection", "predictions", "status", "mode"):
        assert key in snap.data
    assert [s.seq for s in got] == list(range(got[0].seq, got[0].seq + len(got)))


def test_slow_ticks_are_counted_late(factory: Any) -> None:
    svc = NavService(factory, ServiceOptions(scenario=SCENARIO, speed=5.0))  # 20 ms period
    svc.start()
    try:
        stack = svc.stack
        original = stack.tick

        def slow_tick(frame: Any) -> Any:
            time.sleep(0.06)  # three periods
            return original(frame)

        stack.tick = slow_tick
        svc.reset_stats()
        wait_for(lambda: svc.stats().ticks > 10)
        stats = svc.stats()
    finally:
        svc.stop()
    assert stats.skipped > 0
    assert stats.late_ratio > 0.5
