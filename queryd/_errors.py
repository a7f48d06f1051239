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


class UsageError(QuerydError, UserInputError):
    """A command-line argument is wrong (named by its flag); found before anything is loaded."""

    def __init__(self, flag: str, problem: str) -> None:
        super().__init__(f"{flag}: {problem}")
        self.flag = flag


class DamagedMapError(QuerydError, UserInputError):
    """`queryd serve` refuses a map whose files do not match its manifest."""

    def __init__(self, map_dir: str, problems: list[str]) -> None:
        more = f" (and {len(problems) - 1} more problem(s))" if len(problems) > 1 else ""
        super().__init__(f"{map_dir} is damaged: {problems[0]}{more}; `mapstore verify {map_dir}` lists every "
                         f"problem, --no-verify serves it anyway")
        self.problems = problems


class UntrustedReplyError(QuerydError):
    """Every reply came from a peer that is not the pinned daemon (an impostor, or the wrong map)."""

    def __init__(self, key: str, reasons: list[str]) -> None:
        super().__init__(f"{len(reasons)} repl{'y' if len(reasons) == 1 else 'ies'} on '{key}' rejected and none "
                         f"trusted: {reasons[0]}")
        self.reasons = reasons
