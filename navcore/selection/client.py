"""An async client for OpenAI-compatible chat completions (vLLM, Ollama, OpenAI, ...).

One request = one user message with two parts: the annotated camera image as a base64
JPEG ``image_url`` (``data:image/jpeg;base64,...``) and the prompt text. The answer is
constrained with ``response_format: {"type": "json_schema", "json_schema": {"name",
"schema", "strict"}}``, the portable form (OpenAI, vLLM, Ollama >= 0.5); vLLM's own
``structured_outputs: {"json": schema}`` can be sent as well. The removed vLLM field
``guided_json`` is never sent.

Connection errors, timeouts and HTTP 5xx are retried with exponential back-off; after the
last attempt, or on any other HTTP error (4xx: the request itself is wrong, retrying will
not help) the client raises ``SelectorUnavailable``. An answer that arrives but names no
valid path raises ``InvalidAnswer`` (from the parser).
"""

from __future__ import annotations

import asyncio
import logging
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from navcore.errors import InvalidAnswer, SelectorUnavailable
from navcore.selection.encoding import jpeg_data_url
from navcore.selection.parser import ParsedAnswer, parse_answer
from navcore.selection.prompts import answer_schema

if TYPE_CHECKING:
    import httpx

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class VLMClientOptions:
    base_url: str = "http://127.0.0.1:8000/v1"
    """the server's OpenAI-compatible root; the client POSTs to {base_url}/chat/completions"""
    model: str = "Qwen/Qwen2.5-VL-7B-Instruct"
    """model name as the server knows it (vLLM: the served model name)"""
    api_key: str = ""
    """sent as 'Authorization: Bearer <api_key>' when not empty"""
    timeout: float = 10.0
    """limit for one attempt, connection to last byte [s]"""
    retries: int = 2
    """further attempts after a connection error, timeout or 5xx"""
    backoff: float = 0.5
    """wait before the first retry, doubled each time [s]"""
    backoff_max: float = 4.0
    """longest wait between attempts [s]"""
    max_tokens: int = 512
    temperature: float = 0.0
    structured_output: bool = True
    """ask for the answer schema with response_format json_schema"""
    strict: bool = True
    """json_schema.strict"""
    vllm_structured_outputs: bool = False
    """also send vLLM's own structured_outputs: {json: schema} (the field that replaced
    guided_json)"""
    schema_name: str = "path_choice"


class VLMClient:
    """Sends one visual prompt and returns the parsed answer."""

    def __init__(
        self,
        options: VLMClientOptions | None = None,
        *,
        transport: httpx.AsyncBaseTransport | None = None,
    ) -> None:
        self.options = options or VLMClientOptions()
        self._transport = transport

    @property
    def url(self) -> str:
        return self.options.base_url.rstrip("/") + "/chat/completions"

    def headers(self) -> dict[str, str]:
        h = {"Content-Type": "application/json"}
        if self.options.api_key:
            h["Authorization"] = f"Bearer {self.options.api_key}"
        return h

    def payload(self, jpeg: bytes, prompt: str, num_paths: int) -> dict[str, Any]:
        """The request body for one image (JPEG bytes) and prompt."""
        o = self.options
        body: dict[str, Any] = {
            "model": o.model,
            "messages": [
                {
                    "role": "user",
                    "content": [
                        {"type": "image_url", "image_url": {"url": jpeg_data_url(jpeg)}},
                        {"type": "text", "text": prompt},
                    ],
                }
            ],
            "temperature": o.temperature,
            "max_tokens": o.max_tokens,
            "stream": False,
        }
        schema = answer_schema(num_paths)
        if o.structured_output:
            body["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": o.schema_name, "schema": schema, "strict": o.strict},
            }
        if o.vllm_structured_outputs:
            body["structured_outputs"] = {"json": schema}
        return body

    async def complete(self, jpeg: bytes, prompt: str, num_paths: int) -> ParsedAnswer:
        """Ask the model; returns the parsed answer with its latency.

        Raises SelectorUnavailable (unreachable, too slow, refused) or InvalidAnswer.
        """
        import httpx  # here, not at module import: a trial with a built-in selector never
        # sends a request, and httpx takes a third of a second to import

        o = self.options
        body = self.payload(jpeg, prompt, num_paths)
        t_start = time.perf_counter()
        attempts = max(1, o.retries + 1)
        last_error = "no attempt was made"
        timeout = httpx.Timeout(o.timeout)
        async with httpx.AsyncClient(timeout=timeout, transport=self._transport) as http:
            for attempt in range(attempts):
                if attempt:
                    delay = min(o.backoff * 2.0 ** (attempt - 1), o.backoff_max)
                    await asyncio.sleep(delay)
                try:
                    response = await asyncio.wait_for(
                        http.post(self.url, json=body, headers=self.headers()), o.timeout
                    )
                except (httpx.TransportError, TimeoutError) as exc:
                    kind = (
                        "timed out"
                        if isinstance(exc, (TimeoutError, httpx.TimeoutException))
                        else "failed"
                    )
                    last_error = f"request to {self.url} {kind}: {type(exc).__name__} {exc}".strip()
                    log.info("VLM attempt %d/%d: %s", attempt + 1, attempts, last_error)
                    continue
                if response.status_code >= 500:
                    last_error = (
                        f"{self.url} answered HTTP {response.status_code}: {_excerpt(response)}"
                    )
                    log.info("VLM attempt %d/%d: %s", attempt + 1, attempts, last_error)
                    continue
                if response.status_code >= 400:
                    raise SelectorUnavailable(
                        f"{self.url} refused the request with HTTP {response.status_code} "
                        f"(not retried): {_excerpt(response)}"
                    )
                text = _content(response)
                answer = parse_answer(text, num_paths)
                return replace(answer, latency=time.perf_counter() - t_start)
        raise SelectorUnavailable(f"no answer after {attempts} attempt(s): {last_error}")


def _excerpt(response: httpx.Response, limit: int = 300) -> str:
    text = response.text.strip().replace("\n", " ")
    return text[:limit] + ("..." if len(text) > limit else "")


def _content(response: httpx.Response) -> str:
    """The assistant's text in a chat-completions response body."""
    try:
        data = response.json()
        message = data["choices"][0]["message"]
    except (ValueError, KeyError, IndexError, TypeError) as exc:
        raise InvalidAnswer(
            f"the server's reply is not a chat completion ({type(exc).__name__})",
            raw=response.text[:2000],
        ) from exc
    content = message.get("content")
    if isinstance(content, list):  # content parts
        content = "".join(p.get("text", "") for p in content if isinstance(p, dict))
    if not content:
        refusal = message.get("refusal")
        raise InvalidAnswer(
            f"the model returned no content{f' (refusal: {refusal})' if refusal else ''}",
            raw=response.text[:2000],
        )
    return str(content)
