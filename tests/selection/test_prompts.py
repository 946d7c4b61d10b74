"""Prompt templates (data files) and the answer schema."""

from __future__ import annotations

from pathlib import Path

import pytest

from navcore.errors import ConfigError
from navcore.selection import ANSWER_KEYS, answer_schema, load_prompt, render_prompt

ARCHITECTURE = Path("/work/shared/design/ARCHITECTURE.md")


def test_teacher_prompt_is_the_papers_verbatim() -> None:
    text = render_prompt("teacher", 4)
    assert text.startswith("Assume you are navigating a robot toward the goal.")
    assert "Choose one of the 4 paths to follow common social conventions" in text
    assert "depth information from 0 to 255, where low depth means it's further" in text
    assert (
        "Answer format: {'Descriptions for each path':<text>, 'Chosen Path':<number>, "
        "'Analysis and reason to choose':<text>} with top-1 choice." in text
    )
    if ARCHITECTURE.exists():  # the design document quotes it
        doc = ARCHITECTURE.read_text()
        quoted = doc[doc.index("> Assume you are") : doc.index("## Metrics")].strip()
        joined = " ".join(line.lstrip(">").strip() for line in quoted.splitlines())
        assert load_prompt("teacher") == joined


def test_inference_prompt_is_shorter_with_the_same_answer_format() -> None:
    text = render_prompt("inference", 3)
    assert len(text) < len(render_prompt("teacher", 3))
    assert "3 candidate paths" in text
    for key in ANSWER_KEYS:
        assert f"'{key}'" in text
    assert "{" in text and "{{" not in text and "{num_of_path}" not in text


def test_a_prompt_file_can_be_given_by_path(tmp_path: Path) -> None:
    f = tmp_path / "mine.txt"
    f.write_text("Pick one of {num_of_path} paths; answer {{'Chosen Path': <n>}}.\n")
    assert render_prompt(str(f), 5) == "Pick one of 5 paths; answer {'Chosen Path': <n>}."
    (tmp_path / "bad.txt").write_text("no field here")
    with pytest.raises(ConfigError, match="num_of_path"):
        load_prompt(str(tmp_path / "bad.txt"))
    with pytest.raises(ConfigError, match="no prompt"):
        load_prompt(str(tmp_path / "missing.txt"))
    with pytest.raises(ValueError):
        render_prompt("inference", 0)


def test_answer_schema_enumerates_the_labels() -> None:
    schema = answer_schema(4)
    assert schema["required"] == list(ANSWER_KEYS)
    assert schema["additionalProperties"] is False
    assert schema["properties"]["Chosen Path"] == {"type": "integer", "enum": [1, 2, 3, 4]}
    assert schema["properties"]["Descriptions for each path"]["type"] == "string"
