"""The operator console in real headless chromium against the real server on loopback:
the live view updates, a click sets a goal and the robot heads for it, a refused goal
shows the server's reason, a trial started from the console shows in the history and its
detail page, an override changes the followed path, the e-stop stops the robot, manual
driving obeys the dead-man rule, read-only until signed in, no JavaScript errors."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import pytest

from tests.app.conftest import free_point, occupied_point, wait_for
from tests.web.conftest import PageLog, Server

pytestmark = pytest.mark.browser

Page = Any


def live_page(make_page: Callable[..., Page], *, signed_in: bool = True) -> Page:
    page = make_page("/", signed_in=signed_in)
    page.locator("#live-status.on").wait_for()
    page.locator("#trial-form[data-ready]").wait_for(state="attached")  # start-up done
    page.wait_for_function("() => window.etiquette.latest() && window.etiquette.view.map")
    want = "signed in as" if signed_in else "read-only"
    page.locator("#session-status", has_text=want).wait_for()
    return page


def click_world(page: Page, x: float, y: float) -> None:
    sx, sy = page.evaluate("([x, y]) => window.etiquette.view.toScreen(x, y)", [x, y])
    box = page.locator("#map").bounding_box()
    page.mouse.click(box["x"] + sx, box["y"] + sy)


def message(page: Page, text: str, kind: str = "") -> Any:
    """The message in the page's message area that contains ``text`` (waits for it)."""
    loc = page.locator(f"#messages .msg{'.' + kind if kind else ''}", has_text=text).first
    try:
        loc.wait_for()
    except Exception as exc:  # say what the page did show instead
        shown = page.locator("#messages .msg").all_inner_texts()
        raise AssertionError(f"no {kind or 'any'} message {text!r}; shown: {shown}") from exc
    return loc


def moved(a: dict[str, Any], b: dict[str, Any]) -> float:
    return math.hypot(a["x"] - b["x"], a["y"] - b["y"])


def distance(state: dict[str, Any], goal: tuple[float, float]) -> float:
    r = state["robot"]
    return math.hypot(r["x"] - goal[0], r["y"] - goal[1])


def navigating_to(server: Server, goal: tuple[float, float]) -> None:
    r = server.post("/api/goals", {"x": goal[0], "y": goal[1]})
    assert r.status_code == 200, r.text
    wait_for(lambda: server.state()["status"] in ("navigating", "recovering"), timeout=20)


def far_free_goal(server: Server) -> tuple[float, float]:
    """A free point far from the robot (so that it drives for a while)."""
    sim = server.sim
    x0, x1, y0, y1 = (float(v) for v in sim.bounds)
    r = server.state()["robot"]
    best = None
    for i in range(1, 20):
        for j in range(1, 10):
            p = (x0 + (x1 - x0) * i / 20, y0 + (y1 - y0) * j / 10)
            if sim.is_free(p, 0.6):
                d = math.hypot(p[0] - r["x"], p[1] - r["y"])
                if best is None or d > best[0]:
                    best = (d, p)
    assert best is not None
    return (round(best[1][0], 2), round(best[1][1], 2))


# ---------------------------------------------------------------------- sign-in


def test_read_only_until_signed_in_with_the_operator_token(
    make_page: Callable[..., Page], page_log: PageLog, ready: Server, shots: Any
) -> None:
    page = live_page(make_page, signed_in=False)
    for control in ["#estop", "#resume", "#start-trial", "#release", "#drive-mode"]:
        assert page.locator(control).is_disabled(), control
    assert "read-only" in page.locator("#session-status").inner_text()
    # a click on the map says why nothing happens instead of failing silently
    click_world(page, 1.0, 0.0)
    message(page, "sign in with the operator token", "warn")
    shots(page, "01-read-only")

    page_log.allow("/api/console/session")  # the wrong token's 403
    page.fill("#token-input", "not-the-token")
    page.click("#signin-button")
    assert "invalid operator token" in message(page, "sign-in", "error").inner_text()
    assert page.locator("#estop").is_disabled()
    assert page.evaluate("() => window.etiquette.token()") is None

    page.fill("#token-input", ready.token)
    page.click("#signin-button")
    page.locator("#session-status", has_text="signed in as operator").wait_for()
    assert page.locator("#estop").is_enabled() and page.locator("#start-trial").is_enabled()
    assert page.evaluate("() => sessionStorage.getItem('etiquette.operatorToken')") == ready.token
    shots(page, "02-signed-in")

    page.click("#signout")
    page.locator("#session-status", has_text="read-only").wait_for()
    assert page.locator("#estop").is_disabled()


