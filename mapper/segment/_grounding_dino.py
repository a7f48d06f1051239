"""Grounding DINO (text-prompted box detector) through onnxruntime, with the reference pre/post-processing.

Expected ONNX signature (docs/MODELS.md has the export recipes; names in | are alternatives, [] optional):

    inputs : pixel_values | img | image | images   (1, 3, H, W) float32, ImageNet-normalised RGB
             input_ids (1, L) int64;  attention_mask (1, L) int64/bool
             [token_type_ids (1, L)]  [position_ids (1, L)]  [text_token_mask | text_self_attention_masks (1, L, L)]
             [pixel_mask (1, H, W)]
    outputs: logits | pred_logits  (1, Q, T) pre-sigmoid token scores, T >= L (the released models pad to 256)
             pred_boxes | boxes    (1, Q, 4) normalised (cx, cy, w, h) over the unpadded input image

H, W: fixed in the export -> the image is resized to exactly that size; dynamic -> short side `short_side` (800),
long side capped at `max_side` (1333), aspect kept.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._model_errors import ModelRuntimeError, ModelSignatureError
from .._onnx import TensorSpec, open_onnx
from ._caption import Caption, CaptionBuilder
from ._ops import resize_rgb, short_side_size, sigmoid, to_nchw_normalized

ROLE = "Grounding DINO detector"

INPUTS = {
    "image": TensorSpec(("pixel_values", "img", "image", "images"), rank=4),
    "input_ids": TensorSpec(("input_ids",), rank=2),
    "attention_mask": TensorSpec(("attention_mask",), rank=2),
    "token_type_ids": TensorSpec(("token_type_ids",), rank=2, required=False),
    "position_ids": TensorSpec(("position_ids",), rank=2, required=False),
    "text_token_mask": TensorSpec(("text_token_mask", "text_self_attention_masks"), rank=3, required=False),
    "pixel_mask": TensorSpec(("pixel_mask",), rank=3, required=False),
}
OUTPUTS = {
    "logits": TensorSpec(("logits", "pred_logits"), rank=3),
    "boxes": TensorSpec(("pred_boxes", "boxes"), rank=3),
}


@dataclass(frozen=True, eq=False)
class BoxDetections:
    """Detector output before NMS: boxes (K, 4) float32 xyxy px (pixel-centre convention, clipped to the image),
    scores (K,) float32, labels (K,) the label text of each box."""

    boxes: np.ndarray
    scores: np.ndarray
    labels: tuple[str, ...]


def decode_boxes(cxcywh: np.ndarray, height: int, width: int) -> np.ndarray:
    """(Q, 4) normalised (cx, cy, w, h) -> (Q, 4) float32 xyxy px in the pixel-centre convention, clipped to the
    image [-0.5, W - 0.5] x [-0.5, H - 0.5]. Normalised 0 is the image's left/top edge, 1 its right/bottom edge."""
    b = np.asarray(cxcywh, np.float64)
    x0 = (b[:, 0] - b[:, 2] / 2) * width - 0.5
    y0 = (b[:, 1] - b[:, 3] / 2) * height - 0.5
    x1 = (b[:, 0] + b[:, 2] / 2) * width - 0.5
    y1 = (b[:, 1] + b[:, 3] / 2) * height - 0.5
    out = np.stack([np.clip(x0, -0.5, width - 0.5), np.clip(y0, -0.5, height - 0.5),
                    np.clip(x1, -0.5, width - 0.5), np.clip(y1, -0.5, height - 0.5)], axis=1)
    return out.astype(np.float32)


