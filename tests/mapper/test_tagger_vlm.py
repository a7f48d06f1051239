"""VlmTagger against a local OpenAI-compatible server on 127.0.0.1 that the test scripts reply by reply."""
from __future__ import annotations

import base64
import io
import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest

from mapper._errors import InputError, MapperError
from mapper.segment import (ModelConfigError, VlmAuthError, VlmConfig, VlmReplyError, VlmRequestError, VlmTagger,
                            VlmUnreachableError)
from mapper.segment._vlm import retry_after_seconds

KEY = "sk-test-secret-123"


def chat(content) -> dict:
    return {"status": 200, "json": {"id": "x", "object": "chat.completion",
                                    "choices": [{"index": 0, "message": {"role": "assistant", "content": content}}]}}


class FakeServer:
    """Replies from `script` in order (the last one repeats); records every request."""

    def __init__(self):
        self.script: list[dict] = []
        self.requests: list[dict] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def _reply(self):
                length = int(self.headers.get("Content-Length") or 0)
                body = self.rfile.read(length) if length else b""
                outer.requests.append({"method": self.command, "path": self.path, "headers": dict(self.headers),
                                       "body": json.loads(body) if body else None})
                step = outer.script[min(len(outer.requests) - 1, len(outer.script) - 1)]
                if step.get("sleep_s"):
                    time.sleep(step["sleep_s"])
                payload = step["raw"] if "raw" in step else json.dumps(step.get("json", {})).encode()
                try:
                    self.send_response(step.get("status", 200))
                    for k, v in step.get("headers", {}).items():
                        self.send_header(k, v)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(payload)))
                    self.end_headers()
                    self.wfile.write(payload)
                except (BrokenPipeError, ConnectionResetError):
                    pass              # the client gave up (the time-out test)

            do_GET = do_POST = _reply

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True)
        self.thread.start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server():
    s = FakeServer()
    yield s
    s.close()


def tagger(server, *, sleeps=None, **kw) -> VlmTagger:
    cfg = VlmConfig(base_url=server.url, model="vlm-test", api_key=KEY, **{"backoff_initial_s": 0.5, **kw})
    return VlmTagger(cfg, sleep=(sleeps.append if sleeps is not None else (lambda s: None)), rand=lambda: 1.0)


RGB = np.random.default_rng(0).integers(0, 255, (600, 1000, 3), dtype=np.uint8)


def test_request_carries_the_frame_prompt_model_and_key(server):
    server.script = [chat('["Chair", "table"]')]
    assert tagger(server, max_image_side=500).tag(RGB) == ["chair", "table"]
    (req,) = server.requests
    assert req["method"] == "POST" and req["path"] == "/v1/chat/completions"
    assert req["headers"]["Authorization"] == f"Bearer {KEY}"
    body = req["body"]
    assert body["model"] == "vlm-test"
    text, image = body["messages"][0]["content"]
    assert text["type"] == "text" and "JSON array" in text["text"]
    url = image["image_url"]["url"]
    assert url.startswith("data:image/jpeg;base64,")
    from PIL import Image

    img = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1])))
    assert img.format == "JPEG" and img.size == (500, 300)             # long side shrunk, aspect kept


def test_chatty_and_fenced_replies(server):
    server.script = [chat("Sure! I can see:\n```json\n{\"objects\": [\"sofa\", \"Sofa\", \"tv\"]}\n```\nAnything else?"),
                     chat([{"type": "text", "text": "potted plant, lamp"}])]
    t = tagger(server)
    assert t.tag(RGB) == ["sofa", "tv"]
    assert t.tag(RGB) == ["potted plant", "lamp"]
    server.requests.clear()
    server.script = [chat(None)]
    assert t.tag(RGB) == []


@pytest.mark.parametrize("step,match", [({"raw": b"<html>bad gateway</html>"}, "not JSON"),
                                        ({"json": {"error": "nope"}}, "no choices"),
                                        ({"json": {"choices": []}}, "no choices")])
def test_malformed_replies_are_clear_errors(server, step, match):
    server.script = [{"status": 200, **step}]
    with pytest.raises(VlmReplyError, match=match) as err:
        tagger(server).tag(RGB)
    assert server.url in str(err.value) and KEY not in str(err.value)
    assert isinstance(err.value, MapperError)


def test_429_then_success_honours_retry_after(server):
    server.script = [{"status": 429, "headers": {"Retry-After": "3"}, "json": {"error": "slow down"}},
                     chat('["door"]')]
    sleeps: list[float] = []
    assert tagger(server, sleeps=sleeps).tag(RGB) == ["door"]
    assert len(server.requests) == 2
    assert sleeps == [3.0]                     # jittered back-off would be 0.5; the server asked for 3


