"""The social selector's words: per-path descriptions and a one-sentence reason, built
from its scores the way a VLM answers the paper's prompt ("Descriptions for each path",
"Analysis and reason to choose")."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navcore.selection.situations import InferredZone
from navcore.types import FloatArray


@dataclass(frozen=True)
class SocialScores:
    """Per-candidate terms of the social cost."""

    zones: tuple[InferredZone, ...]
    intrusion: FloatArray
    """(C, Z) metres of each candidate's swept footprint inside each zone [m]"""
    crowding: FloatArray
    """(C,) weighted metres within personal space [m]"""
    contact: FloatArray
    """(C,) metres driven touching someone [m]"""
    min_gap: FloatArray
    """(C,) smallest gap from the footprint's side to a person's body [m] (inf: nobody)"""
    lengths: FloatArray
    """(C,) [m]"""
    total: FloatArray
    """(C,) cost (lower is better)"""


def _paths(labels: list[int]) -> str:
    """'path 2', 'paths 1 and 2', 'paths 1, 2 and 4'."""
    if len(labels) == 1:
        return f"path {labels[0]}"
    return "paths " + ", ".join(map(str, labels[:-1])) + f" and {labels[-1]}"


def crossed(sc: SocialScores, i: int, mention: float) -> list[str]:
    """Labels of the situations candidate ``i`` enters by more than ``mention`` metres."""
    labels: list[str] = []
    for z in np.flatnonzero(sc.intrusion[i] > mention):
        if sc.zones[z].label not in labels:
            labels.append(sc.zones[z].label)
    return labels


def describe_path(sc: SocialScores, i: int, mention: float) -> str:
    """One line about candidate ``i``."""
    entered = crossed(sc, i, mention)
    gap = sc.min_gap[i]
    near = f"; closest person {max(gap, 0.0):.1f} m" if np.isfinite(gap) else ""
    what = (
        "passes through " + " and ".join(entered) if entered else "keeps out of every social zone"
    )
    return f"Path {i + 1} ({sc.lengths[i]:.1f} m) {what}{near}."


def explain_choice(sc: SocialScores, k: int, mention: float) -> str:
    """One sentence on why candidate ``k`` was chosen."""
    mine = crossed(sc, k, mention)
    avoided: list[str] = []
    by: dict[str, list[int]] = {}
    for i in range(len(sc.lengths)):
        if i == k:
            continue
        for label in crossed(sc, i, mention):
            if label not in mine:
                by.setdefault(label, []).append(i + 1)
                if label not in avoided:
                    avoided.append(label)
    extra = sc.lengths[k] - sc.lengths.min()
    longer = f", only {extra:.1f} m longer than the shortest" if extra > 0.1 else ""
    if not sc.zones and not np.isfinite(sc.min_gap).any():
        if extra <= 0.1:
            return f"Path {k + 1} is the shortest and nobody is near it."
        return f"Path {k + 1} continues the current path and nobody is near it."
    gap = sc.min_gap[k]
    if not np.isfinite(gap):
        clear = ""
    elif gap >= 0.3:
        clear = f" and stays {gap:.1f} m from the nearest person"
    else:
        clear = f", although it passes {max(gap, 0.0):.1f} m from a person"

    if not mine:
        if len(avoided) > 2:  # keep it one readable sentence
            crossing = sorted({i for a in avoided for i in by[a]})
            return (
                f"Path {k + 1} keeps out of {avoided[0]}, {avoided[1]} and "
                f"{len(avoided) - 2} more social situation{'s' if len(avoided) > 3 else ''}"
                f"{clear}{longer}, while {_paths(crossing)} would enter at least one."
            )
        if avoided:
            others = "; ".join(f"{_paths(by[a])} would cross {a}" for a in avoided)
            return (
                f"Path {k + 1} keeps out of {' and '.join(avoided)}{clear}{longer}, while {others}."
            )
        return f"Path {k + 1} keeps out of every social zone{clear}{longer}."
    return (
        f"Every path disturbs someone; path {k + 1} intrudes least, only brushing "
        f"{' and '.join(mine)}{clear}."
    )
