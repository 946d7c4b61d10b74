"""Operator authentication: a bearer token compared in constant time, and loopback checks.

Writing endpoints need ``Authorization: Bearer <ETIQUETTE_OPERATOR_TOKEN>``; reading is
open to loopback clients and needs the token from anywhere else. With no token configured
(development only, and the server then listens on loopback only) loopback clients may
write too.
"""

from __future__ import annotations

import hmac

from app.core.config import is_loopback_host


def token_matches(given: str | None, expected: str | None) -> bool:
    """Constant-time comparison of a presented token with the configured one."""
    if given is None or expected is None:
        return False
    return hmac.compare_digest(given.encode("utf-8"), expected.encode("utf-8"))


def bearer_token(authorization: str | None) -> str | None:
    """The token of an ``Authorization: Bearer <token>`` header, or None."""
    if not authorization:
        return None
    scheme, _, token = authorization.partition(" ")
    if scheme.lower() != "bearer" or not token.strip():
        return None
    return token.strip()


def client_is_loopback(host: str | None) -> bool:
    return host is not None and is_loopback_host(host)
