"""Commands for the nav thread, and the typed refusals it answers with.

Each command carries a ``Future``; the nav thread applies it between ticks and sets the
result, or one of the ``CommandError`` subclasses whose ``status_code`` the API returns.
"""

from __future__ import annotations

from collections.abc import Mapping
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any, Literal


class CommandError(Exception):
    """A command the nav service refused; ``str(exc)`` is the reason."""

    status_code = 400


class InvalidCommand(CommandError):
    """The command cannot be applied as given (a goal in a wall, no such candidate)."""

    status_code = 422


class Conflict(CommandError):
    """The command conflicts with the current state (e-stopped, a trial is running)."""

    status_code = 409


class NotFound(CommandError):
    status_code = 404


class ServiceUnavailable(CommandError):
    """The nav thread is not running or did not answer in time."""

    status_code = 503


Mode = Literal["auto", "manual"]


@dataclass
class Command:
    who: str = field(default="operator", kw_only=True)
    future: Future[Any] = field(default_factory=Future, kw_only=True, repr=False)

    # A command crosses to the nav process pickled: without its future (which holds a
    # lock), and with a fresh one on the far side.
    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "future"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.future = Future()


@dataclass
class SetGoal(Command):
    x: float
    y: float


@dataclass
class Override(Command):
    index: int | None = None
    path: list[list[float]] | None = None
    hold: float | None = None
    """[s] of simulated time; None = until released"""
    plan_stamp: float | None = None
    """the stamp of the candidate set ``index`` refers to (the snapshot's ``plan_stamp``);
    None = the current set"""


@dataclass
class Release(Command):
    pass


@dataclass
class EStop(Command):
    pass


@dataclass
class Resume(Command):
    """Clear the e-stop and the pause."""


@dataclass
class Pause(Command):
    pass


@dataclass
class SetMode(Command):
    mode: Mode


@dataclass
class ManualVelocity(Command):
    v: float
    """[m/s]"""
    w: float
    """[rad/s]"""
    received: float = 0.0
    """time.monotonic() when the handler got it (the dead-man clock)"""


@dataclass
class ManualSession(Command):
    """A manual-driving client connected (True) or left (False)."""

    connected: bool


@dataclass
class LoadScenario(Command):
    scenario: str
    selector: str | None = None
    config: Mapping[str, Any] | None = None
    seed: int | None = None


@dataclass
class StartTrial(Command):
    trial_id: int
    scenario: str
    method: str
    selector: str
    seed: int
    config: Mapping[str, Any] | None = None


@dataclass
class StopTrial(Command):
    trial_id: int


@dataclass
class Shutdown(Command):
    pass
