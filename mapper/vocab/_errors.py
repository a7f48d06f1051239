"""Errors of the vocabulary; input errors (CLI exit 2) name the file or value that is wrong."""
from __future__ import annotations

from pathlib import Path

from .._errors import InputError


class VocabularyFileError(InputError):
    """A vocabulary or vector file is missing, unreadable, or not what it claims to be."""

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"vocabulary file {str(path)!r} {problem}")
