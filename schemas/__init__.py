"""JSON Schemas of goslam's wire and disk formats, loadable as package data."""
from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=None)
def load_schema(name: str) -> dict:
    """Load `schemas/<name>.schema.json` (e.g. "query_reply")."""
    return json.loads(resources.files(__name__).joinpath(f"{name}.schema.json").read_text())


def validator(name: str):
    """A jsonschema validator for the named schema."""
    import jsonschema

    schema = load_schema(name)
    return jsonschema.Draft202012Validator(schema)
