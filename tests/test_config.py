"""Loading and merging the navigation config file."""

from __future__ import annotations

import pytest

from navcore.config import load_config
from navcore.errors import ConfigError


def test_defaults_name_every_stage():
    cfg = load_config()
    for section in ("perception", "prediction", "costmap", "planner", "controller"):
        assert isinstance(cfg[section]["plugin"], str)
    assert cfg["selection"]["selector"]["plugin"] == "social"


def test_user_file_merges_over_defaults(tmp_path):
    f = tmp_path / "nav.yaml"
    f.write_text("stack: {plan_rate: 4.0}\nprediction: constant_velocity\n")
    cfg = load_config(f)
    assert cfg["stack"]["plan_rate"] == 4.0
    assert cfg["stack"]["rate"] == 10.0  # untouched defaults stay
    assert cfg["prediction"] == {"plugin": "constant_velocity"}


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("planner: [1, 2]\n", "planner"),
        ("plannr: {plugin: multipath}\n", "plannr"),
        ("- just a list\n", "mapping"),
        ("stack: {rate: [\n", "YAML"),
    ],
)
def test_bad_files_name_the_problem(tmp_path, text, match):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=match) as info:
        load_config(f)
    assert "bad.yaml" in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "nope.yaml")
