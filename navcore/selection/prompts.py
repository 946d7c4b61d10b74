"""Prompts for the VLM selector, kept as data files in ``prompts/`` and templated with the
number of paths, plus the JSON schema of the answer they ask for.

``teacher`` is the paper's labelling prompt for a large model, verbatim (it mentions a
depth image, so send it with a depth overlay); ``inference`` is a shorter prompt with the
same answer format for the deployed model. Templates use ``str.format`` with the field
``{num_of_path}`` (literal braces doubled), exactly as the paper writes it.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from navcore.errors import ConfigError

DESCRIPTIONS_KEY = "Descriptions for each path"
CHOICE_KEY = "Chosen Path"
REASON_KEY = "Analysis and reason to choose"
ANSWER_KEYS = (DESCRIPTIONS_KEY, CHOICE_KEY, REASON_KEY)
"""the paper's answer keys, in the paper's order"""

BUILTIN_PROMPTS = ("teacher", "inference")


@lru_cache(maxsize=16)
def load_prompt(name: str) -> str:
    """The template text of a built-in prompt ('teacher', 'inference') or of a .txt file."""
    if name in BUILTIN_PROMPTS:
        text = resources.files("navcore.selection").joinpath("prompts", f"{name}.txt").read_text()
    else:
        path = Path(name)
        if not path.is_file():
            raise ConfigError(
                f"no prompt '{name}' (built-in: {', '.join(BUILTIN_PROMPTS)}, or a .txt file)",
                field="selector.prompt",
            )
        text = path.read_text(encoding="utf-8")
    if "{num_of_path}" not in text:
        raise ConfigError("a prompt template must contain {num_of_path}", source=name)
    return text.strip()


def render_prompt(name: str, num_paths: int) -> str:
    """The prompt ``name`` for ``num_paths`` candidate paths."""
    if num_paths < 1:
        raise ValueError(f"need at least one path, got {num_paths}")
    try:
        return load_prompt(name).format(num_of_path=num_paths)
    except (KeyError, IndexError, ValueError) as exc:
        raise ConfigError(f"bad template field {exc}", source=name) from exc


def answer_schema(num_paths: int) -> dict[str, Any]:
    """JSON schema of the paper's answer for ``num_paths`` paths (labels 1..num_paths).

    The choice is an integer ``enum`` rather than minimum/maximum: every structured-output
    backend (OpenAI strict mode, vLLM's xgrammar and guidance, llama.cpp in Ollama)
    enforces an enum.
    """
    return {
        "type": "object",
        "properties": {
            DESCRIPTIONS_KEY: {"type": "string"},
            CHOICE_KEY: {"type": "integer", "enum": list(range(1, num_paths + 1))},
            REASON_KEY: {"type": "string"},
        },
        "required": list(ANSWER_KEYS),
        "additionalProperties": False,
    }
