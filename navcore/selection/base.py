"""The selection stage's interface: a ``Selector`` turns a ``SelectionRequest`` (candidate
paths drawn on the camera image, the perceived people, the goal) into a ``Selection``.

This is the paper's social-compliance step (Fang et al., "From Obstacles to Etiquette",
Sec. on VLM-informed path selection): geometry proposes, a selector disposes. ``SELECTORS``
maps config names to implementations; importing ``navcore.selection`` registers
"vlm", "shortest", "social" and "oracle".

Selectors are blocking and may take seconds (the pipeline calls them from a worker
thread). They fail with typed errors: ``SelectorUnavailable`` (not reachable, too slow, no
input to work on) or ``InvalidAnswer`` (answered, but named no valid candidate), so a
``FallbackSelector`` or the caller can fall back.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from navcore.registry import Registry
from navcore.types import Candidate, Selection, SelectionRequest, SelectionSource


@runtime_checkable
class Selector(Protocol):
    name: str
    """the config name of the selector ('vlm', 'social', ...)"""

    def select(self, request: SelectionRequest) -> Selection:
        """Choose one of ``request.candidates``; blocking."""
        ...


SELECTORS: Registry[Selector] = Registry("selector")


def make_selection(
    request: SelectionRequest,
    index: int,
    *,
    source: SelectionSource,
    selector: str,
    rationale: str = "",
    descriptions: tuple[str, ...] = (),
    latency: float = 0.0,
    raw: str = "",
) -> Selection:
    """A ``Selection`` of candidate ``index`` (0-based) of ``request``."""
    candidate = request.candidates[index]
    return Selection(
        index=index,
        path=np.asarray(candidate.points, dtype=np.float64),
        source=source,
        selector=selector,
        rationale=rationale,
        descriptions=descriptions,
        latency=latency,
        stamp=request.stamp,
        raw=raw,
        num_candidates=len(request.candidates),
    )


def shortest_index(candidates: tuple[Candidate, ...]) -> int:
    """Index of the shortest candidate (the first one on ties)."""
    if not candidates:
        raise ValueError("no candidates to choose from")
    lengths = [c.length for c in candidates]
    return int(np.argmin(lengths))
