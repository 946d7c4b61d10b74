"""``etiquette scenarios``: list the shipped simulator scenarios."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "scenarios",
        help="list the simulator scenarios",
        description="List the shipped scenarios with a one-line description each.",
    )
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from app.commands.common import fail
    from navcore.errors import NavError
    from navcore.world import list_scenarios

    try:
        rows = list_scenarios()
    except NavError as exc:
        return fail(exc)
    width = max((len(name) for name, _ in rows), default=0)
    for name, description in rows:
        print(f"{name:<{width}}  {description}")
    return 0
