"""A real `queryd serve` subprocess on loopback, and the client-side measurements against it.

Readiness is timed without polling error: the benchmark opens a watcher session that *listens* on its own loopback
port with a liveliness subscriber on KEY/alive, and the daemon is started with `--connect` to it, so the token reaches
the watcher as soon as the daemon declares it (a client that connects to the daemon instead would first wait out
zenoh's connect retry back-off while the daemon is still loading). Queries go the normal way: Client sessions
connected to the daemon's --listen endpoint, multicast scouting off (queryd.make_config).
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class DaemonFailed(RuntimeError):
    def __init__(self, what: str, output: str) -> None:
        super().__init__(f"queryd serve {what}; its output:\n{output[-4000:]}")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Readiness:
    ready_s: float                   # process start -> KEY/alive seen by the watcher
    first_output_s: float | None     # process start -> first stdout/stderr line (python + package imports done)
    serving_line_s: float | None     # process start -> "queryd: serving" printed


class Daemon:
    """`python -m queryd.cli serve MAP --key KEY --listen tcp/127.0.0.1:P --connect <watcher>`; a context manager."""

    def __init__(self, map_dir: Path, key: str, *, extra: list[str] | None = None,
                 env: dict[str, str] | None = None) -> None:
        self.map_dir = Path(map_dir)
        self.key = key
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.extra = list(extra or [])
        self.env = dict(env or {})
        self.proc: subprocess.Popen | None = None
        self.lines: list[tuple[float, str]] = []     # (seconds since start, line)
        self._t0 = 0.0
        self._reader: threading.Thread | None = None
        self._watcher = None

    def start(self, *, timeout_s: float = 180.0) -> Readiness:
        import zenoh

        from queryd import make_config

        watch = f"tcp/127.0.0.1:{free_port()}"
        seen = threading.Event()
        t_alive = [0.0]

        def on_token(sample) -> None:
            if sample.kind == zenoh.SampleKind.PUT and not seen.is_set():
                t_alive[0] = time.monotonic()
                seen.set()

        # The watcher stays open until stop(): closed earlier, the daemon would keep retrying its --connect.
        session = self._watcher = zenoh.open(make_config(listen=[watch]))
        sub = session.liveliness().declare_subscriber(f"{self.key}/alive", on_token, history=True)
        cmd = [sys.executable, "-m", "queryd.cli", "serve", str(self.map_dir), "--key", self.key,
               "--listen", self.endpoint, "--connect", watch, *self.extra]
        self._t0 = time.monotonic()
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env={**os.environ, "PYTHONUNBUFFERED": "1", **self.env})
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        deadline = self._t0 + timeout_s
        while not seen.wait(0.05):
            if self.proc.poll() is not None:
                self._reader.join(2)
                raise DaemonFailed(f"exited with status {self.proc.returncode} before it was ready", self.output)
            if time.monotonic() > deadline:
                self.stop()
                raise DaemonFailed(f"was not ready within {timeout_s:g} s", self.output)
        sub.undeclare()
        # The "serving" line is printed right after the token is declared: give the reader a moment to see it.
        wait_until = time.monotonic() + 2.0
        while time.monotonic() < wait_until and not any(l.startswith("queryd: serving") for _, l in self.lines):
            time.sleep(0.02)
        first = self.lines[0][0] if self.lines else None
        serving = next((t for t, l in self.lines if l.startswith("queryd: serving")), None)
        return Readiness(t_alive[0] - self._t0, first, serving)

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append((time.monotonic() - self._t0, line.rstrip("\n")))

    @property
    def output(self) -> str:
        return "\n".join(f"[{t:7.2f}s] {l}" for t, l in self.lines)

    def stop(self, *, timeout_s: float = 30.0) -> tuple[int | None, float]:
        """SIGTERM (the daemon answers queries in flight, then leaves); -> (exit status, seconds to exit)."""
        if self.proc is None:
            return None, 0.0
        t0 = time.monotonic()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            rc = self.proc.wait()
        if self._reader is not None:
            self._reader.join(2)
        if self._watcher is not None:
            self._watcher.close()
            self._watcher = None
        return rc, time.monotonic() - t0

    def __enter__(self) -> "Daemon":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


# -- measurements ---------------------------------------------------------------------------------------------------
@dataclass
class LatencyRun:
    plan: bool
    wall_ms: list[float] = field(default_factory=list)          # client-side, request sent -> reply parsed
    stages_ms: dict[str, list[float]] = field(default_factory=dict)   # the daemon's own timing_ms, per stage
    found: int = 0          # replies with at least one object
    paths: int = 0          # replies with a path
    errors: list[str] = field(default_factory=list)
    no_path: dict[str, int] = field(default_factory=dict)   # no_path_reason -> count (plan requested, none found)

    def add(self, wall_ms: float, reply: dict) -> None:
        self.wall_ms.append(wall_ms)
        for k, v in (reply.get("timing_ms") or {}).items():
            self.stages_ms.setdefault(k, []).append(float(v))
        self.found += bool(reply.get("objects"))
        self.paths += reply.get("path") is not None
        if self.plan and reply.get("objects") and reply.get("path") is None:
            why = str(reply.get("no_path_reason") or "no reason given")[:120]
            self.no_path[why] = self.no_path.get(why, 0) + 1

    def pct(self, q: float) -> float:
        return float(np.percentile(self.wall_ms, q)) if self.wall_ms else float("nan")

    def stage_median(self) -> dict[str, float]:
        return {k: float(np.median(v)) for k, v in self.stages_ms.items()}


def _connected_client(endpoint: str, key: str, *, timeout_s: float = 20.0):
    """A Client that already sees the daemon (so the first timed query is not a route set-up)."""
    from queryd import Client

    c = Client(connect=[endpoint]).__enter__()
    deadline = time.monotonic() + timeout_s
    while key not in c.alive(key, timeout_s=0.5):
        if time.monotonic() > deadline:
            c.__exit__(None, None, None)
            raise RuntimeError(f"client on {endpoint} never saw {key}/alive")
        time.sleep(0.05)
    return c


def latency(targets: list[tuple[str, str]], texts: list[str], *, plan: bool, repeats: int,
            timeout_s: float = 60.0, progress: bool = False) -> list[LatencyRun]:
    """One sequential client per target (endpoint, key): `texts` asked `repeats` times in order. With several
    targets each text goes to every target in turn, the order alternating, so the machine's load swings (this box is
    shared) hit every target alike and their figures compare side by side."""
    from tqdm import tqdm

    from queryd import QueryRequest, QuerydError

    runs = [LatencyRun(plan) for _ in targets]
    clients = [_connected_client(ep, key) for ep, key in targets]
    try:
        seq = [t for _ in range(repeats) for t in texts]
        for i, text in enumerate(tqdm(seq, desc=f"latency plan={plan}", leave=False, disable=not progress)):
            order = list(range(len(targets)))
            if i % 2:
                order.reverse()
            for j in order:
                t0 = time.perf_counter()
                try:
                    [answer] = clients[j].ask(QueryRequest(text, plan=plan), key=targets[j][1], timeout_s=timeout_s)
                except QuerydError as exc:
                    runs[j].errors.append(f"{text!r}: {exc}")
                    continue
                runs[j].add((time.perf_counter() - t0) * 1e3, answer.reply)
    finally:
        for c in clients:
            c.__exit__(None, None, None)
    return runs


@dataclass
class ThroughputRun:
    clients: int
    duration_s: float
    completed: int
    errors: int
    qps: float
    wall_ms: list[float]


def throughput(endpoint: str, key: str, texts: list[str], *, clients: int = 4, duration_s: float = 10.0,
               timeout_s: float = 60.0, plan: bool = False) -> ThroughputRun:
    """`clients` threads, each with its own zenoh session, asking (without planning unless `plan`) in a closed loop
    for `duration_s`; queries/s = answers / (start -> last answer). Each thread starts at another offset of `texts`."""
    from queryd import QueryRequest, QuerydError

    sessions = [_connected_client(endpoint, key) for _ in range(clients)]
    barrier = threading.Barrier(clients + 1)
    lat: list[list[float]] = [[] for _ in range(clients)]
    errs = [0] * clients
    ends = [0.0] * clients
    t_start = [0.0]

    def worker(i: int) -> None:
        barrier.wait()
        stop_at = t_start[0] + duration_s
        j = i * max(1, len(texts) // clients)
        while time.perf_counter() < stop_at:
            text = texts[j % len(texts)]
            j += 1
            t0 = time.perf_counter()
            try:
                sessions[i].ask(QueryRequest(text, plan=plan), key=key, timeout_s=timeout_s)
                lat[i].append((time.perf_counter() - t0) * 1e3)
            except QuerydError:
                errs[i] += 1
        ends[i] = time.perf_counter()

    threads = [threading.Thread(target=worker, args=(i,), daemon=True) for i in range(clients)]
    for t in threads:
        t.start()
    t_start[0] = time.perf_counter()
    barrier.wait()
    for t in threads:
        t.join()
    for c in sessions:
        c.__exit__(None, None, None)
    elapsed = max(ends) - t_start[0]
    done = sum(len(v) for v in lat)
    return ThroughputRun(clients, elapsed, done, sum(errs), done / elapsed if elapsed > 0 else 0.0,
                         [x for v in lat for x in v])


def merge_throughput(runs: list[ThroughputRun]) -> ThroughputRun:
    """Several slices of one target's throughput as one figure: answers / summed slice time."""
    dur = sum(r.duration_s for r in runs)
    done = sum(r.completed for r in runs)
    return ThroughputRun(runs[0].clients, dur, done, sum(r.errors for r in runs), done / dur if dur > 0 else 0.0,
                         [x for r in runs for x in r.wall_ms])