def test_5xx_retried_with_exponential_backoff_until_exhausted(server):
    server.script = [{"status": 503, "json": {"error": "overloaded"}}]
    sleeps: list[float] = []
    with pytest.raises(VlmRequestError, match=r"HTTP 503 \(after 4 attempts\)") as err:
        tagger(server, sleeps=sleeps, max_retries=3).tag(RGB)
    assert len(server.requests) == 4
    assert sleeps == [0.5, 1.0, 2.0]           # initial * 2^k with rand = 1 (full delay)
    assert KEY not in str(err.value)


def test_jitter_and_caps():
    t = VlmTagger(VlmConfig(base_url="http://127.0.0.1:9/v1", model="m", backoff_initial_s=1.0, backoff_max_s=4.0,
                            retry_after_max_s=10.0), rand=lambda: 0.0)
    assert [t.backoff_s(k, None) for k in range(4)] == [0.5, 1.0, 2.0, 2.0]      # half of the capped exponential
    assert t.backoff_s(0, 120.0) == 10.0                                        # Retry-After capped
    assert retry_after_seconds("2.5") == 2.5
    assert retry_after_seconds("Wed, 21 Oct 2015 07:28:00 GMT", now=1445412470.0) == pytest.approx(10.0)
    assert retry_after_seconds("soon") is None and retry_after_seconds(None) is None


def test_timeout_is_retried(server):
    server.script = [{"sleep_s": 3.0, **chat('["late"]')}, chat('["bed"]')]
    sleeps: list[float] = []
    t0 = time.perf_counter()
    assert tagger(server, sleeps=sleeps, timeout_s=0.3).tag(RGB) == ["bed"]
    assert time.perf_counter() - t0 < 2.5              # did not wait out the slow reply
    assert len(sleeps) == 1 and len(server.requests) == 2


def test_non_retryable_http_error(server):
    server.script = [{"status": 400, "json": {"error": {"message": "image too large"}}}]
    with pytest.raises(VlmRequestError, match="HTTP 400.*image too large"):
        tagger(server).tag(RGB)
    assert len(server.requests) == 1


def test_check(server):
    server.script = [{"json": {"object": "list", "data": [{"id": "vlm-test"}, {"id": "other"}]}}]
    tagger(server).check()
    assert server.requests[-1]["path"] == "/v1/models"
    server.script = [{"json": {"data": [{"id": "gpt-x"}]}}]
    with pytest.raises(ModelConfigError, match="does not serve 'vlm-test'.*gpt-x"):
        tagger(server).check()
    server.script = [{"status": 404, "json": {}}]
    tagger(server).check()                     # no model list: reachable is enough
    server.script = [{"status": 401, "json": {"error": "bad key"}}]
    with pytest.raises(VlmAuthError, match="rejected the API key") as err:
        tagger(server).check()
    assert KEY not in str(err.value) and isinstance(err.value, InputError)


def test_check_unreachable_names_the_url():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]                 # closed again when the block ends: nobody listens there
    t = VlmTagger(VlmConfig(base_url=f"http://127.0.0.1:{port}/v1/", model="m"), sleep=lambda s: None)
    with pytest.raises(VlmUnreachableError, match=f"127.0.0.1:{port}/v1/models") as err:
        t.check()
    assert isinstance(err.value, InputError)
    with pytest.raises(VlmRequestError, match="after 5 attempts"):
        t.tag(RGB[:8, :8])


def test_config_from_environment(server, monkeypatch):
    monkeypatch.setenv("OPENAI_BASE_URL", server.url + "/chat/completions")
    monkeypatch.setenv("OPENAI_API_KEY", "env-key")
    monkeypatch.setenv("GOSLAM_VLM_MODEL", "env-model")
    server.script = [chat('["sink"]')]
    t = VlmTagger(sleep=lambda s: None)
    assert t.base_url == server.url and t.model == "env-model"
    assert t.tag(RGB[:16, :16]) == ["sink"]
    assert server.requests[0]["headers"]["Authorization"] == "Bearer env-key"
    assert server.requests[0]["body"]["model"] == "env-model"
    monkeypatch.delenv("GOSLAM_VLM_MODEL")
    with pytest.raises(ModelConfigError, match="GOSLAM_VLM_MODEL"):
        VlmTagger()
    with pytest.raises(ModelConfigError, match="not an http"):
        VlmTagger(VlmConfig(base_url="ftp://x", model="m"))


def test_make_segmenter_wires_vlm_tagger(server, tmp_path):
    from mapper.segment import make_segmenter

    with pytest.raises(ModelConfigError, match="GOSLAM_VLM_MODEL"):
        make_segmenter("grounded", {"grounded": {"tagger": "vlm", "detector": "d.onnx", "tokenizer": "t.txt"},
                                    "vlm": {"base_url": server.url}})
    with pytest.raises(ModelConfigError, match=r"\[segment.vlm\].*unknown key"):
        make_segmenter("grounded", {"grounded": {"tagger": "vlm"}, "vlm": {"modle": "x"}})
