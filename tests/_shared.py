"""Where the real data of ../shared is (models, vocab, realdata), for the tests that use it.

GOSLAM_SHARED overrides; otherwise the `shared/` folder beside the checkout, as CI lays it out. A test that needs a
file there asks `require(path)` (or uses `needs(...)` as a mark): it skips, naming the missing path, when it is absent.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

SHARED = Path(os.environ.get("GOSLAM_SHARED") or Path(__file__).resolve().parents[1].parent / "shared")


def _reason(paths: tuple[Path, ...]) -> str:
    missing = [str(p) for p in paths if not p.exists()]
    return f"{', '.join(missing)} absent (real data of ../shared; set GOSLAM_SHARED to the folder holding it)"


def require(path: Path) -> Path:
    """`path` when it exists, else skip the calling test saying which file is missing."""
    if not path.exists():
        pytest.skip(_reason((path,)))
    return path


def needs(*paths: Path):
    """A skipif mark for tests that read these files of ../shared."""
    return pytest.mark.skipif(not all(p.exists() for p in paths), reason=_reason(paths))
