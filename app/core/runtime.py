"""Process-wide settings of the interpreter for the server's long-running processes.

The garbage collector's full (generation 2) collections walk every tracked object. After
start the API process holds about 130,000 of them (FastAPI, SQLAlchemy, pydantic schemas)
and the nav process several times more (torch, the stack), so one full collection takes
80 to 100 ms on the reference machine: every request in flight waits that long, and a
tick that falls into it is late. One comes whenever the objects that survived younger
collections since the last one reach a quarter of the long-lived ones, so a server that
runs for hours keeps meeting them. ``freeze_heap`` collects once and moves what survives
start-up into the permanent generation, which collections skip (a full collection then
takes well under a millisecond); later cycles are collected as before.
"""

from __future__ import annotations

import gc
import logging

log = logging.getLogger(__name__)


def freeze_heap() -> int:
    """Collect, then exclude every object alive now from future collections; returns
    how many objects are frozen (keep it: ``gc.get_freeze_count()`` walks the whole frozen
    list, about 15 ms for the API process's on the reference machine)."""
    gc.collect()
    gc.freeze()
    count = gc.get_freeze_count()
    log.debug("garbage collector: %d start-up objects frozen", count)
    return count
