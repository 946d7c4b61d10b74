"""Parse what a VLM really answers into a path choice.

The paper asks for ``{'Descriptions for each path': <text>, 'Chosen Path': <number>,
'Analysis and reason to choose': <text>}``. Models return that as JSON, as a Python dict
with single quotes, inside a code fence, with prose around it, with keys in another case
or spelling, with the number as a string ("2", "Path 2"), or with the template's values
left unquoted. The parser tries, in order:

1. every balanced ``{...}`` object in the text (code fences stripped), read as JSON, then
   with ``ast.literal_eval`` (Python literals), searching nested dicts for the keys;
2. the keys themselves: the text between one recognised key and the next is its value
   (this reads unquoted template-style answers and bare ``Chosen Path: 2`` lines).

A missing, ambiguous or out-of-range choice raises ``InvalidAnswer``: a label outside
1..N is never clamped, and 0 is not read as a 0-based index.
"""

from __future__ import annotations

import ast
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from navcore.errors import InvalidAnswer

_FENCE = re.compile(r"```[a-zA-Z0-9_-]*\s*\n?(.*?)```", re.DOTALL)
_INT = re.compile(r"(?<![\d.])-?\d+(?:\.0+)?(?!\.?\d)")
_PATH_LABEL = re.compile(
    r"(?:^|[\s;,.(\[{'\"])(?:path|route|option)\s*#?\s*(\d+)\s*[:)\-–—=]", re.I
)


@dataclass(frozen=True)
class ParsedAnswer:
    """A VLM answer read into a choice."""

    index: int
    """chosen candidate, 0-based (the label shown was index + 1)"""
    descriptions: tuple[str, ...]
    """one description per path (empty where the answer gave none for that path)"""
    rationale: str
    raw: str
    """the text as the model returned it"""
    latency: float = 0.0
    """request to answer [s] (set by the client)"""
    descriptions_text: str = ""
    """the descriptions as the model wrote them, before splitting per path"""


def _kind(key: str) -> str | None:
    """Which answer field a key names: 'choice', 'descriptions', 'reason' or None."""
    if re.search(r"\d", str(key)):
        return None  # "Path 1" is a path's own entry, not a field
    k = re.sub(r"[^a-z]", "", str(key).lower())
    if any(w in k for w in ("reason", "analysis", "rationale", "explan", "justif")):
        return "reason"
    if k.startswith("desc") or "description" in k:
        return "descriptions"
    if "chosen" in k or "select" in k or k in ("choice", "path", "answer", "chosenpath", "pick"):
        return "choice"
    return None


