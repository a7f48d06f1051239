"""The grounded backend: tagger -> Grounding DINO boxes -> NMS -> SAM masks (all ONNX, CPU or CUDA)."""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._model_errors import ModelConfigError

from ._grounding_dino import GroundingDinoDetector
from ._ops import batched_nms, nms
from ._caption import CaptionBuilder
from ._registry import SegmenterBackend, model_path, register_segmenter
from ._sam import SamBoxSegmenter
from ._taggers import Tagger
from ._types import Detection, SegmentInputError, box_mask, check_prompts, check_rgb
from ._vlm import VlmConfig


@dataclass(frozen=True)
class GroundedConfig:
    """[segment.grounded]: model files (relative: against the config file's folder), thresholds, the tagger.

    detector / tokenizer: the Grounding DINO export and its tokenizer.json (or vocab.txt); sam_encoder /
    sam_decoder: both or neither (neither: box-shaped masks); tagger: "vocabulary" | "vlm" | "none" (prompts only);
    vlm: the [segment.vlm] (or [segment.grounded.vlm]) table."""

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


class GroundedSegmenter:
    """segment(rgb, prompts=None) tags the frame and detects the tags; segment(rgb, prompts=[text]) detects the
    texts. Each kept box (after per-label NMS, or across labels with agnostic_nms) is segmented by SAM (or, without
    SAM, filled as a box mask); masks with fewer than min_pixels pixels are dropped. Detection.label is the prompt /
    tag text, score the detector's, box the detector's box (pixel-centre convention)."""

    name = "grounded"

    def __init__(self, *, detector: GroundingDinoDetector, sam: SamBoxSegmenter | None = None,
                 tagger: Tagger | None = None, nms_iou: float = 0.5, agnostic_nms: bool = False,
                 max_detections: int = 50, min_pixels: int = 20) -> None:
        self.detector = detector
        self.sam = sam
        self.tagger = tagger
        self.nms_iou = float(nms_iou)
        self.agnostic_nms = bool(agnostic_nms)
        self.max_detections = int(max_detections)
        self.min_pixels = int(min_pixels)

    def check(self) -> None:
        """Reach the tagger's service (a VLM) now; models were validated when they were loaded."""
        if self.tagger is not None:
            self.tagger.check()

    def segment(self, rgb: np.ndarray, *, depth_m: np.ndarray | None = None, prompts: Sequence[str] | None = None,
                instances: np.ndarray | None = None, labels: Mapping[int, str] | None = None) -> list[Detection]:
        rgb = check_rgb(rgb)
        prompts = check_prompts(prompts)
        if prompts is None:
            if self.tagger is None:
                raise SegmentInputError("prompts", "the grounded segmenter has no tagger (tagger = \"none\"), so it "
                                        "needs prompts; set vocabulary = [...] or tagger = \"vlm\"")
            prompts = self.tagger.tag(rgb)
        if not prompts:
            return []
        # The caption cleans labels (lower case, no '.'); report the caller's spelling.
        original: dict[str, str] = {}
        for p in prompts:
            original.setdefault(CaptionBuilder.clean(p), p)
        found = self.detector.detect(rgb, prompts)
        if len(found.scores) == 0:
            return []
        if self.agnostic_nms:
            keep = nms(found.boxes, found.scores, self.nms_iou)
        else:
            keep = batched_nms(found.boxes, found.scores, np.asarray(found.labels), self.nms_iou)
        keep = keep[: self.max_detections]
        boxes = found.boxes[keep]
        height, width = rgb.shape[:2]
        if self.sam is not None:
            masks, _ = self.sam.masks(rgb, boxes)
        else:
            masks = np.stack([box_mask(b, height, width) for b in boxes])
        out = []
        for k, i in enumerate(keep):
            if np.count_nonzero(masks[k]) < self.min_pixels:
                continue
            label = found.labels[i]
            out.append(Detection(label=original.get(label, label), score=float(found.scores[i]), box_xyxy=boxes[k],
                                 mask=masks[k]))
        return out


class NullSegmenter:
    """--segmenter none: a map without objects."""

    name = "none"

    def check(self) -> None:
        pass

    def segment(self, rgb: np.ndarray, *, depth_m=None, prompts=None, instances=None, labels=None) -> list[Detection]:
        check_rgb(rgb)
        return []



@dataclass(frozen=True)
class NoneConfig:
    """--segmenter none has no options."""


def _make_none(cfg: NoneConfig, *, embedder=None, device: str = "cpu", base_dir=None) -> NullSegmenter:
    return NullSegmenter()


def _make_grounded(cfg: GroundedConfig, *, embedder=None, device: str = "cpu",
                   base_dir: Path | None = None) -> GroundedSegmenter:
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
    why = "the grounded segmenter needs the detector and its tokenizer"
    detector = GroundingDinoDetector(
        model_path(cfg.detector, "detector", backend="grounded", base_dir=base_dir, why=why),
        model_path(cfg.tokenizer, "tokenizer", backend="grounded", base_dir=base_dir, why=why),
        device=device, box_threshold=cfg.box_threshold, text_threshold=cfg.text_threshold,
        short_side=cfg.short_side, max_side=cfg.max_side, max_text_tokens=cfg.max_text_tokens)
    sam = None
    if cfg.sam_encoder:
        sam = SamBoxSegmenter(model_path(cfg.sam_encoder, "sam_encoder", backend="grounded", base_dir=base_dir, why=""),
                              model_path(cfg.sam_decoder, "sam_decoder", backend="grounded", base_dir=base_dir,
                                         why=""),
                              device=device, image_size=cfg.sam_image_size)
    return GroundedSegmenter(detector=detector, sam=sam, tagger=tagger, nms_iou=cfg.nms_iou,
                             agnostic_nms=cfg.agnostic_nms, max_detections=cfg.max_detections,
                             min_pixels=cfg.min_pixels)


BACKEND = register_segmenter(SegmenterBackend(
    name="grounded", config_type=GroundedConfig, factory=_make_grounded,
    path_keys=("detector", "tokenizer", "sam_encoder", "sam_decoder"),
    summary="Grounding DINO (ONNX) boxes for text prompts + SAM (ONNX) masks"))
NONE_BACKEND = register_segmenter(SegmenterBackend(
    name="none", config_type=NoneConfig, factory=_make_none, summary="no objects"))
