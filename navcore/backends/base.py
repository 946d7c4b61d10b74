"""The Backend protocol: where sensor frames come from and velocity commands go.

A backend is the robot (simulated, replayed or real). The navigation stack never talks to
hardware or the simulator directly; it only calls these three methods.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from navcore.types import SensorFrame, VelocityCommand


@runtime_checkable
class Backend(Protocol):
    name: str

    def sense(self) -> SensorFrame:
        """The latest sensor frame (blocks until one is available)."""
        ...

    def command(self, cmd: VelocityCommand) -> None:
        """Apply a velocity command until the next call."""
        ...

    def stop(self) -> None:
        """Stop the robot and release resources; safe to call twice."""
        ...
