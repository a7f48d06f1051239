"""The client side: send a query to one daemon or, with a wildcard key, to a fleet of them.

Any peer on the network can declare `goslam/<map>/query` and answer. Every reply names the daemon's zenoh id and
the map's id and is signed by the daemon's Ed25519 key; the client drops a reply whose claimed zid is not the zid
zenoh says sent it (a forged claim), and with a pin (Pin: map id, zid, public key) every reply from another
daemon or map. Only the key pin resists a peer that copies the daemon's zenoh id into its own config. zenoh's
TLS + access control (docs/ZENOH_SECURITY.md) keep untrusted peers off the network in the first place.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import zenoh

from ._errors import NoDaemonError, RemoteError, UntrustedReplyError
from ._request import QueryRequest
from ._signing import signer_of_answer, signer_of_error
from ._zconfig import DEFAULT_ENDPOINT, make_config


@dataclass(frozen=True)
class Pin:
    """Which daemon a client trusts: a map id, a daemon zenoh id, a daemon public key (hex; None: any)."""

    map_id: str | None = None
    zid: str | None = None
    public_key: str | None = None

    def problem(self, *, claimed_map: object, claimed_zid: object, sender_zid: str | None,
                signed_by: str | None = None) -> str | None:
        """Why a reply is not trusted, or None. signed_by: the key that validly signed it (None: none did)."""
        if self.public_key is not None and signed_by != self.public_key:
            return ("the reply is not signed by the expected key" if signed_by is None
                    else f"the reply is signed by key {signed_by[:16]}..., not the expected {self.public_key[:16]}...")
        if sender_zid is not None and claimed_zid is not None and str(claimed_zid) != sender_zid:
            return f"the reply claims daemon zid {claimed_zid} but was sent by zid {sender_zid} (forged)"
        if self.zid is not None and (sender_zid or claimed_zid) != self.zid:
            return f"daemon zid {sender_zid or claimed_zid} is not the expected {self.zid}"
        if self.map_id is not None and claimed_map != self.map_id:
            return f"map id {claimed_map} is not the expected {self.map_id}"
        return None


@dataclass(frozen=True)
class Answer:
    key: str                  # the daemon's query key, e.g. goslam/office/query
    reply: dict               # the reply object (CONTRACT.md section 3)
    zid: str | None = None    # the zenoh id that sent the reply, as zenoh reports it
    map_id: str | None = None  # the map id the reply names
    signed_by: str | None = None  # the Ed25519 public key (hex) whose valid signature the reply carries


@dataclass(frozen=True)
class Rejected:
    """A reply the client did not trust."""

    key: str
    zid: str | None
    reason: str


@dataclass(frozen=True)
class AskResult:
    answers: tuple[Answer, ...]
    rejected: tuple[Rejected, ...] = field(default_factory=tuple)


def _sender_zid(reply: zenoh.Reply) -> str | None:
    rid = getattr(reply, "replier_id", None)
    return str(rid.zid) if rid is not None else None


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

    def ask(self, request: QueryRequest, *, key: str = "goslam/*", timeout_s: float = 10.0,
            pin: Pin = Pin()) -> list[Answer]:
        """The trusted answers of every daemon matching `key` (see ask_all)."""
        return list(self.ask_all(request, key=key, timeout_s=timeout_s, pin=pin).answers)

    def ask_all(self, request: QueryRequest, *, key: str = "goslam/*", timeout_s: float = 10.0,
                pin: Pin = Pin()) -> AskResult:
        """Query every daemon matching `key`: the trusted answers, sorted by key, and the rejected replies.

        Raises NoDaemonError when nothing answered, RemoteError when a trusted daemon's error reply is the only
        answer, UntrustedReplyError when replies came but none was trusted.
        """
        body = request.to_json()
        if pin.public_key is not None:   # a fresh nonce in the signed request: no old reply can be replayed
            body["nonce"] = os.urandom(16).hex()
        sent = json.dumps(body).encode()
        replies = self._session.get(
            f"{key}/query",
            payload=sent,
            encoding=zenoh.Encoding.APPLICATION_JSON,
            target=zenoh.QueryTarget.ALL,
            consolidation=zenoh.ConsolidationMode.NONE,
            timeout=timeout_s,
        )
        answers: list[Answer] = []
        errors: list[RemoteError] = []
        rejected: list[Rejected] = []
        for r in replies:
            sender = _sender_zid(r)
            if r.ok is not None:
                where = str(r.ok.key_expr)
                try:
                    body = json.loads(r.ok.payload.to_bytes())
                except ValueError:
                    rejected.append(Rejected(where, sender, "the reply is not JSON"))
                    continue
                if not isinstance(body, dict):
                    rejected.append(Rejected(where, sender, "the reply is not a JSON object"))
                    continue
                att = r.ok.attachment
                signed_by = signer_of_answer(att.to_bytes() if att is not None else None, key_expr=where,
                                             request=sent, reply=r.ok.payload.to_bytes())
                why = pin.problem(claimed_map=body.get("map_id"), claimed_zid=body.get("daemon_zid"),
                                  sender_zid=sender, signed_by=signed_by)
                if why:
                    rejected.append(Rejected(where, sender, why))
                    continue
                answers.append(Answer(key=where, reply=body, zid=sender or body.get("daemon_zid"),
                                      map_id=body.get("map_id"), signed_by=signed_by))
                continue
            raw = r.err.payload.to_bytes()
            try:
                err = json.loads(raw)
            except ValueError:
                err = None
            if not isinstance(err, dict) or err.get("error") not in ("bad_request", "internal"):
                # Not a daemon's reply_err: zenoh's own "Timeout" when the deadline passed. Nothing answered.
                continue
            why = pin.problem(claimed_map=err.get("map_id"), claimed_zid=err.get("daemon_zid"), sender_zid=sender,
                              signed_by=signer_of_error(err, request=sent))
            if why:
                rejected.append(Rejected(key, sender, why))
                continue
            errors.append(RemoteError.of(str(err["error"]), str(err.get("message", ""))))
        if not answers:
            if errors:
                raise errors[0]
            if rejected:
                raise UntrustedReplyError(key, [f"[{x.key}] {x.reason}" for x in rejected])
            raise NoDaemonError(key, timeout_s)
        return AskResult(tuple(sorted(answers, key=lambda a: a.key)), tuple(rejected))

    def info(self, key: str = "goslam/*", *, timeout_s: float = 5.0, pin: Pin = Pin()) -> dict[str, dict]:
        """KEY/info of every daemon matching `key` (trusted ones only, as in ask_all), by daemon key."""
        out = {}
        for r in self._session.get(f"{key}/info", target=zenoh.QueryTarget.ALL,
                                   consolidation=zenoh.ConsolidationMode.NONE, timeout=timeout_s):
            if r.ok is None:
                continue
            try:
                body = json.loads(r.ok.payload.to_bytes())
            except ValueError:
                continue
            att = r.ok.attachment
            signed_by = signer_of_answer(att.to_bytes() if att is not None else None, key_expr=str(r.ok.key_expr),
                                         request=b"?", reply=r.ok.payload.to_bytes())
            if isinstance(body, dict) and pin.problem(claimed_map=body.get("map_id"),
                                                      claimed_zid=body.get("daemon_zid"),
                                                      sender_zid=_sender_zid(r), signed_by=signed_by) is None:
                out[str(r.ok.key_expr).removesuffix("/info")] = body
        return out
