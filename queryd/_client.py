"""The client side: send a query to one daemon or, with a wildcard key, to a fleet of them."""
from __future__ import annotations

import json
from dataclasses import dataclass

import zenoh

from ._errors import NoDaemonError, RemoteError
from ._request import QueryRequest
from ._zconfig import DEFAULT_ENDPOINT, make_config


@dataclass(frozen=True)
class Answer:
    key: str          # the daemon's query key, e.g. goslam/office/query
    reply: dict       # the reply object (CONTRACT.md section 3)


class Client:
    """A zenoh session for asking goslam daemons; hold it in a `with` block."""

    def __init__(self, *, connect: list[str] | None = None, config: zenoh.Config | None = None) -> None:
        self._config = config or make_config(connect=connect or [DEFAULT_ENDPOINT])
        self._session: zenoh.Session | None = None

    def __enter__(self) -> "Client":
        self._session = zenoh.open(self._config)
        return self

    def __exit__(self, *exc) -> None:
        if self._session is not None:
            self._session.close()
            self._session = None

    def alive(self, key: str = "goslam/*", *, timeout_s: float = 1.0) -> list[str]:
        """Keys of the daemons whose liveliness token is visible (each ready to answer)."""
        out = []
        for r in self._session.liveliness().get(f"{key}/alive", timeout=timeout_s):
            if r.ok is not None:
                out.append(str(r.ok.key_expr).removesuffix("/alive"))
        return sorted(out)

    def ask(self, request: QueryRequest, *, key: str = "goslam/*", timeout_s: float = 10.0) -> list[Answer]:
        """Query every daemon matching `key`; raises NoDaemonError when none answered, RemoteError on an error reply
        when it is the only answer."""
        replies = self._session.get(
            f"{key}/query",
            payload=json.dumps(request.to_json()).encode(),
            encoding=zenoh.Encoding.APPLICATION_JSON,
            target=zenoh.QueryTarget.ALL,
            consolidation=zenoh.ConsolidationMode.NONE,
            timeout=timeout_s,
        )
        answers: list[Answer] = []
        errors: list[RemoteError] = []
        for r in replies:
            if r.ok is not None:
                answers.append(Answer(key=str(r.ok.key_expr), reply=json.loads(r.ok.payload.to_bytes())))
            else:
                try:
                    err = json.loads(r.err.payload.to_bytes())
                    errors.append(RemoteError.of(str(err.get("error", "error")), str(err.get("message", ""))))
                except ValueError:
                    errors.append(RemoteError("error", r.err.payload.to_bytes().decode("utf-8", "replace")))
        if not answers:
            if errors:
                raise errors[0]
            raise NoDaemonError(key, timeout_s)
        return sorted(answers, key=lambda a: a.key)

    def info(self, key: str = "goslam/*", *, timeout_s: float = 5.0) -> dict[str, dict]:
        out = {}
        for r in self._session.get(f"{key}/info", target=zenoh.QueryTarget.ALL,
                                   consolidation=zenoh.ConsolidationMode.NONE, timeout=timeout_s):
            if r.ok is not None:
                out[str(r.ok.key_expr).removesuffix("/info")] = json.loads(r.ok.payload.to_bytes())
        return out