# ---------------------------------------------------------------------- live view


def test_the_live_view_updates(make_page: Callable[..., Page], ready: Server) -> None:
    page = live_page(make_page)
    tick = page.locator("#readout-tick")
    robot = page.locator("#readout-robot")
    first_tick, first_robot = tick.inner_text(), robot.inner_text()
    canvas = page.evaluate("() => document.getElementById('map').toDataURL()")
    navigating_to(ready, far_free_goal(ready))  # the robot drives: its footprint moves
    seq = page.evaluate("() => window.etiquette.latest().seq")
    page.wait_for_function("(s) => window.etiquette.latest().seq > s + 5", arg=seq)
    wait_for(lambda: tick.inner_text() != first_tick, timeout=10)
    wait_for(lambda: robot.inner_text() != first_robot, timeout=20)
    # the readout is the stream's robot pose, and the drawing changes with it
    text, x, y = page.evaluate(
        "() => { const e = document.getElementById('readout-robot');"
        " return [e.textContent, Number(e.dataset.x), Number(e.dataset.y)]; }"
    )
    assert text.startswith(f"robot x {x:.2f} m, y {y:.2f} m")
    assert moved({"x": x, "y": y}, ready.state()["robot"]) < 1.5  # at most a moment behind
    wait_for(
        lambda: page.evaluate("() => document.getElementById('map').toDataURL()") != canvas,
        timeout=10,
    )
    assert page.locator("#state-badge").inner_text() in ("navigating", "recovering")
    # the camera image arrives through the token-carrying fetch
    page.wait_for_function("() => document.getElementById('camera').naturalWidth > 0")


def test_a_click_on_the_map_sets_a_goal_and_the_robot_heads_for_it(
    make_page: Callable[..., Page], ready: Server, shots: Any
) -> None:
    page = live_page(make_page)
    goal = far_free_goal(ready)
    start = distance(ready.state(), goal)
    click_world(page, *goal)
    text = message(page, "goal set to", "ok").inner_text()
    x, y = (float(v) for v in text.split("(")[1].split(")")[0].split(","))
    assert math.hypot(x - goal[0], y - goal[1]) < 0.1  # the click landed where aimed
    state = wait_for(lambda: (s := ready.state())["goal"] and s)
    assert math.hypot(state["goal"][0] - goal[0], state["goal"][1] - goal[1]) < 0.1
    wait_for(lambda: distance(ready.state(), goal) < start - 0.5, timeout=30)
    page.locator("#readout-goal", has_text="m away").wait_for()
    page.wait_for_function("() => window.etiquette.latest().candidates.length > 0")
    time.sleep(0.3)  # let a frame with the candidates be drawn
    shots(page, "03-goal-set")


def test_a_refused_goal_shows_the_reason(
    make_page: Callable[..., Page], page_log: PageLog, ready: Server, shots: Any
) -> None:
    page_log.allow("/api/goals")
    page = live_page(make_page)
    x, y = occupied_point(ready.sim)
    click_world(page, x, y)
    refused = message(page, "inside an obstacle", "error").inner_text()
    assert "set goal" in refused and "422" in refused
    shots(page, "04-goal-refused")
    # outside the map: the top-left corner of the canvas is beyond the bounds
    box = page.locator("#map").bounding_box()
    page.mouse.click(box["x"] + 3, box["y"] + 3)
    assert "set goal" in message(page, "outside", "error").inner_text()


# ---------------------------------------------------------------------- override, e-stop


