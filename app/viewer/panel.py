"""The 3D view's side panel: what the selector answered, and the operator's controls.

The read-only part (status, the selector's answer, the camera image with the drawn
candidates, the costmap layer toggle) is shared by every browser (``server.gui``). The
controls (sign-in, path buttons, release, pause, resume, e-stop, the message line) are
built per browser (``client.gui``): each one signs in on its own, as with the console.
They sit right under the status line, so that the e-stop never needs scrolling.
Callbacks only hand commands to the nav service (``submit``) and show its answer.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

from app.core.security import token_matches
from app.nav import commands as c

log = logging.getLogger(__name__)

MAX_PATH_BUTTONS = 6
"""the planner keeps at most 6 candidates"""
WHO = "viser"
"""operator name in the event log for commands from the 3D view"""


class ClientControls:
    """One browser's controls. ``allowed`` says whether it may send commands."""

    def __init__(
        self,
        client: Any,
        submit: Callable[[c.Command], Future[Any]],
        *,
        token: str | None,
        timeout: float,
    ) -> None:
        self.client = client
        self._submit = submit
        self._token = token
        self._timeout = timeout
        self.allowed = token is None
        gui = client.gui
        self.folder = gui.add_folder("Controls", order=6)
        with self.folder:
            if token is not None:
                self.token_input = gui.add_text("Operator token", initial_value="")
                self.sign_in = gui.add_button("Sign in", icon=None)
                self.sign_in.on_click(lambda _e: self._check_token())
            self.path_buttons = [
                gui.add_button(f"Follow path {k + 1}", visible=False, disabled=not self.allowed)
                for k in range(MAX_PATH_BUTTONS)
            ]
            for k, button in enumerate(self.path_buttons):
                button.on_click(lambda _e, k=k: self._follow(k))
            self.release = gui.add_button("Release override", disabled=not self.allowed)
            self.release.on_click(lambda _e: self.send(c.Release(who=WHO), "release"))
            self.pause = gui.add_button("Pause", disabled=not self.allowed)
            self.pause.on_click(lambda _e: self.send(c.Pause(who=WHO), "pause"))
            self.resume = gui.add_button("Resume", disabled=not self.allowed)
            self.resume.on_click(lambda _e: self.send(c.Resume(who=WHO), "resume"))
            self.estop = gui.add_button("E-STOP", color="red", disabled=not self.allowed)
            self.estop.on_click(lambda _e: self.send(c.EStop(who=WHO), "e-stop"))
        self.message = gui.add_markdown(self._default_message(), order=5)
        self._candidates = -1
        self.plan_stamp: float | None = None
        """the plan stamp of the candidates drawn: a path button means that set's path"""
        self.closed = False
        """set when the browser left: its handles take no more updates"""

    def _default_message(self) -> str:
        if self.allowed:
            return "Click the ground to set a goal."
        return "**Read-only**: sign in with the operator token to control the robot."

    @property
    def buttons(self) -> list[Any]:
        return [*self.path_buttons, self.release, self.pause, self.resume, self.estop]

    def _check_token(self) -> None:
        self.allowed = token_matches(self.token_input.value, self._token)
        for button in self.buttons:
            button.disabled = not self.allowed
        self.say("Signed in." if self.allowed else "**Refused**: invalid operator token.")

    def show_candidates(self, count: int, plan_stamp: float | None = None) -> None:
        """Show one path button per candidate of the set planned at ``plan_stamp`` (called
        by the view on every update)."""
        self.plan_stamp = plan_stamp
        if count == self._candidates or self.closed:
            return
        self._candidates = count
        for k, button in enumerate(self.path_buttons):
            button.visible = k < count

    def _follow(self, k: int) -> Any:
        return self.send(c.Override(index=k, plan_stamp=self.plan_stamp, who=WHO), "path")

    def say(self, text: str) -> None:
        if not self.closed:
            self.message.content = text

    def send(self, command: c.Command, what: str) -> Any:
        """Submit a command, wait for the nav thread's answer and show it; None if refused."""
        if not self.allowed:
            self.say(f"**Refused** ({what}): sign in with the operator token first.")
            return None
        future = self._submit(command)
        try:
            result = future.result(self._timeout)
        except c.CommandError as exc:
            self.say(f"**Refused** ({what}): {exc}")
            return None
        except TimeoutError:
            self.say(f"**No answer** ({what}) within {self._timeout:.0f} s.")
            return None
        self.say(_describe(what, result))
        return result


def _describe(what: str, result: Any) -> str:
    if what == "goal" and isinstance(result, dict) and "goal" in result:
        x, y = result["goal"]
        return f"Goal set to ({x:.2f}, {y:.2f})."
    if what == "path" and isinstance(result, dict):
        return f"Following path {result.get('label')} (operator override)."
    return {
        "release": "Override released; the selector chooses again.",
        "pause": "Paused.",
        "resume": "Resumed.",
        "e-stop": "**E-STOP**: the robot is stopped; Resume to go on.",
    }.get(what, "Done.")


def selection_markdown(data: dict[str, Any]) -> str:
    """The selector's answer of a snapshot as Markdown."""
    sel = data.get("selection")
    if not sel:
        return "**Selection**: none yet (set a goal)."
    lines = [
        f"**Chosen path: {sel['label']}** · followed: "
        f"{(data['followed'] + 1) if data.get('followed') is not None else '-'}"
        f"{' · operator override' if data.get('override') else ''}",
        f"source: {sel['source']} · selector: {sel['selector']} · latency: "
        f"{sel['latency'] if sel['latency'] is not None else '-'} s",
    ]
    if sel.get("fallback_reason"):
        lines.append(f"fallback: {sel['fallback_reason']}")
    if sel.get("rationale"):
        lines.append(f"**Reason**: {sel['rationale']}")
    for k, text in enumerate(sel.get("descriptions") or []):
        lines.append(f"{k + 1}. {text}")
    return "\n\n".join(lines)


def status_markdown(data: dict[str, Any]) -> str:
    """Scenario, status, time, flags and running trial metrics of a snapshot."""
    flags = [name for name in ("estop", "paused", "override") if data.get(name)]
    robot = data.get("robot") or {}
    parts = [
        f"**{data.get('scenario')}** · {data.get('status')} · t = {data.get('stamp')} s",
        f"mode: {data.get('mode')} · selector: {data.get('selector')}"
        + (f" · **{', '.join(flags).upper()}**" if flags else ""),
        f"robot ({robot.get('x')}, {robot.get('y')})"
        + (f" · goal {data['goal']}" if data.get("goal") else " · no goal"),
    ]
    trial = data.get("trial")
    if trial:
        m = trial.get("metrics") or {}
        shown = ", ".join(f"{k} {m[k]}" for k in ("nt", "psv", "tfp", "sit", "max_sir") if k in m)
        parts.append(f"trial {trial['id']} ({trial['method']}) t = {trial['t']} s · {shown}")
    if data.get("error"):
        parts.append(f"planner: {data['error']}")
    return "\n\n".join(parts)
