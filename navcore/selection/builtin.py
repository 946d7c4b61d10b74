"""The "shortest" selector: the geometric baseline (the shortest candidate, no social
reasoning), and what the stack follows when nobody is in view."""

from __future__ import annotations

from navcore.errors import SelectorUnavailable
from navcore.selection.base import SELECTORS, make_selection, shortest_index
from navcore.types import Selection, SelectionRequest


@SELECTORS.register("shortest")
class ShortestSelector:
    """Take the shortest candidate (the first one on ties)."""

    name = "shortest"

    def select(self, request: SelectionRequest) -> Selection:
        if not request.candidates:
            raise SelectorUnavailable("no candidates to choose from")
        k = shortest_index(request.candidates)
        lengths = [c.length for c in request.candidates]
        others = sorted(set(range(len(lengths))) - {k})
        rationale = f"Path {k + 1} is the shortest at {lengths[k]:.1f} m"
        if others:
            rationale += f" (the others are {min(lengths[i] for i in others):.1f} m or longer)."
        else:
            rationale += "."
        return make_selection(
            request,
            k,
            source="builtin",
            selector=self.name,
            rationale=rationale,
            descriptions=tuple(f"Path {i + 1} is {n:.1f} m long." for i, n in enumerate(lengths)),
        )
