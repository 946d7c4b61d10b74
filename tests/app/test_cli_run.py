"""``etiquette run`` and ``etiquette table``: real trials of the stack in the simulator."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from app.cli import main
from navcore.metrics import EpisodeLog

KEYS = {"nt", "psv", "tfp", "sit", "max_sir", "success", "collisions", "path_length", "min_gap"}


def test_run_json_is_one_object_with_the_sim_keys(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["run", "--scenario", "wiping-glass-wall", "--selector", "oracle", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS
    # The oracle never enters the ladder's zone and reaches the goal without touching.
    assert out["success"] is True and out["collisions"] == 0
    assert out["sit"] == 0.0 and out["max_sir"] == 0.0 and out["nt"] < 60.0


def test_run_out_writes_the_log_the_selections_and_their_images(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "trial"
    argv = ["run", "--scenario", "photography", "--selector", "social", "--seed", "1"]
    assert main([*argv, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "photography / social / seed 1" in text and "Max SIR [%]" in text
    log = EpisodeLog.read(out / "episode.jsonl")
    assert log.header.scenario == "photography" and log.header.seed == 1
    records = [json.loads(line) for line in (out / "selections.jsonl").read_text().splitlines()]
    assert records and all(r["rationale"] and r["num_candidates"] >= 1 for r in records)
    # A selection made on a camera image keeps the annotated image it was made on.
    drawn = [r["image"] for r in records if r["image"]]
    assert drawn and all((out / name).stat().st_size > 10_000 for name in drawn)
    assert {r["selector"] for r in records} <= {"social", "shortest"}


def test_run_refuses_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--scenario", "ballroom"]) == 2
    assert "unknown scenario 'ballroom'" in capsys.readouterr().err
    bad = tmp_path / "nav.yaml"
    bad.write_text("controller: {plugin: orca, look_ahead: 2.0}\n")
    assert main(["run", "--scenario", "queuing", "--config", str(bad)]) == 2
    assert "look_ahead" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # argparse: not one of the choices
        main(["run", "--scenario", "queuing", "--selector", "random"])


def test_table_runs_the_grid_in_processes_and_writes_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "table"
    argv = ["table", "--scenarios", "wiping-glass-wall", "--selectors", "straight", "oracle"]
    assert main([*argv, "--trials", "2", "--jobs", "2", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "4/4" in captured.err  # the progress bar reached the end
    md = (out / "table.md").read_text()
    assert md.startswith("| method | wiping-glass-wall NT / PSV / TFP / SIT / Max SIR |")
    assert "| straight |" in md and "| oracle |" in md
    trials = list(csv.DictReader((out / "trials.csv").open()))
    assert sorted((r["method"], r["seed"]) for r in trials) == [
        ("oracle", "0"), ("oracle", "1"), ("straight", "0"), ("straight", "1"),
    ]  # fmt: skip
    table = {r["method"]: r for r in csv.DictReader((out / "table.csv").open())}
    assert float(table["oracle"]["sit"]) == 0.0 and float(table["straight"]["sit"]) > 0.0
    assert float(table["oracle"]["success"]) == 1.0
