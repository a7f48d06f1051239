"""`make_embedder(spec)`: the one place that turns a config string into a TextEmbedder."""
from __future__ import annotations

from pathlib import Path

from .._model_errors import ModelConfigError
from ._protocol import TextEmbedder

SPECS = ("minilm", "all-MiniLM-L6-v2", "clip-onnx:MODEL.onnx")


def make_embedder(spec: str = "minilm", *, device: str = "cpu", tokenizer_path: str | Path | None = None,
                  backend: str = "numpy") -> TextEmbedder:
    """spec: "minilm" (default; also its embedder name "all-MiniLM-L6-v2") or "clip-onnx:PATH" (a CLIP text
    encoder in ONNX; its tokenizer is `tokenizer_path` or tokenizer.json next to the model). An embedder's `name` is
    a valid spec again, so a map's stored embedder name recreates the embedder that built it. backend: the MiniLM
    backend ("numpy", fast to load, or "sentence-transformers", which runs on `device`).
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ModelConfigError("embedder", f"empty embedder spec; expected one of {list(SPECS)}")
    spec = spec.strip()
    if spec.lower() in ("minilm", "all-minilm-l6-v2", "sentence-transformers/all-minilm-l6-v2"):
        from ._minilm import MiniLMEmbedder

        if tokenizer_path is not None:
            raise ModelConfigError("embedder", "tokenizer_path is only for clip-onnx embedders")
        return MiniLMEmbedder(device=device, backend=backend)
    if spec.startswith("clip-onnx:"):
        path = spec[len("clip-onnx:"):].strip()
        if not path:
            raise ModelConfigError("embedder", "clip-onnx needs a model path: clip-onnx:/path/to/text_encoder.onnx")
        from ._clip_onnx import OnnxClipTextEmbedder

        return OnnxClipTextEmbedder(path, tokenizer_path, device=device)
    raise ModelConfigError("embedder", f"unknown embedder {spec!r}; expected one of {list(SPECS)}")
