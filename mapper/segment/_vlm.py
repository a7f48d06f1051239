"""VlmTagger: labels for a keyframe from an OpenAI-compatible chat-completions endpoint (stdlib urllib only).

POST {base_url}/chat/completions with the frame as a base64 JPEG data URL and a prompt asking for a JSON list of
object labels; the answer goes through `parse_labels`. Time-outs, dropped connections and HTTP 429 / 5xx are retried
with exponential back-off and jitter, waiting at least what a Retry-After header asks. `check()` (GET
{base_url}/models) turns an unreachable server, a rejected key or an unknown model into an input error before a
build starts. The API key is sent as a Bearer token and never appears in messages.
"""
from __future__ import annotations

import base64
import email.utils
import http.client
import io
import json
import os
import random
import socket
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .._errors import InputError, MapperError
from .._model_errors import ModelConfigError
from ._taggers import parse_labels

DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_PROMPT = (
    "List every distinct physical object visible in this image that a robot could navigate to (furniture, appliances, "
    "fixtures, everyday items). Use short common nouns in singular, e.g. \"office chair\", \"potted plant\". Do not "
    "list walls, floor, ceiling or people. Answer with a JSON array of strings only, for example "
    "[\"chair\", \"table\", \"lamp\"].")
RETRY_STATUS = frozenset({408, 409, 425, 429, 500, 502, 503, 504})


class VlmUnreachableError(InputError):
    """The VLM endpoint cannot be reached or keeps failing (wrong base URL, server down, no network)."""

    def __init__(self, url: str, problem: str) -> None:
        self.url = url
        super().__init__(f"VLM tagger: cannot reach {url}: {problem} (set [segment.vlm] base_url or OPENAI_BASE_URL)")


class VlmAuthError(InputError):
    """The endpoint rejected the API key."""

    def __init__(self, url: str, status: int) -> None:
        super().__init__(f"VLM tagger: {url} rejected the API key (HTTP {status}); set [segment.vlm] api_key or "
                         "OPENAI_API_KEY")


class VlmRequestError(MapperError):
    """A request failed for good during a build (retries exhausted, or a non-retryable HTTP error)."""

    def __init__(self, url: str, problem: str) -> None:
        self.url = url
        self.problem = problem
        super().__init__(f"VLM tagger: request to {url} failed: {problem}")


class VlmReplyError(MapperError):
    """The endpoint answered, but not with a chat-completions reply."""

    def __init__(self, url: str, problem: str, body: bytes | str = b"") -> None:
        snippet = body.decode("utf-8", "replace") if isinstance(body, bytes) else body
        snippet = " ".join(snippet.split())[:200]
        super().__init__(f"VLM tagger: malformed reply from {url}: {problem}" + (f" (body: {snippet!r})" if snippet
                                                                                  else ""))


@dataclass(frozen=True)
class VlmConfig:
    """[segment.vlm] options. base_url / model / api_key default to OPENAI_BASE_URL / GOSLAM_VLM_MODEL /
    OPENAI_API_KEY. Times in seconds."""

    base_url: str | None = None
    model: str | None = None
    api_key: str | None = None
    timeout_s: float = 30.0
    max_retries: int = 4
    backoff_initial_s: float = 0.5
    backoff_max_s: float = 20.0
    retry_after_max_s: float = 60.0
    max_labels: int = 40
    max_image_side: int = 768
    jpeg_quality: int = 85
    max_tokens: int = 400
    temperature: float = 0.0
    prompt: str = field(default=DEFAULT_PROMPT, repr=False)


def retry_after_seconds(value: str | None, *, now: float | None = None) -> float | None:
    """A Retry-After header (delta seconds or an HTTP date) -> seconds to wait, or None if absent/unparseable."""
    if value is None:
        return None
    value = value.strip()
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    if when is None:
        return None
    return max(0.0, when.timestamp() - (time.time() if now is None else now))


def encode_jpeg_data_url(rgb: np.ndarray, *, max_side: int = 768, quality: int = 85) -> str:
    """(H, W, 3) uint8 -> "data:image/jpeg;base64,..." with the long side shrunk to max_side (keeps requests small)."""
    from PIL import Image

    img = Image.fromarray(np.ascontiguousarray(rgb))
    scale = max_side / max(img.size)
    if scale < 1:
        img = img.resize((max(1, round(img.width * scale)), max(1, round(img.height * scale))), Image.BILINEAR)
    buf = io.BytesIO()
    img.save(buf, format="JPEG", quality=int(quality))
    return "data:image/jpeg;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


