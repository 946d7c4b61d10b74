"""Image encoding for the VLM request: RGB -> JPEG bytes -> a base64 ``data:`` URL, the
form OpenAI-compatible servers (vLLM, Ollama, OpenAI) take in an ``image_url`` part."""

from __future__ import annotations

import base64

import cv2
import numpy as np

from navcore.types import UInt8Array


def encode_jpeg(image: UInt8Array, *, quality: int = 90) -> bytes:
    """JPEG bytes of an (H, W, 3) uint8 RGB image (quality 1..100)."""
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise ValueError(f"expected an (H, W, 3) uint8 RGB image, got {img.shape} {img.dtype}")
    ok, buf = cv2.imencode(
        ".jpg", cv2.cvtColor(img, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(quality)]
    )
    if not ok:
        raise ValueError("JPEG encoding failed")
    return buf.tobytes()


def decode_jpeg(data: bytes) -> UInt8Array:
    """(H, W, 3) uint8 RGB image from JPEG (or PNG) bytes."""
    bgr = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ValueError("not a decodable image")
    return np.asarray(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), dtype=np.uint8)


def jpeg_data_url(jpeg: bytes) -> str:
    """``data:image/jpeg;base64,...`` for JPEG bytes."""
    return "data:image/jpeg;base64," + base64.b64encode(jpeg).decode("ascii")


def image_data_url(image: UInt8Array, *, quality: int = 90) -> str:
    """The data URL of an (H, W, 3) uint8 RGB image, JPEG-encoded."""
    return jpeg_data_url(encode_jpeg(image, quality=quality))


def decode_data_url(url: str) -> bytes:
    """The bytes inside a base64 ``data:`` URL."""
    head, sep, payload = url.partition(",")
    if not sep or not head.startswith("data:") or not head.endswith(";base64"):
        raise ValueError("not a base64 data URL")
    return base64.b64decode(payload, validate=True)
