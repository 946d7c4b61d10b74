"""The camera's props: what makes a vending machine recognisable stays in the frame."""

from __future__ import annotations

import math

import numpy as np

from navcore.types import Pose2D
from navcore.world import Simulator

CANS = [(230, 60, 50), (50, 110, 220), (240, 200, 50), (60, 170, 80), (240, 130, 40)]


def test_a_vending_machine_seen_from_the_front_shows_every_colour_of_can() -> None:
    sim = Simulator("queuing", seed=0)
    machine = next(p for p in sim.renderer.props if p.prop.kind == "vending-machine")
    # 2.5 m in front of the machine, looking at it (the camera is 0.3 m ahead of the robot).
    x, y = machine.anchor[:2] + 2.5 * machine.fwd[:2]
    pose = Pose2D(float(x), float(y), math.atan2(-machine.fwd[1], -machine.fwd[0]))
    rgb, _ = sim.renderer.render(pose, [])
    pixels = rgb.reshape(-1, 3).astype(int)
    for can in CANS:
        # Fog at 2 m changes a colour by a few levels only.
        near = np.abs(pixels - np.array(can)).max(axis=1) <= 30
        assert near.sum() >= 30, can
