"""SAM-family box-prompted masks (SAM, MobileSAM, EdgeSAM exports) through onnxruntime: image encoder + prompt decoder.

Expected ONNX signatures (docs/MODELS.md; names in | are alternatives, [] optional):

  encoder inputs : image | images | input_image | pixel_values   (1, 3, S, S) float32, S = 1024 (read from the model
                   when fixed): RGB resized so its long side is S, normalised with mean (123.675, 116.28, 103.53)
                   and std (58.395, 57.12, 57.375) on 0..255, zero-padded at the bottom/right to S x S
  encoder outputs: image_embeddings | embeddings   (1, C, s, s)
  decoder inputs : image_embeddings (1, C, s, s); point_coords (1, N, 2) float32 in the resized-image pixel frame;
                   point_labels (1, N); [mask_input (1, 1, 4s, 4s)]; [has_mask_input (1,)]; [orig_im_size (2,)]
  decoder outputs: masks | low_res_masks (1, K, h, w) logits; [iou_predictions | scores (1, K)]

A box prompt is its two corners as points with labels 2 (top-left) and 3 (bottom-right), coordinates scaled by the
resize (x * new_w / W, y * new_h / H). When the decoder takes orig_im_size and has an output named `masks`, that
output is taken as full-resolution (H, W) logits (the official segment-anything export); otherwise the mask output is
low-resolution logits over the padded S x S input: bilinear up-sampling to S x S, crop to the resized image
(new_h, new_w), bilinear up-sampling to (H, W). Mask = logits > 0. With K > 1 masks the one with the highest
predicted IoU is used (mask 0 without scores).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .._model_errors import ModelRuntimeError, ModelSignatureError
from .._onnx import TensorSpec, open_onnx
from ._ops import long_side_size, resize_bilinear, resize_rgb, to_nchw_normalized

SAM_MEAN = np.array([123.675, 116.28, 103.53], np.float32) / 255.0
SAM_STD = np.array([58.395, 57.12, 57.375], np.float32) / 255.0

ENCODER_INPUTS = {"image": TensorSpec(("image", "images", "input_image", "pixel_values"), rank=4)}
ENCODER_OUTPUTS = {"embeddings": TensorSpec(("image_embeddings", "embeddings"), rank=4)}
DECODER_INPUTS = {
    "image_embeddings": TensorSpec(("image_embeddings", "embeddings"), rank=4),
    "point_coords": TensorSpec(("point_coords",), rank=3),
    "point_labels": TensorSpec(("point_labels",), rank=2),
    "mask_input": TensorSpec(("mask_input",), rank=4, required=False),
    "has_mask_input": TensorSpec(("has_mask_input",), rank=1, required=False),
    "orig_im_size": TensorSpec(("orig_im_size",), rank=1, required=False),
}
DECODER_OUTPUTS = {
    "masks": TensorSpec(("masks", "low_res_masks"), rank=4),
    "low_res_masks": TensorSpec(("low_res_masks",), rank=4, required=False),
    "scores": TensorSpec(("iou_predictions", "scores", "iou_scores"), rank=2, required=False),
}


class SamBoxSegmenter:
    """masks(rgb, boxes) -> (K, H, W) bool masks and (K,) predicted IoU scores, one per box (xyxy px,
    pixel-centre convention)."""

    def __init__(self, encoder_path: str | Path, decoder_path: str | Path, *, device: str = "cpu",
                 image_size: int = 1024) -> None:
        self.encoder = open_onnx(encoder_path, role="SAM image encoder", device=device, inputs=ENCODER_INPUTS,
                                 outputs=ENCODER_OUTPUTS)
        self.decoder = open_onnx(decoder_path, role="SAM prompt decoder", device=device, inputs=DECODER_INPUTS,
                                 outputs=DECODER_OUTPUTS)
        dims = self.encoder.fixed_dims("image")
        if dims[1] not in (None, 3) or (dims[2] and dims[3] and dims[2] != dims[3]):
            raise ModelSignatureError("SAM image encoder", encoder_path, kind="image input shape",
                                      expected=["(1, 3, S, S)"],
                                      found=[str(self.encoder.input_shapes[self.encoder.inputs["image"]])])
        self.image_size = int(dims[2] or dims[3] or image_size)
        # The official export resizes to orig_im_size itself; every other export returns low-res logits.
        self.full_res = ("orig_im_size" in self.decoder.inputs and self.decoder.outputs["masks"] == "masks")
        mdims = self.decoder.fixed_dims("mask_input") if "mask_input" in self.decoder.inputs else None
        self._mask_input_hw = (mdims[2], mdims[3]) if mdims and mdims[2] and mdims[3] else None

    def preprocess(self, rgb: np.ndarray) -> tuple[np.ndarray, tuple[int, int]]:
        """(H, W, 3) uint8 -> (1, 3, S, S) float32 padded input and the resized size (new_h, new_w)."""
        nh, nw = long_side_size(*rgb.shape[:2], self.image_size)
        x = to_nchw_normalized(resize_rgb(rgb, nh, nw), SAM_MEAN, SAM_STD)
        out = np.zeros((1, 3, self.image_size, self.image_size), np.float32)
        out[:, :, :nh, :nw] = x
        return out, (nh, nw)

    def box_prompt(self, box_xyxy: np.ndarray, height: int, width: int, resized: tuple[int, int]
                   ) -> tuple[np.ndarray, np.ndarray]:
        """(4,) box -> point_coords (1, 2, 2) float32 in the resized frame and point_labels (1, 2) = [[2, 3]]."""
        nh, nw = resized
        pts = np.asarray(box_xyxy, np.float64).reshape(2, 2) * np.array([nw / width, nh / height])
        return pts[None].astype(np.float32), np.array([[2.0, 3.0]], np.float32)

    def masks(self, rgb: np.ndarray, boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        height, width = rgb.shape[:2]
        boxes = np.asarray(boxes, np.float32).reshape(-1, 4)
        if len(boxes) == 0:
            return np.zeros((0, height, width), bool), np.zeros(0, np.float32)
        image, resized = self.preprocess(rgb)
        try:
            (emb,) = self.encoder.run({"image": image}, ("embeddings",))
        except Exception as exc:
            raise ModelRuntimeError(f"SAM image encoder {self.encoder.path} failed on {image.shape}: {exc}") from exc
        emb = np.asarray(emb)
        mh, mw = self._mask_input_hw or (4 * emb.shape[2], 4 * emb.shape[3])
        mask_role = "low_res_masks" if not self.full_res and "low_res_masks" in self.decoder.outputs else "masks"
        roles = (mask_role,) + (("scores",) if "scores" in self.decoder.outputs else ())
        out_masks = np.zeros((len(boxes), height, width), bool)
        out_scores = np.zeros(len(boxes), np.float32)
        for k, box in enumerate(boxes):
            coords, labels = self.box_prompt(box, height, width, resized)
            feeds = {"image_embeddings": emb, "point_coords": coords, "point_labels": labels,
                     "mask_input": np.zeros((1, 1, mh, mw), np.float32), "has_mask_input": np.zeros(1, np.float32),
                     "orig_im_size": np.array([height, width], np.float32)}
            try:
                res = self.decoder.run(feeds, roles)
            except Exception as exc:
                raise ModelRuntimeError(f"SAM prompt decoder {self.decoder.path} failed: {exc}") from exc
            logits = np.asarray(res[0])[0]                      # (K, h, w)
            scores = np.asarray(res[1])[0] if len(res) > 1 else None
            j = int(np.argmax(scores)) if scores is not None and logits.shape[0] > 1 else 0
            out_scores[k] = float(scores[j]) if scores is not None else 1.0
            out_masks[k] = self.upsample(logits[j], height, width, resized) > 0
        return out_masks, out_scores

    def upsample(self, logits: np.ndarray, height: int, width: int, resized: tuple[int, int]) -> np.ndarray:
        """Mask logits -> (H, W) float32 logits at the original resolution (see module doc)."""
        if self.full_res:
            if logits.shape != (height, width):
                raise ModelRuntimeError(f"SAM prompt decoder {self.decoder.path}: 'masks' is {logits.shape}, "
                                        f"expected the original size {(height, width)} given orig_im_size")
            return logits.astype(np.float32)
        nh, nw = resized
        s = self.image_size
        padded = resize_bilinear(logits, s, s, keep_h=nh, keep_w=nw)     # up to S x S, only the image part
        return resize_bilinear(padded, height, width)
