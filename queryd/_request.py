"""Parsing and validation of query requests (CONTRACT.md section 3): a JSON payload or selector parameters.

Both forms go through the same field validation (`_validate`), which mirrors schemas/query_request.schema.json.
Everything a peer can send is untrusted: every way a request can be wrong ends in BadRequestError with a message,
never in another exception (tests/queryd/test_fuzz.py holds us to that).
"""
from __future__ import annotations

import json
import math
import unicodedata
import urllib.parse
from dataclasses import dataclass
from typing import Mapping

from ._errors import BadRequestError

MAX_PAYLOAD_BYTES = 16 * 1024
# What the daemon's zenoh session reassembles at most: a payload up to this gets bad_request naming
# MAX_PAYLOAD_BYTES; a larger one is dropped by zenoh before it is buffered (its sender waits out its timeout).
MAX_MESSAGE_BYTES = 1024 * 1024
MAX_TEXT_CHARS = 200
MAX_RESULTS_LIMIT = 100
# An integer literal longer than this is no coordinate or count anyone means; refusing it while parsing keeps
# huge literals (1 followed by 400 zeros) from reaching float(), which raises OverflowError.
MAX_INT_DIGITS = 32
SELECTOR_FIELDS = ("text", "start", "plan", "max_results")


@dataclass(frozen=True)
class QueryRequest:
    text: str
    start: tuple[float, float, float] | None = None   # metres, world; None = first camera position
    plan: bool = True
    max_results: int = 5

    def to_json(self) -> dict:
        out: dict = {"text": self.text, "plan": self.plan, "max_results": self.max_results}
        if self.start is not None:
            out["start"] = list(self.start)
        return out

    def to_selector_parameters(self) -> str:
        """The same request as selector parameters (`text=desk;plan=false`), values percent-encoded."""
        parts = [f"text={urllib.parse.quote(self.text, safe='')}", f"plan={'true' if self.plan else 'false'}",
                 f"max_results={self.max_results}"]
        if self.start is not None:
            parts.append("start=" + ",".join(repr(float(v)) for v in self.start))
        return ";".join(parts)


def payload_too_large(size: int) -> BadRequestError:
    """The error for a payload over the cap; the server raises it from the size alone, before reading the bytes."""
    return BadRequestError(f"payload is {size} bytes, the limit is {MAX_PAYLOAD_BYTES}")


def _refuse_constant(name: str):
    raise BadRequestError(f"payload holds {name}, which is not a number JSON allows (use a finite number)")


def _bounded_int(literal: str) -> int:
    digits = len(literal.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise BadRequestError(f"payload holds an integer literal of {digits} digits (at most {MAX_INT_DIGITS})")
    return int(literal)


def parse_request(payload: bytes) -> QueryRequest:
    """Validate a raw JSON payload; raises BadRequestError naming what is wrong."""
    if len(payload) > MAX_PAYLOAD_BYTES:
        raise payload_too_large(len(payload))
    try:
        text = payload.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BadRequestError(f"payload is not UTF-8 (byte {exc.start})") from None
    try:
        obj = json.loads(text, parse_constant=_refuse_constant, parse_int=_bounded_int)
    except RecursionError:
        raise BadRequestError("payload JSON is nested too deeply") from None
    except ValueError as exc:   # JSONDecodeError, and int() past Python's digit limit
        raise BadRequestError(f"payload is not JSON: {exc}") from None
    if not isinstance(obj, dict):
        raise BadRequestError(f"payload must be a JSON object, got {type(obj).__name__}")
    return _validate(obj)


def parse_selector_parameters(params: Mapping[str, str]) -> QueryRequest:
    """Validate a request given as selector parameters (`KEY/query?text=desk;plan=false;start=0.5,1,0.3`).

    Values are percent-decoded (`text=office%20chair`); each is converted to its JSON type and then validated
    exactly like a JSON payload. Names other than text, start, plan, max_results are ignored, as the schema's
    additionalProperties allows in a payload.
    """
    total = sum(len(k) + len(v) for k, v in params.items())
    if total > MAX_PAYLOAD_BYTES:
        raise BadRequestError(f"selector parameters are {total} bytes, the limit is {MAX_PAYLOAD_BYTES}")
    obj: dict = {}
    for name in SELECTOR_FIELDS:
        raw = params.get(name)
        if raw is None:
            continue
        try:
            value = urllib.parse.unquote(raw, errors="strict")
        except UnicodeDecodeError:
            raise BadRequestError(f"selector parameter '{name}' is not UTF-8 once percent-decoded") from None
        if name == "text":
            obj[name] = value
        elif name == "plan":
            if value not in ("true", "false"):
                raise BadRequestError(f"selector parameter 'plan' must be true or false, got {value[:40]!r}")
            obj[name] = value == "true"
        elif name == "max_results":
            if not value.strip().isdigit() or len(value.strip()) > MAX_INT_DIGITS:
                raise BadRequestError(f"selector parameter 'max_results' must be an integer from 1 to "
                                      f"{MAX_RESULTS_LIMIT}, got {value[:40]!r}")
            obj[name] = int(value)
        else:   # start
            try:
                obj[name] = [float(v) for v in value.split(",")]
            except ValueError:
                raise BadRequestError(f"selector parameter 'start' must be X,Y,Z in metres, got {value[:60]!r}") \
                    from None
    return _validate(obj)


def _finite_float(v: object) -> float | None:
    """float(v) for a JSON number that is a finite float; None for anything else (bools, strings, 1e400)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


def _check_text(q: str) -> str:
    for i, ch in enumerate(q):
        if "\ud800" <= ch <= "\udfff":
            raise BadRequestError(f"'text' holds a lone surrogate (U+{ord(ch):04X}) at character {i}: "
                                  f"not valid Unicode text")
        if unicodedata.category(ch) == "Cc" and ch not in "\t\n\r":
            raise BadRequestError(f"'text' holds the control character U+{ord(ch):04X} at character {i}")
    return q


def _validate(obj: dict) -> QueryRequest:
    if "text" not in obj:
        raise BadRequestError("missing required field 'text'")
    q = obj["text"]
    if not isinstance(q, str):
        raise BadRequestError(f"'text' must be a string, got {type(q).__name__}")
    q = q.strip()
    if not 1 <= len(q) <= MAX_TEXT_CHARS:
        raise BadRequestError(f"'text' must be 1 to {MAX_TEXT_CHARS} characters, got {len(q)}")
    q = _check_text(q)
    start = obj.get("start")
    if start is not None:
        coords = [_finite_float(v) for v in start] if isinstance(start, list) and len(start) == 3 else [None]
        if any(c is None for c in coords):
            raise BadRequestError("'start' must be a list of 3 finite numbers (metres, map frame)")
        start = tuple(coords)
    plan = obj.get("plan", True)
    if not isinstance(plan, bool):
        raise BadRequestError(f"'plan' must be true or false, got {type(plan).__name__}")
    max_results = obj.get("max_results", 5)
    if isinstance(max_results, bool) or not isinstance(max_results, int) or not 1 <= max_results <= MAX_RESULTS_LIMIT:
        raise BadRequestError(f"'max_results' must be an integer from 1 to {MAX_RESULTS_LIMIT}")
    return QueryRequest(text=q, start=start, plan=plan, max_results=max_results)
