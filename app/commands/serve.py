"""``etiquette serve``: the server (API, live streams, console) on the simulator."""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Any

log = logging.getLogger(__name__)


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "serve",
        help="serve the API and console with the nav loop on the simulator",
        description="Start the server: migrations, the nav loop at 10 Hz on the simulator, "
        "the REST API and live streams under /api, the console at /. Settings come from "
        "ETIQUETTE_* environment variables (and DATABASE_URL); flags override them.",
    )
    p.add_argument("--scenario", help="scenario to load at start (default: the first listed)")
    p.add_argument("--selector", help="selector: vlm, social, shortest, oracle")
    p.add_argument("--config", help="navigation config file (YAML)")
    p.add_argument("--host", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, help="HTTP port (default 8000)")
    p.add_argument("--viser-port", type=int, help="port of the 3D view (default 8080)")
    p.set_defaults(func=run)


def settings_from_args(args: argparse.Namespace) -> Any:
    from app.core.config import Settings

    flags = {
        "SCENARIO": args.scenario,
        "SELECTOR": args.selector,
        "NAV_CONFIG": args.config,
        "HOST": args.host,
        "PORT": args.port,
        "VISER_PORT": args.viser_port,
    }
    return Settings(**{k: v for k, v in flags.items() if v is not None})


def run(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    try:
        settings = settings_from_args(args)
    except ValidationError as exc:
        for err in exc.errors():
            where = ".".join(str(p) for p in err["loc"]) or "settings"
            print(f"etiquette serve: {where}: {err['msg']}", file=sys.stderr)
        return 2
    import uvicorn

    from app.main import create_app

    app = create_app(settings)
    uvicorn.run(app, host=settings.HOST, port=settings.PORT, log_level="info")
    return 0
