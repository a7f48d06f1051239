"""Text embedders: texts -> unit vectors, for class matching at build and query time.

    TextEmbedder           the protocol: name, dim, embed(texts) -> (n, dim) float32 unit rows
    MiniLMEmbedder         default, all-MiniLM-L6-v2 (bundled, offline), dim 384; numpy forward (fast load) or
                           sentence-transformers (the reference, runs on cuda)
    OnnxClipTextEmbedder   a CLIP text encoder exported to ONNX + its tokenizer.json
    make_embedder(spec)    "minilm" | "clip-onnx:PATH"

Heavy imports (torch, sentence-transformers, onnxruntime) happen only when an embedder is built.
"""
from __future__ import annotations

from .._model_errors import ModelConfigError, ModelFileError, ModelRuntimeError, ModelSignatureError
from ._factory import make_embedder
from ._protocol import TextEmbedder, unit_rows

__all__ = ["TextEmbedder", "MiniLMEmbedder", "OnnxClipTextEmbedder", "make_embedder", "unit_rows",
           "ModelConfigError", "ModelFileError", "ModelSignatureError", "ModelRuntimeError"]


def __getattr__(name: str):
    # Lazy: importing mapper.embed must not import torch (mapper info / mapstore stay fast).
    if name == "MiniLMEmbedder":
        from ._minilm import MiniLMEmbedder
        return MiniLMEmbedder
    if name == "OnnxClipTextEmbedder":
        from ._clip_onnx import OnnxClipTextEmbedder
        return OnnxClipTextEmbedder
    raise AttributeError(f"module 'mapper.embed' has no attribute {name!r}")
