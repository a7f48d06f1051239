"""Text embedders: the bundled MiniLM (one shared load per test module) and a CLIP text encoder in ONNX."""
from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

from mapper._errors import InputError
from mapper.embed import (ModelConfigError, ModelFileError, ModelSignatureError, TextEmbedder, make_embedder,
                          unit_rows)


@pytest.fixture(scope="module")
def minilm():
    from mapper.embed import MiniLMEmbedder

    return MiniLMEmbedder()


def test_minilm_shape_unit_rows_and_meaning(minilm):
    assert isinstance(minilm, TextEmbedder)
    assert minilm.name == "all-MiniLM-L6-v2" and minilm.dim == 384 and minilm.backend == "numpy"
    v = minilm.embed(["sofa", "couch", "refrigerator", "office chair"])
    assert v.shape == (4, 384) and v.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-5)
    sims = v @ v.T
    assert sims[0, 1] > 0.75 > sims[0, 2]            # synonyms close, unrelated objects far
    assert minilm.embed([]).shape == (0, 384)
    np.testing.assert_allclose(minilm.embed(["sofa"])[0], v[0], atol=1e-5)    # batch-independent
    with pytest.raises(ModelConfigError, match="single string"):
        minilm.embed("sofa")
    with pytest.raises(ModelConfigError, match="item 1"):
        minilm.embed(["sofa", 3])


def test_minilm_is_loaded_once_per_process_and_offline(minilm):
    from mapper.embed import MiniLMEmbedder

    # Identity, not timing (the test machine is shared): the second embedder reuses the loaded model.
    again = make_embedder("minilm")
    assert isinstance(again, MiniLMEmbedder) and again._model is minilm._model
    assert make_embedder(minilm.name)._model is minilm._model       # a map's stored name recreates it
    assert os.environ["HF_HUB_OFFLINE"] == "1" and os.environ["TRANSFORMERS_OFFLINE"] == "1"


def test_numpy_backend_equals_sentence_transformers(minilm):
    """The fast numpy forward against the library pipeline it re-implements (the reference twin)."""
    pytest.importorskip("sentence_transformers")
    from mapper.embed import MiniLMEmbedder

    ref = MiniLMEmbedder(backend="sentence-transformers")
    assert ref.name == minilm.name and ref.dim == minilm.dim
    texts = ["office chair", "a red sofa next to the window", "TV", "ünïcödé lamp", "the lamp by the bed " * 55, "!"]
    np.testing.assert_allclose(minilm.embed(texts), ref.embed(texts), atol=2e-5)     # 275 tokens: both cut at 256


def test_erf_approximation():
    import math

    from mapper.embed._minilm_numpy import _erf

    x = np.linspace(-6, 6, 2001)
    np.testing.assert_allclose(_erf(x), [math.erf(v) for v in x], atol=2e-7)


def test_make_embedder_rejects_unknown_specs():
    with pytest.raises(ModelConfigError, match="unknown embedder 'word2vec'"):
        make_embedder("word2vec")
    with pytest.raises(ModelConfigError, match="needs a model path"):
        make_embedder("clip-onnx:")
    with pytest.raises(InputError):
        make_embedder("")
    with pytest.raises(ModelConfigError, match="backend"):
        make_embedder("minilm", backend="onnx")


def test_unit_rows_keeps_zero_rows_finite():
    out = unit_rows(np.array([[3.0, 4.0], [0.0, 0.0]]))
    np.testing.assert_allclose(out, [[0.6, 0.8], [0.0, 0.0]])


# -- CLIP text encoder in ONNX ---------------------------------------------------------------------------------------

torch = pytest.importorskip("torch")


