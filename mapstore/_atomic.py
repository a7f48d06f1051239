"""Atomic file writes with the user's umask: every output of every goslam command goes through here.

A temp file in the target's folder (so the rename cannot cross a filesystem), widened from tempfile's 0600 to what
`open()` would have made (0666 less the umask: `_modes.honour_umask`), flushed and fsynced, then renamed over the
target. A reader sees the old file or the new one, never half of one; a failure leaves the old one untouched.
"""
from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from ._errors import MapInputError
from ._modes import honour_umask


class AtomicFile:
    """An open temp file that becomes `path` on `commit()` and vanishes on `abort()` (for writers that keep a
    file open across calls, e.g. an MCAP log writer). `parents=True` creates missing folders first."""

    def __init__(self, path: str | Path, *, parents: bool = False) -> None:
        self.path = Path(path)
        if parents:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        elif not self.path.parent.is_dir():
            raise MapInputError(f"output directory {self.path.parent} does not exist")
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp")
        self.tmp_path = Path(tmp)
        try:
            honour_umask(tmp, directory=False)
            self.file: BinaryIO = os.fdopen(fd, "w+b")
        except BaseException:
            os.close(fd)
            self.tmp_path.unlink(missing_ok=True)
            raise
        self.done = False

    def commit(self) -> Path:
        """Flush, fsync and rename into place; returns the path."""
        if self.done:
            return self.path
        try:
            self.file.flush()
            os.fsync(self.file.fileno())
            self.file.close()
            os.replace(self.tmp_path, self.path)
        except BaseException:
            self.abort()
            raise
        self.done = True
        return self.path

    def abort(self) -> None:
        """Close and remove the temp file; the target is untouched."""
        if not self.file.closed:
            self.file.close()
        self.tmp_path.unlink(missing_ok=True)
        self.done = True


@contextmanager
def atomic_write(path: str | Path, *, parents: bool = False) -> Iterator[BinaryIO]:
    """`with atomic_write(out) as f: f.write(...)`: `out` appears whole on a clean exit, not at all on an error."""
    af = AtomicFile(path, parents=parents)
    try:
        yield af.file
    except BaseException:
        af.abort()
        raise
    af.commit()


def write_bytes_atomic(path: str | Path, data: bytes, *, parents: bool = False) -> Path:
    with atomic_write(path, parents=parents) as f:
        f.write(data)
    return Path(path)
