"""LogWriter: write a contract log (ROS 2 CDR in MCAP, `ros2msg` schemas), atomically.

The log goes to a temporary file next to `path`; close() (or leaving the `with` block) finishes the MCAP summary
and renames it into place; an exception inside the block removes it, so a half-written log never appears.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from mcap.writer import CompressionType
from mcap_ros2.writer import Writer as Ros2Writer

from mapstore import AtomicFile, Intrinsics, matrix_to_quat

from . import _msgdefs as md
from ._errors import BadOptionError, ImageSizeMismatchError
from ._images import depth_to_16uc1, depth_to_32fc1, encode_compressed
from ._types import CAMERA_FRAME, WORLD_FRAME, GroundTruthObject, Topics

COLOR_FORMATS = ("rgb8", "bgr8", "jpeg", "png")
DEPTH_FORMATS = ("16UC1", "32FC1")


def _stamp(stamp_ns) -> dict:
    ns = int(stamp_ns)
    if ns < 0:
        raise BadOptionError("stamp_ns", stamp_ns, "must be >= 0")
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _header(stamp_ns: int, frame_id: str) -> dict:
    return {"stamp": _stamp(stamp_ns), "frame_id": frame_id}


class LogWriter:
    """Context manager writing a contract log; used by `mapper simulate` and `mapper import`.

    Images: rgb (H, W, 3) uint8 RGB; depth_m (H, W) float metres (0 / NaN = invalid); instances (H, W) uint16.
    Poses: world_from_camera (4, 4), map <- camera_color_optical_frame, written to /tf at the frame's stamp.
    """

    def __init__(self, path, *, topics: Topics = Topics(), compression: str = "zstd",
                 chunk_size: int = 1 << 20) -> None:
        self.path = Path(path)
        self.topics = topics
        comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}.get(compression)
        if comp is None:
            raise BadOptionError("compression", compression, "expected zstd, lz4 or none")
        self._out = AtomicFile(self.path, parents=True)
        self._writer = Ros2Writer(self._out.file, chunk_size=chunk_size, compression=comp)
        self._schemas: dict[str, object] = {}
        self._seq: dict[str, int] = {}
        self._size: tuple[int, int] | None = None     # (width, height) every image must have
        self._size_from = ""
        self._closed = False
        self.frame_count = 0

    # -- context manager -----------------------------------------------------------------------------------------

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def close(self) -> None:
        """Finish the MCAP (summary, footer) and move it into place."""
        if self._closed:
            return
        try:
            self._writer.finish()
        except BaseException:
            self.abort()
            raise
        self._out.commit()
        self._closed = True

    def abort(self) -> None:
        """Discard the partial log."""
        self._closed = True
        self._out.abort()

    # -- writing -----------------------------------------------------------------------------------------------

    def _schema(self, type_name: str):
        s = self._schemas.get(type_name)
        if s is None:
            s = self._schemas[type_name] = self._writer.register_msgdef(type_name, md.schema_text(type_name))
        return s

    def _write(self, topic: str, type_name: str, msg: dict, stamp_ns: int) -> None:
        if self._closed:
            raise BadOptionError("writer", str(self.path), "is already closed")
        seq = self._seq.get(topic, 0)
        self._seq[topic] = seq + 1
        self._writer.write_message(topic, self._schema(type_name), msg, log_time=int(stamp_ns),
                                   publish_time=int(stamp_ns), sequence=seq)

    def _check_size(self, topic: str, width: int, height: int) -> None:
        if self._size is None:
            self._size, self._size_from = (width, height), topic
        elif self._size != (width, height):
            raise ImageSizeMismatchError(self._size_from, self._size, topic, (width, height))

    def write_camera_info(self, intrinsics: Intrinsics, *, stamp_ns: int, topic: str | None = None,
                          frame_id: str = CAMERA_FRAME) -> None:
        """CameraInfo of the colour camera, or (topic, frame_id) of another one, e.g. a depth camera whose depth
        is written in its own optical frame (`write_frame(depth_frame_id=...)`; ingest registers it)."""
        i = intrinsics
        topic = self.topics.camera_info if topic is None else topic
        self._check_size(topic, int(i.width), int(i.height))
        msg = {
            "header": _header(stamp_ns, frame_id),
            "height": int(i.height), "width": int(i.width),
            "distortion_model": "plumb_bob",
            "d": [0.0] * 5,
            "k": [i.fx, 0.0, i.cx, 0.0, i.fy, i.cy, 0.0, 0.0, 1.0],
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [i.fx, 0.0, i.cx, 0.0, 0.0, i.fy, i.cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
        }
        self._write(topic, md.CAMERA_INFO, msg, stamp_ns)

    def _image(self, topic: str, stamp_ns: int, width: int, height: int, encoding: str, step: int,
               data: bytes, frame_id: str = CAMERA_FRAME) -> None:
        msg = {"header": _header(stamp_ns, frame_id), "height": height, "width": width, "encoding": encoding,
               "is_bigendian": 0, "step": step, "data": data}
        self._write(topic, md.IMAGE, msg, stamp_ns)

    def write_transform(self, parent: str, child: str, parent_from_child: np.ndarray, *, stamp_ns: int,
                        static: bool = False) -> None:
        """One TransformStamped on /tf (or /tf_static when static): parent <- child, (4, 4) rigid."""
        m = np.asarray(parent_from_child, dtype=np.float64)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise BadOptionError("transform", m.shape, "expected a finite (4, 4) matrix")
        r = m[:3, :3]
        if not np.allclose(r @ r.T, np.eye(3), atol=1e-5) or np.linalg.det(r) < 0:
            raise BadOptionError("transform", f"{parent} <- {child}", "rotation part is not a rotation matrix")
        w, x, y, z = matrix_to_quat(r)
        msg = {"transforms": [{
            "header": _header(stamp_ns, parent),
            "child_frame_id": child,
            "transform": {"translation": {"x": m[0, 3], "y": m[1, 3], "z": m[2, 3]},
                          "rotation": {"x": x, "y": y, "z": z, "w": w}},
        }]}
        topic = "/tf_static" if static else self.topics.tf
        self._write(topic, md.TF_MESSAGE, msg, stamp_ns)

    def write_labels(self, labels: Mapping[int, str], *, stamp_ns: int) -> None:
        payload = json.dumps({str(int(k)): str(v) for k, v in labels.items()}, sort_keys=True)
        self._write(self.topics.labels, md.STRING, {"data": payload}, stamp_ns)

    def write_frame(self, *, stamp_ns: int, rgb: np.ndarray | None, depth_m: np.ndarray,
                    world_from_camera: np.ndarray | None = None, instances: np.ndarray | None = None,
                    labels: Mapping[int, str] | None = None, color_format: str = "rgb8",
                    depth_format: str = "16UC1", color_data: bytes | None = None,
                    depth_frame_id: str = CAMERA_FRAME) -> None:
        """Write one frame: colour, depth, then /tf, instances and labels when given, all at stamp_ns.

        depth_frame_id: the depth image's optical frame (default: the colour camera's, i.e. registered depth).

        color_data: an already encoded JPEG/PNG (color_format 'jpeg'/'png') written as is, so importers pass a
        dataset's files through without re-encoding; `rgb` may then be None.
        """
        if color_format not in COLOR_FORMATS:
            raise BadOptionError("color_format", color_format, f"expected one of {', '.join(COLOR_FORMATS)}")
        if depth_format not in DEPTH_FORMATS:
            raise BadOptionError("depth_format", depth_format, f"expected one of {', '.join(DEPTH_FORMATS)}")
        depth = np.asarray(depth_m)
        if depth.ndim != 2:
            raise BadOptionError("depth_m", depth.shape, "expected an (H, W) array")
        h, w = depth.shape
        t = self.topics
        if color_data is not None:
            if color_format not in ("jpeg", "png"):
                raise BadOptionError("color_format", color_format, "color_data needs 'jpeg' or 'png'")
            from ._images import compressed_size

            cw, ch = compressed_size(color_data)
            self._check_size(t.color_compressed, cw, ch)
            self._write(t.color_compressed, md.COMPRESSED_IMAGE,
                        {"header": _header(stamp_ns, CAMERA_FRAME), "format": color_format, "data": bytes(color_data)},
                        stamp_ns)
        else:
            rgb = np.asarray(rgb)
            if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
                raise BadOptionError("rgb", f"{rgb.shape} {rgb.dtype}", "expected an (H, W, 3) uint8 array")
            ch, cw = rgb.shape[:2]
            if color_format in ("rgb8", "bgr8"):
                self._check_size(t.color, cw, ch)
                pix = rgb if color_format == "rgb8" else rgb[..., ::-1]
                self._image(t.color, stamp_ns, cw, ch, color_format, 3 * cw, np.ascontiguousarray(pix).tobytes())
            else:
                self._check_size(t.color_compressed, cw, ch)
                self._write(t.color_compressed, md.COMPRESSED_IMAGE,
                            {"header": _header(stamp_ns, CAMERA_FRAME), "format": color_format,
                             "data": encode_compressed(rgb, color_format)}, stamp_ns)
        self._check_size(t.depth, w, h)
        if depth_format == "16UC1":
            self._image(t.depth, stamp_ns, w, h, "16UC1", 2 * w, depth_to_16uc1(depth).tobytes(), depth_frame_id)
        else:
            self._image(t.depth, stamp_ns, w, h, "32FC1", 4 * w, depth_to_32fc1(depth).tobytes(), depth_frame_id)
        if world_from_camera is not None:
            self.write_transform(WORLD_FRAME, CAMERA_FRAME, world_from_camera, stamp_ns=stamp_ns)
        if instances is not None:
            inst = np.asarray(instances)
            if inst.ndim != 2 or not np.issubdtype(inst.dtype, np.integer):
                raise BadOptionError("instances", f"{inst.shape} {inst.dtype}", "expected an (H, W) integer array")
            if inst.size and (inst.min() < 0 or inst.max() > 65535):
                raise BadOptionError("instances", "values", "instance ids must fit in uint16")
            self._check_size(t.instances, inst.shape[1], inst.shape[0])
            self._image(t.instances, stamp_ns, inst.shape[1], inst.shape[0], "16UC1", 2 * inst.shape[1],
                        inst.astype("<u2").tobytes())
        if labels is not None:
            self.write_labels(labels, stamp_ns=stamp_ns)
        self.frame_count += 1

    def write_ground_truth(self, objects: Sequence[GroundTruthObject], *, stamp_ns: int) -> None:
        payload = json.dumps([o.to_dict() for o in objects])
        self._write(self.topics.groundtruth, md.STRING, {"data": payload}, stamp_ns)
