"""Shared bits of the dataset importers: file checks, PNG/JPEG loading, nanosecond stamps, progress bars."""
from __future__ import annotations

import sys
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from ..ingest import DatasetError


def require_dir(src_dir) -> Path:
    src = Path(src_dir)
    if not src.exists():
        raise DatasetError(src, "dataset folder does not exist")
    if not src.is_dir():
        raise DatasetError(src, "is not a folder")
    return src


def require_file(path: Path, what: str) -> Path:
    if not path.is_file():
        raise DatasetError(path, f"missing {what}")
    return path


def seconds_to_ns(text: str, *, where: str) -> int:
    """'1305031102.175304' -> 1305031102175304000 exactly (no float rounding)."""
    try:
        ns = int((Decimal(text) * 1_000_000_000).to_integral_value())
    except InvalidOperation:
        raise DatasetError(where, f"bad timestamp {text!r}") from None
    if ns < 0:
        raise DatasetError(where, f"negative timestamp {text!r}")
    return ns


def read_image_array(path: Path) -> np.ndarray:
    """Any PNG/JPEG as a numpy array (uint8 RGB, or the raw integer plane of a 16-bit PNG)."""
    from PIL import Image

    if not path.is_file():
        raise DatasetError(path, "missing image file")
    try:
        with Image.open(path) as im:
            if im.mode in ("I;16", "I;16B", "I;16L", "I"):
                return np.array(im, dtype=np.int64 if im.mode == "I" else np.uint16)
            return np.array(im.convert("RGB"), dtype=np.uint8)
    except (OSError, ValueError) as exc:
        raise DatasetError(path, f"image does not decode ({exc})") from None


def read_depth_png(path: Path, scale: float) -> np.ndarray:
    """16-bit depth PNG / scale -> (H, W) float32 metres, 0 = invalid."""
    raw = read_image_array(path)
    if raw.ndim != 2 or raw.dtype == np.uint8:
        raise DatasetError(path, f"depth image is not a 16-bit single-channel PNG (shape {raw.shape}, {raw.dtype})")
    return (raw.astype(np.float64) / scale).astype(np.float32)


def image_format(path: Path) -> str:
    """'jpeg' or 'png' from the file's own header (not its name)."""
    with open(path, "rb") as f:
        head = f.read(8)
    if head.startswith(b"\x89PNG"):
        return "png"
    if head.startswith(b"\xff\xd8"):
        return "jpeg"
    raise DatasetError(path, "colour image is neither PNG nor JPEG")


def progress(iterable, *, total: int, desc: str):
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc, unit="frame", disable=not sys.stderr.isatty())
