"""DriverLogWriter: write a log the way a real RGB-D driver and `ros2 bag record -s mcap` do (tests, benchmarks).

Not a contract log: realsense-ros 4.x topic names (`/camera/camera/color/image_raw`, `.../aligned_depth_to_color/
image_raw` or the depth camera's own `.../depth/image_rect_raw`), depth through image_transport's compressedDepth
(png or rvl, 16UC1 or 32FC1) or raw, CameraInfo with the lens distortion, frames named by the driver
(camera_link, camera_color_optical_frame, camera_depth_optical_frame), /tf_static written once with every static
transform, /tf at whatever rate and phase the robot's odometry has. The reader must get the same frames out of it
as out of the contract log of the same scene.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer as Ros2Writer

from mapstore import AtomicFile, matrix_to_quat

from . import _msgdefs as md
from ._camera import CameraModel
from ._depthcodec import encode_compressed_depth
from ._errors import BadOptionError
from ._images import depth_to_16uc1, depth_to_32fc1, encode_compressed

DEPTH_TRANSPORTS = ("raw", "compressedDepth png", "compressedDepth rvl")


def _header(stamp_ns: int, frame_id: str) -> dict:
    ns = int(stamp_ns)
    return {"stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}, "frame_id": frame_id}


def _transform(parent: str, child: str, parent_from_child: np.ndarray, stamp_ns: int) -> dict:
    m = np.asarray(parent_from_child, dtype=np.float64)
    w, x, y, z = matrix_to_quat(m[:3, :3])
    return {"header": _header(stamp_ns, parent), "child_frame_id": child,
            "transform": {"translation": {"x": m[0, 3], "y": m[1, 3], "z": m[2, 3]},
                          "rotation": {"x": x, "y": y, "z": z, "w": w}}}


class DriverLogWriter:
    """Context manager; atomic like LogWriter (temp file renamed on a clean exit).

    namespace: realsense-ros 4.x `/<camera_namespace>/<camera_name>` (default `/camera/camera`).
    aligned: depth on `.../aligned_depth_to_color/...` in the colour optical frame; else on `.../depth/
      image_rect_raw` in camera_depth_optical_frame with its own CameraInfo.
    depth_transport: 'raw' (sensor_msgs/Image) or 'compressedDepth png' / 'compressedDepth rvl'.
    depth_encoding: '16UC1' (mm) or '32FC1' (m).  color_transport: 'raw' (bgr8, as the driver) or 'compressed'.
    """

    def __init__(self, path, *, namespace: str = "/camera/camera", aligned: bool = True,
                 depth_transport: str = "compressedDepth png", depth_encoding: str = "16UC1",
                 color_transport: str = "raw", chunk_size: int = 1 << 20) -> None:
        if depth_transport not in DEPTH_TRANSPORTS:
            raise BadOptionError("depth_transport", depth_transport, f"expected one of {', '.join(DEPTH_TRANSPORTS)}")
        if depth_encoding not in ("16UC1", "32FC1"):
            raise BadOptionError("depth_encoding", depth_encoding, "expected 16UC1 or 32FC1")
        if color_transport not in ("raw", "compressed"):
            raise BadOptionError("color_transport", color_transport, "expected raw or compressed")
        self.path = Path(path)
        self.ns = namespace.rstrip("/")
        self.aligned = aligned
        self.depth_transport = depth_transport
        self.depth_encoding = depth_encoding
        self.color_transport = color_transport
        self.color_frame = "camera_color_optical_frame"
        self.depth_frame = self.color_frame if aligned else "camera_depth_optical_frame"
        base = f"{self.ns}/aligned_depth_to_color" if aligned else f"{self.ns}/depth"
        raw_depth = f"{base}/image_raw" if aligned else f"{base}/image_rect_raw"
        self.color_topic = f"{self.ns}/color/image_raw" + ("/compressed" if color_transport == "compressed" else "")
        self.color_info_topic = f"{self.ns}/color/camera_info"
        self.depth_topic = raw_depth if depth_transport == "raw" else f"{raw_depth}/compressedDepth"
        self.depth_info_topic = f"{base}/camera_info"
        self._out = AtomicFile(self.path, parents=True)
        self._writer = Ros2Writer(self._out.file, chunk_size=chunk_size)
        self._schemas: dict[str, object] = {}
        self._static: list[dict] = []
        self._closed = False

    def __enter__(self) -> "DriverLogWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self._out.abort()

    def _write(self, topic: str, type_name: str, msg: dict, stamp_ns: int) -> None:
        s = self._schemas.get(type_name)
        if s is None:
            s = self._schemas[type_name] = self._writer.register_msgdef(type_name, md.schema_text(type_name))
        self._writer.write_message(topic, s, msg, log_time=int(stamp_ns), publish_time=int(stamp_ns))

    def add_static(self, parent: str, child: str, parent_from_child: np.ndarray) -> None:
        """A /tf_static transform; all of them go out in one latched message when the first image is written."""
        self._static.append(_transform(parent, child, parent_from_child, 0))

    def _flush_static(self, stamp_ns: int) -> None:
        if self._static:
            self._write("/tf_static", md.TF_MESSAGE, {"transforms": self._static}, stamp_ns)
            self._static = []

    def write_tf(self, parent: str, child: str, parent_from_child: np.ndarray, *, stamp_ns: int) -> None:
        self._flush_static(stamp_ns)
        self._write("/tf", md.TF_MESSAGE, {"transforms": [_transform(parent, child, parent_from_child, stamp_ns)]},
                    stamp_ns)

    def _camera_info(self, topic: str, cam: CameraModel, stamp_ns: int) -> None:
        k = np.asarray(cam.k, dtype=np.float64)
        self._write(topic, md.CAMERA_INFO, {
            "header": _header(stamp_ns, cam.frame_id), "height": cam.height, "width": cam.width,
            "distortion_model": cam.distortion_model, "d": list(cam.d), "k": k.ravel().tolist(),
            "r": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
            "p": [k[0, 0], 0.0, k[0, 2], 0.0, 0.0, k[1, 1], k[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0],
            "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}, stamp_ns)

    def write_frame(self, *, stamp_ns: int, rgb: np.ndarray, depth_m: np.ndarray, color_camera: CameraModel,
                    depth_camera: CameraModel | None = None) -> None:
        """Colour (bgr8 or jpeg), its CameraInfo, depth through the chosen transport and its CameraInfo.
        depth_m: (H_d, W_d) metres in the depth optical frame (= colour's when aligned), 0 invalid."""
        self._flush_static(stamp_ns)
        ccam = CameraModel(color_camera.k, color_camera.width, color_camera.height, color_camera.distortion_model,
                           color_camera.d, self.color_frame)
        self._camera_info(self.color_info_topic, ccam, stamp_ns)
        h, w = rgb.shape[:2]
        if self.color_transport == "raw":
            data = np.ascontiguousarray(rgb[..., ::-1]).tobytes()
            self._write(self.color_topic, md.IMAGE, {"header": _header(stamp_ns, self.color_frame), "height": h,
                                                     "width": w, "encoding": "bgr8", "is_bigendian": 0,
                                                     "step": 3 * w, "data": data}, stamp_ns)
        else:
            self._write(self.color_topic, md.COMPRESSED_IMAGE,
                        {"header": _header(stamp_ns, self.color_frame), "format": "bgr8; jpeg compressed bgr8",
                         "data": encode_compressed(rgb, "jpeg")}, stamp_ns)
        dcam = depth_camera if depth_camera is not None else ccam
        self._camera_info(self.depth_info_topic, CameraModel(dcam.k, dcam.width, dcam.height, dcam.distortion_model,
                                                             dcam.d, self.depth_frame), stamp_ns)
        dh, dw = depth_m.shape
        if self.depth_transport == "raw":
            if self.depth_encoding == "16UC1":
                data, step = depth_to_16uc1(depth_m).tobytes(), 2 * dw
            else:
                data, step = depth_to_32fc1(depth_m).tobytes(), 4 * dw
            self._write(self.depth_topic, md.IMAGE, {"header": _header(stamp_ns, self.depth_frame), "height": dh,
                                                     "width": dw, "encoding": self.depth_encoding,
                                                     "is_bigendian": 0, "step": step, "data": data}, stamp_ns)
        else:
            fmt, data = encode_compressed_depth(depth_m, encoding=self.depth_encoding,
                                                compression=self.depth_transport.split()[1])
            self._write(self.depth_topic, md.COMPRESSED_IMAGE,
                        {"header": _header(stamp_ns, self.depth_frame), "format": fmt, "data": data}, stamp_ns)

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._writer.finish()
        self._out.commit()
