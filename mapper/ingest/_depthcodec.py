"""image_transport `compressedDepth`: the depth transport realsense-ros and most ROS 2 recorders write.

A `sensor_msgs/msg/CompressedImage` whose `format` reads `"16UC1; compressedDepth png"`, `"32FC1; compressedDepth
png"`, `"...; compressedDepth rvl"` (or just `"16UC1; compressedDepth"`: older recorders, png). `data` is a 12-byte
header (int32 format, float32 depthQuantA, float32 depthQuantB, little-endian) followed by
  png: a 16-bit single-channel PNG;
  rvl: uint32 cols, uint32 rows, then the RVL stream (Wilson, "Fast Lossless Depth Image Compression", 2017).
16UC1 values are millimetres (0 = invalid). 32FC1 is stored as quantised inverse depth v = A / d + B (0 = invalid)
and read back as d = A / (v - B).

RVL: run lengths of zeros and non-zeros, each non-zero a zig-zag delta from the previous non-zero; every integer a
variable-length code of 3-bit groups (low group first, high bit of a nibble = more to come), nibbles packed 8 to a
little-endian 32-bit word, first nibble in the word's top bits. `rvl_decode` is vectorised (every integer's
nibbles at once, one Python step per run, not per pixel); `rvl_decode_reference` is the obviously-correct
pixel-by-pixel twin the tests compare it with, and `rvl_encode` writes the stream for tests and benchmarks.
"""
from __future__ import annotations

import io
import struct

import numpy as np

CONFIG_HEADER = struct.Struct("<iff")       # format (INV_DEPTH = 1 in image_transport), depthQuantA, depthQuantB
_RVL_SIZE = struct.Struct("<II")            # cols, rows
INV_DEPTH = 1


class DepthCodecError(ValueError):
    """A compressedDepth payload that does not decode; the reader turns it into a BadMessageError naming the topic."""


def is_compressed_depth(fmt: str) -> bool:
    f = fmt.lower()
    return "compresseddepth" in f or f.strip().endswith("rvl")


def parse_depth_format(fmt: str) -> tuple[str, str]:
    """('16UC1' | '32FC1', 'png' | 'rvl') from a CompressedImage.format; DepthCodecError for anything else."""
    head, _, tail = fmt.partition(";")
    encoding = head.strip()
    if encoding == "mono16":
        encoding = "16UC1"
    if encoding not in ("16UC1", "32FC1"):
        raise DepthCodecError(f"compressedDepth image encoding {encoding!r} is not 16UC1 or 32FC1")
    t = tail.strip().lower()
    if "rvl" in t:
        return encoding, "rvl"
    if t in ("", "compresseddepth") or "png" in t:
        return encoding, "png"
    raise DepthCodecError(f"compressedDepth compression {tail.strip()!r} is not png or rvl")


# -- RVL -----------------------------------------------------------------------------------------------------------

def _vle_nibbles(value: int) -> list[int]:
    out = []
    while True:
        nib = value & 0x7
        value >>= 3
        if value:
            nib |= 0x8
        out.append(nib)
        if not value:
            return out


def rvl_encode(values: np.ndarray) -> bytes:
    """RVL stream (no size header) of a flat uint16 array. Slow (Python per pixel): for tests and fixtures."""
    v = np.asarray(values, dtype=np.uint16).ravel()
    nibbles: list[int] = []
    n = len(v)
    i = 0
    previous = 0
    while i < n:
        z = i
        while z < n and v[z] == 0:
            z += 1
        nibbles += _vle_nibbles(z - i)
        nz = z
        while nz < n and v[nz] != 0:
            nz += 1
        nibbles += _vle_nibbles(nz - z)
        for k in range(z, nz):
            cur = int(v[k])
            delta = cur - previous
            nibbles += _vle_nibbles(((delta << 1) ^ (delta >> 31)) & 0xFFFFFFFF)
            previous = cur
        i = nz
    nibbles += [0] * (-len(nibbles) % 8)
    nib = np.asarray(nibbles, dtype=np.uint32).reshape(-1, 8)
    words = np.zeros(len(nib), dtype=np.uint32)
    for k in range(8):
        words |= nib[:, k] << np.uint32(28 - 4 * k)
    return words.astype("<u4").tobytes()


