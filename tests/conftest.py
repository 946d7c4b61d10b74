"""Settings for the whole test session."""

from __future__ import annotations

import os

# Apps started inside the test process must not freeze its heap (``app.core.runtime``):
# every earlier test's garbage cycles would then be kept for good. The server started as
# its own process (tests/app/test_serve_process.py) freezes, as shipped.
os.environ.setdefault("ETIQUETTE_GC_FREEZE", "false")
