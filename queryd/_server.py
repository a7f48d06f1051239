"""The zenoh side of the daemon: queryables on KEY/query and KEY/info, a liveliness token, a worker pool.

zenoh runs callbacks on its own threads and serialises them per queryable, so the callback only hands the query to
a thread pool; every query is replied to and dropped exactly once (an undropped query makes the caller wait out its
timeout).

Every reply (answers and errors alike) names the map (`map_id`) and the daemon's zenoh id (`daemon_zid`), so a
client can pin the daemon it trusts; the client also checks that the claimed zid is the one zenoh says replied.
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
                 info_paths: bool = False) -> None:
        """info_paths: also publish the map's absolute path and its source log's path on KEY/info (off by
        default: any peer can read KEY/info)."""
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
        self._info_paths = info_paths
        self.map_id: str | None = getattr(engine, "map_id", None)
        self.zid: str | None = None

    # -- lifecycle --------------------------------------------------------------------------------------------
    def start(self) -> "QueryServer":
        self._session = zenoh.open(self._config)
        self.zid = str(self._session.zid())
        self._entities.append(self._session.declare_queryable(f"{self.key}/query", self._on_query))
        self._entities.append(self._session.declare_queryable(f"{self.key}/info", self._on_info))
        # Readiness is announced last: the engine (map, models, planner workers) is loaded before we get here.
        self._token = self._session.liveliness().declare_token(f"{self.key}/alive")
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
        if self._token is not None:
            try:
                self._token.undeclare()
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
            self._reply_error(query, "internal", "daemon is shutting down", identity=self._identity())
            return
        with self.stats.lock:
            self.stats.in_flight += 1
        try:
            self._pool.submit(self._handle_query, query)
        except RuntimeError:  # pool already shut down
            with self.stats.lock:
                self.stats.in_flight -= 1
            self._reply_error(query, "internal", "daemon is shutting down", identity=self._identity())

    def _identity(self) -> dict:
        return {"map_id": self.map_id, "daemon_zid": self.zid}

    @staticmethod
    def _request_of(query: zenoh.Query) -> QueryRequest:
        """The request of a query: its JSON payload, or else its selector parameters (`?text=desk;plan=false`)."""
        payload = query.payload
        # The size is known before the bytes are copied out: an oversized payload costs no Python memory.
        size = len(payload) if payload is not None else 0
        if size > MAX_PAYLOAD_BYTES:
            raise payload_too_large(size)
        params = query.parameters
        has_params = params is not None and not params.is_empty()
        if size and has_params:
            raise BadRequestError("give the request as a JSON payload or as selector parameters, not both")
        if has_params:
            return parse_selector_parameters(dict(params))
        return parse_request(payload.to_bytes() if payload is not None else b"")

    def _handle_query(self, query: zenoh.Query) -> None:
        try:
            request = self._request_of(query)
            reply = {**self.engine.answer(request), **self._identity()}
            query.reply(f"{self.key}/query", json.dumps(reply, allow_nan=False).encode(),
                        encoding=zenoh.Encoding.APPLICATION_JSON)
            with self.stats.lock:
                self.stats.answered += 1
        except BadRequestError as exc:
            with self.stats.lock:
                self.stats.bad_requests += 1
            self._reply_error(query, "bad_request", exc.detail, drop=False, identity=self._identity())
        except Exception as exc:  # noqa: BLE001 - the daemon must survive any request
            log.exception("internal error answering a query")
            with self.stats.lock:
                self.stats.internal_errors += 1
            self._reply_error(query, "internal", f"{type(exc).__name__}: {exc}", drop=False,
                              identity=self._identity())
        finally:
            query.drop()
            with self.stats.lock:
                self.stats.in_flight -= 1

    def _on_info(self, query: zenoh.Query) -> None:
        try:
            info = {**self.engine.info(include_paths=self._info_paths), **self._identity()}
            query.reply(f"{self.key}/info", json.dumps(info, allow_nan=False).encode(),
                        encoding=zenoh.Encoding.APPLICATION_JSON)
        except Exception as exc:  # noqa: BLE001
            log.exception("internal error answering info")
            self._reply_error(query, "internal", f"{type(exc).__name__}: {exc}", drop=False,
                              identity=self._identity())
        finally:
            query.drop()

    @staticmethod
    def _reply_error(query: zenoh.Query, kind: str, message: str, *, drop: bool = True,
                     identity: dict | None = None) -> None:
        try:
            query.reply_err(json.dumps({"error": kind, "message": message[:2000], **(identity or {})}).encode(),
                            encoding=zenoh.Encoding.APPLICATION_JSON)
        except Exception:  # noqa: BLE001 - the caller may be gone
            pass
        if drop:
            query.drop()