def _nibbles(stream) -> np.ndarray:
    buf = bytes(stream)
    if len(buf) % 4:
        buf += b"\0" * (-len(buf) % 4)
    words = np.frombuffer(buf, dtype="<u4")
    shifts = np.arange(28, -1, -4, dtype=np.uint32)
    return ((words[:, None] >> shifts[None, :]) & 0xF).astype(np.uint8).ravel()


def rvl_decode(stream, num_pixels: int) -> np.ndarray:
    """(num_pixels,) uint16 from an RVL stream. DepthCodecError when the stream ends early."""
    nib = _nibbles(stream)
    ends = np.flatnonzero(nib < 8)              # the last nibble of each integer
    if len(ends) == 0:
        raise DepthCodecError("RVL stream holds no integer")
    starts = np.concatenate([[0], ends[:-1] + 1])
    lengths = ends - starts + 1
    if lengths.max() > 11:                     # 11 nibbles hold 33 bits: more is not an int32
        raise DepthCodecError("RVL stream holds a run longer than 32 bits (corrupt)")
    pos = np.arange(ends[-1] + 1) - np.repeat(starts, lengths)
    ints = np.add.reduceat((nib[:ends[-1] + 1].astype(np.int64) & 7) << (3 * pos), starts)
    # Walk the runs (zeros, nonzeros, then that many deltas): one step per run, not per pixel.
    out = np.zeros(num_pixels, dtype=np.uint16)
    run_int: list[int] = []       # index into ints of each run's first delta
    run_pix: list[int] = []       # pixel of each run's first non-zero
    run_len: list[int] = []
    p = 0
    filled = 0
    ints_list = ints.tolist()
    n_ints = len(ints_list)
    while filled < num_pixels:
        if p + 1 >= n_ints:
            raise DepthCodecError(f"RVL stream ends after {filled} of {num_pixels} pixels")
        zeros, nonzeros = ints_list[p], ints_list[p + 1]
        filled += zeros
        if filled + nonzeros > num_pixels or p + 2 + nonzeros > n_ints:
            raise DepthCodecError(f"RVL stream overruns the image at pixel {filled} of {num_pixels}")
        if nonzeros:
            run_int.append(p + 2)
            run_pix.append(filled)
            run_len.append(nonzeros)
        filled += nonzeros
        p += 2 + nonzeros
    if not run_len:
        return out
    lens = np.asarray(run_len, np.int64)
    offs = np.arange(int(lens.sum())) - np.repeat(np.cumsum(lens) - lens, lens)
    src = np.repeat(np.asarray(run_int, np.int64), lens) + offs
    dst = np.repeat(np.asarray(run_pix, np.int64), lens) + offs
    positive = ints[src]
    delta = (positive >> 1) ^ -(positive & 1)
    # uint16 arithmetic wraps exactly as the C decoder's does
    out[dst] = (np.cumsum(delta) & 0xFFFF).astype(np.uint16)
    return out


def rvl_decode_reference(stream, num_pixels: int) -> np.ndarray:
    """Pixel-by-pixel twin of rvl_decode (the decoder as the paper writes it)."""
    nib = _nibbles(stream).tolist()
    k = 0

    def vle() -> int:
        nonlocal k
        value, shift = 0, 0
        while True:
            if k >= len(nib):
                raise DepthCodecError("RVL stream ends early")
            n = nib[k]
            k += 1
            value |= (n & 7) << shift
            shift += 3
            if not n & 8:
                return value

    out = np.zeros(num_pixels, dtype=np.uint16)
    i = 0
    previous = 0
    while i < num_pixels:
        zeros = vle()
        i += zeros
        nonzeros = vle()
        if i + nonzeros > num_pixels:
            raise DepthCodecError("RVL stream overruns the image")
        for _ in range(nonzeros):
            positive = vle()
            delta = (positive >> 1) ^ -(positive & 1)
            previous = (previous + delta) & 0xFFFF
            out[i] = previous
            i += 1
    return out


# -- compressedDepth -------------------------------------------------------------------------------------------