def test_an_override_changes_the_followed_path(
    make_page: Callable[..., Page], ready: Server, shots: Any
) -> None:
    page = live_page(make_page)
    goal = far_free_goal(ready)
    navigating_to(ready, goal)
    # the page shows paths planned for this goal (not the previous test's, whose sets the
    # new goal has dropped: a click on one of those would be refused as stale)
    page.wait_for_function(
        "([x, y]) => { const s = window.etiquette.latest();"
        " return s.goal && Math.hypot(s.goal[0] - x, s.goal[1] - y) < 1e-3"
        " && s.candidates.length >= 2 && s.followed !== null && s.selection; }",
        arg=list(goal),
        timeout=30_000,
    )
    followed = page.evaluate("() => window.etiquette.latest().followed")
    target = 1 if followed == 0 else 0
    # The click names the candidate set on screen (its plan stamp): "path 2" is the path 2
    # the operator saw, even when the robot has replanned before the click arrives.
    with page.expect_response("**/api/selections/override") as answered:
        page.locator(f"#overrides button[data-index='{target}']").click()
    body = answered.value.request.post_data_json
    assert body["index"] == target and isinstance(body["plan_stamp"], float)
    assert answered.value.status == 200
    chosen = answered.value.json()
    assert chosen["plan_stamp"] == pytest.approx(body["plan_stamp"], abs=1e-3)
    message(page, f"following path {target + 1}", "ok")
    state = wait_for(
        lambda: (
            (s := ready.state())["selection"]["source"] == "operator"
            and s["followed"] is not None
            and s
        ),
        timeout=10,
    )
    assert state["override"] is True
    assert state["selection"]["index"] == target
    assert state["selection"]["plan_stamp"] == pytest.approx(body["plan_stamp"], abs=1e-3)
    # the chosen path is the reference; the robot follows the current candidate nearest it
    ref, path = state["reference"], chosen["path"]
    assert ref[0] == pytest.approx(path[0], abs=2e-3)
    assert ref[-1] == pytest.approx(path[-1], abs=2e-3)
    page.locator("#overrides button.followed").wait_for()
    page.locator("#rationale", has_text="operator").wait_for()
    # once replanned, the choice's index means an older set: no button is outlined as chosen
    page.wait_for_function(
        "() => { const s = window.etiquette.latest(), sel = s.selection;"
        " return sel && sel.source === 'operator'"
        " && Math.abs(sel.plan_stamp - s.plan_stamp) > 1e-3"
        " && document.querySelectorAll('#overrides button.override').length > 0"
        " && !document.querySelector('#overrides button.chosen'); }",
        timeout=15_000,
    )
    shots(page, "05-override")
    page.click("#release")
    message(page, "given back to the selector", "ok")
    wait_for(lambda: ready.state()["override"] is False, timeout=10)


def test_the_estop_stops_the_robot(
    make_page: Callable[..., Page], page_log: PageLog, ready: Server, shots: Any
) -> None:
    page = live_page(make_page)
    navigating_to(ready, far_free_goal(ready))
    wait_for(lambda: abs(ready.state()["command"]["v"]) > 0.05, timeout=20)
    page.click("#estop")
    message(page, "E-STOP", "ok")
    state = wait_for(lambda: (s := ready.state())["estop"] and s, timeout=5)
    assert state["command"] == {"v": 0.0, "w": 0.0}
    braking_from = state["robot"]

    def still() -> dict[str, Any] | None:
        a = ready.state()
        time.sleep(0.3)  # 1.2 simulated seconds
        b = ready.state()
        assert a["command"] == b["command"] == {"v": 0.0, "w": 0.0}
        return b if moved(a["robot"], b["robot"]) < 1e-3 else None

    # the simulated robot brakes within its acceleration limits, then stands still
    rest = wait_for(still, timeout=15, step=0.0)
    assert moved(braking_from, rest["robot"]) < 1.5
    time.sleep(0.5)
    assert moved(rest["robot"], ready.state()["robot"]) < 1e-3
    page.locator("#estop-state", has_text="E-STOPPED").wait_for()
    shots(page, "06-estop")
    # a goal is refused while e-stopped, and the console says so
    page_log.allow("/api/goals")
    click_world(page, *free_point(ready.sim))
    message(page, "set goal: conflict (409)", "error")
    page.click("#resume")
    message(page, "resumed", "ok")
    wait_for(lambda: ready.state()["estop"] is False, timeout=5)


# ---------------------------------------------------------------------- manual driving