def _label(value: Any, raw: str) -> int:
    """The 1-based label a choice value names."""
    if isinstance(value, bool):
        raise InvalidAnswer(f"the chosen path is a boolean ({value!r})", raw=raw)
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if value.is_integer():
            return int(value)
        raise InvalidAnswer(f"the chosen path {value!r} is not a whole number", raw=raw)
    if isinstance(value, (list, tuple)) and len(value) == 1:
        return _label(value[0], raw)
    if isinstance(value, str):
        numbers = {int(float(m)) for m in _INT.findall(value)}
        if len(numbers) == 1:
            return numbers.pop()
        if not numbers:
            raise InvalidAnswer(f"the chosen path {value!r} names no number", raw=raw)
        raise InvalidAnswer(f"the chosen path {value!r} names several numbers", raw=raw)
    raise InvalidAnswer(f"the chosen path {value!r} is not a number", raw=raw)


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, str):
        return value.strip()
    if isinstance(value, Mapping):
        return "; ".join(f"{k}: {_text(v)}" for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return " ".join(_text(v) for v in value)
    return str(value)


def _split_descriptions(value: Any, num_paths: int) -> tuple[str, ...]:
    """Per-path descriptions from a dict, a list or a 'Path 1: ...; Path 2: ...' text."""
    out = [""] * num_paths
    if isinstance(value, Mapping):
        for key, text in value.items():
            numbers = _INT.findall(str(key))
            if len(numbers) == 1 and 1 <= int(float(numbers[0])) <= num_paths:
                out[int(float(numbers[0])) - 1] = _text(text)
        return tuple(out)
    if isinstance(value, (list, tuple)):
        for i, text in enumerate(value[:num_paths]):
            out[i] = _text(text)
        return tuple(out)
    text = _text(value)
    marks = list(_PATH_LABEL.finditer(text))
    for j, m in enumerate(marks):
        label = int(m.group(1))
        stop = marks[j + 1].start() + 1 if j + 1 < len(marks) else len(text)
        if 1 <= label <= num_paths and not out[label - 1]:
            out[label - 1] = text[m.end() : stop].strip(" \t\n;,'\"")
    return tuple(out)


def _objects(text: str) -> list[str]:
    """Balanced {...} substrings (outermost first), skipping braces inside quotes."""
    found: list[str] = []
    i = 0
    while True:
        start = text.find("{", i)
        if start < 0:
            return found
        depth, quote, j = 0, "", start
        while j < len(text):
            ch = text[j]
            if quote:
                if ch == "\\":
                    j += 1
                elif ch == quote:
                    quote = ""
            elif ch in "\"'" and _opens_string(text, j):
                quote = ch
            elif ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0:
                    found.append(text[start : j + 1])
                    break
            j += 1
        i = start + 1


def _opens_string(text: str, j: int) -> bool:
    """Whether a quote at ``j`` opens a string (not an apostrophe inside a word)."""
    if text[j] == '"':
        return True
    before = text[j - 1] if j > 0 else " "
    return not before.isalnum()


def _load(obj: str) -> Any:
    for loader in (json.loads, ast.literal_eval):
        try:
            return loader(obj)
        except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
            continue
    # curly quotes and trailing commas are the common near-misses
    fixed = obj.translate({0x2018: "'", 0x2019: "'", 0x201C: '"', 0x201D: '"'})
    fixed = re.sub(r",\s*([}\]])", r"\1", fixed)
    if fixed != obj:
        return _load(fixed)
    return None


def _find_fields(value: Any) -> dict[str, Any] | None:
    """The answer fields of a dict, searching nested dicts breadth-first."""
    queue = [value]
    while queue:
        item = queue.pop(0)
        if not isinstance(item, Mapping):
            continue
        fields: dict[str, Any] = {}
        for key, v in item.items():
            kind = _kind(key)
            if kind == "choice" and isinstance(v, Mapping):
                continue  # e.g. {"answer": {...}}: the fields are inside
            if kind is not None and kind not in fields:
                fields[kind] = v
        if "choice" in fields:
            per_path = {k: v for k, v in item.items() if re.fullmatch(r"\D*\d+\D*", str(k))}
            if "descriptions" not in fields and per_path:
                fields["descriptions"] = per_path  # {"Path 1": ..., "Path 2": ...}
            return fields
        queue.extend(v for v in item.values() if isinstance(v, Mapping))
    return None


_KEY_LINE = re.compile(
    r"""["'*]*\s*(descriptions?\s+(?:for|of)\s+(?:each|every|all)\s+paths?|path\s+descriptions?
    |descriptions?|chosen[\s_-]*path|selected[\s_-]*path|chosen|choice
    |analysis\s+and\s+reasons?\s+(?:to|for)\s+(?:choose|choosing|choice)|analysis|reason(?:ing)?
    |rationale)\s*["'*]*\s*[:=]""",
    re.I | re.X,
)


def _fields_from_keys(text: str) -> dict[str, Any] | None:
    """Fields read as 'key: value' spans, for answers that are not a literal."""
    marks = list(_KEY_LINE.finditer(text))
    fields: dict[str, Any] = {}
    for j, m in enumerate(marks):
        kind = _kind(m.group(1))
        stop = marks[j + 1].start() if j + 1 < len(marks) else len(text)
        value = text[m.end() : stop].strip().rstrip(",}").strip().strip("'\"").strip()
        if kind is None or kind in fields:
            continue
        if kind == "choice":
            # the choice is the first number after the key, e.g. "Chosen Path: 2 (left)"
            first = re.match(
                r"[\s'\"*#]*(?:path|route|option)?\s*#?\s*(-?\d+(?:\.0+)?)\b", value, re.I
            )
            value = first.group(1) if first else value.splitlines()[0] if value else ""
        fields[kind] = value
    return fields if "choice" in fields else None


def parse_answer(text: str, num_paths: int) -> ParsedAnswer:
    """Read a model's answer for ``num_paths`` candidates; raises ``InvalidAnswer``."""
    if num_paths < 1:
        raise ValueError(f"need at least one path, got {num_paths}")
    raw = text if isinstance(text, str) else str(text)
    if not raw.strip():
        raise InvalidAnswer("the answer is empty", raw=raw)
    fenced = _FENCE.findall(raw)
    sources = [*fenced, raw] if fenced else [raw]
    fields: dict[str, Any] | None = None
    for source in sources:
        for obj in _objects(source):
            fields = _find_fields(_load(obj))
            if fields is not None:
                break
        if fields is not None:
            break
    if fields is None:
        fields = _fields_from_keys(raw)
    if fields is None:
        raise InvalidAnswer("the answer names no chosen path", raw=raw)
    label = _label(fields["choice"], raw)
    if not 1 <= label <= num_paths:
        raise InvalidAnswer(
            f"the chosen path {label} is not one of the {num_paths} paths (1..{num_paths})",
            raw=raw,
        )
    descriptions = fields.get("descriptions")
    return ParsedAnswer(
        index=label - 1,
        descriptions=_split_descriptions(descriptions, num_paths),
        rationale=_text(fields.get("reason")),
        raw=raw,
        descriptions_text=_text(descriptions),
    )
