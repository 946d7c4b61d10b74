"""NavStack: one receding-horizon navigation tick, from a sensor frame to a velocity.

``tick(frame)`` runs, in order: perceive people -> predict their motion -> build the
prediction-fused costmap -> plan candidate paths (at ``plan_rate``) -> apply a selection
answer that has come in, or ask for one (asynchronously, at most one in flight) -> follow
the candidate closest to the reference path with the ORCA controller. Every stage's
output goes into the returned ``TickResult``.

People's predictions and the full costmap (inflation, prediction layer) are made on the
ticks that plan, and at the planning rate while the stack does not plan (for display);
``TickResult.costmap_changed`` says when. The planner is their only reader: the controller
reads the obstacle layer, which is made from every tick's point cloud. The predictor's
``skip`` keeps its random sample sequence that of predicting every tick, so the robot moves
exactly as with ``predict_every_tick``.

The reference path is the latest choice (by the selector, the fallback, or an operator);
after each replan the stack follows the current candidate closest to it, so a choice made
on an older candidate set keeps its meaning (the paper's retrieval step). The last
``PLAN_HISTORY`` candidate sets are kept by their planning stamp, so that an operator's
choice of "path 2" means path 2 of the set the operator saw, not of a set planned since.
"""

from __future__ import annotations

import logging
import math
import time
from collections import deque
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from navcore import pipeline_types as st
from navcore.config import SelectionOptions, StackOptions, load_config
from navcore.errors import (
    ConfigError,
    GoalOccupied,
    GoalOutOfBounds,
    PlanningError,
    StaleCandidates,
)
from navcore.pipeline_types import TickResult
from navcore.registry import make_options
from navcore.scheduling import SelectionScheduler, describe_error
from navcore.types import (
    Candidate,
    Costmap,
    FloatArray,
    HumanState,
    Pose2D,
    Predictions,
    SelectionRequest,
    SensorFrame,
    VelocityCommand,
)
from navcore.types import Selection as SelectionT

log = logging.getLogger(__name__)

OBSTACLE_RADIUS = 3.0
"""the controller sees the obstacles within this distance of the robot (square) [m], unless
it says how far it looks (``obstacle_range``; the ORCA controller: 1.52 m by default)"""

PLAN_HISTORY = 16
"""candidate sets kept for choices made on an older set (8 s at the default 2 Hz)"""

STAMP_TOLERANCE = 1e-3
"""[s] a plan stamp matches a kept set within this (clients see stamps rounded to 1 ms)"""


def _stage_registries() -> dict[str, Any]:
    from navcore.control import CONTROLLERS
    from navcore.costmap import COSTMAPS
    from navcore.perception import PERCEPTION
    from navcore.planning import PLANNERS
    from navcore.prediction import PREDICTORS

    return {
        "perception": PERCEPTION,
        "prediction": PREDICTORS,
        "costmap": COSTMAPS,
        "planner": PLANNERS,
        "controller": CONTROLLERS,
    }


