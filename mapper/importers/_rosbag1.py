"""ROS 1 bag (`.bag`, e.g. TUM RGB-D's own files) -> ROS 2 MCAP log with the same topics, read by the one ingest.

The `rosbags` package reads the bag (its message definitions come from the bag itself). Every message of a type
the ingest reads is rewritten as its ROS 2 twin in CDR with the `ros2msg` schemas of mapper.ingest, topic names
and stamps unchanged:
  sensor_msgs/Image, CompressedImage, CameraInfo (ROS 1 `D K R P` -> ROS 2 `d k r p`), tf/tfMessage and
  tf2_msgs/TFMessage (both -> tf2_msgs/msg/TFMessage; `/tf_static` stays static), std_msgs/String.
The ROS 1 header's `seq` is dropped (ROS 2 has none). Everything else is skipped and counted per topic. The
result is not rewritten into the contract's topic names: topic discovery, the tf tree, distortion and depth
registration are the ingest's job, so a converted bag behaves exactly like a ROS 2 recording of the same data.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mapstore import atomic_write

from .. import ingest as md   # the ROS 2 type names and schema_text of mapper.ingest
from ..ingest import DatasetError, LogInfo, summarise_log

_TYPES = {
    "sensor_msgs/msg/Image": md.IMAGE,
    "sensor_msgs/msg/CompressedImage": md.COMPRESSED_IMAGE,
    "sensor_msgs/msg/CameraInfo": md.CAMERA_INFO,
    "tf2_msgs/msg/TFMessage": md.TF_MESSAGE,
    "tf/msg/tfMessage": md.TF_MESSAGE,
    "std_msgs/msg/String": md.STRING,
}


@dataclass(frozen=True)
class Rosbag1Result:
    """out: the MCAP written; written: topic -> messages converted; skipped: topic -> (ROS 1 type, count)."""

    out: Path
    written: dict[str, int]
    skipped: dict[str, tuple[str, int]] = field(default_factory=dict)
    info: LogInfo | None = None           # `mapper info` of the result: what a build would use or lack


def _field(msg, *names):
    for n in names:
        if hasattr(msg, n):
            return getattr(msg, n)
    raise AttributeError(names[0])


def _header(h) -> dict:
    return {"stamp": {"sec": int(h.stamp.sec), "nanosec": int(h.stamp.nanosec)}, "frame_id": str(h.frame_id)}


def _bytes(a) -> bytes:
    return np.asarray(a, dtype=np.uint8).tobytes()


def _convert(type_name: str, m) -> dict:
    if type_name == md.IMAGE:
        return {"header": _header(m.header), "height": int(m.height), "width": int(m.width),
                "encoding": str(m.encoding), "is_bigendian": int(m.is_bigendian), "step": int(m.step),
                "data": _bytes(m.data)}
    if type_name == md.COMPRESSED_IMAGE:
        return {"header": _header(m.header), "format": str(m.format), "data": _bytes(m.data)}
    if type_name == md.CAMERA_INFO:
        roi = m.roi
        return {"header": _header(m.header), "height": int(m.height), "width": int(m.width),
                "distortion_model": str(m.distortion_model),
                "d": [float(v) for v in _field(m, "D", "d")], "k": [float(v) for v in _field(m, "K", "k")],
                "r": [float(v) for v in _field(m, "R", "r")], "p": [float(v) for v in _field(m, "P", "p")],
                "binning_x": int(m.binning_x), "binning_y": int(m.binning_y),
                "roi": {"x_offset": int(roi.x_offset), "y_offset": int(roi.y_offset), "height": int(roi.height),
                        "width": int(roi.width), "do_rectify": bool(roi.do_rectify)}}
    if type_name == md.TF_MESSAGE:
        out = []
        for t in m.transforms:
            tr, q = t.transform.translation, t.transform.rotation
            out.append({"header": _header(t.header), "child_frame_id": str(t.child_frame_id),
                        "transform": {"translation": {"x": float(tr.x), "y": float(tr.y), "z": float(tr.z)},
                                      "rotation": {"x": float(q.x), "y": float(q.y), "z": float(q.z),
                                                   "w": float(q.w)}}})
        return {"transforms": out}
    return {"data": str(m.data)}


def import_rosbag1(bag, out, *, progress: bool = False) -> Rosbag1Result:
    """Convert ROS 1 bag `bag` to the ROS 2 MCAP `out` (atomic). DatasetError for a missing / unreadable bag."""
    from mcap_ros2.writer import Writer as Ros2Writer
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from ._common import progress as bar

    bag = Path(bag)
    if not bag.is_file():
        raise DatasetError(bag, "ROS 1 bag does not exist or is not a file")
    out = Path(out)
    written: dict[str, int] = {}
    skipped: dict[str, tuple[str, int]] = {}
    with atomic_write(out, parents=True) as f:
        writer = Ros2Writer(f)
        schemas: dict[str, object] = {}
        try:
            reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS1_NOETIC))
            reader.open()
        except Exception as exc:   # rosbags raises its own ReaderError / AnyReaderError for a bad file
            raise DatasetError(bag, f"is not a readable ROS 1 bag ({exc})") from None
        try:
            conns = [c for c in reader.connections if c.msgtype in _TYPES]
            for c in reader.connections:
                if c.msgtype not in _TYPES:
                    prev = skipped.get(c.topic, (c.msgtype, 0))
                    skipped[c.topic] = (c.msgtype, prev[1] + c.msgcount)
            total = sum(c.msgcount for c in conns)
            try:
                for conn, t_ns, raw in bar(reader.messages(connections=conns), total=total,
                                           desc="import rosbag1") if progress else reader.messages(
                                               connections=conns):
                    type_name = _TYPES[conn.msgtype]
                    msg = reader.deserialize(raw, conn.msgtype)
                    s = schemas.get(type_name)
                    if s is None:
                        s = schemas[type_name] = writer.register_msgdef(type_name, md.schema_text(type_name))
                    writer.write_message(conn.topic, s, _convert(type_name, msg), log_time=int(t_ns),
                                         publish_time=int(t_ns))
                    written[conn.topic] = written.get(conn.topic, 0) + 1
            except DatasetError:
                raise
            except Exception as exc:
                raise DatasetError(bag, f"message does not decode ({type(exc).__name__}: {exc})") from None
        finally:
            reader.close()
        writer.finish()
    return Rosbag1Result(out=out, written=written, skipped=skipped, info=summarise_log(out))
