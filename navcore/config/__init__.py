"""The navigation stack's configuration file: load, merge with the defaults, validate.

A config file is YAML with one section per stage (``perception``, ``prediction``,
``costmap``, ``planner``, ``selection``, ``controller``) plus ``stack``. Each stage section
names its implementation in ``plugin`` and its parameters beside it. A user file is merged
over ``default.yaml``: a stage that keeps the default plugin keeps the default parameters
it does not mention; a stage that names another plugin starts from that plugin's own
defaults.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from navcore.errors import ConfigError

STAGES = ("perception", "prediction", "costmap", "planner", "controller")
SECTIONS = ("stack", *STAGES, "selection")


def default_config() -> dict[str, Any]:
    text = resources.files("navcore.config").joinpath("default.yaml").read_text("utf-8")
    return yaml.safe_load(text)


def _merge_stage(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    if "plugin" in over and over["plugin"] != base.get("plugin"):
        return dict(over)
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _merge_stage(out[k], v)
        else:
            out[k] = v
    return out


def merge_config(base: Mapping[str, Any], over: Mapping[str, Any], *, source: str) -> dict:
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if key not in SECTIONS:
            raise ConfigError(
                f"unknown section (known: {', '.join(SECTIONS)})", source=source, field=key
            )
        if isinstance(value, str) and key in STAGES:
            value = {"plugin": value}
        if not isinstance(value, Mapping):
            raise ConfigError("expected a mapping", source=source, field=key)
        out[key] = _merge_stage(out.get(key, {}), value)
    return out


def load_config(config: str | Path | Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The merged configuration from a file path, a mapping, or None (the defaults)."""
    base = default_config()
    if config is None:
        return base
    if isinstance(config, Mapping):
        return merge_config(base, config, source="<config>")
    path = Path(config)
    try:
        text = path.read_text("utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read config file ({exc.strerror})", source=str(path)) from None
    try:
        data = yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"not valid YAML: {exc}", source=str(path)) from None
    if not isinstance(data, Mapping):
        raise ConfigError("top level must be a mapping of sections", source=str(path))
    return merge_config(base, data, source=str(path))


@dataclass(frozen=True)
class StackOptions:
    rate: float = 10.0
    """control rate [Hz]"""
    plan_rate: float = 2.0
    """replanning rate [Hz]"""
    goal_tolerance: float = 0.4
    """[m]; inside the metrics' 0.5 m so that odometry drift never leaves a goal the
    stack thinks reached short of the scored tolerance"""
    ground_truth_people: bool = False
    """ablation: take people from the simulator's ground truth"""


@dataclass(frozen=True)
class SelectionOptions:
    selector: Mapping[str, Any] = field(default_factory=lambda: {"plugin": "social"})
    fallback: tuple[str, ...] = ("social", "shortest")
    reselect_period: float = 1.0
    """ask again this long after an answer [s]"""
    simulated_latency: float = 0.0
    """latency applied to built-in selectors in simulated time [s]"""
    skip_when_nobody: bool = True
    max_image_age: float = 0.6
    """the newest camera image usable for a request [s]"""
    clock: str = "simulated"
    """'simulated' (honour latency in the stack's clock) or 'realtime'"""
