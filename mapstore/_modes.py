"""File modes that honour the user's umask.

`tempfile.mkstemp` / `mkdtemp` create 0600 / 0700 whatever the umask (they must: the name is guessable), so a map
or an export renamed into place from one would be unreadable to every other account. Each temp path is widened
here to what a plain `open()` / `mkdir()` would have made: 0666 / 0777 less the umask.
"""
from __future__ import annotations

import os
import threading
from pathlib import Path

_lock = threading.Lock()


def current_umask() -> int:
    """The process umask, e.g. 0o022. Read from /proc where the kernel reports it (no race); elsewhere set and
    restored under a lock (os.umask is the only portable way to read it)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _lock:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def honour_umask(path: str | Path, *, directory: bool) -> None:
    """chmod a just-created temp file (0666 & ~umask) or directory (0777 & ~umask)."""
    os.chmod(path, (0o777 if directory else 0o666) & ~current_umask())
