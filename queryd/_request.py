"""Parsing and validation of query request payloads (CONTRACT.md section 3)."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

from ._errors import BadRequestError

MAX_PAYLOAD_BYTES = 16 * 1024
MAX_TEXT_CHARS = 200
MAX_RESULTS_LIMIT = 100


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


def parse_request(payload: bytes) -> QueryRequest:
    """Validate a raw payload; raises BadRequestError naming what is wrong."""
    if len(payload) > MAX_PAYLOAD_BYTES:
        raise BadRequestError(f"payload is {len(payload)} bytes, the limit is {MAX_PAYLOAD_BYTES}")
    try:
        text = payload.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BadRequestError(f"payload is not UTF-8 (byte {exc.start})") from None
    try:
        obj = json.loads(text)
    except RecursionError:
        raise BadRequestError("payload JSON is nested too deeply") from None
    except ValueError as exc:
        raise BadRequestError(f"payload is not JSON: {exc}") from None
    if not isinstance(obj, dict):
        raise BadRequestError(f"payload must be a JSON object, got {type(obj).__name__}")
    if "text" not in obj:
        raise BadRequestError("missing required field 'text'")
    q = obj["text"]
    if not isinstance(q, str):
        raise BadRequestError(f"'text' must be a string, got {type(q).__name__}")
    q = q.strip()
    if not 1 <= len(q) <= MAX_TEXT_CHARS:
        raise BadRequestError(f"'text' must be 1 to {MAX_TEXT_CHARS} characters, got {len(q)}")
    start = obj.get("start")
    if start is not None:
        if (not isinstance(start, list) or len(start) != 3
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in start)
                or not all(math.isfinite(v) for v in start)):
            raise BadRequestError("'start' must be a list of 3 finite numbers (metres, map frame)")
        start = tuple(float(v) for v in start)
    plan = obj.get("plan", True)
    if not isinstance(plan, bool):
        raise BadRequestError(f"'plan' must be true or false, got {type(plan).__name__}")
    max_results = obj.get("max_results", 5)
    if isinstance(max_results, bool) or not isinstance(max_results, int) or not 1 <= max_results <= MAX_RESULTS_LIMIT:
        raise BadRequestError(f"'max_results' must be an integer from 1 to {MAX_RESULTS_LIMIT}")
    return QueryRequest(text=q, start=start, plan=plan, max_results=max_results)
