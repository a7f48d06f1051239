"""Taggers name the objects in a keyframe so the grounded backend knows what to prompt the detector with.

    VocabularyTagger(labels)   the same fixed vocabulary for every frame
    VlmTagger(config)          asks an OpenAI-compatible vision-language model (see _vlm.py)

`parse_labels(text)` turns whatever a chat model wrote into clean labels.
"""
from __future__ import annotations

import json
import re
from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .._model_errors import ModelConfigError
from ._types import normalize_label


@runtime_checkable
class Tagger(Protocol):
    name: str

    def tag(self, rgb: np.ndarray) -> list[str]:
        """(H, W, 3) uint8 -> distinct normalised labels of the objects in view (may be empty)."""
        ...

    def check(self) -> None:
        """Raise an InputError now if tagging cannot work (an unreachable service), before a build starts."""
        ...


def clean_labels(items: Sequence[str], *, max_words: int = 6, max_labels: int | None = None) -> list[str]:
    """Normalise (normalize_label), drop empties and over-long phrases, de-duplicate keeping first-seen order."""
    out: dict[str, None] = {}
    for item in items:
        label = normalize_label(str(item))
        if not label or len(label) > 60 or len(label.split()) > max_words:
            continue
        out.setdefault(label, None)
        if max_labels is not None and len(out) >= max_labels:
            break
    return list(out)


class VocabularyTagger:
    """Tags every frame with the same labels (a closed vocabulary; the detector decides which are in view)."""

    name = "vocabulary"

    def __init__(self, labels: Sequence[str]) -> None:
        if isinstance(labels, str):
            raise ModelConfigError("vocabulary", "expected a list of labels, got a single string")
        self.labels = clean_labels(labels)
        if not self.labels:
            raise ModelConfigError("vocabulary", "the tagger vocabulary is empty; list the labels to look for, e.g. "
                                   "vocabulary = [\"chair\", \"table\"]")

    def tag(self, rgb: np.ndarray) -> list[str]:
        return list(self.labels)

    def check(self) -> None:
        pass


# Keys a model tends to put its list under, most specific first.
_LIST_KEYS = ("objects", "labels", "items", "tags", "classes", "object_labels", "detections", "names", "result",
              "results")
_NAME_KEYS = ("label", "name", "object", "class", "category", "tag")
_FENCE = re.compile(r"```[a-zA-Z0-9_-]*\s*\n?(.*?)```", re.S)
_MAX_PLAIN_WORDS = 4
_BULLET = re.compile(r"^\s*(?:[-*+\u2022]|\d+[.)]|\(\d+\))\s*")


def _from_value(value: Any) -> list[str] | None:
    """Labels from a decoded JSON value, or None if it does not look like a label list."""
    if isinstance(value, list):
        out = []
        for item in value:
            if isinstance(item, str):
                out.append(item)
            elif isinstance(item, dict):
                name = next((item[k] for k in _NAME_KEYS if isinstance(item.get(k), str)), None)
                if name is not None:
                    out.append(name)
        return out if out or not value else None
    if isinstance(value, dict):
        for k in _LIST_KEYS:
            if k in value:
                got = _from_value(value[k]) if isinstance(value[k], list) else None
                if got is not None:
                    return got
                if isinstance(value[k], str):
                    return _split_plain(value[k])
        for v in value.values():
            if isinstance(v, list):
                got = _from_value(v)
                if got is not None:
                    return got
    return None


def _json_candidates(text: str):
    """Every JSON array/object embedded in `text`, in order of appearance."""
    decoder = json.JSONDecoder()
    for m in re.finditer(r"[\[{]", text):
        try:
            value, _ = decoder.raw_decode(text, m.start())
        except ValueError:
            continue
        yield value


def _split_plain(text: str) -> list[str]:
    """A comma/semicolon/newline separated list, bullets and numbering removed, prose lines dropped."""
    items: list[str] = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.endswith(":"):
            continue
        if ":" in line:                       # "Objects I see: chair, table" -> the part after the colon
            line = line.rsplit(":", 1)[1]
        line = _BULLET.sub("", line)
        parts = re.split(r"[,;]", line)
        if len(parts) > 1:
            # "a chair, a table and a lamp": the last item carries the conjunction.
            last = re.split(r"\s+(?:and|&)\s+", parts[-1])
            parts = parts[:-1] + last
        parts = [p for p in parts if p.strip()]
        # A line with a long clause is prose ("I'm sorry, I cannot see any objects."), not a list.
        if any(len(p.split()) > _MAX_PLAIN_WORDS for p in parts):
            continue
        items.extend(parts)
    return items


def parse_labels(text: str, *, max_labels: int | None = None) -> list[str]:
    """A chat model's answer -> clean labels. Accepts a JSON array (of strings or of {"label": ...} objects), a JSON
    object with a list field ("objects", "labels", ...), either inside ``` fences or surrounded by chatty text, and
    falls back to comma / newline separated lists (prose lines of more than four words are dropped there)."""
    if not isinstance(text, str):
        return []
    sources = [m.group(1) for m in _FENCE.finditer(text)] + [text]
    for src in sources:
        try:
            got = _from_value(json.loads(src))
        except ValueError:
            got = None
        if got is None:
            got = next((g for v in _json_candidates(src) if (g := _from_value(v)) is not None), None)
        if got is not None:
            return clean_labels(got, max_labels=max_labels)
    body = sources[0] if len(sources) > 1 else text
    return clean_labels(_split_plain(body), max_words=_MAX_PLAIN_WORDS, max_labels=max_labels)