class NavStack:
    """The navigation loop; not thread-safe (one thread ticks it)."""

    def __init__(
        self,
        config: Mapping[str, Any],
        *,
        predict_every_tick: bool = False,
        annotate: bool = True,
    ) -> None:
        """``predict_every_tick``: predict people and rebuild the whole costmap on every
        tick instead of at the planning rate (module docstring); the robot's motion is the
        same either way, only the published predictions and costmap are fresher.

        ``annotate``: draw the candidates on each request's image (what the console shows
        and a trial's ``--out`` saves). False leaves built-in selectors' requests with the
        raw image only (``image`` None, no ``uv``), which they never read, saving the
        drawing in batch runs; the vlm selector's requests are always drawn."""
        self.predict_every_tick = predict_every_tick
        self.config = dict(config)
        self.options: StackOptions = make_options(
            StackOptions, self.config.get("stack", {}), where="stack"
        )
        sel_cfg = dict(self.config.get("selection", {}))
        self.selection_options: SelectionOptions = make_options(
            SelectionOptions, sel_cfg, where="selection"
        )
        regs = _stage_registries()
        perception_cfg = self.config["perception"]
        if self.options.ground_truth_people:
            perception_cfg = {"plugin": "ground_truth"}
        self.perception = regs["perception"].build(perception_cfg)
        self.predictor = regs["prediction"].build(self.config["prediction"])
        self.costmap_builder = regs["costmap"].build(self.config["costmap"])
        self.planner = regs["planner"].build(self.config["planner"])
        self.controller = regs["controller"].build(self.config["controller"])
        # The obstacle window: what the controller can be affected by, and a cell more
        # (an outline's edge lies up to a cell beyond the points in it).
        reach = getattr(self.controller, "obstacle_range", None)
        self.obstacle_radius = (
            OBSTACLE_RADIUS
            if reach is None
            else float(reach)
            + float(getattr(getattr(self.costmap_builder, "options", None), "resolution", 0.1))
        )
        self.selector, self.selector_name = self._build_selector()
        builtin = self.selector_name != "vlm"
        self.annotate = annotate or not builtin
        self.scheduler = SelectionScheduler(
            self.selector.select,
            clock=self.selection_options.clock,
            extra_latency=self.selection_options.simulated_latency if builtin else 0.0,
            inline=builtin and self.selection_options.clock == "simulated",
        )
        self.goal: FloatArray | None = None
        self.reset()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_config(
        cls,
        config: str | Path | Mapping[str, Any] | None = None,
        *,
        selector: str | Mapping[str, Any] | None = None,
        predict_every_tick: bool = False,
        annotate: bool = True,
        **sections: Any,
    ) -> NavStack:
        """Build from a config file or mapping merged over the defaults.

        ``selector`` replaces the selection section's selector (a name or a mapping);
        other keyword arguments replace or merge whole sections (``costmap={...}``);
        ``predict_every_tick`` and ``annotate`` as in the constructor.
        """
        cfg = load_config(config)
        if sections:
            from navcore.config import merge_config

            cfg = merge_config(cfg, sections, source="<overrides>")
        if selector is not None:
            sel = {"plugin": selector} if isinstance(selector, str) else dict(selector)
            cfg["selection"] = {**cfg.get("selection", {}), "selector": sel}
        return cls(cfg, predict_every_tick=predict_every_tick, annotate=annotate)

    def _build_selector(self) -> tuple[Any, str]:
        from navcore.selection import SELECTORS, FallbackSelector

        spec = self.selection_options.selector
        spec = {"plugin": spec} if isinstance(spec, str) else dict(spec)
        name = str(spec.get("plugin"))
        primary = SELECTORS.build(spec)
        chain = [f for f in self.selection_options.fallback if f != name]
        for fb in chain:
            if fb not in SELECTORS.names():
                raise ConfigError(f"unknown fallback selector '{fb}'", field="selection.fallback")
        if not chain:
            return primary, name
        fallbacks = [SELECTORS.build({"plugin": fb}) for fb in chain]
        return FallbackSelector(primary, fallbacks), name

    # ------------------------------------------------------------------ control surface
    def reset(self) -> None:
        """Forget everything about the current run (tracks, paths, selections)."""
        if hasattr(self.perception, "reset"):
            self.perception.reset()
        if hasattr(self.controller, "reset"):
            self.controller.reset()
        self.scheduler.cancel()
        self.candidates: tuple[Candidate, ...] = ()
        self.plan_stamp: float | None = None
        """planning stamp of ``candidates`` [s]; None without candidates"""
        self._plans: deque[tuple[float, tuple[Candidate, ...]]] = deque(maxlen=PLAN_HISTORY)
        self._goal_stamp = -math.inf
        """when the goal was last set or cleared (and the kept sets dropped) [s]"""
        self.reference: FloatArray | None = None
        self.selection: SelectionT | None = None
        self.recent: list[SelectionT] = []
        self.followed: Candidate | None = None
        self.costmap: Costmap | None = None
        self.predictions: Predictions | None = None
        self._last_plan_stamp = -math.inf
        self._last_costmap_stamp = -math.inf
        self._last_answer_stamp = -math.inf
        self._last_image: tuple[float, SensorFrame] | None = None
        self._annotated: Any = None
        self._override_until: float | None = None
        self._override_active = False
        self._replan_now = True
        self._stamp = 0.0
        self.reached = False

    def set_goal(self, goal: FloatArray, *, check: bool = True) -> FloatArray:
        """Set a new goal in the map frame.

        With ``check``, a goal outside the current costmap or in a lethal cell is refused
        with GoalOutOfBounds / GoalOccupied (the reason is in the message).
        """
        g = np.asarray(goal, dtype=np.float64).reshape(2)
        if not np.all(np.isfinite(g)):
            raise GoalOutOfBounds(f"goal {g.tolist()} is not a finite point")
        if check and self.costmap is not None:
            x0, x1, y0, y1 = self.costmap.extent
            if not (x0 <= g[0] < x1 and y0 <= g[1] < y1):
                raise GoalOutOfBounds(
                    f"goal ({g[0]:.2f}, {g[1]:.2f}) is outside the map "
                    f"[{x0:.1f}, {x1:.1f}] x [{y0:.1f}, {y1:.1f}]"
                )
            obstacles = self.costmap.layers.get("obstacles")
            rc = self.costmap.world_to_cell(g)
            if obstacles is not None and obstacles[rc[0], rc[1]] > 0:
                raise GoalOccupied(f"goal ({g[0]:.2f}, {g[1]:.2f}) is inside an obstacle")
        self.goal = g
        self.reached = False
        self.reference = None
        self.selection = None
        self.followed = None
        self._forget_plans()
        self.scheduler.cancel()
        self._replan_now = True
        return g

    def clear_goal(self) -> None:
        self.goal = None
        self._forget_plans()
        self.followed = None
        self.reference = None

    def _forget_plans(self) -> None:
        self.candidates = ()
        self.plan_stamp = None
        self._plans.clear()
        self._goal_stamp = self._stamp

    def candidates_at(self, plan_stamp: float) -> tuple[Candidate, ...]:
        """The candidate set planned at ``plan_stamp`` [s] (one of the last PLAN_HISTORY).

        Raises StaleCandidates when no kept set has that stamp."""
        return self._kept_plan(plan_stamp)[1]

    def _kept_plan(self, plan_stamp: float) -> tuple[float, tuple[Candidate, ...]]:
        for kept in reversed(self._plans):
            if abs(kept[0] - plan_stamp) <= STAMP_TOLERANCE:
                return kept
        if plan_stamp <= self._goal_stamp:
            raise StaleCandidates(
                f"the candidates planned at t={plan_stamp:.3f} s were for an earlier goal "
                f"(the goal changed at t={self._goal_stamp:.3f} s); choose from the current "
                "candidates"
            )
        if not self._plans:
            raise StaleCandidates(
                f"no candidate set planned at t={plan_stamp:.3f} s: there are no candidates"
            )
        raise StaleCandidates(
            f"no candidate set planned at t={plan_stamp:.3f} s is kept (the last "
            f"{len(self._plans)} plans are from t={self._plans[0][0]:.3f} to "
            f"{self._plans[-1][0]:.3f} s); choose from the current candidates"
        )

    def override(
        self,
        index: int | None = None,
        path: FloatArray | None = None,
        hold: float | None = None,
        *,
        plan_stamp: float | None = None,
    ) -> SelectionT:
        """An operator's choice: a candidate index or a path; held for ``hold`` seconds
        (None: until released). It replaces the reference like any selection.

        ``plan_stamp`` names the candidate set the index refers to (``TickResult.plan_stamp``
        of what the operator saw); the current set when None. A choice on an older set is
        followed like a selector's answer on one: through the current candidate nearest it.
        Raises StaleCandidates when that set is no longer kept, IndexError for an index
        the set does not have."""
        if (index is None) == (path is None):
            raise ValueError("give exactly one of a candidate index or a path")
        if plan_stamp is not None and index is None:
            raise ValueError("a plan stamp goes with a candidate index, not a path")
        num = len(self.candidates)
        if index is not None:
            if plan_stamp is None:
                plan_stamp, cands = self.plan_stamp, self.candidates
            else:
                plan_stamp, cands = self._kept_plan(plan_stamp)
            num = len(cands)
            if not 0 <= index < num:
                raise IndexError(f"candidate {index} does not exist (there are {num})")
            pts = cands[index].points
        else:
            pts = np.asarray(path, dtype=np.float64).reshape(-1, 2)
            if len(pts) < 2 or not np.all(np.isfinite(pts)):
                raise ValueError("an override path needs at least two finite points")
            index = -1
        sel = SelectionT(
            index=index,
            path=pts,
            source="operator",
            selector="operator",
            rationale="operator override",
            stamp=self._stamp,
            num_candidates=num,
            plan_stamp=plan_stamp,
        )
        self.scheduler.cancel()
        self._apply_selection(sel)
        self._override_active = True
        self._override_until = None if hold is None else self._stamp + float(hold)
        return sel

    def release_override(self) -> None:
        self._override_active = False
        self._override_until = None
        self._last_answer_stamp = -math.inf  # ask the selector again at once

    @property
    def override_active(self) -> bool:
        return self._override_active

    def close(self) -> None:
        self.scheduler.close()
        if hasattr(self.selector, "close"):
            self.selector.close()

    # ------------------------------------------------------------------ the tick
    def tick(self, frame: SensorFrame) -> TickResult:
        t_all = time.perf_counter()
        timings: dict[str, float] = {}
        stamp = frame.stamp
        self._stamp = stamp
        robot = frame.odom
        if frame.image is not None:
            self._last_image = (frame.image_stamp or stamp, frame)

        def lap(name: str, t0: float) -> float:
            t1 = time.perf_counter()
            timings[name] = (t1 - t0) * 1e3
            return t1

        t = time.perf_counter()
        people = tuple(self.perception.update(frame))
        t = lap("perception", t)

        from navcore.prediction import AgentState

        # The planner is the only reader of the predictions and of the full costmap
        # (inflation, prediction layer); the controller reads the obstacle layer alone.
        # So both are made on the ticks that plan, and at the planning rate otherwise
        # (for display); between them, only the obstacle grid is made.
        plan_due = self._plan_due(stamp, robot)
        full = (
            self.predict_every_tick
            or plan_due
            or self.costmap is None
            or stamp - self._last_costmap_stamp >= 1.0 / self.options.plan_rate - 1e-9
        )
        v, _w = frame.odom_velocity
        agent = AgentState(
            position=robot.xy,
            velocity=np.array([v * math.cos(robot.theta), v * math.sin(robot.theta)]),
        )
        skip = getattr(self.predictor, "skip", None)
        if full or skip is None or self.predictions is None:
            self.predictions = self.predictor.predict(people, robot=agent, stamp=stamp)
        else:
            skip(people)  # the sample sequence stays that of predicting every tick
        predictions: Predictions = self.predictions
        t = lap("prediction", t)

        T_map_lidar = robot.matrix4() @ frame.T_robot_lidar
        obstacle_map = getattr(self.costmap_builder, "obstacle_map", None)
        if full or obstacle_map is None:
            self.costmap = self.costmap_builder.build(
                frame.points, T_map_lidar, robot=robot, predictions=predictions, stamp=stamp
            )
            self._last_costmap_stamp = stamp
            obstacles_now: Costmap = self.costmap
            rebuilt = True
        else:
            # Only the controller reads it, and only near the robot.
            obstacles_now = obstacle_map(
                frame.points, T_map_lidar, robot=robot, stamp=stamp, near=self.obstacle_radius
            )
            rebuilt = False
        costmap = self.costmap
        assert costmap is not None
        t = lap("costmap", t)

        if (
            self._override_active
            and self._override_until is not None
            and stamp >= self._override_until
        ):
            self.release_override()

        status = st.NAVIGATING
        error: str | None = None
        replanned = False
        request: SelectionRequest | None = None
        new_selection: SelectionT | None = None
        if self.goal is None:
            status = st.IDLE
        elif self.reached or robot.distance_to(self.goal) <= self.options.goal_tolerance:
            self.reached = True
            status = st.GOAL_REACHED
        else:
            if plan_due:
                try:
                    self.candidates = tuple(self.planner.plan(costmap, robot, self.goal))
                    self.plan_stamp = stamp
                    self._plans.append((stamp, self.candidates))
                    replanned = True
                except PlanningError as exc:
                    error = f"{type(exc).__name__}: {exc}"
                    log.debug("planning failed at %.2f: %s", stamp, error)
                self._last_plan_stamp = stamp
                self._replan_now = False
            t = lap("planning", t)

            self.scheduler.wait_for(stamp)
            answer = self.scheduler.poll(stamp)
            if answer is not None:
                new_selection = self._take_answer(answer)
            if self.candidates:
                request = self._maybe_request(frame, people, robot, stamp)
                if self.reference is None:
                    # Nothing chosen yet: follow the shortest while the selector thinks.
                    shortest = min(self.candidates, key=lambda c: c.length)
                    self.reference = shortest.points
                if replanned or new_selection is not None or self.followed is None:
                    from navcore.planning import retrieve

                    self.followed = retrieve(self.candidates, self.reference, position=robot.xy)
            t = lap("selection", t)
            if self.followed is None:
                status = st.NO_PATH

        command = VelocityCommand.stop()
        subgoal = None
        recovery = None
        if status in (st.NAVIGATING,) and self.followed is not None:
            from navcore.control import RobotState, obstacle_segments_from_costmap

            state = RobotState.from_odometry(robot, frame.odom_velocity)
            obstacles = obstacle_segments_from_costmap(
                obstacles_now,
                robot.xy,
                self.obstacle_radius,
                exclude=[p.position for p in people],
            )
            out = self.controller.compute(
                state, self.followed.points, people, obstacles, stamp=stamp
            )
            command = out.command
            subgoal = out.subgoal
            recovery = out.recovery
            if recovery:
                status = st.RECOVERING
            t = lap("control", t)
        if error and status == st.NAVIGATING and self.followed is not None:
            pass  # keep following the last good path while planning fails
        elif error and self.followed is None:
            status = st.NO_PATH
        timings["total"] = (time.perf_counter() - t_all) * 1e3

        return TickResult(
            stamp=stamp,
            robot=robot,
            status=status,
            goal=None if self.goal is None else self.goal.copy(),
            command=command,
            people=people,
            predictions=predictions,
            costmap=costmap,
            costmap_changed=rebuilt,
            candidates=self.candidates,
            plan_stamp=self.plan_stamp,
            replanned=replanned,
            reference=self.reference,
            followed=self.followed,
            selection=self.selection,
            new_selection=new_selection,
            request=request,
            annotated_image=self._annotated,
            subgoal=subgoal,
            recovery=recovery,
            error=error,
            timings=timings,
        )

    def _plan_due(self, stamp: float, robot: Pose2D) -> bool:
        """Whether this tick will plan (the test of the planning step in ``tick``)."""
        if self.goal is None:
            return False
        if self.reached or robot.distance_to(self.goal) <= self.options.goal_tolerance:
            return False
        due = stamp - self._last_plan_stamp >= 1.0 / self.options.plan_rate - 1e-9
        return due or self._replan_now or not self.candidates

    # ------------------------------------------------------------------ selection
    def _apply_selection(self, sel: SelectionT) -> None:
        self.selection = sel
        self.reference = np.asarray(sel.path, dtype=np.float64)
        self.recent = [*self.recent[-4:], sel]
        self.followed = None

    def _take_answer(self, answer: Any) -> SelectionT | None:
        self._last_answer_stamp = answer.apply_at
        if self._override_active:
            return None  # an operator holds the choice; the selector's answer is dropped
        sel = answer.selection
        if sel is None:
            log.warning("selector failed: %s", describe_error(answer.error))
            return None
        self._apply_selection(sel)
        return sel

    def _maybe_request(
        self, frame: SensorFrame, people: tuple[HumanState, ...], robot: Pose2D, stamp: float
    ) -> SelectionRequest | None:
        opts = self.selection_options
        if self._override_active or self.scheduler.busy:
            return None
        if self.selection is not None and stamp - self._last_answer_stamp < opts.reselect_period:
            return None
        image_frame = None
        if self._last_image is not None and stamp - self._last_image[0] <= opts.max_image_age:
            image_frame = self._last_image[1]
        camera = image_frame.camera if image_frame is not None else frame.camera
        from navcore.selection import draw_candidates, people_in_view

        if opts.skip_when_nobody and not people_in_view(people, camera, robot):
            shortest = min(self.candidates, key=lambda c: c.length)
            sel = SelectionT(
                index=shortest.index,
                path=shortest.points,
                source="builtin",
                selector="shortest",
                rationale="Nobody is in view, so the shortest path is taken.",
                stamp=stamp,
                num_candidates=len(self.candidates),
                plan_stamp=self.plan_stamp,
            )
            if self.selection is None or self.selection.selector != "shortest":
                self._apply_selection(sel)
            else:
                self.reference = shortest.points
                self.followed = None
            self._last_answer_stamp = stamp
            return None
        if image_frame is None or image_frame.image is None or camera is None:
            return None
        annotated, uv = None, []
        if self.annotate:
            annotated, uv = draw_candidates(
                image_frame.image, self.candidates, camera, image_frame.odom.matrix4()
            )
            self._annotated = annotated
        request = SelectionRequest(
            stamp=stamp,
            candidates=self.candidates,
            plan_stamp=self.plan_stamp,
            robot=robot,
            goal=self.goal.copy() if self.goal is not None else np.zeros(2),
            people=people,
            image=annotated,
            raw_image=image_frame.image,
            depth=image_frame.depth,
            uv=tuple(uv),
            camera=camera,
            recent=tuple(self.recent),
            truth=frame.truth,
        )
        self.scheduler.submit(request)
        return request