def _clip_tokenizer(path):
    from tokenizers import Tokenizer, models, normalizers, pre_tokenizers, processors, trainers

    tok = Tokenizer(models.BPE(unk_token="<|endoftext|>"))
    tok.normalizer = normalizers.Sequence([normalizers.NFC(), normalizers.Lowercase()])
    tok.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    trainer = trainers.BpeTrainer(vocab_size=300, special_tokens=["<|startoftext|>", "<|endoftext|>"],
                                  initial_alphabet=pre_tokenizers.ByteLevel.alphabet())
    tok.train_from_iterator(["a photo of a chair", "office chair", "a red sofa", "potted plant on a table",
                             "the lamp by the window"] * 5, trainer)
    bos, eos = tok.token_to_id("<|startoftext|>"), tok.token_to_id("<|endoftext|>")
    tok.post_processor = processors.TemplateProcessing(single="<|startoftext|> $A <|endoftext|>",
                                                       special_tokens=[("<|startoftext|>", bos), ("<|endoftext|>", eos)])
    tok.save(str(path))
    return tok


class TinyClipText(torch.nn.Module):
    """Embeds tokens, adds positions, and pools: masked mean (text_embeds) or per-token states (last_hidden_state)."""

    def __init__(self, vocab=300, dim=6, hidden=False):
        super().__init__()
        g = torch.Generator().manual_seed(0)
        self.emb = torch.nn.Parameter(torch.randn(vocab, 8, generator=g))
        self.pos = torch.nn.Parameter(torch.randn(80, 8, generator=g))
        self.proj = torch.nn.Parameter(torch.randn(8, dim, generator=g))
        self.hidden = hidden

    def forward(self, input_ids, attention_mask):
        x = self.emb[input_ids] + self.pos[: input_ids.shape[1]][None]
        if self.hidden:
            # A causal running mean, so the state at <|endoftext|> depends on the whole text (as in CLIP).
            csum = torch.cumsum(x * attention_mask[..., None], dim=1)
            count = torch.cumsum(attention_mask, dim=1)[..., None].clamp(min=1)
            return (csum / count) @ self.proj
        m = attention_mask[..., None].float()
        return ((x * m).sum(1) / m.sum(1)) @ self.proj


def _export(module, path, names, dynamic=True, length=5):
    ids = torch.zeros(1, length, dtype=torch.long)
    axes = {"input_ids": {0: "n", 1: "L"}, "attention_mask": {0: "n", 1: "L"}} if dynamic else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(module, (ids, torch.ones_like(ids)), str(path), input_names=["input_ids", "attention_mask"],
                          output_names=names, dynamic_axes=axes, dynamo=False, opset_version=17)
    return path


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    d = tmp_path_factory.mktemp("clip")
    tok = _clip_tokenizer(d / "tokenizer.json")
    pooled = TinyClipText()
    hidden = TinyClipText(hidden=True)
    return {"dir": d, "tok": tok, "pooled": pooled, "hidden": hidden,
            "pooled_onnx": _export(pooled, d / "text.onnx", ["text_embeds"]),
            "hidden_onnx": _export(hidden, d / "hidden.onnx", ["last_hidden_state"]),
            "fixed_onnx": _export(pooled, d / "fixed.onnx", ["text_embeds"], dynamic=False, length=77)}


def _reference(module, tok, texts):
    """The module run in torch on the tokenizer's own ids, one text at a time (no padding to get wrong)."""
    rows = []
    for t in texts:
        ids = torch.tensor([tok.encode(t).ids])
        with torch.no_grad():
            out = module(ids, torch.ones_like(ids))
        rows.append((out[0, -1] if out.ndim == 3 else out[0]).numpy())
    return unit_rows(np.stack(rows))


TEXTS = ["office chair", "a red sofa", "the lamp by the window with a potted plant on a table"]


