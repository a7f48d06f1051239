"""The TextEmbedder interface (docs/ARCHITECTURE.md) and the helpers every backend shares."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from .._model_errors import ModelConfigError


@runtime_checkable
class TextEmbedder(Protocol):
    """Maps texts to unit vectors; cosine similarity is the dot product of two rows.

    `name` identifies the embedding space (a map stores it next to its class embeddings, and a query must use an
    embedder with the same name); `dim` is the row length.
    """

    name: str
    dim: int

    def embed(self, texts: Sequence[str]) -> np.ndarray:
        """texts (n,) -> (n, dim) float32, unit rows (L2 norm 1)."""
        ...


def check_texts(texts: Sequence[str]) -> list[str]:
    """Validate the argument of `embed`: a sequence of strings (a bare str is a mistake, not n characters)."""
    if isinstance(texts, (str, bytes)):
        raise ModelConfigError("embed(texts)", "expected a sequence of strings, got a single string")
    out = list(texts)
    for i, t in enumerate(out):
        if not isinstance(t, str):
            raise ModelConfigError("embed(texts)", f"item {i} is {type(t).__name__}, expected str")
    return out


def unit_rows(x: np.ndarray) -> np.ndarray:
    """(n, d) -> (n, d) float32 with L2-normalised rows (an all-zero row stays zero rather than becoming NaN)."""
    x = np.asarray(x, dtype=np.float64)
    norms = np.linalg.norm(x, axis=1, keepdims=True)
    return (x / np.where(norms > 0, norms, 1.0)).astype(np.float32)
