"""Annotated selection images on disk, named by the SHA-256 of their PNG bytes.

``DATA_DIR/images/ab/abcdef....png``: the same image stored twice is one file, and a
selection row keeps only the hash.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np


class ImageStore:
    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def path(self, digest: str) -> Path:
        if len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest):
            raise ValueError(f"not a SHA-256 hex digest: {digest!r}")
        return self.root / digest[:2] / f"{digest}.png"

    def put(self, rgb: np.ndarray) -> str:
        """Store an (H, W, 3) uint8 RGB image; returns its content hash."""
        import cv2

        image = np.ascontiguousarray(rgb)
        if image.ndim == 3 and image.shape[2] == 3:
            image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
        ok, buf = cv2.imencode(".png", image)
        if not ok:
            raise ValueError("could not encode the image as PNG")
        data = buf.tobytes()
        digest = hashlib.sha256(data).hexdigest()
        target = self.path(digest)
        if not target.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=target.parent, suffix=".tmp")
            try:
                with os.fdopen(fd, "wb") as fh:
                    fh.write(data)
                os.replace(tmp, target)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
        return digest
