"""Read and validate scenario YAML files into ``Scenario`` (schema in ``schema.py``).

Every problem raises ``ScenarioError`` naming the file, the field path
(``people[2].waypoints[0]``) and what is wrong; unknown keys are refused so that a typo
does not silently drop a setting. Shipped scenarios live in ``navcore/world/scenarios/``
and are found by name.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from navcore.errors import ScenarioError
from navcore.geometry import footprint_polygon, intersection_area, points_in_polygon
from navcore.types import Pose2D
from navcore.world.schema import (
    ACTIVITIES,
    AT_END,
    PROP_KINDS,
    REACTIONS,
    GroupSpec,
    PersonSpec,
    PropSpec,
    RobotSpec,
    Scenario,
    WallSpec,
    ZoneSpec,
)
from navcore.world.validation import Reader, segments_cross

SCENARIO_DIR = Path(__file__).parent / "scenarios"

_TOP = {"name", "description", "time_limit", "robot", "walls", "props", "people", "groups",
        "zones", "bounds", "notes"}  # fmt: skip
_WALL = {"from", "to", "height", "glass"}
_PROP = {"id", "kind", "center", "size", "yaw_deg", "elevation", "color"}
_GROUP = {"id", "waypoints", "speed", "spacing", "at_end", "react"}
_PERSON = {"id", "activity", "position", "heading_deg", "waypoints", "speed", "at_end",
           "group", "react", "elevation", "height", "radius", "shirt", "jitter"}  # fmt: skip
_ZONE = {"id", "kind", "polygon", "attach", "between", "width", "extend"}


def _walls(r: Reader, raw: Any) -> tuple[WallSpec, ...]:
    out = []
    for i, item in enumerate(r.items(raw, "walls")):
        path = f"walls[{i}]"
        d = r.mapping(item, path, _WALL)
        a = r.point(r.require(d, "from", path), f"{path}.from")
        b = r.point(r.require(d, "to", path), f"{path}.to")
        if math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-6:
            raise r.fail(path, "wall has zero length (from == to)")
        height = r.number(d.get("height", 3.0), f"{path}.height", positive=True)
        glass = r.boolean(d.get("glass", False), f"{path}.glass")
        out.append(WallSpec(a, b, height, glass))
    return tuple(out)


def _props(r: Reader, raw: Any) -> tuple[PropSpec, ...]:
    out: list[PropSpec] = []
    for i, item in enumerate(r.items(raw, "props")):
        path = f"props[{i}]"
        d = r.mapping(item, path, _PROP)
        pid = r.text(str(r.require(d, "id", path)), f"{path}.id")
        if any(p.id == pid for p in out):
            raise r.fail(f"{path}.id", f"duplicate prop id '{pid}'")
        kind = r.choice(r.require(d, "kind", path), f"{path}.kind", PROP_KINDS)
        center = r.point(r.require(d, "center", path), f"{path}.center")
        sx, sy, sz = r.vector(r.require(d, "size", path), f"{path}.size", 3)
        if min(sx, sy, sz) <= 0:
            raise r.fail(f"{path}.size", f"every size must be > 0, got {[sx, sy, sz]}")
        yaw = math.radians(r.number(d.get("yaw_deg", 0.0), f"{path}.yaw_deg"))
        elev = r.number(d.get("elevation", 0.0), f"{path}.elevation", nonneg=True)
        color = r.color(d["color"], f"{path}.color") if d.get("color") is not None else None
        out.append(PropSpec(pid, kind, center, (sx, sy, sz), yaw, elev, color))
    return tuple(out)


def _groups(r: Reader, raw: Any) -> tuple[GroupSpec, ...]:
    out: list[GroupSpec] = []
    for i, item in enumerate(r.items(raw, "groups")):
        path = f"groups[{i}]"
        d = r.mapping(item, path, _GROUP)
        gid = r.text(str(r.require(d, "id", path)), f"{path}.id")
        if any(g.id == gid for g in out):
            raise r.fail(f"{path}.id", f"duplicate group id '{gid}'")
        wps = r.points(r.require(d, "waypoints", path), f"{path}.waypoints", min_len=2)
        speed = r.number(r.require(d, "speed", path), f"{path}.speed", positive=True)
        spacing = r.number(d.get("spacing", 1.0), f"{path}.spacing", positive=True)
        at_end = r.choice(d.get("at_end", "stop"), f"{path}.at_end", AT_END)
        react = r.choice(d.get("react", "none"), f"{path}.react", REACTIONS)
        out.append(GroupSpec(gid, wps, speed, spacing, at_end, react))
    return tuple(out)


def _people(r: Reader, raw: Any, groups: tuple[GroupSpec, ...]) -> tuple[PersonSpec, ...]:
    out: list[PersonSpec] = []
    group_ids = {g.id for g in groups}
    for i, item in enumerate(r.items(raw, "people")):
        path = f"people[{i}]"
        d = r.mapping(item, path, _PERSON)
        pid_raw = r.require(d, "id", path)
        if isinstance(pid_raw, bool) or not isinstance(pid_raw, int):
            raise r.fail(f"{path}.id", f"expected an integer id, got {pid_raw!r}")
        if any(p.id == pid_raw for p in out):
            raise r.fail(f"{path}.id", f"duplicate person id {pid_raw}")
        activity = r.choice(r.require(d, "activity", path), f"{path}.activity", ACTIVITIES)
        group = d.get("group")
        if group is not None:
            group = r.text(str(group), f"{path}.group")
            if group not in group_ids:
                raise r.fail(
                    f"{path}.group", f"unknown group '{group}'; known: {sorted(group_ids)}"
                )
            for key in ("position", "waypoints", "speed"):
                if key in d:
                    raise r.fail(f"{path}.{key}", "a group member is placed by its group")
            position = None
        else:
            position = r.point(r.require(d, "position", path), f"{path}.position")
        wps = r.points(d.get("waypoints"), f"{path}.waypoints", min_len=0)
        speed = 0.0
        if wps:
            speed = r.number(r.require(d, "speed", path), f"{path}.speed", positive=True)
        elif "speed" in d:
            raise r.fail(f"{path}.speed", "speed given but no waypoints to walk along")
        heading = None
        if d.get("heading_deg") is not None:
            heading = math.radians(r.number(d["heading_deg"], f"{path}.heading_deg"))
        elif not wps and group is None:
            raise r.fail(f"{path}.heading_deg", "a person without waypoints needs a heading")
        shirt = r.color(d["shirt"], f"{path}.shirt") if d.get("shirt") is not None else None
        out.append(
            PersonSpec(
                id=pid_raw,
                activity=activity,
                position=position,
                heading=heading,
                waypoints=wps,
                speed=speed,
                at_end=r.choice(d.get("at_end", "stop"), f"{path}.at_end", AT_END),
                group=group,
                react=r.choice(d.get("react", "none"), f"{path}.react", REACTIONS),
                elevation=r.number(d.get("elevation", 0.0), f"{path}.elevation", nonneg=True),
                height=r.number(d.get("height", 1.7), f"{path}.height", positive=True),
                radius=r.number(d.get("radius", 0.2), f"{path}.radius", positive=True),
                shirt=shirt,
                jitter=r.number(d.get("jitter", 0.0), f"{path}.jitter", nonneg=True),
            )
        )
    for g in groups:
        if not any(p.group == g.id for p in out):
            raise r.fail(f"groups[{groups.index(g)}]", f"group '{g.id}' has no members")
    return tuple(out)


def _zones(r: Reader, raw: Any, people: tuple[PersonSpec, ...]) -> tuple[ZoneSpec, ...]:
    out: list[ZoneSpec] = []
    ids = {p.id for p in people}
    for i, item in enumerate(r.items(raw, "zones")):
        path = f"zones[{i}]"
        d = r.mapping(item, path, _ZONE)
        zid = r.text(str(r.require(d, "id", path)), f"{path}.id")
        if any(z.id == zid for z in out):
            raise r.fail(f"{path}.id", f"duplicate zone id '{zid}'")
        kind = r.text(r.require(d, "kind", path), f"{path}.kind")
        shapes = [k for k in ("polygon", "attach", "between") if k in d]
        if len(shapes) != 1:
            raise r.fail(path, f"give exactly one of polygon, attach, between (got {shapes})")
        if shapes[0] == "polygon":
            out.append(ZoneSpec(zid, kind, polygon=r.polygon(d["polygon"], f"{path}.polygon")))
            continue
        if shapes[0] == "attach":
            a = r.mapping(d["attach"], f"{path}.attach", {"person", "polygon"})
            pid = r.require(a, "person", f"{path}.attach")
            if pid not in ids:
                raise r.fail(
                    f"{path}.attach.person", f"unknown person {pid!r}; known: {sorted(ids)}"
                )
            poly = r.polygon(r.require(a, "polygon", f"{path}.attach"), f"{path}.attach.polygon")
            out.append(ZoneSpec(zid, kind, polygon=poly, attach_person=int(pid)))
            continue
        anchors: list[int | tuple[float, float]] = []
        for j, a in enumerate(r.items(d["between"], f"{path}.between")):
            where = f"{path}.between[{j}]"
            if isinstance(a, int) and not isinstance(a, bool):
                if a not in ids:
                    raise r.fail(where, f"unknown person {a}; known: {sorted(ids)}")
                anchors.append(a)
            else:
                anchors.append(r.point(a, where))
        if len(anchors) < 2:
            raise r.fail(f"{path}.between", "needs at least two anchors (person ids or [x, y])")
        width = r.number(r.require(d, "width", path), f"{path}.width", positive=True)
        extend = r.number(d.get("extend", 0.0), f"{path}.extend", nonneg=True)
        out.append(ZoneSpec(zid, kind, anchors=tuple(anchors), width=width, extend=extend))
    return tuple(out)


def _check_robot(
    r: Reader, robot: RobotSpec, walls: tuple[WallSpec, ...], props: tuple[PropSpec, ...]
) -> None:
    fp = footprint_polygon(robot.start.x, robot.start.y, robot.start.theta)
    for p in props:
        if intersection_area(fp, p.polygon()) > 1e-9:
            raise r.fail("robot.start", f"the robot footprint overlaps prop '{p.id}'")
    edges = np.stack([fp, np.roll(fp, -1, axis=0)], axis=1)
    for i, w in enumerate(walls):
        a, b = np.array(w.a), np.array(w.b)
        inside = points_in_polygon(np.stack([a, b]), fp).any()
        if inside or any(segments_cross(e[0], e[1], a, b) for e in edges):
            raise r.fail("robot.start", f"the robot footprint crosses walls[{i}]")


def parse_scenario(data: Any, *, source: str = "<memory>") -> Scenario:
    """Validate a parsed YAML document and build the ``Scenario``."""
    r = Reader(source)
    d = r.mapping(data, "", _TOP) if data is not None else None
    if d is None:
        raise r.fail("", "the file is empty")
    name = r.text(r.require(d, "name", ""), "name")
    description = r.text(r.require(d, "description", ""), "description")
    time_limit = r.number(d.get("time_limit", 90.0), "time_limit", positive=True)
    rob = r.mapping(r.require(d, "robot", ""), "robot", {"start", "goal"})
    sx, sy, sh = r.vector(r.require(rob, "start", "robot"), "robot.start", 3)
    goal = r.point(r.require(rob, "goal", "robot"), "robot.goal")
    robot = RobotSpec(Pose2D(sx, sy, math.radians(sh)), goal)
    walls = _walls(r, d.get("walls"))
    props = _props(r, d.get("props"))
    groups = _groups(r, d.get("groups"))
    people = _people(r, d.get("people"), groups)
    zones = _zones(r, d.get("zones"), people)
    bounds = None
    if d.get("bounds") is not None:
        b = r.vector(d["bounds"], "bounds", 4)
        if b[0] >= b[1] or b[2] >= b[3]:
            raise r.fail("bounds", f"expected [x_min, x_max, y_min, y_max], got {list(b)}")
        bounds = (b[0], b[1], b[2], b[3])
    _check_robot(r, robot, walls, props)
    extra = {"notes": d["notes"]} if "notes" in d else {}
    return Scenario(
        name=name,
        description=description,
        robot=robot,
        walls=walls,
        props=props,
        people=people,
        groups=groups,
        zones=zones,
        time_limit=time_limit,
        bounds=bounds,
        source=source,
        extra=extra,
    )


def scenario_names() -> list[str]:
    """Names of the shipped scenarios, sorted."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name, or a scenario file by path."""
    text = str(name_or_path)
    looks_like_path = (
        isinstance(name_or_path, Path)
        or text.endswith((".yaml", ".yml"))
        or ("/" in text or "\\" in text)
    )
    if looks_like_path:
        path = Path(text)
        if not path.is_file():
            raise ScenarioError("no such scenario file", source=text)
    else:
        path = SCENARIO_DIR / f"{text}.yaml"
        if not path.is_file():
            known = ", ".join(scenario_names()) or "none"
            raise ScenarioError(f"unknown scenario '{text}' (known: {known})")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ScenarioError(f"not valid YAML{where}", source=str(path)) from None
    return parse_scenario(data, source=str(path))


def list_scenarios() -> list[tuple[str, str]]:
    """(name, one-line description) of every shipped scenario."""
    out = []
    for name in scenario_names():
        scen = load_scenario(name)
        out.append((scen.name, scen.description.splitlines()[0]))
    return out
