from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ._oracle_map import build_oracle_map


@pytest.fixture(scope="session")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


@pytest.fixture(scope="session")
def office_map(tmp_path_factory, embedder) -> Path:
    return build_oracle_map(tmp_path_factory.mktemp("maps") / "office", scene="office", embedder=embedder)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Daemon:
    def __init__(self, map_dir: Path, key: str, *, extra: list[str] | None = None, port: int | None = None,
                 listen: bool = True) -> None:
        """listen=False: no --listen flag (the --config in `extra` says where)."""
        self.port = port or free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.key = key
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "queryd.cli", "serve", str(map_dir), "--key", key,
             *(["--listen", self.endpoint] if listen else []), *(extra or [])],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})

    def wait_ready(self, timeout_s: float = 90.0, *, config=None) -> None:
        """Poll the liveliness token until the daemon says it is ready (config: the client's zenoh config)."""
        from queryd import Client

        deadline = time.monotonic() + timeout_s
        with Client(connect=[self.endpoint], config=config) as c:
            while time.monotonic() < deadline:
                if self.proc.poll() is not None:
                    raise AssertionError(f"daemon exited early:\n{self.proc.stdout.read()}")
                if self.key in c.alive(self.key, timeout_s=0.5):
                    return
                time.sleep(0.1)
        raise AssertionError("daemon not ready in time")

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.terminate()
        try:
            return self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return -9


@pytest.fixture(scope="session")
def daemon(office_map):
    """One real daemon (with its planner) on loopback, shared by the test modules that only query it."""
    d = Daemon(office_map, "goslam/office-test")
    try:
        d.wait_ready()
        yield d
    finally:
        d.stop()
