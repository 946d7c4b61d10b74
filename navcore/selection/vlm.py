"""The "vlm" selector: the paper's VLM-informed path selection over an OpenAI-compatible
server (the fine-tuned Qwen2.5-VL 7B served by vLLM in the paper).

The annotated image (``request.image``; drawn here from ``request.raw_image`` when the
caller did not draw it) goes to the model with the prompt for the number of candidates;
the teacher prompt's depth view can be added side by side or blended. ``select`` blocks:
it runs the async client on its own event loop (``asyncio.run``), or, when called from a
thread whose loop is already running, on a helper thread. Use ``aselect`` from async code.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
from collections.abc import Coroutine
from dataclasses import dataclass, fields
from typing import Any, TypeVar

import cv2
import numpy as np

from navcore.errors import SelectorUnavailable
from navcore.selection.base import SELECTORS, make_selection
from navcore.selection.client import VLMClient, VLMClientOptions
from navcore.selection.drawing import depth_overlay, draw_candidates
from navcore.selection.encoding import encode_jpeg
from navcore.selection.parser import ParsedAnswer
from navcore.selection.prompts import render_prompt
from navcore.types import Selection, SelectionRequest, UInt8Array

T = TypeVar("T")


@dataclass(frozen=True)
class VLMSelectorOptions(VLMClientOptions):
    prompt: str = "inference"
    """'inference' (short), 'teacher' (the paper's labelling prompt) or a .txt template"""
    depth: str = "none"
    """add the depth view: 'none', 'side' (side by side) or 'blend'"""
    max_depth: float = 10.0
    """depth shown as 0 (the furthest) from this range on [m]"""
    jpeg_quality: int = 90
    image_width: int = 0
    """resize the image sent to this width [px] (0: as taken)"""


def _run(coro: Coroutine[Any, Any, T]) -> T:
    """Run a coroutine to completion from synchronous code, whatever the calling thread."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return asyncio.run(coro)
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        return pool.submit(asyncio.run, coro).result()


@SELECTORS.register("vlm", options=VLMSelectorOptions)
class VLMSelector:
    """Ask a vision-language model which numbered path to take."""

    name = "vlm"

    def __init__(self, options: VLMSelectorOptions | None = None) -> None:
        self.options = options or VLMSelectorOptions()
        if self.options.depth not in ("none", "side", "blend"):
            raise ValueError(f"depth must be 'none', 'side' or 'blend', not {self.options.depth!r}")
        render_prompt(self.options.prompt, 1)  # fail at construction on a bad prompt
        client_fields = {f.name: getattr(self.options, f.name) for f in fields(VLMClientOptions)}
        self.client = VLMClient(VLMClientOptions(**client_fields))

    def prompt_image(self, request: SelectionRequest) -> UInt8Array:
        """The image sent for ``request``: annotated, with the depth view if configured."""
        image = request.image
        if image is None and request.raw_image is not None and request.camera is not None:
            image, _ = draw_candidates(
                request.raw_image, request.candidates, request.camera, request.robot.matrix4()
            )
        if image is None:
            raise SelectorUnavailable("the vlm selector needs an image; the request has none")
        if self.options.depth != "none" and request.depth is not None:
            image = depth_overlay(
                image, request.depth, mode=self.options.depth, max_depth=self.options.max_depth
            )
        w = self.options.image_width
        if w > 0 and image.shape[1] != w:
            h = max(1, round(image.shape[0] * w / image.shape[1]))
            image = np.asarray(cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA), np.uint8)
        return image

    async def ask(self, request: SelectionRequest) -> ParsedAnswer:
        """The model's parsed answer for ``request`` (async)."""
        n = len(request.candidates)
        if n == 0:
            raise SelectorUnavailable("no candidates to choose from")
        jpeg = encode_jpeg(self.prompt_image(request), quality=self.options.jpeg_quality)
        return await self.client.complete(jpeg, render_prompt(self.options.prompt, n), n)

    def _selection(self, request: SelectionRequest, answer: ParsedAnswer) -> Selection:
        return make_selection(
            request,
            answer.index,
            source="model",
            selector=self.name,
            rationale=answer.rationale,
            descriptions=answer.descriptions if any(answer.descriptions) else (),
            latency=answer.latency,
            raw=answer.raw,
        )

    async def aselect(self, request: SelectionRequest) -> Selection:
        return self._selection(request, await self.ask(request))

    def select(self, request: SelectionRequest) -> Selection:
        return _run(self.aselect(request))
