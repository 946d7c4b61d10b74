"""The Driver protocol: something that drives the simulated robot without the nav stack.

Drivers are baselines and test fixtures (the straight driver is the paper's "ignores
people" baseline). A driver sees the sensor frame and may ask the simulator for its goal;
``DRIVERS`` maps config names to implementations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from navcore.registry import Registry
from navcore.types import SensorFrame, VelocityCommand

if TYPE_CHECKING:
    from navcore.world.simulator import Simulator


class Driver(Protocol):
    name: str

    def reset(self) -> None:
        """Forget any state from a previous episode."""
        ...

    def __call__(self, frame: SensorFrame, sim: Simulator) -> VelocityCommand:
        """The command for the next step."""
        ...


DRIVERS: Registry[Driver] = Registry("driver")
