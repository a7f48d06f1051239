"""The root error of queryd; each subclass builds its own message."""
from __future__ import annotations

from schemas import GoslamError, UserInputError


class QuerydError(GoslamError):
    """Root of every error queryd raises on purpose."""


class BadRequestError(QuerydError, UserInputError):
    """A request payload that breaks the contract (answered with reply_err {"error": "bad_request"})."""

    def __init__(self, detail: str) -> None:
        super().__init__(f"bad request: {detail}")
        self.detail = detail


class NoDaemonError(QuerydError):
    def __init__(self, key: str, timeout_s: float) -> None:
        super().__init__(f"no goslam daemon answered on '{key}' within {timeout_s:g} s (is `queryd serve` running and reachable?)")


class RemoteError(QuerydError):
    """The daemon answered with an error reply (`RemoteError.of(kind, message)` picks the subclass)."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f"daemon replied {kind}: {message}")
        self.kind = kind
        self.message = message

    @staticmethod
    def of(kind: str, message: str) -> "RemoteError":
        """The error for a reply of this kind: the daemon refusing our request is our bad input (exit 2)."""
        return RemoteBadRequestError(kind, message) if kind == "bad_request" else RemoteError(kind, message)


class RemoteBadRequestError(RemoteError, UserInputError):
    """The daemon refused the request as malformed."""
