"""The root error of queryd; each subclass builds its own message."""
from __future__ import annotations


class QuerydError(Exception):
    """Root of every error queryd raises on purpose."""


class BadRequestError(QuerydError):
    """A request payload that breaks the contract (answered with reply_err {"error": "bad_request"})."""

    def __init__(self, detail: str) -> None:
        super().__init__(f"bad request: {detail}")
        self.detail = detail


class NoDaemonError(QuerydError):
    def __init__(self, key: str, timeout_s: float) -> None:
        super().__init__(f"no goslam daemon answered on '{key}' within {timeout_s:g} s (is `queryd serve` running and reachable?)")


class RemoteError(QuerydError):
    """The daemon answered with an error reply."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f"daemon replied {kind}: {message}")
        self.kind = kind
        self.message = message
