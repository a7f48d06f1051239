"""The zenoh side of the daemon: queryables on KEY/query and KEY/info, a liveliness token, a worker pool.

zenoh runs callbacks on its own threads and serialises them per queryable, so the callback only hands the query to
a thread pool; every query is replied to and dropped exactly once (an undropped query makes the caller wait out its
timeout).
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
from ._request import QueryRequest, parse_request

log = logging.getLogger("queryd")


class Engine(Protocol):
    def answer(self, request: QueryRequest) -> dict: ...
    def info(self) -> dict: ...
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

    def __init__(self, engine: Engine, *, key: str, config: zenoh.Config, workers: int = 4) -> None:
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

    # -- lifecycle --------------------------------------------------------------------------------------------
    def start(self) -> "QueryServer":
        self._session = zenoh.open(self._config)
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
            self._reply_error(query, "internal", "daemon is shutting down")
            return
        with self.stats.lock:
            self.stats.in_flight += 1
        try:
            self._pool.submit(self._handle_query, query)
        except RuntimeError:  # pool already shut down
            with self.stats.lock:
                self.stats.in_flight -= 1
            self._reply_error(query, "internal", "daemon is shutting down")

    def _handle_query(self, query: zenoh.Query) -> None:
        try:
            payload = query.payload.to_bytes() if query.payload is not None else b""
            request = parse_request(payload)
            reply = self.engine.answer(request)
            query.reply(f"{self.key}/query", json.dumps(reply).encode(), encoding=zenoh.Encoding.APPLICATION_JSON)
            with self.stats.lock:
                self.stats.answered += 1
        except BadRequestError as exc:
            with self.stats.lock:
                self.stats.bad_requests += 1
            self._reply_error(query, "bad_request", exc.detail, drop=False)
        except Exception as exc:  # noqa: BLE001 - the daemon must survive any request
            log.exception("internal error answering a query")
            with self.stats.lock:
                self.stats.internal_errors += 1
            self._reply_error(query, "internal", f"{type(exc).__name__}: {exc}", drop=False)
        finally:
            query.drop()
            with self.stats.lock:
                self.stats.in_flight -= 1

    def _on_info(self, query: zenoh.Query) -> None:
        try:
            query.reply(f"{self.key}/info", json.dumps(self.engine.info()).encode(),
                        encoding=zenoh.Encoding.APPLICATION_JSON)
        except Exception as exc:  # noqa: BLE001
            log.exception("internal error answering info")
            self._reply_error(query, "internal", str(exc), drop=False)
        finally:
            query.drop()

    @staticmethod
    def _reply_error(query: zenoh.Query, kind: str, message: str, *, drop: bool = True) -> None:
        try:
            query.reply_err(json.dumps({"error": kind, "message": message[:2000]}).encode(),
                            encoding=zenoh.Encoding.APPLICATION_JSON)
        except Exception:  # noqa: BLE001 - the caller may be gone
            pass
        if drop:
            query.drop()
