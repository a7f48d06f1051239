"""Image messages: a fast CDR parser for sensor_msgs Image / CompressedImage, and the pixel codecs.

Why a hand parser: the generic mcap_ros2 decoder copies the pixel bytes into Python objects; these two message
layouts are fixed, so the header is read with struct and the pixels are viewed in place (np.frombuffer).
tests/mapper/test_ingest_codec.py checks it against mcap_ros2's decoder (the reference twin).
"""
from __future__ import annotations

import io
import struct
from dataclasses import dataclass

import numpy as np

from ._errors import BadMessageError, UnsupportedEncodingError

from ._topics import COLOR_ENCODINGS, COMPRESSED_FORMATS, DEPTH_ENCODINGS, INSTANCE_ENCODINGS, compressed_kind


class CdrError(ValueError):
    pass


_STRUCTS = {e + f: struct.Struct(e + f) for e in "<>" for f in "iIBd"}


class _Cdr:
    """Minimal CDR (XCDR1 / plain XCDR2) reader for fields of at most 4-byte alignment."""

    __slots__ = ("buf", "pos", "end", "align8")

    def __init__(self, buf: memoryview) -> None:
        if len(buf) < 4:
            raise CdrError("message shorter than the CDR encapsulation header")
        kind = buf[1]
        if buf[0] != 0 or kind not in (0x00, 0x01, 0x06, 0x07):
            raise CdrError(f"unsupported CDR encapsulation 0x{buf[0]:02x}{kind:02x}")
        self.end = "<" if kind & 1 else ">"
        self.align8 = 8 if kind in (0x00, 0x01) else 4   # XCDR2 aligns 8-byte values to 4
        self.buf = buf
        self.pos = 4

    def _take(self, fmt: str, size: int, align: int):
        pos = self.pos + (-(self.pos - 4)) % align
        if pos + size > len(self.buf):
            raise CdrError("message ends early")
        (v,) = _STRUCTS[self.end + fmt].unpack_from(self.buf, pos)
        self.pos = pos + size
        return v

    def i32(self) -> int:
        return self._take("i", 4, 4)

    def u32(self) -> int:
        return self._take("I", 4, 4)

    def f64(self) -> float:
        return self._take("d", 8, self.align8)

    def u8(self) -> int:
        return self._take("B", 1, 1)

    def string(self) -> str:
        n = self.u32()
        if self.pos + n > len(self.buf):
            raise CdrError("string runs past the message")
        raw = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        return raw.rstrip(b"\0").decode("utf-8", errors="replace")

    def byte_seq(self) -> memoryview:
        n = self.u32()
        if self.pos + n > len(self.buf):
            raise CdrError(f"byte sequence of {n} bytes runs past the message")
        out = self.buf[self.pos:self.pos + n]
        self.pos += n
        return out


@dataclass(frozen=True)
class ImageMsg:
    """A decoded sensor_msgs/msg/Image or CompressedImage; `data` views the message buffer."""

    stamp_ns: int
    frame_id: str
    height: int          # 0 for CompressedImage (unknown until decoded)
    width: int
    encoding: str        # Image.encoding, or CompressedImage.format
    is_bigendian: int
    step: int
    data: memoryview


def parse_image(buf: memoryview) -> ImageMsg:
    r = _Cdr(buf)
    sec, nsec = r.i32(), r.u32()
    frame_id = r.string()
    height, width = r.u32(), r.u32()
    encoding = r.string()
    big = r.u8()
    step = r.u32()
    data = r.byte_seq()
    return ImageMsg(sec * 1_000_000_000 + nsec, frame_id, height, width, encoding, big, step, data)


def parse_compressed(buf: memoryview) -> ImageMsg:
    r = _Cdr(buf)
    sec, nsec = r.i32(), r.u32()
    frame_id = r.string()
    fmt = r.string()
    data = r.byte_seq()
    return ImageMsg(sec * 1_000_000_000 + nsec, frame_id, 0, 0, fmt, 0, 0, data)


def parse_tf_message(buf: memoryview) -> list[tuple[str, str, int, tuple, tuple]]:
    """tf2_msgs/msg/TFMessage -> [(parent, child, stamp_ns, (tx, ty, tz), (qx, qy, qz, qw))]."""
    r = _Cdr(buf)
    n = r.u32()
    if n > len(buf):
        raise CdrError(f"transform count {n} exceeds the message size")
    out = []
    for _ in range(n):
        sec, nsec = r.i32(), r.u32()
        parent = r.string()
        child = r.string()
        t = (r.f64(), r.f64(), r.f64())
        q = (r.f64(), r.f64(), r.f64(), r.f64())
        out.append((parent, child, sec * 1_000_000_000 + nsec, t, q))
    return out




def compressed_size(data) -> tuple[int, int]:
    """(width, height) from a JPEG/PNG header, without decoding the pixels."""
    from PIL import Image

    with Image.open(io.BytesIO(data)) as im:
        return im.size


