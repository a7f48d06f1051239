"""`make_segmenter(name, config, *, embedder)` and the typed configs behind the `[segment]` TOML table.

    [segment]                    # keys here apply to whichever backend is chosen ...
    segmenter = "grounded"       # (read by the build, passed over here, like `embedder`)
    min_pixels = 20
    [segment.annotations]        # ... and a backend's own table overrides them
    match_threshold = 0.55
    family_threshold = 0.80
    [segment.grounded]
    detector = "models/groundingdino_swint.onnx"      # relative paths: against base_dir (the config file's folder)
    tokenizer = "models/bert-base-uncased/tokenizer.json"   # or vocab.txt
    sam_encoder = "models/mobile_sam_encoder.onnx"    # both or neither (neither: box-shaped masks)
    sam_decoder = "models/mobile_sam_decoder.onnx"
    tagger = "vocabulary"                              # "vocabulary" | "vlm" | "none" (prompts only)
    vocabulary = ["chair", "table", "sofa"]
    [segment.vlm]                                      # or [segment.grounded.vlm]
    model = "gpt-4o-mini"                              # default: $GOSLAM_VLM_MODEL
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._model_errors import ModelConfigError
from ..embed import TextEmbedder
from ._types import Segmenter
from ._vlm import VlmConfig

SEGMENTERS = ("annotations", "grounded", "none")
# Keys of the [segment] table that the build reads itself (which backend, which embedder); not backend options.
PASS_THROUGH_KEYS = ("segmenter", "embedder")


@dataclass(frozen=True)
class AnnotationsConfig:
    min_pixels: int = 20
    match_threshold: float = 0.55
    family_threshold: float = 0.80


@dataclass(frozen=True)
class GroundedConfig:
    detector: str | None = None
    tokenizer: str | None = None
    sam_encoder: str | None = None
    sam_decoder: str | None = None
    box_threshold: float = 0.35
    text_threshold: float = 0.25
    nms_iou: float = 0.5
    agnostic_nms: bool = False
    max_detections: int = 50
    min_pixels: int = 20
    short_side: int = 800
    max_side: int = 1333
    max_text_tokens: int = 256
    sam_image_size: int = 1024
    tagger: str = "vocabulary"
    vocabulary: tuple[str, ...] = ()
    vlm: VlmConfig = field(default_factory=VlmConfig)


def _coerce(section: str, key: str, value: Any, ftype: Any) -> Any:
    where = f"[{section}] {key}"
    t = ftype if isinstance(ftype, str) else getattr(ftype, "__name__", str(ftype))
    if t in ("bool",):
        if not isinstance(value, bool):
            raise ModelConfigError(where, f"expected true/false, got {value!r}")
        return value
    if t in ("int",):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ModelConfigError(where, f"expected an integer, got {value!r}")
        return value
    if t in ("float",):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ModelConfigError(where, f"expected a number, got {value!r}")
        return float(value)
    if t.startswith("str"):              # "str" and "str | None"
        if not isinstance(value, (str, Path)):
            raise ModelConfigError(where, f"expected a string, got {value!r}")
        return str(value)
    if t.startswith("tuple[str"):
        if isinstance(value, str) or not all(isinstance(v, str) for v in value):
            raise ModelConfigError(where, f"expected a list of strings, got {value!r}")
        return tuple(value)
    return value


def _build(cls, section: str, values: Mapping[str, Any]):
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ModelConfigError(f"[{section}]", f"unknown key(s) {unknown}; known: {sorted(fields)}")
    kwargs = {k: _coerce(section, k, v, fields[k].type) for k, v in values.items()}
    return cls(**kwargs)


def _section(config: Mapping[str, Any] | None, name: str, cls) -> tuple[dict, dict]:
    """(keys for `cls` from the top level merged with config[name], other sub-tables)."""
    config = dict(config or {})
    known = {f.name for f in dataclasses.fields(cls)}
    all_keys = ({f.name for f in dataclasses.fields(AnnotationsConfig)} | {f.name for f in dataclasses.fields(
        GroundedConfig)})
    merged: dict[str, Any] = {}
    for k, v in config.items():
        if k in SEGMENTERS or k == "vlm" or k in PASS_THROUGH_KEYS:
            continue
        if k not in all_keys:
            raise ModelConfigError("[segment]", f"unknown key {k!r}; known: {sorted(all_keys | {'vlm'})} and the "
                                   f"tables {list(SEGMENTERS[:2])}")
        if k in known:
            merged[k] = v
    own = config.get(name) or {}
    if not isinstance(own, Mapping):
        raise ModelConfigError(f"[segment] {name}", "expected a table")
    merged.update(own)
    return merged, config


def parse_annotations_config(config: Mapping[str, Any] | None) -> AnnotationsConfig:
    merged, _ = _section(config, "annotations", AnnotationsConfig)
    return _build(AnnotationsConfig, "segment.annotations", merged)


def parse_grounded_config(config: Mapping[str, Any] | None) -> GroundedConfig:
    merged, config = _section(config, "grounded", GroundedConfig)
    vlm_values = dict(config.get("vlm") or {})
    vlm_values.update(merged.pop("vlm", None) or {})
    cfg = _build(GroundedConfig, "segment.grounded", merged)
    return dataclasses.replace(cfg, vlm=_build(VlmConfig, "segment.vlm", vlm_values))


def _path(value: str | None, key: str, base_dir: Path | None) -> Path:
    if not value:
        raise ModelConfigError(f"[segment.grounded] {key}", "not set; the grounded segmenter needs the detector and "
                               "its tokenizer (see docs/MODELS.md)")
    p = Path(value).expanduser()
    return p if p.is_absolute() or base_dir is None else Path(base_dir) / p


def make_segmenter(name: str, config: Mapping[str, Any] | AnnotationsConfig | GroundedConfig | None = None, *,
                   embedder: TextEmbedder | None = None, device: str = "cpu",
                   base_dir: str | Path | None = None) -> Segmenter:
    """name: "annotations" | "grounded" | "none". config: the [segment] table (a mapping, see module doc) or a
    typed config. embedder: matches prompts to annotation labels (annotations). Model files are opened and their
    signatures checked here, so a bad file fails before a build starts; call `.check()` on the result to reach
    external services (the VLM tagger) too."""
    if name == "none":
        from ._grounded import NullSegmenter

        return NullSegmenter()
    if name == "annotations":
        from ._annotations import AnnotationsSegmenter

        cfg = config if isinstance(config, AnnotationsConfig) else parse_annotations_config(
            None if isinstance(config, GroundedConfig) else config)
        return AnnotationsSegmenter(embedder=embedder, min_pixels=cfg.min_pixels,
                                    match_threshold=cfg.match_threshold, family_threshold=cfg.family_threshold)
    if name == "grounded":
        cfg = config if isinstance(config, GroundedConfig) else parse_grounded_config(
            None if isinstance(config, AnnotationsConfig) else config)
        return _make_grounded(cfg, device=device, base_dir=Path(base_dir) if base_dir else None)
    raise ModelConfigError("segmenter", f"unknown segmenter {name!r}; expected one of {list(SEGMENTERS)}")


def _make_grounded(cfg: GroundedConfig, *, device: str, base_dir: Path | None):
    from ._grounded import GroundedSegmenter
    from ._grounding_dino import GroundingDinoDetector
    from ._sam import SamBoxSegmenter
    from ._taggers import VocabularyTagger
    from ._vlm import VlmTagger

    if cfg.tagger not in ("vocabulary", "vlm", "none"):
        raise ModelConfigError("[segment.grounded] tagger", f"{cfg.tagger!r}; expected vocabulary, vlm or none")
    if cfg.tagger == "vocabulary" and not cfg.vocabulary:
        raise ModelConfigError("[segment.grounded] vocabulary", "empty; list the labels to detect, or set tagger = "
                               "\"vlm\" (a vision-language model names them) or \"none\" (prompted queries only)")
    if bool(cfg.sam_encoder) != bool(cfg.sam_decoder):
        raise ModelConfigError("[segment.grounded] sam_encoder/sam_decoder", "give both or neither")
    for key in ("box_threshold", "text_threshold", "nms_iou"):
        v = getattr(cfg, key)
        if not 0.0 <= v <= 1.0:
            raise ModelConfigError(f"[segment.grounded] {key}", f"must be in [0, 1], got {v}")
    # The tagger first: a bad VLM setting (no model named) should not wait for model loading.
    tagger = None
    if cfg.tagger == "vocabulary":
        tagger = VocabularyTagger(cfg.vocabulary)
    elif cfg.tagger == "vlm":
        tagger = VlmTagger(cfg.vlm)
    detector = GroundingDinoDetector(_path(cfg.detector, "detector", base_dir), _path(cfg.tokenizer, "tokenizer",
                                     base_dir), device=device, box_threshold=cfg.box_threshold,
                                     text_threshold=cfg.text_threshold, short_side=cfg.short_side,
                                     max_side=cfg.max_side, max_text_tokens=cfg.max_text_tokens)
    sam = None
    if cfg.sam_encoder:
        sam = SamBoxSegmenter(_path(cfg.sam_encoder, "sam_encoder", base_dir),
                              _path(cfg.sam_decoder, "sam_decoder", base_dir), device=device,
                              image_size=cfg.sam_image_size)
    return GroundedSegmenter(detector=detector, sam=sam, tagger=tagger, nms_iou=cfg.nms_iou,
                             agnostic_nms=cfg.agnostic_nms, max_detections=cfg.max_detections,
                             min_pixels=cfg.min_pixels)
