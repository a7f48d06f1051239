"""Frame resizing for `--downscale F`: colour box-filtered, depth and instance ids sampled (never blended)."""
from __future__ import annotations

import numpy as np
from PIL import Image


def _nearest_index(n_src: int, n_dst: int) -> np.ndarray:
    # Pixel centres at integers: destination pixel j covers source [(j) * s, (j + 1) * s), centre (j + 0.5) * s - 0.5.
    return np.clip(np.floor((np.arange(n_dst) + 0.5) * n_src / n_dst).astype(np.int64), 0, n_src - 1)


def resize_rgb(rgb: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W, 3) uint8 -> (height, width, 3) uint8, area average."""
    if rgb.shape[:2] == (height, width):
        return rgb
    return np.asarray(Image.fromarray(np.ascontiguousarray(rgb)).resize((width, height), Image.BOX))


def resize_nearest(img: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W[, C]) -> (height, width[, C]) by nearest sampling (depth metres, instance ids)."""
    if img.shape[:2] == (height, width):
        return img
    rows = _nearest_index(img.shape[0], height)
    cols = _nearest_index(img.shape[1], width)
    return np.ascontiguousarray(img[rows][:, cols])
