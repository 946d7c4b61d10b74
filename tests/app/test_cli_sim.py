"""``etiquette scenarios`` and ``etiquette sim``: listing, metrics output, files, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.cli import main
from navcore.metrics import EpisodeLog

KEYS = {"nt", "psv", "tfp", "sit", "max_sir", "success", "collisions", "path_length", "min_gap"}


def test_scenarios_lists_names_with_descriptions(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = [line.split()[0] for line in lines]
    assert names == ["photography", "queuing", "walking-talk", "wiping-glass-wall"]
    assert all(len(line.split(maxsplit=1)[1]) > 20 for line in lines)


def test_sim_json_has_exactly_the_metric_keys(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "--scenario", "photography", "--driver", "straight", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS
    assert out["success"] is True and out["collisions"] == 0 and out["sit"] > 0


def test_sim_table_and_out_dir(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["sim", "--scenario", "queuing", "--seed", "3", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Max SIR [%]" in text and "queuing / straight / seed 3" in text
    log = EpisodeLog.read(out / "episode.jsonl")
    assert log.header.scenario == "queuing" and log.header.seed == 3
    assert len(log.samples) > 100 and log.samples[-1].t > 10.0
    frames = sorted((out / "frames").glob("*.png"))
    # One frame per simulated second, from t = 0 to the end of the episode.
    assert len(frames) == int(log.samples[-1].t) + 1
    assert json.loads((out / "metrics.json").read_text()).keys() == KEYS


def test_sim_unknown_scenario_lists_the_known(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "--scenario", "ballroom"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario 'ballroom'" in err and "walking-talk" in err


def test_sim_bad_path_and_bad_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "--scenario", str(tmp_path / "missing.yaml")]) == 2
    assert "no such scenario file" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ndescription: y\nrobot: {start: [0, 0], goal: [1, 0]}\n")
    assert main(["sim", "--scenario", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "robot.start" in err


def test_sim_unknown_driver(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "--scenario", "queuing", "--driver", "wobbly"]) == 2
    assert "unknown driver 'wobbly'" in capsys.readouterr().err
