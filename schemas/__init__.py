"""The contract package, the bottom layer: JSON Schemas of goslam's wire and disk formats (package data) and the
error rule every command follows (`UserInputError`, `exit_code`)."""
from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

from ._errors import (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    GoslamError,
    UserInputError,
    exit_code,
    is_user_input_error,
    one_line,
    report_error,
)

__all__ = [
    "EXIT_BAD_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED", "EXIT_OK", "GoslamError", "UserInputError", "exit_code",
    "is_user_input_error", "load_schema", "one_line", "report_error", "validator",
]


@lru_cache(maxsize=None)
def load_schema(name: str) -> dict:
    """Load `schemas/<name>.schema.json` (e.g. "query_reply")."""
    return json.loads(resources.files(__name__).joinpath(f"{name}.schema.json").read_text())


def validator(name: str):
    """A jsonschema validator for the named schema."""
    import jsonschema

    schema = load_schema(name)
    return jsonschema.Draft202012Validator(schema)
