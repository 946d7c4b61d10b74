"""The VLM client against a scripted OpenAI-compatible server on loopback."""

from __future__ import annotations

import asyncio
import json
import socket
from typing import Any

import numpy as np
import pytest

from navcore.errors import InvalidAnswer, SelectorUnavailable
from navcore.selection import (
    VLMClient,
    VLMClientOptions,
    answer_schema,
    decode_data_url,
    decode_jpeg,
    encode_jpeg,
)

from .fake_server import FakeServer, Reply
from .test_parser import SHAPES

ANSWER = '{"Descriptions for each path": "Path 1: a; Path 2: b", "Chosen Path": 2, "Analysis and reason to choose": "b is polite"}'


def image() -> np.ndarray:
    """A smooth test card (JPEG keeps it within a few grey levels)."""
    v, u = np.mgrid[0:60, 0:80]
    img = np.stack([u * 3, v * 4, np.full_like(u, 90)], axis=-1).astype(np.uint8)
    img[16:32, 16:48] = (255, 0, 0)
    return img


def client(server: FakeServer, **kw: Any) -> VLMClient:
    opts = {"base_url": server.base_url, "model": "test-model", "timeout": 2.0, "backoff": 0.01}
    return VLMClient(VLMClientOptions(**{**opts, **kw}))


def ask(c: VLMClient, jpeg: bytes | None = None, prompt: str = "pick one", n: int = 3):
    return asyncio.run(c.complete(jpeg if jpeg is not None else encode_jpeg(image()), prompt, n))


def keys_anywhere(obj: Any) -> set[str]:
    if isinstance(obj, dict):
        return set(obj) | {k for v in obj.values() for k in keys_anywhere(v)}
    if isinstance(obj, list):
        return {k for v in obj for k in keys_anywhere(v)}
    return set()


def test_the_request_carries_image_prompt_and_schema(server: FakeServer) -> None:
    server.reset(Reply(ANSWER))
    img = image()
    jpeg = encode_jpeg(img)
    answer = ask(client(server, api_key="secret", max_tokens=300), jpeg, "Choose one of 3 paths.")
    assert answer.index == 1 and answer.rationale == "b is polite"
    assert answer.descriptions == ("a", "b", "")
    assert answer.latency > 0
    (req,) = server.received
    assert req.path == "/v1/chat/completions"
    assert req.headers["authorization"] == "Bearer secret"
    body = req.body
    assert body["model"] == "test-model"
    assert body["temperature"] == 0.0 and body["max_tokens"] == 300
    (message,) = body["messages"]
    assert message["role"] == "user"
    kinds = [part["type"] for part in message["content"]]
    assert kinds == ["image_url", "text"]
    url = message["content"][0]["image_url"]["url"]
    assert url.startswith("data:image/jpeg;base64,")
    sent = decode_data_url(url)
    assert sent == jpeg
    decoded = decode_jpeg(sent)
    assert decoded.shape == img.shape
    assert np.abs(decoded.astype(int) - img.astype(int)).mean() < 4
    assert message["content"][1]["text"] == "Choose one of 3 paths."
    rf = body["response_format"]
    assert rf["type"] == "json_schema"
    assert rf["json_schema"]["schema"] == answer_schema(3)
    assert rf["json_schema"]["strict"] is True and rf["json_schema"]["name"]
    assert "guided_json" not in keys_anywhere(body)
    assert "structured_outputs" not in body


def test_vllm_structured_outputs_can_be_sent_too_but_never_guided_json(server: FakeServer) -> None:
    server.reset(Reply(ANSWER))
    ask(client(server, vllm_structured_outputs=True), n=4)
    body = server.received[0].body
    assert body["structured_outputs"] == {"json": answer_schema(4)}
    assert body["response_format"]["json_schema"]["schema"] == answer_schema(4)
    assert not {"guided_json", "guided_decoding_backend"} & keys_anywhere(body)


def test_no_api_key_no_authorization_and_schema_can_be_off(server: FakeServer) -> None:
    server.reset(Reply(ANSWER))
    ask(client(server, structured_output=False))
    req = server.received[0]
    assert "authorization" not in req.headers
    assert "response_format" not in req.body


@pytest.mark.parametrize("name", list(SHAPES))
def test_every_answer_shape_from_the_server(server: FakeServer, name: str) -> None:
    text, expected = SHAPES[name]
    server.reset(Reply(text))
    answer = ask(client(server))
    assert answer.index == expected and answer.raw == text


def test_content_given_as_parts_is_joined(server: FakeServer) -> None:
    body = {
        "choices": [
            {
                "message": {
                    "role": "assistant",
                    "content": [
                        {"type": "text", "text": '{"Chosen Path": '},
                        {"type": "text", "text": "3}"},
                    ],
                }
            }
        ]
    }
    server.reset(Reply(body=json.dumps(body)))
    assert ask(client(server)).index == 2


def test_a_slow_server_times_out_retries_then_is_unavailable(server: FakeServer) -> None:
    server.reset(*[Reply(ANSWER, delay=0.6)] * 3)
    with pytest.raises(SelectorUnavailable, match="3 attempt"):
        ask(client(server, timeout=0.2, retries=2))
    assert len(server.received) == 3


def test_server_errors_are_retried_until_an_answer(server: FakeServer) -> None:
    server.reset(Reply(status=500), Reply(status=503), Reply(ANSWER))
    answer = ask(client(server, retries=2))
    assert answer.index == 1
    assert len(server.received) == 3


def test_server_errors_beyond_the_retries_are_unavailable(server: FakeServer) -> None:
    server.reset(Reply(status=500), Reply(status=502))
    with pytest.raises(SelectorUnavailable, match="HTTP 502"):
        ask(client(server, retries=1))
    assert len(server.received) == 2


def test_client_errors_are_not_retried(server: FakeServer) -> None:
    server.reset(Reply(status=400), Reply(ANSWER))
    with pytest.raises(SelectorUnavailable, match=r"HTTP 400.*not retried"):
        ask(client(server, retries=3))
    assert len(server.received) == 1


def test_an_invalid_answer_is_not_retried(server: FakeServer) -> None:
    server.reset(Reply('{"Chosen Path": 7}'), Reply(ANSWER))
    with pytest.raises(InvalidAnswer, match="not one of the 3"):
        ask(client(server))
    assert len(server.received) == 1


def test_a_body_that_is_no_chat_completion_is_an_invalid_answer(server: FakeServer) -> None:
    server.reset(Reply(body="<html>proxy error</html>"))
    with pytest.raises(InvalidAnswer, match="not a chat completion"):
        ask(client(server))
    server.reset(
        Reply(body=json.dumps({"choices": [{"message": {"content": None, "refusal": "no"}}]}))
    )
    with pytest.raises(InvalidAnswer, match="refusal"):
        ask(client(server))


def test_nothing_listening_is_unavailable_after_retries() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again when the block ends: nothing listens
    c = VLMClient(VLMClientOptions(base_url=f"http://127.0.0.1:{port}/v1", retries=2, backoff=0.01))
    with pytest.raises(SelectorUnavailable, match="3 attempt"):
        asyncio.run(c.complete(encode_jpeg(image()), "p", 3))