def test_manual_driving_with_the_keyboard_and_the_dead_man_rule(
    make_page: Callable[..., Page], ready: Server, shots: Any
) -> None:
    page = live_page(make_page)
    page.click("#drive-mode")
    page.locator("#drive-status", has_text="manual: ready").wait_for()
    wait_for(lambda: ready.state()["mode"] == "manual", timeout=5)
    page.locator("#drive-status").click()  # focus off the buttons: keys go to the page
    before = ready.state()["robot"]
    page.keyboard.down("w")
    try:
        wait_for(lambda: ready.state()["command"]["v"] > 0.1, timeout=5)
        # held for longer than the dead-man time (0.5 s): the pad keeps sending, so the
        # command stays (a pad that sent once would be stopped by the server by now)
        time.sleep(0.6)
        driving = []
        for _ in range(10):
            driving.append(ready.state()["command"]["v"] > 0.1)
            time.sleep(0.06)
        assert sum(driving) >= len(driving) // 2, driving
        page.locator("#drive-status", has_text="driving").wait_for()
        shots(page, "07-manual")
    finally:
        page.keyboard.up("w")
    wait_for(lambda: ready.state()["command"]["v"] == 0.0, timeout=3)
    moved = ready.state()["robot"]
    assert math.hypot(moved["x"] - before["x"], moved["y"] - before["y"]) > 0.2
    # an on-screen pad button drives while it is pressed and stops on release
    button = page.locator("#pad button[data-dir='left']")
    button.hover()
    page.mouse.down()
    try:
        wait_for(lambda: ready.state()["command"]["w"] > 0.1, timeout=5)
    finally:
        page.mouse.up()
    wait_for(lambda: ready.state()["command"]["w"] == 0.0, timeout=3)
    page.click("#drive-mode")
    message(page, "back in auto mode", "info")
    wait_for(lambda: ready.state()["mode"] == "auto", timeout=5)


# ---------------------------------------------------------------------- trials

METHOD = "console-check"


@pytest.fixture(scope="module")
def console_trial(browser: Any, server: Server) -> dict[str, Any]:
    """A trial started from the console's trial form and stopped from it."""
    from tests.web.conftest import open_page

    for path, body in [("/api/safety/resume", None), ("/api/safety/mode", {"mode": "auto"})]:
        assert server.post(path, body).status_code == 200
    log = PageLog()
    page = open_page(browser, server, signed_in=True, log=log)
    try:
        page.goto(server.base + "/")
        page.locator("#session-status", has_text="signed in").wait_for()
        page.locator("#trial-form[data-ready]").wait_for(state="attached")
        page.select_option("#scenario", "queuing")
        page.select_option("#selector", "shortest")
        page.fill("#method", METHOD)
        page.fill("#seed", "3")
        page.click("#start-trial")
        started = message(page, "started", "ok").inner_text()
        trial_id = int(started.split("#")[1].split(" ")[0].rstrip(":"))
        page.locator("#trial-info", has_text=f"trial #{trial_id}").wait_for()
        page.locator("#metrics [data-metric='nt']").wait_for()
        # a few path choices later the console's stop button ends it
        wait_for(lambda: server.get(f"/api/trials/{trial_id}")["selections"] >= 2, timeout=30)
        page.click("#stop-trial")
        message(page, f"trial #{trial_id} stopped", "ok")
        page.locator("#trial-info", has_text="no trial running").wait_for()
        final = server.get(f"/api/trials/{trial_id}")
        assert final["status"] == "stopped"
        # the panel then shows the stored final metrics
        page.locator("#trial-info", has_text="final metrics").wait_for()
        nt = page.locator("#metrics [data-metric='nt']").inner_text()
        assert nt == f"{final['nt']:.1f} s"
        assert log.errors == []
    finally:
        page.context.close()
    return server.get(f"/api/trials/{trial_id}")


