"""Progress monitoring and the order of the recovery behaviours."""

from __future__ import annotations

import numpy as np
import pytest

from navcore.control import ProgressMonitor, Recovery, RecoveryOptions
from navcore.errors import FailedToMakeProgress


def test_monitor_needs_a_full_window():
    m = ProgressMonitor(window=5.0, min_progress=0.3)
    stuck = [m.update(0.1 * k, np.zeros(2)) for k in range(60)]
    assert not any(stuck[:50]) and all(stuck[50:])  # from t = 5.0 s on


def test_monitor_sees_progress():
    m = ProgressMonitor(window=5.0, min_progress=0.3)
    # 0.08 m/s: 0.4 m per window, enough
    assert not any(m.update(0.1 * k, np.array([0.008 * k, 0.0])) for k in range(100))


def run_stuck(rec: Recovery, seconds: float, dt: float = 0.1, t0: float = 0.0):
    seen = []
    for k in range(round(seconds / dt)):
        b = rec.update(t0 + k * dt, np.zeros(2))
        if b is not None and (not seen or seen[-1] != b):
            seen.append(b)
    return seen


def test_behaviours_run_in_order_wait_rotate_back_up():
    rec = Recovery(RecoveryOptions())
    seen = run_stuck(rec, 40.0)
    assert seen[:4] == ["wait", "rotate", "back_up", "wait"]


def test_progress_resets_the_order():
    rec = Recovery(RecoveryOptions())
    t = 0.0
    while rec.update(t, np.zeros(2)) != "wait":
        t += 0.1
    while rec.update(t, np.zeros(2)) == "wait":
        t += 0.1
    # the robot now moves 1 m: progress, so the next trouble starts again with "wait"
    for k in range(20):
        assert rec.update(t, np.array([0.05 * k, 0.0])) is None
        t += 0.1
    assert run_stuck(rec, 10.0, t0=t)[0] == "wait"


def test_gives_up_after_max_cycles():
    rec = Recovery(RecoveryOptions(max_cycles=1))
    with pytest.raises(FailedToMakeProgress):
        run_stuck(rec, 120.0)


def test_rotation_sense_follows_the_hint():
    rec = Recovery(RecoveryOptions())
    t = 0.0
    while rec.update(t, np.zeros(2), turn_hint=-0.5) is None:
        t += 0.1
    assert rec.direction == -1.0
