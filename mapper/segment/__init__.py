"""Object segmentation backends: images -> Detection(label, score, box, mask, instance_id).

    Detection, Segmenter                  the interface (docs/ARCHITECTURE.md)
    AnnotationsSegmenter                  simulator instance masks + labels; prompts matched with a text embedder
    GroundedSegmenter                     Grounding DINO (ONNX) boxes + SAM / MobileSAM / EdgeSAM (ONNX) masks
    VocabularyTagger, VlmTagger           what the grounded backend prompts for when it proposes objects
    make_segmenter(name, config, *, embedder)   "annotations" | "grounded" | "none"

Models and their expected ONNX signatures: docs/MODELS.md. onnxruntime is imported only when a model is loaded.
"""
from __future__ import annotations

from .._model_errors import ModelConfigError, ModelFileError, ModelRuntimeError, ModelSignatureError
from ._annotations import AnnotationsSegmenter, LabelMatch, LabelMatcher
from ._factory import SEGMENTERS, AnnotationsConfig, GroundedConfig, make_segmenter
from ._grounded import GroundedSegmenter, NullSegmenter
from ._grounding_dino import GroundingDinoDetector
from ._ops import box_iou, nms
from ._sam import SamBoxSegmenter
from ._taggers import Tagger, VocabularyTagger, parse_labels
from ._types import Detection, Segmenter, SegmentInputError, box_from_mask, box_mask, normalize_label
from ._vlm import (VlmAuthError, VlmConfig, VlmReplyError, VlmRequestError, VlmTagger, VlmUnreachableError)

__all__ = [
    "Detection", "Segmenter", "SEGMENTERS", "make_segmenter",
    "AnnotationsSegmenter", "AnnotationsConfig", "LabelMatcher", "LabelMatch",
    "GroundedSegmenter", "GroundedConfig", "GroundingDinoDetector", "SamBoxSegmenter", "NullSegmenter",
    "Tagger", "VocabularyTagger", "VlmTagger", "VlmConfig", "parse_labels",
    "box_from_mask", "box_mask", "box_iou", "nms", "normalize_label",
    "SegmentInputError", "ModelConfigError", "ModelFileError", "ModelSignatureError", "ModelRuntimeError",
    "VlmUnreachableError", "VlmAuthError", "VlmRequestError", "VlmReplyError",
]
