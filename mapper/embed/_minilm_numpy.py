"""all-MiniLM-L6-v2 forward pass in numpy over the bundled safetensors weights.

Why: importing sentence-transformers (+ transformers, torch, sklearn) costs 5 s on an idle 2-core machine and over
12 s on a busy one, while the daemon must be ready in under 15 s. The network is small (6 BERT layers, 384 wide), so
numpy runs it in a few milliseconds per short text and the whole load is the weight file read (~0.3 s).

This is exactly the sentence-transformers pipeline of the bundled model (modules.json): BertModel -> mean pooling over
the attention mask (1_Pooling/config.json) -> L2 normalisation, with max_seq_length 256 (sentence_bert_config.json)
and the bundled tokenizer.json. tests/mapper/test_embed.py compares it with sentence-transformers itself.
"""
from __future__ import annotations

import contextlib
import json
import threading
from pathlib import Path

import numpy as np

from .._model_errors import ModelFileError


# Below this many tokens the GEMMs are too small to gain from BLAS threads, and on a busy machine OpenBLAS's spinning
# threads make one short query 10-20x slower (measured 25 ms single-threaded vs 460 ms with 2 threads, load 10).
_MULTITHREAD_TOKENS = 2048
_BLAS_LOCK = threading.Lock()


@contextlib.contextmanager
def _single_thread_blas():
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:               # optional: without it BLAS keeps its own threading
        yield
        return
    # One limiter at a time: overlapping set/restore pairs from two threads could leave the limit behind.
    with _BLAS_LOCK, threadpool_limits(limits=1, user_api="blas"):
        yield


def _erf(x: np.ndarray) -> np.ndarray:
    """erf by Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7, below float32 resolution of GELU's output)."""
    s = np.sign(x)
    a = np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t + 0.254829592) * t \
        * np.exp(-a * a)
    return s * y


def _gelu(x: np.ndarray) -> np.ndarray:
    # BERT's "gelu" is the exact erf form, not the tanh approximation.
    return (0.5 * x * (1.0 + _erf(x / np.float32(np.sqrt(2.0))))).astype(np.float32)


def _layer_norm(x: np.ndarray, w: np.ndarray, b: np.ndarray, eps: float) -> np.ndarray:
    mu = x.mean(-1, keepdims=True)
    var = ((x - mu) ** 2).mean(-1, keepdims=True)
    return (x - mu) / np.sqrt(var + eps) * w + b


class MiniLMNumpy:
    """BERT encoder + mean pooling + normalisation. encode(texts) -> (n, 384) float32 unit rows."""

    def __init__(self, model_dir: str | Path) -> None:
        from safetensors.numpy import load_file
        from tokenizers import Tokenizer

        model_dir = Path(model_dir)
        try:
            cfg = json.loads((model_dir / "config.json").read_text())
            st_cfg = json.loads((model_dir / "sentence_bert_config.json").read_text())
            self.w = {k: v.astype(np.float32) for k, v in load_file(str(model_dir / "model.safetensors")).items()}
            self.tok = Tokenizer.from_file(str(model_dir / "tokenizer.json"))
        except (OSError, ValueError, KeyError) as exc:
            raise ModelFileError("text embedder", model_dir, f"incomplete MiniLM model folder ({exc})") from exc
        # Contiguous (in, out) copies of the dense weights, made once (GEMM-friendly layout).
        self.wt = {k[: -len(".weight")]: np.ascontiguousarray(v.T) for k, v in self.w.items()
                   if k.startswith("encoder.layer.") and k.endswith(".weight") and v.ndim == 2}
        self.layers = int(cfg["num_hidden_layers"])
        self.heads = int(cfg["num_attention_heads"])
        self.hidden = int(cfg["hidden_size"])
        self.eps = float(cfg.get("layer_norm_eps", 1e-12))
        self.max_len = int(st_cfg.get("max_seq_length", 256))
        self.tok.no_padding()
        self.tok.enable_truncation(self.max_len)
        self.pad_id = self.tok.token_to_id("[PAD]") or 0

    def tokenize(self, texts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        encs = self.tok.encode_batch(texts)
        n = max(len(e.ids) for e in encs)
        ids = np.full((len(texts), n), self.pad_id, np.int64)
        mask = np.zeros((len(texts), n), np.float32)
        for i, e in enumerate(encs):
            ids[i, :len(e.ids)] = e.ids
            mask[i, :len(e.ids)] = 1
        return ids, mask

    def encode(self, texts: list[str]) -> np.ndarray:
        ids, mask = self.tokenize(texts)
        if ids.size > _MULTITHREAD_TOKENS:
            return self._forward(ids, mask)
        with _single_thread_blas():
            return self._forward(ids, mask)

    def _forward(self, ids: np.ndarray, mask: np.ndarray) -> np.ndarray:
        w = self.w
        b, n = ids.shape
        x = (w["embeddings.word_embeddings.weight"][ids] + w["embeddings.position_embeddings.weight"][:n][None]
             + w["embeddings.token_type_embeddings.weight"][0])
        x = _layer_norm(x, w["embeddings.LayerNorm.weight"], w["embeddings.LayerNorm.bias"], self.eps)
        h, d = self.heads, self.hidden // self.heads
        bias = ((1.0 - mask) * np.float32(-1e9))[:, None, None, :]        # padding keys get no attention
        for i in range(self.layers):
            p = f"encoder.layer.{i}."

            def lin(t, name):
                # One 2-D GEMM over all tokens with the pre-transposed weight: a 3-D @ 2-D product would run one
                # small GEMM per text and re-read the weight each time.
                flat = t.reshape(-1, t.shape[-1]) @ self.wt[p + name] + w[p + name + ".bias"]
                return flat.reshape(t.shape[:-1] + (flat.shape[-1],))

            q = lin(x, "attention.self.query").reshape(b, n, h, d).transpose(0, 2, 1, 3)
            k = lin(x, "attention.self.key").reshape(b, n, h, d).transpose(0, 2, 1, 3)
            v = lin(x, "attention.self.value").reshape(b, n, h, d).transpose(0, 2, 1, 3)
            s = q @ k.transpose(0, 1, 3, 2) / np.float32(np.sqrt(d)) + bias
            s = np.exp(s - s.max(-1, keepdims=True))
            a = (s / s.sum(-1, keepdims=True)) @ v
            a = a.transpose(0, 2, 1, 3).reshape(b, n, self.hidden)
            x = _layer_norm(x + lin(a, "attention.output.dense"), w[p + "attention.output.LayerNorm.weight"],
                            w[p + "attention.output.LayerNorm.bias"], self.eps)
            f = lin(_gelu(lin(x, "intermediate.dense")), "output.dense")
            x = _layer_norm(x + f, w[p + "output.LayerNorm.weight"], w[p + "output.LayerNorm.bias"], self.eps)
        pooled = (x * mask[..., None]).sum(1) / np.maximum(mask.sum(1, keepdims=True), 1e-9)
        return pooled.astype(np.float32)
