"""The root error of the mapstore package; each subclass builds its own message.

Errors caused by what the user handed us (a path that is not a map, a damaged or too-new map, a bad argument) also
derive from `schemas.UserInputError`: every CLI exits 2 on those, 1 on anything else (`schemas.exit_code`).
"""
from __future__ import annotations

from pathlib import Path

from schemas import GoslamError, UserInputError


class MapstoreError(GoslamError):
    """Root of every error mapstore raises on purpose."""


class MapInputError(MapstoreError, UserInputError):
    """Bad input (an argument, an array of the wrong shape, a missing source file)."""

    def __init__(self, what: str) -> None:
        super().__init__(what)


class NotAMapError(MapstoreError, UserInputError):
    """The path is not a committed map directory (missing, a temp dir, no manifest)."""

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{path}: not a goslam map ({reason})")


class UnsupportedVersionError(MapstoreError, UserInputError):
    """The map was written by a newer (or unknown) format version than this reader supports."""

    def __init__(self, path: str | Path, found: object, supported: int) -> None:
        self.path = Path(path)
        self.found = found
        self.supported = supported
        super().__init__(
            f"{path}: map format version {found} is not supported by this mapstore (reads versions 1..{supported}); "
            f"upgrade goslam to open it"
        )


class CorruptMapError(MapstoreError, UserInputError):
    """A file of the map is damaged, missing or inconsistent with the manifest."""

    def __init__(self, file: str | Path, detail: str) -> None:
        self.file = str(file)
        self.detail = detail
        super().__init__(f"{file}: {detail}")


class MapWriteError(MapstoreError):
    """Writing a map failed or the writer was misused (the previous map, if any, is untouched)."""

    def __init__(self, path: str | Path, detail: str) -> None:
        self.path = Path(path)
        self.detail = detail
        super().__init__(f"cannot write map {path}: {detail}")


class RenderUnavailableError(MapstoreError, UserInputError):
    """A rendering backend (the mapper rasterizer) is not installed or not importable."""

    def __init__(self, what: str, cause: str) -> None:
        super().__init__(f"{what} is unavailable: {cause}")
