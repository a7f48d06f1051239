"""The root error of the mapper package; each subclass builds its own message."""
from __future__ import annotations

from schemas import GoslamError, UserInputError


class MapperError(GoslamError):
    """Root of every error the mapper raises on purpose."""


class InputError(MapperError, UserInputError):
    """Bad input from the user (a log, a flag, a config, a model file): the CLI exits 2."""
