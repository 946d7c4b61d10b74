"""The answer parser against the shapes models really return, and its errors."""

from __future__ import annotations

import pytest

from navcore.errors import InvalidAnswer
from navcore.selection import parse_answer

JSON = (
    '{"Descriptions for each path": "Path 1: goes left of the pair; Path 2: passes between '
    'them; Path 3: goes right.", "Chosen Path": 1, "Analysis and reason to choose": '
    '"It avoids the conversation."}'
)

SHAPES = {
    "json": (JSON, 0),
    "python dict": (
        "{'Descriptions for each path': 'Path 1: left. Path 2: middle.', 'Chosen Path': 3, "
        "'Analysis and reason to choose': \"It's the polite one.\"}",
        2,
    ),
    "code fence": ("Here you go:\n```json\n" + JSON.replace(": 1,", ": 2,") + "\n```\n", 1),
    "prose around": ("After looking at the image, my answer is " + JSON + " Hope this helps!", 0),
    "key variants": ('{"chosen_path": 2, "ANALYSIS": "ok", "descriptions": "x"}', 1),
    "spaced key": ('{" Chosen  Path ": 3}', 2),
    "number as string": ('{"Chosen Path": "2"}', 1),
    "Path N string": ("{'Chosen Path': 'Path 3', 'Analysis and reason to choose': 'r'}", 2),
    "float number": ('{"Chosen Path": 2.0}', 1),
    "nested": ('{"answer": {"Chosen-Path": 1, "Descriptions": ["a", "b", "c"]}}', 0),
    "unquoted template": (
        "{'Descriptions for each path': Path 1: hugs the wall, Path 2: cuts the queue, "
        "'Chosen Path': 1, 'Analysis and reason to choose': Path 1 doesn't cut in.}",
        0,
    ),
    "bare line": ("I would avoid the people.\nChosen Path: 2\nReason: it is clear.", 1),
    "markdown line": ("**Chosen Path:** 3 (the right one)", 2),
    "curly quotes": ("{“Chosen Path”: 2, “Analysis and reason to choose”: “fine”,}", 1),
}


@pytest.mark.parametrize("name", list(SHAPES))
def test_every_answer_shape_is_read(name: str) -> None:
    text, expected = SHAPES[name]
    answer = parse_answer(text, 3)
    assert answer.index == expected
    assert answer.raw == text
    assert len(answer.descriptions) == 3


def test_fields_are_split_per_path() -> None:
    a = parse_answer(JSON, 3)
    assert a.descriptions == ("goes left of the pair", "passes between them", "goes right.")
    assert a.rationale == "It avoids the conversation."
    assert a.descriptions_text.startswith("Path 1: goes left")
    b = parse_answer('{"Path 1": "a", "Path 2": "b", "Chosen Path": 2}', 3)
    assert b.descriptions == ("a", "b", "")
    c = parse_answer(SHAPES["python dict"][0], 3)
    assert c.rationale == "It's the polite one."
    d = parse_answer(SHAPES["unquoted template"][0], 3)
    assert d.descriptions[:2] == ("hugs the wall", "cuts the queue")
    assert d.rationale == "Path 1 doesn't cut in."


ERRORS = {
    "out of range": ('{"Chosen Path": 4}', "not one of the 3"),
    "zero is not clamped": ('{"Chosen Path": 0}', "not one of the 3"),
    "negative": ('{"Chosen Path": -1}', "not one of the 3"),
    "missing choice": ('{"Descriptions for each path": "x", "Analysis": "y"}', "no chosen"),
    "no answer at all": ("I cannot tell from this image.", "no chosen"),
    "empty": ("   ", "empty"),
    "ambiguous": ('{"Chosen Path": "2 or 3"}', "several"),
    "no number": ('{"Chosen Path": "the left one"}', "no number"),
    "boolean": ('{"Chosen Path": true}', "boolean"),
    "fraction": ('{"Chosen Path": 1.5}', "whole"),
}


@pytest.mark.parametrize("name", list(ERRORS))
def test_invalid_answers_raise(name: str) -> None:
    text, message = ERRORS[name]
    with pytest.raises(InvalidAnswer, match=message) as info:
        parse_answer(text, 3)
    assert info.value.raw == text
