"""The zenoh side of the daemon: queryables on KEY/query and KEY/info, a liveliness token, a worker pool.

zenoh runs callbacks on its own threads and serialises them per queryable, so the callback only hands the query to
a thread pool; every query is replied to and dropped exactly once (an undropped query makes the caller wait out its
timeout).

Every reply (answers and errors alike) names the map (`map_id`) and the daemon's zenoh id (`daemon_zid`) and is
signed with the daemon's Ed25519 key (queryd/_signing.py), so a client can pin the daemon it trusts; the client
also checks that the claimed zid is the one zenoh says replied.
"""
from __future__ import annotations

import json
import logging
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Protocol

import zenoh

from ._errors import BadRequestError
from ._request import MAX_PAYLOAD_BYTES, QueryRequest, parse_request, parse_selector_parameters, payload_too_large
from ._signing import ALG, ReplySigner

log = logging.getLogger("queryd")


class Engine(Protocol):
    def answer(self, request: QueryRequest) -> dict: ...
    def info(self, *, include_paths: bool = False) -> dict: ...
    def close(self) -> None: ...


@dataclass
class ServerStats:
    answered: int = 0
    bad_requests: int = 0
    internal_errors: int = 0
    in_flight: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)


class QueryServer:
    """Serves `engine` on `key` (e.g. "goslam/office") until stop(); use as a context manager."""

    def __init__(self, engine: Engine, *, key: str, config: zenoh.Config, workers: int = 4,
                 info_paths: bool = False, signer: ReplySigner | None = None) -> None:
        """info_paths: also publish the map's absolute path and its source log's path on KEY/info (off by
        default: any peer can read KEY/info). signer: the key that signs every reply (default: a new one)."""
        if not key or any(c in key for c in "*$?#") or key.startswith("/") or key.endswith("/"):
            raise ValueError(f"invalid daemon key '{key}': use a concrete key expression like goslam/office")
        self.engine = engine
        self.key = key
        self._config = config
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="queryd-worker")
        self._stopping = threading.Event()
        self.stats = ServerStats()
        self._session: zenoh.Session | None = None
        self._entities: list = []
        self._token = None
        self._key_token = None
        self._info_paths = info_paths
        self.map_id: str | None = getattr(engine, "map_id", None)
        self.zid: str | None = None
        self.signer = signer or ReplySigner.generate()

    # -- lifecycle --------------------------------------------------------------------------------------------
    def start(self) -> "QueryServer":
        self._session = zenoh.open(self._config)
        self.zid = str(self._session.zid())
        self._entities.append(self._session.declare_queryable(f"{self.key}/query", self._on_query))
        self._entities.append(self._session.declare_queryable(f"{self.key}/info", self._on_info))
        # Readiness is announced last: the engine (map, models, planner workers) is loaded before we get here.
        self._token = self._session.liveliness().declare_token(f"{self.key}/alive")
        # The public key rides on a second token, so a fleet's keys are listed without asking each daemon.
        self._key_token = self._session.liveliness().declare_token(
            f"{self.key}/alive/{ALG}/{self.signer.public_key}")
        log.info("queryd ready on %s/query", self.key)
        return self

    def stop(self, *, timeout_s: float = 30.0) -> None:
        """Stop accepting, answer the queries in flight, then leave the network."""
        if self._stopping.is_set():
            return
        self._stopping.set()
        for ent in self._entities:
            try:
                ent.undeclare()
            except Exception:  # noqa: BLE001 - best effort on shutdown
                pass
        self._entities.clear()
        deadline = time.monotonic() + timeout_s
        while self.stats.in_flight and time.monotonic() < deadline:
            time.sleep(0.01)
        self._pool.shutdown(wait=True)
        for token in (self._token, self._key_token):
            if token is None:
                continue
            try:
                token.undeclare()
            except Exception:  # noqa: BLE001
                pass
        if self._session is not None:
            self._session.close()
        log.info("queryd stopped (%d answered, %d bad requests, %d internal errors)",
                 self.stats.answered, self.stats.bad_requests, self.stats.internal_errors)

    def __enter__(self) -> "QueryServer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- handlers ---------------------------------------------------------------------------------------------
    def _on_query(self, query: zenoh.Query) -> None:
        if self._stopping.is_set():
            self._reply_error(query, "internal", "daemon is shutting down", request=b"")
            return
        with self.stats.lock:
            self.stats.in_flight += 1
        try:
            self._pool.submit(self._handle_query, query)
        except RuntimeError:  # pool already shut down
            with self.stats.lock:
                self.stats.in_flight -= 1
            self._reply_error(query, "internal", "daemon is shutting down", request=b"")

    def _identity(self) -> dict:
        return {"map_id": self.map_id, "daemon_zid": self.zid}

    @staticmethod
    def _request_of(query: zenoh.Query) -> tuple[QueryRequest | BadRequestError, bytes]:
        """(the request of a query, or why it is bad; the request bytes its reply's signature binds).

        The request is the JSON payload, or else the selector parameters (`?text=desk;plan=false`)."""
        payload = query.payload
        # The size is known before the bytes are copied out: an oversized payload costs no Python memory.
        size = len(payload) if payload is not None else 0
        if size > MAX_PAYLOAD_BYTES:
            return payload_too_large(size), b""
        params = query.parameters
        has_params = params is not None and not params.is_empty()
        raw = payload.to_bytes() if size else b""
        signed = raw if size or not has_params else b"?" + str(params).encode("utf-8", "surrogatepass")
        try:
            if size and has_params:
                raise BadRequestError("give the request as a JSON payload or as selector parameters, not both")
            return (parse_selector_parameters(dict(params)) if has_params else parse_request(raw)), signed
        except BadRequestError as exc:
            return exc, signed

    def _handle_query(self, query: zenoh.Query) -> None:
        signed = b""
        try:
            request, signed = self._request_of(query)
            if isinstance(request, BadRequestError):
                raise request
            reply_key = f"{self.key}/query"
            body = json.dumps({**self.engine.answer(request), **self._identity()}, allow_nan=False).encode()
            query.reply(reply_key, body, encoding=zenoh.Encoding.APPLICATION_JSON,
                        attachment=self.signer.attachment(key_expr=reply_key, request=signed, reply=body))
            with self.stats.lock:
                self.stats.answered += 1
        except BadRequestError as exc:
            with self.stats.lock:
                self.stats.bad_requests += 1
            self._reply_error(query, "bad_request", exc.detail, drop=False, request=signed)
        except Exception as exc:  # noqa: BLE001 - the daemon must survive any request
            log.exception("internal error answering a query")
            with self.stats.lock:
                self.stats.internal_errors += 1
            self._reply_error(query, "internal", f"{type(exc).__name__}: {exc}", drop=False, request=signed)
        finally:
            query.drop()
            with self.stats.lock:
                self.stats.in_flight -= 1

    def _on_info(self, query: zenoh.Query) -> None:
        try:
            reply_key = f"{self.key}/info"
            info = {**self.engine.info(include_paths=self._info_paths), **self._identity(),
                    "public_key": self.signer.public_key}
            body = json.dumps(info, allow_nan=False).encode()
            params = query.parameters
            signed = b"?" + str(params).encode("utf-8", "surrogatepass") if params is not None else b"?"
            query.reply(reply_key, body, encoding=zenoh.Encoding.APPLICATION_JSON,
                        attachment=self.signer.attachment(key_expr=reply_key, request=signed, reply=body))
        except Exception as exc:  # noqa: BLE001
            log.exception("internal error answering info")
            self._reply_error(query, "internal", f"{type(exc).__name__}: {exc}", drop=False, request=b"")
        finally:
            query.drop()

    def _reply_error(self, query: zenoh.Query, kind: str, message: str, *, request: bytes,
                     drop: bool = True) -> None:
        try:
            body = self.signer.sign_error({"error": kind, "message": message[:2000], **self._identity()},
                                          request=request)
            query.reply_err(json.dumps(body).encode(), encoding=zenoh.Encoding.APPLICATION_JSON)
        except Exception:  # noqa: BLE001 - the caller may be gone
            pass
        if drop:
            query.drop()