def _plane(msg: ImageMsg, topic: str, dtype: str, channels: int) -> np.ndarray:
    """(H, W[, C]) view of a raw Image's pixels, honouring step (row padding) and is_bigendian."""
    item = np.dtype(dtype).itemsize
    row = msg.width * channels * item
    step = msg.step or row
    if step < row:
        raise BadMessageError(topic, f"step {step} is smaller than width * pixel size ({row})")
    need = step * (msg.height - 1) + row if msg.height else 0
    if len(msg.data) < need:
        raise BadMessageError(topic, f"image data holds {len(msg.data)} bytes, expected {step * msg.height} "
                                     f"for {msg.width}x{msg.height} {msg.encoding}")
    order = ">" if msg.is_bigendian else "<"
    dt = np.dtype(dtype).newbyteorder(order) if item > 1 else np.dtype(dtype)
    raw = np.frombuffer(msg.data, dtype=np.uint8, count=min(len(msg.data), step * msg.height))
    if len(raw) < step * msg.height:  # last row may omit its padding
        raw = np.concatenate([raw, np.zeros(step * msg.height - len(raw), np.uint8)])
    rows = raw.reshape(msg.height, step)[:, :row]
    arr = np.ascontiguousarray(rows).view(dt).reshape((msg.height, msg.width) + ((channels,) if channels > 1 else ()))
    return arr


def decode_color(msg: ImageMsg, topic: str, *, compressed: bool) -> np.ndarray:
    """(H, W, 3) uint8 RGB, a fresh writable array."""
    if compressed:
        kind = compressed_kind(msg.encoding)
        if kind is None:
            raise UnsupportedEncodingError(topic, msg.encoding, supported=COMPRESSED_FORMATS)
        from PIL import Image

        try:
            with Image.open(io.BytesIO(msg.data)) as im:
                return np.array(im.convert("RGB"), dtype=np.uint8)
        except Exception as exc:
            raise BadMessageError(topic, f"{kind} image does not decode ({exc})") from None
    enc = msg.encoding
    if enc not in COLOR_ENCODINGS:
        raise UnsupportedEncodingError(topic, enc, supported=COLOR_ENCODINGS)
    arr = _plane(msg, topic, "u1", 4 if enc in ("rgba8", "bgra8") else 3)
    if enc == "rgb8":
        return arr.copy()
    if enc == "bgr8":
        return arr[..., ::-1].copy()
    if enc == "rgba8":
        return arr[..., :3].copy()
    return arr[..., 2::-1].copy()


def decode_depth(msg: ImageMsg, topic: str) -> np.ndarray:
    """(H, W) float32 metres, 0 = invalid. 16UC1/mono16 are millimetres (0 and 65535, the "no return" code of
    several drivers, invalid); 32FC1 metres (NaN, inf, 0 and negative invalid)."""
    enc = msg.encoding
    if enc in ("16UC1", "mono16"):
        mm = _plane(msg, topic, "u2", 1)
        d = mm.astype(np.float32) / np.float32(1000.0)
        d[mm == 65535] = 0.0
        return d
    if enc == "32FC1":
        d = _plane(msg, topic, "f4", 1).astype(np.float32)
        d[~np.isfinite(d) | (d < 0)] = 0.0
        return d
    raise UnsupportedEncodingError(topic, enc, supported=DEPTH_ENCODINGS)


def decode_instances(msg: ImageMsg, topic: str) -> np.ndarray:
    """(H, W) uint16 instance ids, 0 = none."""
    if msg.encoding not in INSTANCE_ENCODINGS:
        raise UnsupportedEncodingError(topic, msg.encoding, supported=INSTANCE_ENCODINGS)
    return _plane(msg, topic, "u2", 1).astype(np.uint16)


# -- encoding (LogWriter) ---------------------------------------------------------------------------------------

def encode_compressed(rgb: np.ndarray, kind: str, *, jpeg_quality: int = 95) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    im = Image.fromarray(np.ascontiguousarray(rgb), mode="RGB")
    if kind == "jpeg":
        im.save(out, format="JPEG", quality=jpeg_quality)
    else:
        im.save(out, format="PNG", compress_level=1)  # level 1: fast, still lossless
    return out.getvalue()


def depth_to_16uc1(depth_m: np.ndarray) -> np.ndarray:
    """metres -> uint16 millimetres (REP 118): invalid (0, NaN, inf, < 0) and beyond 65.535 m -> 0."""
    d = np.asarray(depth_m, dtype=np.float64)
    mm = np.rint(d * 1000.0)
    bad = ~np.isfinite(mm) | (mm <= 0) | (mm > 65535)
    mm[bad] = 0
    return mm.astype("<u2")


def depth_to_32fc1(depth_m: np.ndarray) -> np.ndarray:
    """metres -> float32 metres (REP 118): invalid (0, inf, < 0) -> NaN."""
    d = np.asarray(depth_m, dtype=np.float32).astype("<f4", copy=True)
    d[~np.isfinite(d) | (d <= 0)] = np.nan
    return d
