"""A CLIP text encoder exported to ONNX, tokenised with a Hugging Face `tokenizer.json` (the `tokenizers` package).

We do not re-implement CLIP's byte-level BPE: the `tokenizer.json` that ships with every Hugging Face CLIP checkpoint
(e.g. openai/clip-vit-base-patch32) holds the exact normaliser, BPE merges and the <|startoftext|> ... <|endoftext|>
template, and `tokenizers` runs it. See docs/MODELS.md for the export recipe and the expected signature:

    inputs : input_ids (n, L) int64 [, attention_mask (n, L) int64]     L = 77 for CLIP (fixed or dynamic)
    outputs: text_embeds | pooler_output | pooled_output | text_features | sentence_embedding  (n, D)
             or last_hidden_state (n, L, D), pooled here at the last real token (CLIP's <|endoftext|>)
"""
from __future__ import annotations

import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._model_errors import ModelConfigError, ModelFileError, ModelRuntimeError, ModelSignatureError
from .._onnx import TensorSpec, open_onnx
from ._protocol import check_texts, unit_rows

EMBEDDING_OUTPUTS = ("text_embeds", "pooler_output", "pooled_output", "text_features", "sentence_embedding",
                     "last_hidden_state")

_INPUTS = {
    "input_ids": TensorSpec(("input_ids",), rank=2),
    "attention_mask": TensorSpec(("attention_mask",), rank=2, required=False),
}
_OUTPUTS = {"embeds": TensorSpec(EMBEDDING_OUTPUTS)}


def load_tokenizer(path: str | Path, *, role: str):
    """A `tokenizers.Tokenizer` from a tokenizer.json, with its own padding/truncation switched off (we pad)."""
    from tokenizers import Tokenizer

    path = Path(path).expanduser()
    if not path.is_file():
        raise ModelFileError(role, path, "no such file")
    try:
        tok = Tokenizer.from_file(str(path))
    except Exception as exc:
        raise ModelFileError(role, path, f"not a Hugging Face tokenizer.json ({str(exc)[:200]})") from exc
    tok.no_padding()
    tok.no_truncation()
    return tok


class OnnxClipTextEmbedder:
    """Texts -> (n, D) float32 unit rows from a CLIP text encoder in ONNX.

    model_path: the .onnx file; tokenizer_path: its tokenizer.json (default: tokenizer.json next to the model).
    max_length: tokens per text including the start/end tokens (CLIP: 77); a model with a fixed sequence length uses
    that instead. pad_token: the padding token (default: the tokenizer's own, else <|endoftext|>, else id 0).
    """

    def __init__(self, model_path: str | Path, tokenizer_path: str | Path | None = None, *, device: str = "cpu",
                 max_length: int = 77, pad_token: str | None = None, name: str | None = None) -> None:
        model_path = Path(model_path).expanduser()
        if tokenizer_path is None:
            tokenizer_path = model_path.with_name("tokenizer.json")
        self.model_path = model_path
        self.tokenizer_path = Path(tokenizer_path).expanduser()
        self._model = open_onnx(model_path, role="CLIP text encoder", device=device, inputs=_INPUTS, outputs=_OUTPUTS)
        self._tok = load_tokenizer(self.tokenizer_path, role="CLIP tokenizer")
        fixed = self._model.fixed_dims("input_ids")
        self.fixed_length = fixed[1]
        self.max_length = int(self.fixed_length or max_length)
        if self.max_length < 2:
            raise ModelConfigError("clip max_length", f"{self.max_length} leaves no room for start/end tokens")
        self.pad_id = self._pad_id(pad_token)
        self._lock = threading.Lock()
        self.name = name or f"clip-onnx:{model_path.resolve()}"
        # One probe run: the model really runs with our feeds, and it tells us D when the output shape is dynamic.
        probe = self._forward(["a photo of a chair"])
        self.dim = int(probe.shape[1])

    def _pad_id(self, pad_token: str | None) -> int:
        if pad_token is not None:
            pid = self._tok.token_to_id(pad_token)
            if pid is None:
                raise ModelConfigError("clip pad_token", f"{pad_token!r} is not in {self.tokenizer_path}")
            return pid
        for cand in ("<|endoftext|>", "<pad>", "[PAD]"):
            pid = self._tok.token_to_id(cand)
            if pid is not None:
                return pid
        return 0

    def _encode(self, texts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        encs = self._tok.encode_batch(texts)
        length = self.fixed_length or min(self.max_length, max(len(e.ids) for e in encs))
        ids = np.full((len(texts), length), self.pad_id, np.int64)
        mask = np.zeros((len(texts), length), np.int64)
        for i, e in enumerate(encs):
            row = e.ids
            if len(row) > length:
                # Keep the end token: CLIP pools at it. Truncate the words, not the template.
                row = row[:length - 1] + row[-1:]
            ids[i, :len(row)] = row
            mask[i, :len(row)] = 1
        return ids, mask

    def _forward(self, texts: list[str]) -> np.ndarray:
        ids, mask = self._encode(texts)
        try:
            with self._lock:
                (out,) = self._model.run({"input_ids": ids, "attention_mask": mask}, ("embeds",))
        except Exception as exc:
            raise ModelRuntimeError(f"CLIP text encoder {self.model_path} failed on input_ids {ids.shape}: {exc}") from exc
        out = np.asarray(out)
        if out.ndim == 3 and out.shape[:2] == ids.shape:
            # last_hidden_state: pool at the last real token, which the CLIP template makes <|endoftext|>.
            last = mask.sum(axis=1) - 1
            out = out[np.arange(len(texts)), last]
        if out.ndim != 2 or out.shape[0] != len(texts):
            raise ModelSignatureError("CLIP text encoder", self.model_path, kind="output shape",
                                      expected=[f"({len(texts)}, D) or ({len(texts)}, {ids.shape[1]}, D)"],
                                      found=[str(tuple(out.shape))])
        return out

    def embed(self, texts: Sequence[str]) -> np.ndarray:
        texts = check_texts(texts)
        if not texts:
            return np.zeros((0, self.dim), np.float32)
        rows = []
        # A fixed-batch export (n = 1) is common; a dynamic one takes the whole list.
        fixed_batch = self._model.fixed_dims("input_ids")[0]
        step = fixed_batch or 256
        for i in range(0, len(texts), step):
            chunk = texts[i:i + step]
            if fixed_batch and len(chunk) < fixed_batch:
                out = self._forward(chunk + [""] * (fixed_batch - len(chunk)))[:len(chunk)]
            else:
                out = self._forward(chunk)
            rows.append(out)
        return unit_rows(np.concatenate(rows, axis=0))

    def __repr__(self) -> str:
        return f"OnnxClipTextEmbedder({str(self.model_path)!r}, dim={self.dim})"