class GroundingDinoDetector:
    """Text-prompted boxes: detect(rgb, labels) -> BoxDetections.

    A query is kept when its best token probability over all label tokens is > box_threshold; its label is the
    label whose token span holds the highest probability, which must be > text_threshold (else the query is dropped);
    its score is that probability.
    """

    def __init__(self, model_path: str | Path, tokenizer_path: str | Path, *, device: str = "cpu",
                 box_threshold: float = 0.35, text_threshold: float = 0.25, short_side: int = 800,
                 max_side: int | None = 1333, max_text_tokens: int = 256) -> None:
        self.model = open_onnx(model_path, role=ROLE, device=device, inputs=INPUTS, outputs=OUTPUTS)
        dims = self.model.fixed_dims("image")
        if dims[1] not in (None, 3):
            raise ModelSignatureError(ROLE, model_path, kind="image input shape", expected=["(1, 3, H, W)"],
                                      found=[str(self.model.input_shapes[self.model.inputs["image"]])])
        self.fixed_hw = (dims[2], dims[3]) if dims[2] and dims[3] else None
        text_len = self.model.fixed_dims("input_ids")[1]
        self.fixed_text_len = text_len
        self.captions = CaptionBuilder(tokenizer_path, max_tokens=min(max_text_tokens, text_len or max_text_tokens))
        self.box_threshold = float(box_threshold)
        self.text_threshold = float(text_threshold)
        self.short_side = int(short_side)
        self.max_side = max_side

    def input_size(self, height: int, width: int) -> tuple[int, int]:
        """(h, w) of the image the network sees for an (height, width) frame."""
        if self.fixed_hw:
            return self.fixed_hw
        return short_side_size(height, width, self.short_side, self.max_side)

    def preprocess(self, rgb: np.ndarray) -> np.ndarray:
        h, w = self.input_size(*rgb.shape[:2])
        return to_nchw_normalized(resize_rgb(rgb, h, w))

    def detect(self, rgb: np.ndarray, labels: Sequence[str]) -> BoxDetections:
        height, width = rgb.shape[:2]
        image = self.preprocess(rgb)
        boxes, scores, names = [], [], []
        for caption in self.captions.build(labels):
            b, s, n = self._run(image, caption, height, width)
            boxes.append(b)
            scores.append(s)
            names.extend(n)
        if not boxes:
            return BoxDetections(np.zeros((0, 4), np.float32), np.zeros(0, np.float32), ())
        return BoxDetections(np.concatenate(boxes), np.concatenate(scores), tuple(names))

    def _run(self, image: np.ndarray, caption: Caption, height: int, width: int):
        n_tokens = caption.input_ids.size
        if self.fixed_text_len:
            caption = self.captions.padded(caption, self.fixed_text_len)
        feeds = {"image": image, "input_ids": caption.input_ids[None], "attention_mask": caption.attention_mask[None],
                 "token_type_ids": caption.token_type_ids[None],
                 "pixel_mask": np.ones((1,) + image.shape[2:], np.int64)}
        if "position_ids" in self.model.inputs or "text_token_mask" in self.model.inputs:
            mask, pos = self.captions.phrase_masks(caption.input_ids)
            feeds["position_ids"] = pos[None]
            feeds["text_token_mask"] = mask[None]
        try:
            logits, boxes = self.model.run(feeds, ("logits", "boxes"))
        except Exception as exc:
            raise ModelRuntimeError(f"{ROLE} {self.model.path} failed on image {image.shape}, "
                                    f"{caption.input_ids.size} tokens: {exc}") from exc
        logits = np.asarray(logits)[0]
        boxes = np.asarray(boxes)[0]
        if logits.shape[1] < n_tokens or boxes.shape != (logits.shape[0], 4):
            raise ModelRuntimeError(f"{ROLE} {self.model.path}: outputs logits {logits.shape} / boxes {boxes.shape} "
                                    f"do not fit {n_tokens} tokens (expected (Q, >= {n_tokens}) and (Q, 4))")
        probs = sigmoid(logits[:, :n_tokens])
        # Per query and label: the best probability among the label's tokens.
        per_label = np.stack([probs[:, span].max(axis=1) if span.size else np.zeros(len(probs), np.float32)
                              for span in caption.spans], axis=1)
        best = per_label.argmax(axis=1)
        score = per_label[np.arange(len(probs)), best]
        keep = (score > self.box_threshold) & (score > self.text_threshold)
        xyxy = decode_boxes(boxes[keep], height, width)
        return xyxy, score[keep].astype(np.float32), [caption.labels[j] for j in best[keep]]