def test_clip_onnx_matches_torch_reference_with_padding(clip):
    from mapper.embed import OnnxClipTextEmbedder

    emb = OnnxClipTextEmbedder(clip["pooled_onnx"])               # tokenizer.json next to the model
    assert isinstance(emb, TextEmbedder) and emb.dim == 6
    v = emb.embed(TEXTS)
    assert v.shape == (3, 6) and v.dtype == np.float32
    # The batch pads the short texts; the attention mask must make that invisible.
    np.testing.assert_allclose(v, _reference(clip["pooled"], clip["tok"], TEXTS), atol=1e-5)
    np.testing.assert_allclose(emb.embed(TEXTS[:1])[0], v[0], atol=1e-5)
    assert emb.embed([]).shape == (0, 6)


def test_clip_onnx_last_hidden_state_pooled_at_end_token(clip):
    from mapper.embed import OnnxClipTextEmbedder

    emb = OnnxClipTextEmbedder(clip["hidden_onnx"], clip["dir"] / "tokenizer.json")
    np.testing.assert_allclose(emb.embed(TEXTS), _reference(clip["hidden"], clip["tok"], TEXTS), atol=1e-5)


def test_clip_onnx_fixed_batch_and_length_export(clip):
    from mapper.embed import OnnxClipTextEmbedder

    fixed = OnnxClipTextEmbedder(clip["fixed_onnx"], clip["dir"] / "tokenizer.json")
    assert fixed.fixed_length == 77
    np.testing.assert_allclose(fixed.embed(TEXTS), _reference(clip["pooled"], clip["tok"], TEXTS), atol=1e-5)
    # Longer than 77 tokens: truncated, but the end token stays last (CLIP pools there).
    ids, mask = fixed._encode(["chair " * 200])
    assert ids.shape == (1, 77) and mask.sum() == 77 and ids[0, -1] == clip["tok"].token_to_id("<|endoftext|>")


def test_make_embedder_clip_spec_round_trips(clip):
    emb = make_embedder(f"clip-onnx:{clip['pooled_onnx']}")
    assert emb.name == f"clip-onnx:{clip['pooled_onnx'].resolve()}"
    np.testing.assert_allclose(make_embedder(emb.name).embed(["sofa"]), emb.embed(["sofa"]), atol=1e-6)


def test_clip_onnx_bad_files_are_input_errors(clip, tmp_path):
    from mapper.embed import OnnxClipTextEmbedder

    with pytest.raises(ModelFileError, match="missing.onnx.*no such file"):
        OnnxClipTextEmbedder(tmp_path / "missing.onnx", clip["dir"] / "tokenizer.json")
    with pytest.raises(ModelFileError, match="tokenizer.json.*no such file"):
        OnnxClipTextEmbedder(clip["pooled_onnx"], tmp_path / "tokenizer.json")
    bad = _export(TinyClipText(), tmp_path / "bad.onnx", ["features_of_text"])
    with pytest.raises(ModelSignatureError) as err:
        OnnxClipTextEmbedder(bad, clip["dir"] / "tokenizer.json")
    assert "text_embeds" in str(err.value) and "features_of_text" in str(err.value) and "bad.onnx" in str(err.value)
    notjson = tmp_path / "tok.json"
    notjson.write_text("{oops")
    with pytest.raises(ModelFileError, match="tokenizer.json|tok.json"):
        OnnxClipTextEmbedder(clip["pooled_onnx"], notjson)


def test_cuda_device_falls_back_to_cpu_with_a_warning(clip, caplog):
    import onnxruntime as ort

    from mapper.embed import OnnxClipTextEmbedder
    from mapper._onnx import providers_for

    if "CUDAExecutionProvider" in ort.get_available_providers():
        assert providers_for("cuda")[0] == "CUDAExecutionProvider"
        return
    with caplog.at_level("WARNING"):
        emb = OnnxClipTextEmbedder(clip["pooled_onnx"], device="cuda")
    assert "CUDAExecutionProvider" in caplog.text
    assert emb.embed(["sofa"]).shape == (1, 6)
    with pytest.raises(ModelConfigError, match="unknown device 'tpu'"):
        providers_for("tpu")
