"""The root error of the mapstore package; each subclass builds its own message.

`input_error = True` marks errors caused by what the user handed us (a path that is not a map, a damaged or
too-new map, a bad argument): the CLI maps those to exit status 2, anything else to 1.
"""
from __future__ import annotations

from pathlib import Path


class MapstoreError(Exception):
    """Root of every error mapstore raises on purpose."""

    input_error = False


class InputError(MapstoreError):
    """Bad input (an argument, an array of the wrong shape, a missing source file)."""

    input_error = True

    def __init__(self, what: str) -> None:
        super().__init__(what)


class NotAMapError(MapstoreError):
    """The path is not a committed map directory (missing, a temp dir, no manifest)."""

    input_error = True

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{path}: not a goslam map ({reason})")


class UnsupportedVersionError(MapstoreError):
    """The map was written by a newer (or unknown) format version than this reader supports."""

    input_error = True

    def __init__(self, path: str | Path, found: object, supported: int) -> None:
        self.path = Path(path)
        self.found = found
        self.supported = supported
        super().__init__(
            f"{path}: map format version {found} is not supported by this mapstore (reads versions 1..{supported}); "
            f"upgrade goslam to open it"
        )


class CorruptMapError(MapstoreError):
    """A file of the map is damaged, missing or inconsistent with the manifest."""

    input_error = True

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


class RenderUnavailableError(MapstoreError):
    """A rendering backend (the mapper rasterizer) is not installed or not importable."""

    input_error = True

    def __init__(self, what: str, cause: str) -> None:
        super().__init__(f"{what} is unavailable: {cause}")
