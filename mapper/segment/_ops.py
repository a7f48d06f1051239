"""Numpy kernels of the grounded pipeline: IoU, NMS, bilinear resize, image normalisation, sigmoid.

Each fast kernel has an obviously correct twin (`*_reference`) that the tests compare it with.
"""
from __future__ import annotations

import numpy as np

IMAGENET_MEAN = np.array([0.485, 0.456, 0.406], np.float32)
IMAGENET_STD = np.array([0.229, 0.224, 0.225], np.float32)


def sigmoid(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, np.float32)
    # exp of a large negative number only underflows to 0 (no overflow warning), unlike 1/(1+exp(-x)) for x << 0.
    e = np.exp(-np.abs(x))
    return np.where(x >= 0, 1.0 / (1.0 + e), e / (1.0 + e)).astype(np.float32)


def box_area(boxes: np.ndarray) -> np.ndarray:
    """(N, 4) xyxy -> (N,) areas (0 for degenerate boxes)."""
    boxes = np.asarray(boxes, np.float64)
    return np.clip(boxes[:, 2] - boxes[:, 0], 0, None) * np.clip(boxes[:, 3] - boxes[:, 1], 0, None)


def box_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 4), (M, 4) xyxy -> (N, M) IoU; a pair whose union is empty has IoU 0."""
    a = np.asarray(a, np.float64).reshape(-1, 4)
    b = np.asarray(b, np.float64).reshape(-1, 4)
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    wh = np.clip(rb - lt, 0, None)
    inter = wh[..., 0] * wh[..., 1]
    union = box_area(a)[:, None] + box_area(b)[None, :] - inter
    return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def nms(boxes: np.ndarray, scores: np.ndarray, iou_threshold: float) -> np.ndarray:
    """Greedy non-maximum suppression. boxes (N, 4) xyxy, scores (N,) -> kept indices (K,) int64, best score first.

    A box is dropped when its IoU with an already kept, higher-scoring box is > iou_threshold. Equal scores keep the
    lower index first (stable order), so the result is deterministic.
    """
    boxes = np.asarray(boxes, np.float64).reshape(-1, 4)
    scores = np.asarray(scores, np.float64).reshape(-1)
    if boxes.shape[0] != scores.shape[0]:
        raise ValueError(f"nms: {boxes.shape[0]} boxes but {scores.shape[0]} scores")
    order = np.argsort(-scores, kind="stable")
    keep: list[int] = []
    while order.size:
        i = int(order[0])
        keep.append(i)
        if order.size == 1:
            break
        rest = order[1:]
        iou = box_iou(boxes[i:i + 1], boxes[rest])[0]
        order = rest[iou <= iou_threshold]
    return np.asarray(keep, np.int64)


def batched_nms(boxes: np.ndarray, scores: np.ndarray, groups: np.ndarray, iou_threshold: float) -> np.ndarray:
    """NMS within each group (e.g. label) independently; kept indices sorted by descending score (stable)."""
    groups = np.asarray(groups)
    keep = []
    for g in np.unique(groups):
        idx = np.flatnonzero(groups == g)
        keep.append(idx[nms(boxes[idx], scores[idx], iou_threshold)])
    if not keep:
        return np.zeros(0, np.int64)
    keep = np.concatenate(keep)
    return keep[np.argsort(-np.asarray(scores)[keep], kind="stable")]


def _iou_scalar(a, b) -> float:
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    inter = max(iw, 0.0) * max(ih, 0.0)
    area_a = max(a[2] - a[0], 0.0) * max(a[3] - a[1], 0.0)
    area_b = max(b[2] - b[0], 0.0) * max(b[3] - b[1], 0.0)
    union = area_a + area_b - inter
    return inter / union if union > 0 else 0.0


def nms_reference(boxes, scores, iou_threshold: float) -> list[int]:
    """The definition, one pair at a time: visit boxes by descending score (ties: lower index first); keep a box
    unless a kept box overlaps it with IoU > threshold."""
    boxes = [[float(c) for c in b] for b in np.asarray(boxes).reshape(-1, 4)]
    scores = [float(s) for s in np.asarray(scores).reshape(-1)]
    order = sorted(range(len(scores)), key=lambda i: (-scores[i], i))
    kept: list[int] = []
    for i in order:
        if all(_iou_scalar(boxes[i], boxes[k]) <= iou_threshold for k in kept):
            kept.append(i)
    return kept


def _linear_taps(in_size: int, out_size: int, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Source index pairs and weights for the first `count` outputs of a half-pixel bilinear resize."""
    scale = in_size / out_size
    src = (np.arange(count, dtype=np.float64) + 0.5) * scale - 0.5
    src = np.clip(src, 0, None)             # torch's align_corners=False clamps negative positions to 0
    i0 = np.minimum(np.floor(src).astype(np.int64), in_size - 1)
    i1 = np.minimum(i0 + 1, in_size - 1)
    w1 = (src - i0).astype(np.float32)
    return i0, i1, w1


