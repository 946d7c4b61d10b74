"""Agreement with the reference RVO2 library (pyrvo) under the plain 1/2 rule."""

from __future__ import annotations

import pytest

try:
    import pyrvo  # noqa: F401
except ImportError:  # pragma: no cover - depends on the environment
    pytest.skip("pyrvo (the reference RVO2) cannot be imported", allow_module_level=True)

from navcore.control.reference import compare_random_scenes

NUM_SCENES = 250


@pytest.fixture(scope="module")
def comparisons():
    return compare_random_scenes(NUM_SCENES, seed=0)


def test_orca_lines_match_rvo2(comparisons):
    worst = max(a.line_error for scene in comparisons for a in scene)
    assert worst <= 1e-5  # float32 round-off only


def test_new_velocities_agree_within_1e_3(comparisons):
    agreeing = sum(all(a.error <= 1e-3 for a in scene) for scene in comparisons)
    assert agreeing >= 200
    # every feasible LP agrees; the rest are ill-conditioned 3-D fallbacks where RVO2's
    # float32 answer is no better than ours (see reference.AgentComparison.roundoff_case)
    for scene in comparisons:
        for a in scene:
            assert a.error <= 1e-3 or a.roundoff_case, a
            if a.feasible:
                assert a.error <= 1e-3, a


def test_scenes_exercise_every_branch(comparisons):
    flat = [a for scene in comparisons for a in scene]
    assert len(flat) >= 1000
    assert any(not a.feasible for a in flat)  # the 3-D fallback ran
    assert sum(a.error <= 1e-3 and not a.feasible for a in flat) > 10
