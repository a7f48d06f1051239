"""Keyframe images: RGB PNG, 16-bit depth PNG in millimetres (0 = invalid), optional 16-bit instance PNG, optional
RGB JPEG at the segmentation resolution."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from ._errors import CorruptMapError, MapInputError

DEPTH_SCALE_MM_PER_M = 1000.0
MAX_DEPTH_MM = 65535
_PNG_LEVEL = 3   # zlib level: level 9 costs ~5x the time for ~10% smaller keyframes


def _save_png(img: Image.Image, path: Path) -> None:
    # no fsync here: the writer fsyncs every file once, at commit, while hashing it
    img.save(path, format="PNG", compress_level=_PNG_LEVEL)


def write_rgb(path: Path, rgb: np.ndarray) -> None:
    """rgb: (H, W, 3) uint8."""
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8:
        raise MapInputError(f"keyframe rgb must be (H, W, 3) uint8, got {a.shape} {a.dtype}")
    _save_png(Image.fromarray(np.ascontiguousarray(a)), path)


def write_rgb_jpeg(path: Path, rgb: np.ndarray, *, quality: int) -> None:
    """rgb: (H, W, 3) uint8, lossy: the segmentation images are 16x the pixels of a 160x120 keyframe, and a detector
    does not need them bit-exact."""
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8:
        raise MapInputError(f"segmentation image must be (H, W, 3) uint8, got {a.shape} {a.dtype}")
    if not 1 <= int(quality) <= 95:
        raise MapInputError(f"segmentation image JPEG quality must be in 1..95, got {quality}")
    # 4:4:4 keeps colour edges at full resolution (a detector sees them); no fsync: the writer does it at commit
    Image.fromarray(np.ascontiguousarray(a)).save(path, format="JPEG", quality=int(quality), subsampling=0)


def depth_to_mm(depth_m: np.ndarray) -> np.ndarray:
    """(H, W) float metres -> uint16 millimetres; invalid (<= 0, non-finite, beyond 65.535 m) -> 0."""
    d = np.asarray(depth_m, dtype=np.float64)
    mm = np.rint(np.where(np.isfinite(d), d, 0.0) * DEPTH_SCALE_MM_PER_M)
    mm[(mm <= 0) | (mm > MAX_DEPTH_MM)] = 0
    return mm.astype(np.uint16)


def mm_to_depth(mm: np.ndarray) -> np.ndarray:
    """uint16 millimetres -> (H, W) float32 metres (0 stays 0)."""
    return np.asarray(mm, dtype=np.float32) / np.float32(DEPTH_SCALE_MM_PER_M)


def _write_u16(path: Path, a: np.ndarray) -> None:
    _save_png(Image.fromarray(np.ascontiguousarray(a.astype("<u2", copy=False))), path)


def write_depth(path: Path, depth_m: np.ndarray) -> None:
    a = np.asarray(depth_m)
    if a.ndim != 2 or not np.issubdtype(a.dtype, np.floating):
        raise MapInputError(f"keyframe depth_m must be (H, W) float metres, got {a.shape} {a.dtype}")
    _write_u16(path, depth_to_mm(a))


def write_instances(path: Path, instances: np.ndarray) -> None:
    a = np.asarray(instances)
    if a.ndim != 2 or a.dtype not in (np.uint16, np.int32, np.int64, np.uint8, np.uint32):
        raise MapInputError(f"keyframe instances must be (H, W) uint16, got {a.shape} {a.dtype}")
    if a.size and (a.min() < 0 or a.max() > 65535):
        raise MapInputError("keyframe instance ids must fit in uint16 (0..65535)")
    _write_u16(path, a.astype(np.uint16))


def _open(path: Path, name: str, kind: str = "PNG") -> Image.Image:
    try:
        img = Image.open(path)
        if img.format != kind:
            raise CorruptMapError(name, f"is a {img.format} file, expected {kind}")
        img.load()
        return img
    except FileNotFoundError:
        raise CorruptMapError(name, "is missing") from None
    except CorruptMapError:
        raise
    except Exception as e:  # Pillow raises many kinds for damaged images
        raise CorruptMapError(name, f"cannot be decoded as {kind} ({e})") from None


def read_rgb(path: Path, name: str) -> np.ndarray:
    img = _open(path, name)
    if img.mode != "RGB":
        raise CorruptMapError(name, f"is a {img.mode} PNG, expected RGB")
    return np.asarray(img, dtype=np.uint8)


def read_rgb_jpeg(path: Path, name: str, *, width: int, height: int) -> np.ndarray:
    """(height, width, 3) uint8; a file of another size is refused (the map records the size)."""
    img = _open(path, name, "JPEG")
    if img.mode != "RGB":
        raise CorruptMapError(name, f"is a {img.mode} JPEG, expected RGB")
    if img.size != (width, height):
        raise CorruptMapError(name, f"is {img.size[0]}x{img.size[1]} but the map records {width}x{height}")
    return np.asarray(img, dtype=np.uint8)


def jpeg_size(path: Path, name: str) -> tuple[int, int]:
    """(width, height) from the JPEG header, without decoding it; CorruptMapError when it is no JPEG."""
    try:
        with Image.open(path) as img:
            if img.format != "JPEG":
                raise CorruptMapError(name, f"is a {img.format} file, expected JPEG")
            return img.size
    except FileNotFoundError:
        raise CorruptMapError(name, "is missing") from None
    except CorruptMapError:
        raise
    except Exception as e:
        raise CorruptMapError(name, f"cannot be read as JPEG ({e})") from None


def read_u16(path: Path, name: str) -> np.ndarray:
    img = _open(path, name)
    if img.mode not in ("I;16", "I;16L", "I;16B", "I"):
        raise CorruptMapError(name, f"is a {img.mode} PNG, expected 16-bit greyscale")
    return np.asarray(img).astype(np.uint16)


def read_depth(path: Path, name: str) -> np.ndarray:
    return mm_to_depth(read_u16(path, name))
