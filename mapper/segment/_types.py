"""Detection and the Segmenter protocol (docs/ARCHITECTURE.md), plus the conventions every backend shares.

Box convention: `box_xyxy = [x0, y0, x1, y1]` float32 in continuous pixel coordinates of the OpenCV pixel-centre
convention (the centre of pixel (u, v) is at (u, v), so the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5]).
A box is the rectangle's *edges*: a mask covering columns u0..u1 and rows v0..v1 has the box
[u0 - 0.5, v0 - 0.5, u1 + 0.5, v1 + 0.5], whose width is the pixel count u1 - u0 + 1. A detector box given in
normalised image coordinates (0 = left image edge, 1 = right edge) maps to x = x_norm * W - 0.5.
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .._errors import InputError


class SegmentInputError(InputError):
    """An image / instance map / prompt handed to a segmenter has the wrong type or shape."""

    def __init__(self, what: str, problem: str) -> None:
        super().__init__(f"segment: {what}: {problem}")


@dataclass(frozen=True, eq=False)
class Detection:
    """One object in one image.

    label: the class text (an annotation label, a prompt, or a tag); score: confidence in [0, 1];
    box_xyxy: (4,) float32 px, pixel-centre convention, edges (see module doc); mask: (H, W) bool;
    instance_id: the simulator id for the annotations backend, 0 otherwise.
    """

    label: str
    score: float
    box_xyxy: np.ndarray
    mask: np.ndarray
    instance_id: int = 0

    @property
    def pixel_count(self) -> int:
        return int(np.count_nonzero(self.mask))


@runtime_checkable
class Segmenter(Protocol):
    """prompts=None: propose every object it can (a tagger names them); prompts=[text, ...]: only objects matching one
    of the texts. rgb: (H, W, 3) uint8; depth_m: (H, W) float32 metres or None; instances: (H, W) uint16 simulator
    ids (0 = none) or None; labels: {instance id: label}. Returns detections with (H, W) masks."""

    name: str

    def segment(self, rgb: np.ndarray, *, depth_m: np.ndarray | None = None, prompts: Sequence[str] | None = None,
                instances: np.ndarray | None = None, labels: Mapping[int, str] | None = None) -> list[Detection]:
        ...


def box_from_mask(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool -> (4,) float32 [u0 - 0.5, v0 - 0.5, u1 + 0.5, v1 + 0.5] (edges of the covered pixels).
    An empty mask gives NaNs (callers drop empty masks first)."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return np.full(4, np.nan, np.float32)
    return np.array([cols[0] - 0.5, rows[0] - 0.5, cols[-1] + 0.5, rows[-1] + 0.5], np.float32)


def box_mask(box_xyxy: np.ndarray, height: int, width: int) -> np.ndarray:
    """(H, W) bool: pixels whose centre lies inside the box (edges inclusive), the inverse of box_from_mask."""
    x0, y0, x1, y1 = (float(c) for c in box_xyxy)
    u = np.arange(width)
    v = np.arange(height)
    return ((v >= y0) & (v <= y1))[:, None] & ((u >= x0) & (u <= x1))[None, :]


_ARTICLES = re.compile(r"^(?:a|an|the|some)\s+")


def normalize_label(text: str) -> str:
    """Canonical label text: lower case, '_'/'-' as spaces, no surrounding punctuation or leading article, single
    spaces. "The Office_Chair." -> "office chair"."""
    t = text.strip().lower().replace("_", " ").replace("-", " ")
    t = re.sub(r"\s+", " ", t)
    t = t.strip(" \t\"'`.,;:!?()[]{}*#")
    t = _ARTICLES.sub("", t)
    return t.strip()


def check_rgb(rgb: np.ndarray) -> np.ndarray:
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise SegmentInputError("rgb", f"expected (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    return rgb


def check_prompts(prompts: Sequence[str] | None) -> list[str] | None:
    if prompts is None:
        return None
    if isinstance(prompts, str):
        raise SegmentInputError("prompts", "expected a sequence of strings, got a single string")
    out = []
    for p in prompts:
        if not isinstance(p, str):
            raise SegmentInputError("prompts", f"expected strings, got {type(p).__name__}")
        if normalize_label(p):
            out.append(p)
    return out