class VlmTagger:
    """tag(rgb) -> labels from a VLM. sleep / rand are injectable so tests see the back-off without waiting."""

    name = "vlm"

    def __init__(self, config: VlmConfig = VlmConfig(), *, sleep: Callable[[float], None] = time.sleep,
                 rand: Callable[[], float] = random.random) -> None:
        self.config = config
        base = config.base_url or os.environ.get("OPENAI_BASE_URL") or DEFAULT_BASE_URL
        base = base.strip().rstrip("/")
        if base.endswith("/chat/completions"):
            base = base[: -len("/chat/completions")]
        if not base.startswith(("http://", "https://")):
            raise ModelConfigError("VLM base_url", f"{base!r} is not an http(s) URL (e.g. https://api.openai.com/v1)")
        self.base_url = base
        self.model = config.model or os.environ.get("GOSLAM_VLM_MODEL")
        if not self.model:
            raise ModelConfigError("VLM model", "no model named; set [segment.vlm] model or GOSLAM_VLM_MODEL "
                                   "(e.g. gpt-4o-mini)")
        self._api_key = config.api_key or os.environ.get("OPENAI_API_KEY") or None
        if config.max_retries < 0 or config.timeout_s <= 0:
            raise ModelConfigError("VLM", "max_retries must be >= 0 and timeout_s > 0")
        self._sleep = sleep
        self._rand = rand
        self.delays: list[float] = []          # every back-off wait, for logs and tests

    def __repr__(self) -> str:
        return f"VlmTagger(base_url={self.base_url!r}, model={self.model!r})"

    # -- HTTP -------------------------------------------------------------------------------------------------------
    def _headers(self) -> dict[str, str]:
        h = {"Content-Type": "application/json", "Accept": "application/json", "User-Agent": "goslam-vlm-tagger"}
        if self._api_key:
            h["Authorization"] = f"Bearer {self._api_key}"
        return h

    def backoff_s(self, attempt: int, retry_after: float | None) -> float:
        """Wait before retry number attempt + 1: exponential (initial * 2^attempt, capped) with equal jitter
        (half fixed, half random), but never less than the server's Retry-After (capped at retry_after_max_s)."""
        c = self.config
        base = min(c.backoff_max_s, c.backoff_initial_s * (2.0 ** attempt))
        delay = base * (0.5 + 0.5 * self._rand())
        if retry_after is not None:
            delay = max(delay, min(retry_after, c.retry_after_max_s))
        return delay

    def _request(self, method: str, path: str, body: dict | None, *, retries: int, timeout_s: float
                 ) -> tuple[int, bytes]:
        url = f"{self.base_url}{path}"
        data = json.dumps(body).encode("utf-8") if body is not None else None
        last = "no attempt made"
        for attempt in range(retries + 1):
            retry_after = None
            try:
                req = urllib.request.Request(url, data=data, method=method, headers=self._headers())
                with urllib.request.urlopen(req, timeout=timeout_s) as resp:
                    return resp.status, resp.read()
            except urllib.error.HTTPError as exc:
                payload = exc.read() if exc.fp is not None else b""
                if exc.code in (401, 403):
                    raise VlmAuthError(url, exc.code) from None
                if exc.code not in RETRY_STATUS:
                    return exc.code, payload
                last = f"HTTP {exc.code}"
                retry_after = retry_after_seconds(exc.headers.get("Retry-After") if exc.headers else None)
            except urllib.error.URLError as exc:
                reason = exc.reason
                last = "timed out" if isinstance(reason, (TimeoutError, socket.timeout)) else f"{reason}"
            except (TimeoutError, socket.timeout):
                last = f"timed out after {timeout_s:g} s"
            except (ConnectionError, http.client.HTTPException, OSError) as exc:
                last = f"{type(exc).__name__}: {exc}"
            if attempt < retries:
                delay = self.backoff_s(attempt, retry_after)
                self.delays.append(delay)
                self._sleep(delay)
        raise VlmRequestError(url, f"{last} (after {retries + 1} attempt{'s' if retries else ''})")

    # -- API --------------------------------------------------------------------------------------------------------
    def check(self) -> None:
        """Raise VlmUnreachableError / VlmAuthError / ModelConfigError unless the endpoint answers and (when it lists
        its models) serves the configured model. One quick attempt plus one retry."""
        try:
            status, body = self._request("GET", "/models", None, retries=1,
                                         timeout_s=min(self.config.timeout_s, 10.0))
        except VlmRequestError as exc:
            raise VlmUnreachableError(exc.url, exc.problem) from None
        if status in (404, 405, 501):
            return            # a server without a model list (many local gateways): reachable is all we can check
        if status >= 400:
            raise VlmUnreachableError(f"{self.base_url}/models", f"HTTP {status}")
        try:
            ids = [m.get("id") for m in json.loads(body).get("data", []) if isinstance(m, dict)]
        except (ValueError, AttributeError):
            return
        ids = [i for i in ids if isinstance(i, str)]
        if ids and self.model not in ids:
            raise ModelConfigError("VLM model", f"{self.base_url} does not serve {self.model!r}; it lists "
                                   f"{ids[:12]}{' ...' if len(ids) > 12 else ''}")

    def tag(self, rgb: np.ndarray) -> list[str]:
        c = self.config
        url = encode_jpeg_data_url(rgb, max_side=c.max_image_side, quality=c.jpeg_quality)
        body = {"model": self.model, "temperature": c.temperature, "max_tokens": c.max_tokens,
                "messages": [{"role": "user", "content": [
                    {"type": "text", "text": c.prompt},
                    {"type": "image_url", "image_url": {"url": url}}]}]}
        status, payload = self._request("POST", "/chat/completions", body, retries=c.max_retries,
                                        timeout_s=c.timeout_s)
        endpoint = f"{self.base_url}/chat/completions"
        if status >= 400:
            detail = " ".join(payload.decode("utf-8", "replace").split())[:200]
            hint = " (is base_url the API root, e.g. https://api.openai.com/v1?)" if status == 404 else ""
            raise VlmRequestError(endpoint, f"HTTP {status}: {detail}{hint}")
        return parse_labels(self.content_of(payload, endpoint), max_labels=c.max_labels)

    @staticmethod
    def content_of(payload: bytes, endpoint: str) -> str:
        """The assistant's text of a chat-completions reply (string content or a list of text parts)."""
        try:
            reply = json.loads(payload)
        except ValueError:
            raise VlmReplyError(endpoint, "not JSON", payload) from None
        try:
            content = reply["choices"][0]["message"]["content"]
        except (KeyError, IndexError, TypeError):
            raise VlmReplyError(endpoint, "no choices[0].message.content", payload) from None
        if isinstance(content, list):
            content = "\n".join(p.get("text", "") for p in content if isinstance(p, dict))
        if content is None:
            content = ""           # a refusal / tool call with no text: no labels
        if not isinstance(content, str):
            raise VlmReplyError(endpoint, f"content is {type(content).__name__}", payload)
        return content
