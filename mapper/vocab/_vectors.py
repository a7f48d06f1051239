"""Embedder vectors of the vocabulary's texts (every surface form and definition), per embedder.

The package ships them for the default embedder (data/minilm.npz); any other embedder (a CLIP ONNX text encoder)
computes its own once, ~35 s for MiniLM-sized models on 2 cores, and caches them under
$XDG_CACHE_HOME/goslam/vocab (~/.cache/goslam/vocab), written atomically.
"""
from __future__ import annotations

import hashlib
import os
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ._errors import VocabularyFileError
from ._vocab import Vocabulary

KIND_FORM, KIND_DEF = 0, 1


@dataclass(frozen=True)
class TextRows:
    """The vocabulary's embedded texts: texts (R,), concept (R,) int32 concept index, kind (R,) int8 (form/def)."""

    texts: tuple[str, ...]
    concept: np.ndarray
    kind: np.ndarray

    @property
    def digest(self) -> str:
        return hashlib.sha256("\n".join(self.texts).encode()).hexdigest()[:16]


def text_rows(vocab: Vocabulary) -> TextRows:
    texts, concept, kind = [], [], []
    for i, c in enumerate(vocab.concepts):
        for f in c.forms:
            texts.append(f)
            concept.append(i)
            kind.append(KIND_FORM)
        if c.definition:
            texts.append(c.definition)
            concept.append(i)
            kind.append(KIND_DEF)
    return TextRows(tuple(texts), np.asarray(concept, np.int32), np.asarray(kind, np.int8))


def compute_vectors(vocab: Vocabulary, embedder, *, progress: bool = False, batch: int = 256) -> np.ndarray:
    """(R, D) float32 unit rows, row r = embedder.embed(text_rows(vocab).texts[r])."""
    rows = text_rows(vocab)
    out = []
    rng = range(0, len(rows.texts), batch)
    if progress and sys.stderr.isatty():
        from tqdm import tqdm

        rng = tqdm(rng, desc=f"embedding the vocabulary ({embedder.name})", unit="batch", file=sys.stderr)
    for s in rng:
        out.append(np.asarray(embedder.embed(list(rows.texts[s:s + batch])), np.float32))
    return np.concatenate(out) if out else np.zeros((0, embedder.dim), np.float32)


def _quantise(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    scale = np.maximum(np.abs(v).max(axis=1, keepdims=True), 1e-12) / 127.0
    return np.round(v / scale).astype(np.int8), scale.astype(np.float32)


def save_vectors(path: str | Path, vectors: np.ndarray, *, vocab: Vocabulary, embedder: str) -> None:
    """int8 rows with a per-row scale (cosine error ~1e-3, a quarter of float32's size), written atomically."""
    path = Path(path)
    q, scale = _quantise(np.asarray(vectors, np.float32))
    from mapstore import atomic_write

    with atomic_write(path, parents=True) as f:
        np.savez_compressed(f, q=q, scale=scale, digest=np.array(text_rows(vocab).digest),
                            embedder=np.array(embedder))


def read_vectors(path: str | Path, *, vocab: Vocabulary, embedder: str) -> np.ndarray | None:
    """The vectors in `path` when they were made for this vocabulary and embedder, else None."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with np.load(path) as z:
            if str(z["embedder"]) != embedder or str(z["digest"]) != text_rows(vocab).digest:
                return None
            v = z["q"].astype(np.float32) * z["scale"]
    except (OSError, ValueError, KeyError) as exc:
        raise VocabularyFileError(path, f"cannot be read ({exc}); delete it to recompute") from None
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return (v / np.where(n > 0, n, 1.0)).astype(np.float32)


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "goslam" / "vocab"


def vocabulary_vectors(vocab: Vocabulary, embedder, *, progress: bool = False) -> np.ndarray:
    """(R, D) unit rows for text_rows(vocab): shipped (default embedder), cached, or computed and cached."""
    shipped = Path(str(resources.files("mapper.vocab").joinpath("data/minilm.npz")))
    v = read_vectors(shipped, vocab=vocab, embedder=embedder.name)
    if v is not None:
        return v
    safe = hashlib.sha256(embedder.name.encode()).hexdigest()[:16]
    cached = cache_dir() / f"{safe}-{text_rows(vocab).digest}.npz"
    v = read_vectors(cached, vocab=vocab, embedder=embedder.name)
    if v is not None:
        return v
    v = compute_vectors(vocab, embedder, progress=progress)
    try:
        save_vectors(cached, v, vocab=vocab, embedder=embedder.name)
    except OSError:
        pass   # a read-only home only costs the next start the same wait
    return v
