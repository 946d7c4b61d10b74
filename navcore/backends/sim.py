"""The simulator as a Backend: ``command`` advances the simulation one step.

``sense()`` returns the frame of the latest step; ``command(cmd)`` applies the velocity for
one simulator step (dt) and senses again. Batch runs therefore go as fast as the CPU allows
while the stack sees simulated time; the server paces the loop to real time itself.
"""

from __future__ import annotations

from typing import Any

from navcore.types import SensorFrame, VelocityCommand


class SimBackend:
    name = "sim"

    def __init__(
        self,
        scenario: Any,
        *,
        seed: int | None = None,
        sim_config: Any = None,
    ) -> None:
        from navcore.world import Simulator, load_scenario

        self.scenario = load_scenario(scenario) if isinstance(scenario, str) else scenario
        self.sim = Simulator(self.scenario, sim_config, seed=seed)
        self.frame, self.info = self.sim.reset(seed=seed)
        self.terminated = False
        self.truncated = False
        self.stopped = False

    def reset(self, *, seed: int | None = None) -> SensorFrame:
        self.frame, self.info = self.sim.reset(seed=seed)
        self.terminated = self.truncated = False
        self.stopped = False
        return self.frame

    def sense(self) -> SensorFrame:
        return self.frame

    def command(self, cmd: VelocityCommand) -> None:
        if self.stopped:
            cmd = VelocityCommand.stop()
        self.frame, _reward, self.terminated, self.truncated, self.info = self.sim.step(cmd)

    def stop(self) -> None:
        self.stopped = True

    @property
    def time(self) -> float:
        return float(self.sim.time)
