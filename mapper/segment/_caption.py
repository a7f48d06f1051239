"""Grounding DINO's text side: the caption "label1 . label2 .", BERT WordPiece tokens, per-label token spans, and the
phrase-wise attention mask / position ids of the reference implementation.

The tokenizer is BERT uncased WordPiece (Grounding DINO's text backbone is bert-base-uncased) loaded with the
`tokenizers` package from either a Hugging Face tokenizer.json or a plain vocab.txt.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._model_errors import ModelConfigError, ModelFileError
from ._types import normalize_label

SPECIAL_TOKENS = ("[CLS]", "[SEP]", ".", "?")   # phrase delimiters of Grounding DINO


@dataclass(frozen=True, eq=False)
class Caption:
    """One tokenised caption. input_ids/attention_mask/token_type_ids: (L,) int64; spans[j]: token indices (int64)
    of labels[j] inside the caption."""

    text: str
    labels: tuple[str, ...]
    input_ids: np.ndarray
    attention_mask: np.ndarray
    token_type_ids: np.ndarray
    spans: tuple[np.ndarray, ...]


def load_wordpiece(path: str | Path, *, role: str = "Grounding DINO tokenizer"):
    """A `tokenizers` tokenizer from tokenizer.json (used as is) or vocab.txt (BERT uncased WordPiece)."""
    path = Path(path).expanduser()
    if not path.is_file():
        raise ModelFileError(role, path, "no such file (give the detector's tokenizer.json or vocab.txt)")
    try:
        if path.suffix == ".json":
            from tokenizers import Tokenizer

            tok = Tokenizer.from_file(str(path))
        else:
            from tokenizers import BertWordPieceTokenizer

            tok = BertWordPieceTokenizer(str(path), lowercase=True)
    except Exception as exc:
        raise ModelFileError(role, path, f"not a tokenizer.json or WordPiece vocab.txt ({str(exc)[:200]})") from exc
    tok.no_padding()
    tok.no_truncation()
    for t in ("[CLS]", "[SEP]", "."):
        if tok.token_to_id(t) is None:
            raise ModelFileError(role, path, f"vocabulary lacks {t!r}; Grounding DINO needs a BERT WordPiece vocab")
    return tok


class CaptionBuilder:
    """Builds Grounding DINO captions from labels, splitting them into several captions when they exceed
    `max_tokens` (the model's text length, 256 for the released checkpoints)."""

    def __init__(self, tokenizer_path: str | Path, *, max_tokens: int = 256) -> None:
        self.tokenizer_path = Path(tokenizer_path)
        self.tok = load_wordpiece(tokenizer_path)
        if max_tokens < 4:
            raise ModelConfigError("max_text_tokens", f"must be >= 4, got {max_tokens}")
        self.max_tokens = int(max_tokens)
        self.special_ids = np.array([i for t in SPECIAL_TOKENS if (i := self.tok.token_to_id(t)) is not None],
                                    np.int64)
        self.pad_id = self.tok.token_to_id("[PAD]") or 0

    @staticmethod
    def clean(label: str) -> str:
        # '.' and '?' delimit phrases for the model: inside a label they would split it in two.
        return normalize_label(label.replace(".", " ").replace("?", " "))

    def _count(self, label: str) -> int:
        return len(self.tok.encode(label, add_special_tokens=False).ids) + 1     # + the " ." after it

    def build(self, labels: Sequence[str]) -> list[Caption]:
        """labels -> captions covering every distinct (cleaned) label once, each within max_tokens."""
        cleaned = [c for c in dict.fromkeys(self.clean(l) for l in labels) if c]
        chunks: list[list[str]] = []
        used = 2                                   # [CLS] ... [SEP]
        for label in cleaned:
            n = self._count(label)
            if n + 2 > self.max_tokens:
                raise ModelConfigError("grounded prompt", f"label {label!r} alone needs {n + 2} tokens, more than "
                                       f"the detector's {self.max_tokens}")
            if not chunks or used + n > self.max_tokens:
                chunks.append([])
                used = 2
            chunks[-1].append(label)
            used += n
        return [self._caption(c) for c in chunks]

    def _caption(self, labels: list[str]) -> Caption:
        text, bounds = "", []
        for label in labels:
            start = len(text)
            text += label
            bounds.append((start, len(text)))
            text += " . "
        text = text.rstrip()
        enc = self.tok.encode(text)
        ids = np.asarray(enc.ids, np.int64)
        offsets = enc.offsets
        spans = []
        for start, end in bounds:
            spans.append(np.asarray([k for k, (s, e) in enumerate(offsets) if e > s and s >= start and e <= end],
                                    np.int64))
        return Caption(text=text, labels=tuple(labels), input_ids=ids, attention_mask=np.ones_like(ids),
                       token_type_ids=np.zeros_like(ids), spans=tuple(spans))

    def padded(self, caption: Caption, length: int) -> Caption:
        """The caption padded with [PAD] (attention 0) to a model's fixed text length."""
        n = caption.input_ids.size
        if n > length:
            raise ModelConfigError("grounded prompt", f"caption needs {n} tokens, the detector takes {length}")
        pad = length - n
        return Caption(text=caption.text, labels=caption.labels,
                       input_ids=np.concatenate([caption.input_ids, np.full(pad, self.pad_id, np.int64)]),
                       attention_mask=np.concatenate([caption.attention_mask, np.zeros(pad, np.int64)]),
                       token_type_ids=np.zeros(length, np.int64), spans=caption.spans)

    def phrase_masks(self, input_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(L,) ids -> text self-attention mask (L, L) bool and position ids (L,) int64, as
        generate_masks_with_special_tokens_and_transfer_map in the Grounding DINO reference: tokens attend within
        their phrase (the run ending at a delimiter), positions restart at 0 after each delimiter."""
        return phrase_masks(input_ids, self.special_ids)


def phrase_masks(input_ids: np.ndarray, special_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ids = np.asarray(input_ids)
    n = ids.size
    mask = np.eye(n, dtype=bool)
    pos = np.zeros(n, np.int64)
    prev = 0
    for col in np.flatnonzero(np.isin(ids, special_ids)):
        col = int(col)
        if col == 0 or col == n - 1:
            mask[col, col] = True
            pos[col] = 0
        else:
            mask[prev + 1:col + 1, prev + 1:col + 1] = True
            pos[prev + 1:col + 1] = np.arange(col - prev)
        prev = col
    return mask, pos
