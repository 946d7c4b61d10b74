"""The robot's share of the avoidance effort against each person (ORCA's responsibility).

Plain ORCA (van den Berg et al. 2011) lets each of two agents take half of the velocity
change ``u`` that resolves their conflict: the robot's half-plane passes through
``v_robot + share * u`` with ``share = 1/2``. People do not run ORCA, so the paper
("From Obstacles to Etiquette", Fang et al.) gives the robot a larger share when the
person comes straight at it, and keeps 1/2 otherwise.

Velocity-guided rule used here. With ``p = p_person - p_robot`` (relative position) and
``v = v_robot - v_person`` (relative velocity, RVO2's convention, so ``v`` points along
``p`` when the two close in on each other along the line joining them), let ``theta`` be
the angle between ``p`` and ``v`` in [0, pi]:

    share = max_share - (max_share - 1/2) * theta / (pi / 2)   for 0 <= theta < pi/2
    share = 1/2                                                 for theta >= pi/2

It is linear on (0, pi/2) as the paper says, reaches ``max_share`` (default 1: the robot
takes the whole of ``u``) when the person approaches exactly along the joining line
(``theta = 0``, included by continuity: the most dangerous case must not fall back to
1/2), and is continuous at pi/2. Agents that separate (``theta >= pi/2``) keep 1/2.

Degenerate guards: zero relative velocity (``|v| <= 1e-9`` m/s: no approach direction)
and coincident agents (``|p| <= 1e-9`` m: no joining line) give 1/2.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from navcore.control.vec import clamp, row_norm
from navcore.types import FloatArray

DEGENERATE = 1e-9  # [m] or [m/s] below which a relative position/velocity has no direction

ResponsibilityRule = Callable[[FloatArray, FloatArray], FloatArray]


def half_share(rel_position: FloatArray, rel_velocity: FloatArray) -> FloatArray:
    """Plain ORCA: (N,) all 1/2."""
    return np.full(len(np.asarray(rel_position).reshape(-1, 2)), 0.5)


def velocity_guided_share(
    rel_position: FloatArray, rel_velocity: FloatArray, *, max_share: float = 1.0
) -> FloatArray:
    """(N,) robot's share from (N, 2) ``p_person - p_robot`` [m] and (N, 2)
    ``v_robot - v_person`` [m/s] (rule in the module docstring)."""
    if not 0.5 <= max_share <= 1.0:
        raise ValueError(f"max_share must lie in [0.5, 1], got {max_share}")
    p = np.asarray(rel_position, dtype=np.float64).reshape(-1, 2)
    v = np.asarray(rel_velocity, dtype=np.float64).reshape(-1, 2)
    np_ = row_norm(p)
    nv = row_norm(v)
    ok = (np_ > DEGENERATE) & (nv > DEGENERATE)
    cos = np.einsum("ij,ij->i", p, v) / np.where(ok, np_ * nv, 1.0)
    theta = np.arccos(clamp(cos, -1.0, 1.0))
    ramp = max_share - (max_share - 0.5) * theta / (math.pi / 2.0)
    return np.where(ok & (theta < math.pi / 2.0), ramp, 0.5)


def make_rule(name: str, *, max_share: float = 1.0) -> ResponsibilityRule:
    """``"half"`` or ``"velocity_guided"`` as a function of (rel_position, rel_velocity)."""
    if name == "half":
        return half_share
    if name == "velocity_guided":
        if not 0.5 <= max_share <= 1.0:
            raise ValueError(f"max_share must lie in [0.5, 1], got {max_share}")
        return lambda p, v: velocity_guided_share(p, v, max_share=max_share)
    raise ValueError(f"unknown responsibility rule '{name}' (known: half, velocity_guided)")
