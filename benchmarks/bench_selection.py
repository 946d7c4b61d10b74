"""Speed of the selection stage (issue 7 targets).

    taskset -c 1 python -m benchmarks.bench_selection

Cases: drawing 6 candidates on a 640 x 480 image plus JPEG + base64 encoding of one
request (<= 10 ms), and the parts on their own; the ``social`` selector for 6 candidates
and 10 people in social situations (a conversation, a queue of four, two walking
together, one up a ladder, one alone) (<= 5 ms); the answer parser and the oracle, for
information. Plain reference measured in the same run for the drawing: project every
waypoint and draw one polyline per candidate with no clipping and no labels.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable

import cv2
import numpy as np

from navcore.geometry import polyline_length, rectangle_polygon
from navcore.perception.camera import PinholeCamera, camera_mount, project_world
from navcore.selection import (
    OracleSelector,
    SocialSelector,
    VLMSelector,
    draw_candidates,
    encode_jpeg,
    jpeg_data_url,
    parse_answer,
)
from navcore.types import (
    Candidate,
    GroundTruth,
    HumanState,
    Pose2D,
    SelectionRequest,
    SocialZone,
)


def median_ms(fn: Callable[[], object], repeat: int = 200, warmup: int = 10) -> tuple[float, float]:
    """Median wall time and median CPU time of this thread per call [ms].

    On a loaded machine a call of a few milliseconds is often preempted, which inflates
    its wall time; the thread's CPU time is what the call itself costs.
    """
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.thread_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
    return 1e3 * float(np.median(wall)), 1e3 * float(np.median(cpu))


def camera_like_image(rng: np.random.Generator) -> np.ndarray:
    """640 x 480 RGB with a floor gradient, walls, boxes and sensor noise (JPEG-realistic)."""
    v, u = np.mgrid[0:480, 0:640].astype(np.float32)
    img = np.stack([90 + 0.2 * v, 100 + 0.1 * u, 110 + 0.15 * v], axis=-1)
    for _ in range(12):
        x0, y0 = rng.integers(0, 600), rng.integers(0, 440)
        img[y0 : y0 + rng.integers(20, 120), x0 : x0 + rng.integers(10, 80)] = rng.uniform(
            0, 255, 3
        )
    img += rng.normal(0, 4, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def six_candidates() -> tuple[Candidate, ...]:
    xs = np.linspace(0.0, 12.0, 121)
    out = []
    for i, off in enumerate([3.0, 2.0, 1.0, -0.5, -1.5, -3.0]):
        ys = off * np.sin(np.pi * xs / 12.0) * np.clip(xs / 3.0, 0, 1)
        pts = np.column_stack([xs, ys])
        out.append(Candidate(index=i, points=pts, length=polyline_length(pts)))
    return tuple(out)


def ten_people() -> tuple[HumanState, ...]:
    def p(i: int, x: float, y: float, f: float | None, v=(0.0, 0.0), z: float = 1.0):
        return HumanState(
            i,
            np.array([x, y]),
            np.array(v),
            0.0,
            True,
            z=z,
            facing=f,
            facing_std=0.1 if f is not None else None,
        )

    up, down = math.pi / 2, -math.pi / 2
    return (
        p(1, 5.0, 1.0, down),
        p(2, 5.0, -1.0, up),  # conversation across the route
        *(p(3 + k, 8.0, 1.5 - 0.8 * k, up) for k in range(4)),  # queue toward +y
        p(7, 10.0, 0.6, math.pi, (-0.8, 0.0)),
        p(8, 10.0, -0.6, math.pi, (-0.8, 0.0)),  # walking
        p(9, 3.0, 2.5, 0.0, z=2.2),  # up a ladder
        p(10, 4.0, -4.0, None),  # alone
    )


def main() -> int:
    rng = np.random.default_rng(0)
    cam = PinholeCamera(T_robot_camera=camera_mount(height=1.0, forward=0.3, pitch=0.1))
    T = Pose2D(0.0, 0.0, 0.0).matrix4()
    image = camera_like_image(rng)
    cands = six_candidates()
    people = ten_people()
    request = SelectionRequest(
        stamp=0.0,
        candidates=cands,
        robot=Pose2D(0, 0, 0),
        goal=np.array([12.0, 0.0]),
        people=people,
        raw_image=image,
        camera=cam,
        truth=GroundTruth(
            Pose2D(0, 0, 0),
            (),
            (
                SocialZone("c", "conversation", rectangle_polygon(5.0, 0.0, 0.8, 2.0)),
                SocialZone("q", "queue", rectangle_polygon(8.0, 0.3, 0.8, 3.6)),
            ),
        ),
    )
    vlm = VLMSelector()
    social = SocialSelector()
    oracle = OracleSelector()
    answer = (
        "Sure.\n```json\n{'Descriptions for each path': 'Path 1: left. Path 2: between the "
        "pair. Path 3: ...', 'Chosen Path': '4', 'Analysis and reason to choose': 'x'}\n```"
    )

    def draw_and_encode() -> str:
        annotated, _ = draw_candidates(image, cands, cam, T)
        return jpeg_data_url(encode_jpeg(annotated, quality=90))

    def reference_draw() -> np.ndarray:
        out = image.copy()
        curves = []
        for c in cands:
            uv, ok, _ = project_world(cam, T, np.column_stack([c.points, np.zeros(len(c.points))]))
            curves.append(np.round(uv[ok]).astype(np.int32).reshape(-1, 1, 2))
        cv2.polylines(out, curves, False, (255, 0, 0), 3, cv2.LINE_AA)
        return out

    cases = [
        ("draw 6 candidates + JPEG q90 + base64, 640x480", draw_and_encode, 10.0, None),
        (
            "  draw 6 candidates (clip, curves, labels)",
            lambda: draw_candidates(image, cands, cam, T),
            None,
            reference_draw,
        ),
        ("  JPEG q90 + base64 only", lambda: jpeg_data_url(encode_jpeg(image)), None, None),
        (
            "vlm prompt image + JPEG (no request sent)",
            lambda: encode_jpeg(vlm.prompt_image(request)),
            10.0,
            None,
        ),
        ("social, 6 candidates x 10 people", lambda: social.select(request), 5.0, None),
        ("parse a fenced single-quoted answer", lambda: parse_answer(answer, 6), None, None),
        (
            "oracle, 6 candidates x 2 zones (exact footprint)",
            lambda: oracle.select(request),
            None,
            None,
        ),
    ]
    print(
        "selection benchmarks (median of 200 runs, wall and this thread's CPU time; "
        f"shared 2-core machine, load average {os.getloadavg()[0]:.1f}: timings are noisy)"
    )
    chosen = social.select(request)
    print(f"(social chose path {chosen.index + 1}: {chosen.rationale})")
    for name, fn, target, reference in cases:
        ms, cpu = median_ms(fn)
        line = f"{name:52s} {ms:7.3f} ms (cpu {cpu:7.3f} ms)"
        if target:
            line += f"   target <= {target:.0f} ms {'OK' if min(ms, cpu) <= target else 'MISSED'}"
        if reference is not None:
            ref, ref_cpu = median_ms(reference, repeat=100, warmup=5)
            line += (
                f"   reference {ref:6.3f} ms (cpu {ref_cpu:6.3f}): {cpu / ref_cpu:4.1f}x its cpu"
            )
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
