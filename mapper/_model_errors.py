"""Errors of the model backends (embedders, detectors, segmenters); all are input errors (CLI exit 2)."""
from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from ._errors import InputError, MapperError


class ModelConfigError(InputError):
    """A model spec or config value is wrong (unknown backend, bad option, unknown key)."""

    def __init__(self, what: str, problem: str) -> None:
        self.what = what
        self.problem = problem
        super().__init__(f"{what}: {problem}")


class ModelFileError(InputError):
    """A model file named in the config is missing, unreadable or not a valid model."""

    def __init__(self, role: str, path: str | Path, problem: str) -> None:
        self.role = role
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"{role} model file {str(path)!r}: {problem}")


class ModelSignatureError(InputError):
    """A model file loads, but its inputs/outputs are not the ones this backend feeds and reads."""

    def __init__(self, role: str, path: str | Path, *, kind: str, expected: Iterable[str],
                 found: Iterable[str], detail: str = "") -> None:
        self.role = role
        self.path = Path(path)
        self.kind = kind
        self.expected = list(expected)
        self.found = list(found)
        extra = f"; {detail}" if detail else ""
        super().__init__(
            f"{role} model file {str(path)!r} has the wrong {kind}: expected {self.expected}, found {self.found}{extra}"
            " (see docs/MODELS.md for the export recipe)")


class ModelRuntimeError(MapperError):
    """A model that validated at load failed while running (an internal failure, CLI exit 1)."""