def resize_bilinear(x: np.ndarray, out_h: int, out_w: int, *, keep_h: int | None = None,
                    keep_w: int | None = None) -> np.ndarray:
    """(..., h, w) float -> (..., keep_h, keep_w) float32: bilinear resize to (out_h, out_w) with half-pixel centres
    (torch.nn.functional.interpolate(mode="bilinear", align_corners=False)), returning only the top-left
    keep_h x keep_w block (default: all of it) without computing the rest."""
    x = np.asarray(x, np.float32)
    h, w = x.shape[-2:]
    keep_h = out_h if keep_h is None else keep_h
    keep_w = out_w if keep_w is None else keep_w
    r0, r1, wr = _linear_taps(h, out_h, keep_h)
    c0, c1, wc = _linear_taps(w, out_w, keep_w)
    rows = x[..., r0, :] * (1 - wr)[:, None] + x[..., r1, :] * wr[:, None]
    return rows[..., c0] * (1 - wc) + rows[..., c1] * wc


def resize_bilinear_reference(x: np.ndarray, out_h: int, out_w: int) -> np.ndarray:
    """Per output pixel: sample the input at ((v + 0.5) * h / out_h - 0.5, (u + 0.5) * w / out_w - 0.5), clamped,
    by weighting the four neighbours. (h, w) only."""
    x = np.asarray(x, np.float64)
    h, w = x.shape
    out = np.zeros((out_h, out_w))
    for v in range(out_h):
        sy = max((v + 0.5) * h / out_h - 0.5, 0.0)
        y0 = min(int(np.floor(sy)), h - 1)
        y1 = min(y0 + 1, h - 1)
        fy = sy - y0
        for u in range(out_w):
            sx = max((u + 0.5) * w / out_w - 0.5, 0.0)
            x0 = min(int(np.floor(sx)), w - 1)
            x1 = min(x0 + 1, w - 1)
            fx = sx - x0
            out[v, u] = ((1 - fy) * ((1 - fx) * x[y0, x0] + fx * x[y0, x1])
                         + fy * ((1 - fx) * x[y1, x0] + fx * x[y1, x1]))
    return out.astype(np.float32)


def resize_rgb(rgb: np.ndarray, out_h: int, out_w: int) -> np.ndarray:
    """(H, W, 3) uint8 -> (out_h, out_w, 3) uint8 with PIL bilinear (what the models' torchvision/PIL transforms use)."""
    if rgb.shape[:2] == (out_h, out_w):
        return rgb
    from PIL import Image

    return np.asarray(Image.fromarray(rgb).resize((out_w, out_h), Image.BILINEAR))


def to_nchw_normalized(rgb: np.ndarray, mean: np.ndarray = IMAGENET_MEAN, std: np.ndarray = IMAGENET_STD
                       ) -> np.ndarray:
    """(H, W, 3) uint8 -> (1, 3, H, W) float32, (x / 255 - mean) / std."""
    x = (rgb.astype(np.float32) / 255.0 - mean) / std
    return np.ascontiguousarray(x.transpose(2, 0, 1)[None])


def short_side_size(height: int, width: int, short_side: int, max_side: int | None) -> tuple[int, int]:
    """(new_h, new_w) for a resize of the short side to `short_side` with the long side capped at `max_side`
    (Grounding DINO's RandomResize([800], max_size=1333) rule, aspect kept)."""
    size = short_side
    if max_side is not None:
        lo, hi = min(height, width), max(height, width)
        if hi / lo * size > max_side:
            size = int(round(max_side * lo / hi))
    if width <= height:
        return int(size * height / width), size
    return size, int(size * width / height)


def long_side_size(height: int, width: int, long_side: int) -> tuple[int, int]:
    """(new_h, new_w) with the long side = long_side (SAM's ResizeLongestSide.get_preprocess_shape)."""
    scale = long_side / max(height, width)
    return int(height * scale + 0.5), int(width * scale + 0.5)