def compressed_depth_size(data) -> tuple[int, int]:
    """(width, height) of a compressedDepth payload without decoding the pixels."""
    body = memoryview(data)[CONFIG_HEADER.size:]
    if len(body) >= 8 and bytes(body[:4]) != b"\x89PNG":
        cols, rows = _RVL_SIZE.unpack_from(body, 0)
        return int(cols), int(rows)
    from PIL import Image

    with Image.open(io.BytesIO(bytes(body))) as im:
        return im.size


def decode_compressed_depth(fmt: str, data) -> np.ndarray:
    """(H, W) float32 metres, 0 = invalid, from a compressedDepth CompressedImage. DepthCodecError if corrupt."""
    encoding, compression = parse_depth_format(fmt)
    data = memoryview(data)
    if len(data) <= CONFIG_HEADER.size:
        raise DepthCodecError(f"payload of {len(data)} bytes holds no image after the 12-byte header")
    _fmt, quant_a, quant_b = CONFIG_HEADER.unpack_from(data, 0)
    body = data[CONFIG_HEADER.size:]
    if compression == "rvl":
        if len(body) < 8:
            raise DepthCodecError("RVL payload lacks its cols/rows header")
        cols, rows = _RVL_SIZE.unpack_from(body, 0)
        if rows == 0 or cols == 0 or rows * cols > 5 * len(body) + 64:
            raise DepthCodecError(f"RVL payload claims {cols}x{rows} pixels in {len(body)} bytes (corrupt)")
        plane = rvl_decode(body[8:], rows * cols).reshape(rows, cols)
    else:
        from PIL import Image

        try:
            with Image.open(io.BytesIO(bytes(body))) as im:
                if im.mode not in ("I;16", "I;16B", "I;16L", "I"):
                    raise DepthCodecError(f"compressedDepth PNG is mode {im.mode}, not 16-bit single channel")
                plane = np.array(im).astype(np.uint16)
        except DepthCodecError:
            raise
        except Exception as exc:
            raise DepthCodecError(f"compressedDepth PNG does not decode ({exc})") from None
    if encoding == "16UC1":
        d = plane.astype(np.float32) / np.float32(1000.0)
        d[plane == 65535] = 0.0
        return d
    v = plane.astype(np.float32)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.float32(quant_a) / (v - np.float32(quant_b))
    d[(plane == 0) | ~np.isfinite(d) | (d <= 0)] = 0.0
    return d.astype(np.float32)


def encode_compressed_depth(depth_m: np.ndarray, *, encoding: str = "16UC1", compression: str = "png",
                            depth_max_m: float = 10.0, depth_quantization: float = 100.0) -> tuple[str, bytes]:
    """(format, data) of a compressedDepth CompressedImage, as image_transport's publisher writes them.

    depth_m: (H, W) metres, 0/NaN invalid. 32FC1 quantises inverse depth with image_transport's default
    depth_max / depth_quantization parameters.
    """
    from PIL import Image

    d = np.asarray(depth_m, dtype=np.float64)
    if encoding == "16UC1":
        mm = np.rint(np.nan_to_num(d, nan=0.0, posinf=0.0) * 1000.0)
        mm[(mm < 0) | (mm > min(65535, depth_max_m * 1000.0))] = 0
        plane = mm.astype(np.uint16)
        quant_a = quant_b = 0.0
    elif encoding == "32FC1":
        quant_a = depth_quantization * (depth_quantization + 1.0)
        quant_b = 1.0 - quant_a / depth_max_m
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = quant_a / d + quant_b
        ok = np.isfinite(d) & (d > 0) & (d < depth_max_m)
        plane = np.where(ok, np.clip(inv, 0, 65535), 0).astype(np.uint16)   # C++ truncates the float
    else:
        raise ValueError(f"encoding {encoding!r}")
    header = CONFIG_HEADER.pack(INV_DEPTH, np.float32(quant_a), np.float32(quant_b))
    if compression == "png":
        out = io.BytesIO()
        Image.fromarray(plane.astype(np.uint16)).save(out, format="PNG", compress_level=1)
        body = out.getvalue()
    elif compression == "rvl":
        body = _RVL_SIZE.pack(plane.shape[1], plane.shape[0]) + rvl_encode(plane)
    else:
        raise ValueError(f"compression {compression!r}")
    return f"{encoding}; compressedDepth {compression}", header + body
