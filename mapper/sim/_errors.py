"""Input errors of the simulator; each builds its own message (the CLI maps InputError to exit 2)."""
from __future__ import annotations

from collections.abc import Sequence

from .._errors import InputError


class UnknownSceneError(InputError):
    """A scene name that the simulator does not know."""

    def __init__(self, name: str, valid: Sequence[str]) -> None:
        self.name = name
        self.valid = tuple(valid)
        super().__init__(f"unknown scene {name!r}; valid scenes: {', '.join(self.valid)}")


class SimulateOptionError(InputError):
    """A simulator option outside its valid range."""

    def __init__(self, option: str, value: object, requirement: str) -> None:
        self.option = option
        self.value = value
        super().__init__(f"{option}={value!r} is invalid: {requirement}")
