"""Segmenting at one resolution and using the result at another: the build segments the log's full-resolution
colour and fuses at the SLAM resolution; queryd re-segments a map's segmentation images (e.g. 640x480) and
back-projects at its keyframes' resolution (e.g. 160x120). Both carry the masks down the same way, here."""
from __future__ import annotations

import dataclasses

import numpy as np

from ._types import Detection


def centre_index(src: int, dst: int) -> np.ndarray:
    """For each of dst output pixels, the source pixel under its centre ((i + 0.5) * src / dst): (dst,) int64."""
    return np.minimum(((np.arange(dst) + 0.5) * (src / dst)).astype(np.int64), src - 1)


def carry_detections(detections, *, width: int, height: int) -> list[Detection]:
    """Detections on an (H, W) image -> the same objects on a (height, width) image of the same view: boxes scaled
    about the pixel-centre convention (x' = (x + 0.5) * width / W - 0.5), masks sampled at the target pixels'
    centres (nearest); a mask that vanishes at the target resolution is dropped."""
    out = []
    for d in detections:
        h, w = d.mask.shape
        if (h, w) == (height, width):
            out.append(d)
            continue
        sx, sy = width / w, height / h
        mask = np.ascontiguousarray(np.asarray(d.mask, bool)[centre_index(h, height)][:, centre_index(w, width)])
        if not mask.any():
            continue
        b = np.asarray(d.box_xyxy, np.float64)
        box = np.array([(b[0] + 0.5) * sx - 0.5, (b[1] + 0.5) * sy - 0.5, (b[2] + 0.5) * sx - 0.5,
                        (b[3] + 0.5) * sy - 0.5], np.float32)
        out.append(dataclasses.replace(d, box_xyxy=box, mask=mask))
    return out


def segment_at_resolution(segmenter, rgb: np.ndarray, depth_m: np.ndarray | None, *, width: int, height: int,
                          **segment_options) -> list[Detection]:
    """Segment `rgb` (H, W, 3) uint8 as it is, then carry the detections to (height, width).

    depth_m: (h', w') float32 metres of the same view at any resolution (sampled at rgb's pixel centres when it
    differs: the weight-free box segmenter reads depth aligned with the colour), or None. segment_options go to
    `segmenter.segment` (prompts, ...)."""
    if depth_m is not None and depth_m.shape != rgb.shape[:2]:
        h, w = rgb.shape[:2]
        depth_m = np.ascontiguousarray(depth_m[centre_index(depth_m.shape[0], h)][:, centre_index(depth_m.shape[1], w)])
    return carry_detections(segmenter.segment(rgb, depth_m=depth_m, **segment_options), width=width, height=height)
