"""Scenario files: the shipped ones load; broken ones fail naming file, field and problem."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from navcore.errors import ScenarioError
from navcore.world import list_scenarios, load_scenario, parse_scenario, scenario_names
from tests.world.conftest import corridor

PAPER = {"wiping-glass-wall", "walking-talk", "photography", "queuing"}


def test_the_four_paper_scenarios_are_shipped_with_descriptions() -> None:
    rows = dict(list_scenarios())
    assert set(rows) == PAPER
    assert all(desc and "\n" not in desc for desc in rows.values())
    assert scenario_names() == sorted(PAPER)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_shipped_scenario_layout(name: str) -> None:
    s = load_scenario(name)
    assert s.name == name
    assert s.time_limit == 90.0
    assert (s.robot.start.x, s.robot.start.y, s.robot.start.theta) == (0.0, 0.0, 0.0)
    assert s.robot.goal[0] == pytest.approx(12.0, abs=1.0) and abs(s.robot.goal[1]) < 0.5
    assert s.zones and s.people and s.walls


def _write(tmp_path: Path, doc: Any, name: str = "broken.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc)
    return path


def _error(tmp_path: Path, doc: Any) -> ScenarioError:
    path = _write(tmp_path, doc)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(path) in str(info.value)
    return info.value


def _with(**extra: Any) -> dict[str, Any]:
    return corridor(**copy.deepcopy(extra))


WALKER = {"id": 1, "activity": "walking", "position": [5, 1], "waypoints": [[8, 1]], "speed": 1.0}


@pytest.mark.parametrize(
    ("doc", "field", "words"),
    [
        ({k: v for k, v in corridor().items() if k != "robot"}, "robot", "missing"),
        (_with(time_limit="long"), "time_limit", "number"),
        (_with(people=[{"activity": "standing", "position": [1, 1]}]), "people[0].id", "missing"),
        (
            _with(people=[{"id": 1, "activity": "dancing", "position": [5, 1], "heading_deg": 0}]),
            "people[0].activity",
            "dancing",
        ),
        (
            _with(
                people=[
                    WALKER,
                    {**WALKER, "id": 2},
                    {**WALKER, "id": 3, "waypoints": [[1, 2], "here"]},
                ]
            ),
            "people[2].waypoints[1]",
            "2 numbers",
        ),
        (_with(people=[{**WALKER, "speed": -1.0}]), "people[0].speed", "> 0"),
        (_with(people=[{**WALKER, "speed": None}]), "people[0].speed", "missing"),
        (_with(people=[WALKER, {**WALKER}]), "people[1].id", "duplicate"),
        (
            _with(people=[WALKER], zones=[{"id": "z", "kind": "x", "between": [1, 7], "width": 1}]),
            "zones[0].between[1]",
            "unknown person 7",
        ),
        (
            _with(
                people=[WALKER],
                zones=[{"id": "z", "kind": "x", "attach": {"person": 9, "polygon": [[0, 0]]}}],
            ),
            "zones[0].attach.person",
            "unknown person",
        ),
        (
            _with(zones=[{"id": "z", "kind": "x", "polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}]),
            "zones[0].polygon",
            "bad polygon",
        ),
        (
            _with(zones=[{"id": "z", "kind": "x", "polygon": [[0, 0], [1, 1], [2, 2]]}]),
            "zones[0].polygon",
            "zero area",
        ),
        (
            _with(zones=[{"id": "z", "kind": "x", "polygon": [[0, 0], [1, 0]]}]),
            "zones[0].polygon",
            "at least 3",
        ),
        (
            _with(
                zones=[
                    {
                        "id": "z",
                        "kind": "x",
                        "polygon": [[0, 0], [1, 0], [0, 1]],
                        "width": 1,
                        "between": [[0, 0], [1, 1]],
                    }
                ]
            ),
            "zones[0]",
            "exactly one",
        ),
        (_with(walls=[{"from": [0, 0], "to": [0, 0]}]), "walls[0]", "zero length"),
        (_with(walls=[{"from": [0, 5], "to": [1, 5], "glass": "yes"}]), "walls[0].glass", "true"),
        (
            _with(props=[{"id": "p", "kind": "sofa", "center": [5, 1], "size": [1, 1, 1]}]),
            "props[0].kind",
            "sofa",
        ),
        (
            _with(props=[{"id": "p", "kind": "box", "center": [5, 1], "size": [1, 0, 1]}]),
            "props[0].size",
            "> 0",
        ),
        (
            _with(props=[{"id": "p", "kind": "box", "center": [0.2, 0], "size": [1, 1, 1]}]),
            "robot.start",
            "overlaps prop 'p'",
        ),
        (_with(colour="red"), "", "unknown key"),
        (
            _with(people=[{"id": 1, "activity": "standing", "position": [5, 1]}]),
            "people[0].heading_deg",
            "needs a heading",
        ),
        (
            _with(people=[{"id": 1, "activity": "talking", "group": "pair"}]),
            "people[0].group",
            "unknown group",
        ),
        (
            _with(groups=[{"id": "pair", "waypoints": [[1, 1], [2, 2]], "speed": 1.0}]),
            "groups[0]",
            "no members",
        ),
    ],
)
def test_broken_file_names_field_and_problem(
    tmp_path: Path, doc: dict[str, Any], field: str, words: str
) -> None:
    err = _error(tmp_path, doc)
    assert err.field == field
    assert words in str(err)


def test_not_yaml_and_empty_file(tmp_path: Path) -> None:
    err = _error(tmp_path, "name: [unclosed\n")
    assert "not valid YAML" in str(err)
    err = _error(tmp_path, "")
    assert "empty" in str(err)


def test_unknown_name_lists_the_known_ones() -> None:
    with pytest.raises(ScenarioError, match=r"unknown scenario 'nowhere'.*queuing"):
        load_scenario("nowhere")


def test_missing_file_path() -> None:
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario("/does/not/exist.yaml")


def test_valid_document_parses_units_and_defaults() -> None:
    doc = corridor(
        people=[{"id": 4, "activity": "standing", "position": [3, 2], "heading_deg": 90}],
        props=[
            {
                "id": "m",
                "kind": "vending-machine",
                "center": [7, 3],
                "size": [0.8, 1, 1.8],
                "yaw_deg": -90,
            }
        ],
    )
    s = parse_scenario(doc, source="mem")
    p = s.person(4)
    assert p.heading == pytest.approx(1.5707963, abs=1e-6)
    assert p.elevation == 0.0 and p.radius == 0.2 and p.height == 1.7
    assert s.props[0].yaw == pytest.approx(-1.5707963, abs=1e-6)
    assert s.walls[0].height == 3.0 and not s.walls[0].glass
