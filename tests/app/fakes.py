"""A small fake simulator, backend and stack with the navcore contracts (service unit tests).

The robot drives straight at its goal at 0.5 m/s; three straight candidates are offered;
every 10th tick a built-in "selection" arrives with a small annotated image.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from navcore import pipeline_types as st
from navcore.errors import ConfigError
from navcore.metrics.episode import EpisodeHeader, EpisodeSample
from navcore.pipeline_types import TickResult
from navcore.types import Candidate, Pose2D, Selection, SensorFrame, VelocityCommand

DT = 0.1


class FakeSim:
    bounds = (-2.0, 20.0, -5.0, 5.0)

    def __init__(self, scenario: str, seed: int) -> None:
        self.scenario, self.seed = scenario, seed
        self.time = 0.0
        self.pose = Pose2D(0.0, 0.0, 0.0)
        self.velocity = (0.0, 0.0)
        self.goal = np.array([12.0, 0.0])
        self.steps = 0

    def is_free(self, xy: Any, clearance: float) -> bool:
        # a 1 m pillar at (6, 3)
        return math.hypot(xy[0] - 6.0, xy[1] - 3.0) > 0.5 + clearance

    def set_goal(self, xy: Any) -> None:
        self.goal = np.asarray(xy, dtype=float)

    def step(self, cmd: VelocityCommand) -> None:
        x, y, th = self.pose.x, self.pose.y, self.pose.theta
        th += cmd.w * DT
        self.pose = Pose2D(x + cmd.v * math.cos(th) * DT, y + cmd.v * math.sin(th) * DT, th)
        self.velocity = (cmd.v, cmd.w)
        self.time = round(self.time + DT, 9)
        self.steps += 1

    def episode_header(self, *, method: str = "") -> EpisodeHeader:
        return EpisodeHeader(
            scenario=self.scenario,
            goal=(float(self.goal[0]), float(self.goal[1])),
            dt=DT,
            method=method,
            seed=self.seed,
            time_limit=90.0,
        )

    def episode_sample(self) -> EpisodeSample:
        return EpisodeSample(
            t=self.time,
            robot=(self.pose.x, self.pose.y, self.pose.theta),
            velocity=self.velocity,
            people_ids=(7,),
            people=np.array([[5.0, 2.5]]),
            people_velocity=np.array([[0.0, 0.0]]),
        )

    def frame(self) -> SensorFrame:
        image = np.zeros((24, 32, 3), np.uint8) if self.steps % 5 == 0 else None
        return SensorFrame(
            stamp=self.time,
            odom=self.pose,
            odom_velocity=self.velocity,
            points=np.zeros((0, 3), np.float32),
            T_robot_lidar=np.eye(4),
            image=image,
        )


class FakeBackend:
    name = "fake"

    def __init__(self, scenario: str, seed: int) -> None:
        self.sim = FakeSim(scenario, seed)
        self.commands: list[VelocityCommand] = []
        self.stopped = False

    def sense(self) -> SensorFrame:
        return self.sim.frame()

    def command(self, cmd: VelocityCommand) -> None:
        self.commands.append(cmd)
        self.sim.step(cmd)

    def stop(self) -> None:
        self.stopped = True


class FakeStack:
    selector_name = "shortest"

    def __init__(self, selector: str | None) -> None:
        self.selector_name = selector or "shortest"
        self.goal: np.ndarray | None = None
        self.candidates: tuple[Candidate, ...] = ()
        self.selection: Selection | None = None
        self.override_active = False
        self.ticks = 0
        self.closed = False
        self._stamp = 0.0

    def set_goal(self, goal: Any, *, check: bool = True) -> np.ndarray:
        self.goal = np.asarray(goal, dtype=float)
        self.selection = None
        return self.goal

    def override(self, index: int | None = None, path: Any = None, hold: float | None = None):
        if (index is None) == (path is None):
            raise ValueError("give exactly one of a candidate index or a path")
        if index is not None and not 0 <= index < len(self.candidates):
            raise IndexError(f"candidate {index} does not exist")
        pts = self.candidates[index].points if index is not None else np.asarray(path, float)
        self.selection = Selection(
            index=-1 if index is None else index,
            path=pts,
            source="operator",
            selector="operator",
            stamp=self._stamp,
        )
        self.override_active = True
        return self.selection

    def release_override(self) -> None:
        self.override_active = False

    def close(self) -> None:
        self.closed = True

    def tick(self, frame: SensorFrame) -> TickResult:
        self.ticks += 1
        self._stamp = frame.stamp
        robot = frame.odom
        if self.goal is None:
            return TickResult(
                stamp=frame.stamp,
                robot=robot,
                status=st.IDLE,
                goal=None,
                command=VelocityCommand.stop(),
            )
        d = self.goal - robot.xy
        if float(np.hypot(*d)) <= 0.5:
            return TickResult(
                stamp=frame.stamp,
                robot=robot,
                status=st.GOAL_REACHED,
                goal=self.goal.copy(),
                command=VelocityCommand.stop(),
            )
        self.candidates = tuple(
            Candidate(
                index=k,
                points=np.stack(
                    [
                        np.linspace(robot.x, self.goal[0], 20),
                        np.linspace(robot.y + off, self.goal[1], 20),
                    ],
                    axis=1,
                ),
                length=float(np.hypot(*d)),
            )
            for k, off in enumerate((1.0, 0.0, -1.0))
        )
        new = None
        if not self.override_active and self.ticks % 10 == 0:
            new = Selection(
                index=1,
                path=self.candidates[1].points,
                source="builtin",
                selector=self.selector_name,
                rationale="straight ahead",
                stamp=frame.stamp,
                num_candidates=3,
            )
            self.selection = new
        heading = math.atan2(d[1], d[0])
        err = (heading - robot.theta + math.pi) % (2 * math.pi) - math.pi
        return TickResult(
            stamp=frame.stamp,
            robot=robot,
            status=st.NAVIGATING,
            goal=self.goal.copy(),
            command=VelocityCommand(0.5, max(-1.0, min(1.0, 2.0 * err))),
            candidates=self.candidates,
            followed=self.candidates[1],
            reference=self.candidates[1].points,
            selection=self.selection,
            new_selection=new,
            annotated_image=np.full((24, 32, 3), 128, np.uint8) if new is not None else None,
        )


class FakeFactory:
    """NavFactory over the fakes; remembers what it built."""

    def __init__(self) -> None:
        self.backends: list[FakeBackend] = []
        self.stacks: list[FakeStack] = []

    def scenarios(self) -> list[tuple[str, str]]:
        return [("corridor", "an empty corridor"), ("plaza", "an open plaza")]

    def selectors(self) -> list[str]:
        return ["oracle", "shortest", "social", "vlm"]

    def backend(self, scenario: str, seed: int) -> FakeBackend:
        from app.nav.commands import InvalidCommand

        if scenario not in [n for n, _ in self.scenarios()]:
            raise InvalidCommand(f"unknown scenario '{scenario}'")
        self.backends.append(FakeBackend(scenario, seed))
        return self.backends[-1]

    def stack(self, config: Any, selector: str | None) -> FakeStack:
        from app.nav.commands import InvalidCommand

        if selector is not None and selector not in self.selectors():
            raise InvalidCommand(f"unknown selector '{selector}'")
        for key in config or {}:
            if key not in (
                "stack",
                "perception",
                "prediction",
                "costmap",
                "planner",
                "controller",
                "selection",
            ):
                raise InvalidCommand(str(ConfigError("unknown section", field=key)))
        self.stacks.append(FakeStack(selector))
        return self.stacks[-1]