def test_a_trial_started_from_the_console_shows_in_the_history_with_its_metrics(
    make_page: Callable[..., Page], console_trial: dict[str, Any], server: Server, shots: Any
) -> None:
    t = console_trial
    assert (t["scenario"], t["method"], t["selector"], t["seed"]) == (
        "queuing",
        METHOD,
        "shortest",
        3,
    )
    assert t["nt"] is not None
    page = make_page("/history.html")
    row = page.locator(f"#trials tbody tr[data-id='{t['id']}']")
    row.wait_for()
    cells = row.locator("td").all_inner_texts()
    assert cells[2:7] == ["queuing", METHOD, "shortest", "3", t["status"]]
    assert cells[7] == f"{t['nt']:.1f}" and cells[8] == f"{t['psv']:.1f}"
    assert cells[11] == f"{t['max_sir']:.1f}"
    assert cells[12] == ("yes" if t["success"] else "no") and cells[13] == str(t["collisions"])
    # filtered by method: only this trial
    page.select_option("#filter-method", METHOD)
    page.wait_for_function("() => [...document.querySelectorAll('#trials tbody tr')].length === 1")
    assert "method=" + METHOD in page.url
    page.select_option("#filter-method", "")
    page.select_option("#filter-scenario", "photography")
    page.locator("#empty").wait_for()  # no trial in that scenario
    page.select_option("#filter-scenario", "")
    row.wait_for()
    # sorting by NT: the header says so and the order follows the values
    page.click("#trials th[data-key='nt']")
    assert page.locator("#trials th[data-key='nt']").get_attribute("aria-sort") == "descending"
    page.click("#trials th[data-key='nt']")
    assert page.locator("#trials th[data-key='nt']").get_attribute("aria-sort") == "ascending"
    values = [
        float(v)
        for v in page.locator("#trials tbody tr td:nth-child(8)").all_inner_texts()
        if v != "–"
    ]
    assert values == sorted(values)
    shots(page, "08-history")


def test_the_trial_page_shows_trajectory_timeline_metrics_and_exports(
    make_page: Callable[..., Page], console_trial: dict[str, Any], server: Server, shots: Any
) -> None:
    t = console_trial
    page = make_page(f"/trial.html?id={t['id']}")
    page.locator("#title", has_text=f"Trial #{t['id']}").wait_for()
    page.locator("#metrics [data-metric='nt']", has_text=f"{t['nt']:.1f}").wait_for()
    cards = page.locator("#timeline .selection-card")
    selections = server.get(f"/api/trials/{t['id']}/selections")["count"]
    assert selections > 0
    wait_for(lambda: cards.count() == min(selections, 1000), timeout=10)
    # the annotated images load (with the token) for the choices that stored one
    page.wait_for_function(
        "() => [...document.querySelectorAll('.selection-card img')].some(i => i.naturalWidth > 0)"
    )
    samples = server.get(f"/api/trials/{t['id']}/samples?limit=1")["count"]
    assert page.locator("#scrub").get_attribute("max") == str(samples - 1)
    # a click on a choice shows its candidates and moves the time to it
    first = server.get(f"/api/trials/{t['id']}/selections?limit=1")["data"][0]
    ts = [x["t"] for x in server.get(f"/api/trials/{t['id']}/samples")["data"]]
    nearest = min(range(len(ts)), key=lambda i: abs(ts[i] - first["t"]))
    cards.first.click()
    assert "active" in (cards.first.get_attribute("class") or "")
    assert page.locator("#scrub").input_value() == str(nearest)
    shots(page, "09-trial-detail")
    with page.expect_download() as info:
        page.click("#export-csv")
    download = info.value
    assert download.suggested_filename == f"trial-{t['id']}.csv"
    with open(download.path()) as f:
        lines = f.read().splitlines()
    assert len(lines) == samples + 1 and "people" in lines[0]
    with page.expect_download() as info:
        page.click("#export-jsonl")
    assert info.value.suggested_filename == f"trial-{t['id']}.jsonl"


def test_every_page_loads_without_javascript_errors(
    make_page: Callable[..., Page],
    page_log: PageLog,
    console_trial: dict[str, Any],
    server: Server,
) -> None:
    page = make_page("/")
    for path, ready_selector in [
        ("/", "#live-status.on"),
        ("/history.html", "#trials tbody tr"),
        (f"/trial.html?id={console_trial['id']}", "#timeline .selection-card"),
    ]:
        page.goto(server.base + path)
        page.locator(ready_selector).first.wait_for()
        time.sleep(0.5)  # live frames, camera refreshes and polls
        assert page_log.errors == [], path
        assert page.locator("#messages .msg.error").count() == 0, path


def test_an_unknown_trial_page_says_so_in_words(
    make_page: Callable[..., Page], page_log: PageLog
) -> None:
    page_log.allow("/api/trials/999999")
    page = make_page("/trial.html?id=999999")
    text = message(page, "trial 999999 not found", "error").inner_text()
    assert "not found (404)" in text
    page = make_page("/trial.html")
    message(page, "no trial id in the address", "error")
