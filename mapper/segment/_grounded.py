"""The grounded backend: tagger -> Grounding DINO boxes -> NMS -> SAM masks (all ONNX, CPU or CUDA)."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ._grounding_dino import GroundingDinoDetector
from ._ops import batched_nms, nms
from ._caption import CaptionBuilder
from ._sam import SamBoxSegmenter
from ._taggers import Tagger
from ._types import Detection, SegmentInputError, box_mask, check_prompts, check_rgb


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

