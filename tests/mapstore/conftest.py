from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ._helpers import make_content, write_map


@pytest.fixture(scope="session")
def content() -> dict:
    return make_content(seed=0)


@pytest.fixture(scope="session")
def source_log(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("log") / "run.mcap"
    p.write_bytes(b"not really an mcap, only hashed" * 100)
    return p


@pytest.fixture(scope="session")
def built_map(tmp_path_factory, content, source_log) -> Path:
    """One committed map shared by read-only tests (never modify it)."""
    return write_map(tmp_path_factory.mktemp("maps") / "office", content, source_log=source_log)


@pytest.fixture
def map_copy(tmp_path, built_map) -> Path:
    """A private copy of the shared map, for tests that damage or replace it."""
    dst = tmp_path / "office"
    shutil.copytree(built_map, dst)
    return dst
