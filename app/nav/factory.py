"""Building what the nav service runs: simulator backends and navigation stacks.

``SimFactory`` is the default: scenarios come from ``navcore.world``, the backend is
``SimBackend`` and the stack is ``NavStack.from_config`` on the server's config file merged
with the request's sections. Requests may only name listed scenarios (never a path).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

from app.nav.commands import InvalidCommand


class NavFactory(Protocol):
    def scenarios(self) -> list[tuple[str, str]]:
        """(name, one-line description) of each loadable scenario."""
        ...

    def selectors(self) -> list[str]: ...

    def backend(self, scenario: str, seed: int) -> Any:
        """A Backend (with ``.sim`` for simulators) on a fresh episode."""
        ...

    def stack(self, config: Mapping[str, Any] | None, selector: str | None) -> Any:
        """A NavStack; ``config`` holds sections merged over the server's config."""
        ...


class SimFactory:
    def __init__(self, config_file: str | Path | None = None, *, sim_config: Any = None):
        from navcore.config import load_config

        self.base_config = load_config(config_file)
        self.sim_config = sim_config
        self._scenarios: list[tuple[str, str]] | None = None

    def scenarios(self) -> list[tuple[str, str]]:
        if self._scenarios is None:
            from navcore.world import list_scenarios

            self._scenarios = [(str(n), str(d)) for n, d in list_scenarios()]
        return list(self._scenarios)

    def selectors(self) -> list[str]:
        from navcore.selection import SELECTORS

        return sorted(SELECTORS.names())

    def check_scenario(self, scenario: str) -> None:
        names = [n for n, _ in self.scenarios()]
        if scenario not in names:
            raise InvalidCommand(f"unknown scenario '{scenario}' (known: {', '.join(names)})")

    def backend(self, scenario: str, seed: int) -> Any:
        from navcore.backends.sim import SimBackend

        self.check_scenario(scenario)
        return SimBackend(scenario, seed=seed, sim_config=self.sim_config)

    def stack(self, config: Mapping[str, Any] | None, selector: str | None) -> Any:
        from navcore.config import merge_config
        from navcore.errors import ConfigError
        from navcore.pipeline import NavStack

        if selector is not None and selector not in self.selectors():
            raise InvalidCommand(
                f"unknown selector '{selector}' (known: {', '.join(self.selectors())})"
            )
        try:
            cfg = copy.deepcopy(self.base_config)
            if config:
                cfg = merge_config(cfg, config, source="<request config>")
            return NavStack.from_config(cfg, selector=selector)
        except ConfigError as exc:
            raise InvalidCommand(str(exc)) from None
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidCommand(f"invalid config: {exc}") from None
