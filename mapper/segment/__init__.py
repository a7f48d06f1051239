"""Object segmentation backends: images -> Detection(label, score, box, mask, instance_id).

    Detection, Segmenter                  the interface (docs/ARCHITECTURE.md)
    AnnotationsSegmenter                  simulator instance masks + labels; prompts matched with a text embedder
    GroundedSegmenter                     Grounding DINO (ONNX) boxes + SAM / MobileSAM / EdgeSAM (ONNX) masks
    DetectSegmenter                       a closed-vocabulary ONNX box detector (YOLOX, COCO) + SAM or depth masks
    depth_box_mask                        the weight-free box-prompted segmenter (aligned depth, optional colour)
    VocabularyTagger, VlmTagger           what the grounded backend prompts for when it proposes objects
    make_segmenter(name, config, *, embedder)   any registered backend: segmenter_names()
    segment_at_resolution, carry_detections     segment one resolution, use the masks at another (build, queryd)
    register_segmenter(SegmenterBackend(...))  how a backend module adds itself (docs/ARCHITECTURE.md)

Models and their expected ONNX signatures: docs/MODELS.md. onnxruntime is imported only when a model is loaded.
"""
from __future__ import annotations

from .._model_errors import ModelConfigError, ModelFileError, ModelRuntimeError, ModelSignatureError
# Importing a backend module registers it; the order here is the order of the --segmenter choices.
from ._annotations import AnnotationsConfig, AnnotationsSegmenter, LabelMatch, LabelMatcher
from ._grounded import GroundedConfig, GroundedSegmenter, NullSegmenter
from ._detect import COCO_CLASSES, COCO_SYNONYMS, DetectConfig, DetectSegmenter, OnnxBoxDetector
from ._boxseg import BoxSegOptions, depth_box_mask, depth_box_mask_reference
from ._resolution import carry_detections, segment_at_resolution
from ._registry import (SegmenterBackend, make_segmenter, parse_segment_config, record_model_paths,
                        register_segmenter, segmenter_backend, segmenter_names)
from ._grounding_dino import GroundingDinoDetector
from ._ops import box_iou, nms
from ._sam import SamBoxSegmenter
from ._taggers import Tagger, VocabularyTagger, parse_labels
from ._types import Detection, Segmenter, SegmentInputError, box_from_mask, box_mask, normalize_label
from ._vlm import (VlmAuthError, VlmConfig, VlmReplyError, VlmRequestError, VlmTagger, VlmUnreachableError)

__all__ = [
    "Detection", "Segmenter", "carry_detections", "segment_at_resolution", "make_segmenter", "segmenter_names", "segmenter_backend", "register_segmenter",
    "SegmenterBackend", "parse_segment_config", "record_model_paths",
    "DetectSegmenter", "DetectConfig", "OnnxBoxDetector", "COCO_CLASSES", "COCO_SYNONYMS",
    "BoxSegOptions", "depth_box_mask", "depth_box_mask_reference",
    "AnnotationsSegmenter", "AnnotationsConfig", "LabelMatcher", "LabelMatch",
    "GroundedSegmenter", "GroundedConfig", "GroundingDinoDetector", "SamBoxSegmenter", "NullSegmenter",
    "Tagger", "VocabularyTagger", "VlmTagger", "VlmConfig", "parse_labels",
    "box_from_mask", "box_mask", "box_iou", "nms", "normalize_label",
    "SegmentInputError", "ModelConfigError", "ModelFileError", "ModelSignatureError", "ModelRuntimeError",
    "VlmUnreachableError", "VlmAuthError", "VlmRequestError", "VlmReplyError",
]
