"""Name -> implementation registries, so a stage is swapped by config, not by code.

Each stage subpackage owns one ``Registry`` (``PLANNERS``, ``SELECTORS``...) and registers
its implementations with the decorator; ``build`` turns a config mapping such as
``{"plugin": "multipath", "anchors": 40}`` into an instance, checking the parameters
against the implementation's options dataclass.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any, Generic, TypeVar

from navcore.errors import ConfigError

T = TypeVar("T")


@dataclasses.dataclass(frozen=True)
class _Entry:
    factory: Callable[..., Any]
    options: type | None


class Registry(Generic[T]):
    """Maps plugin names to factories taking one options dataclass (or none)."""

    def __init__(self, stage: str) -> None:
        self.stage = stage
        self._entries: dict[str, _Entry] = {}

    def register(
        self, name: str, *, options: type | None = None
    ) -> Callable[[Callable[..., T]], Callable[..., T]]:
        def deco(factory: Callable[..., T]) -> Callable[..., T]:
            if name in self._entries:
                raise ValueError(f"{self.stage} '{name}' is registered twice")
            self._entries[name] = _Entry(factory, options)
            return factory

        return deco

    def names(self) -> list[str]:
        return sorted(self._entries)

    def options_type(self, name: str) -> type | None:
        return self._get(name).options

    def _get(self, name: str) -> _Entry:
        try:
            return self._entries[name]
        except KeyError:
            known = ", ".join(self.names()) or "none"
            raise ConfigError(
                f"unknown {self.stage} '{name}' (known: {known})", field=f"{self.stage}.plugin"
            ) from None

    def build(self, config: Mapping[str, Any] | str, **extra: Any) -> T:
        """Instantiate from ``{"plugin": name, **params}`` or a bare name."""
        if isinstance(config, str):
            config = {"plugin": config}
        params = dict(config)
        name = params.pop("plugin", None)
        if not isinstance(name, str):
            raise ConfigError(f"{self.stage} needs a 'plugin' name", field=f"{self.stage}.plugin")
        entry = self._get(name)
        if entry.options is None:
            if params:
                raise ConfigError(
                    f"{self.stage} '{name}' takes no parameters, got {sorted(params)}",
                    field=self.stage,
                )
            return entry.factory(**extra)
        opts = make_options(entry.options, params, where=f"{self.stage}.{name}")
        return entry.factory(opts, **extra)


def make_options(cls: type, params: Mapping[str, Any], *, where: str) -> Any:
    """Build an options dataclass from a mapping, refusing unknown keys and bad types."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise ConfigError(f"unknown parameter(s) {unknown}; known: {sorted(fields)}", field=where)
    kwargs: dict[str, Any] = {}
    for key, value in params.items():
        default = fields[key].default
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ConfigError(f"expected true/false, got {value!r}", field=f"{where}.{key}")
        if isinstance(default, (int, float)) and not isinstance(default, bool):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"expected a number, got {value!r}", field=f"{where}.{key}")
            value = type(default)(value) if isinstance(default, float) else value
        if isinstance(default, tuple) and isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(str(exc), field=where) from exc
