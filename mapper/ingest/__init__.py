"""mapper.ingest: read and write contract logs (ROS 2 MCAP RGB-D, see CONTRACT.md section 1).

    reader = LogReader("run.mcap")                 # indexes the log (no pixels decoded), resolves topics
    reader.intrinsics, reader.info()               # mapstore.Intrinsics, LogInfo
    for frame in reader.frames(stride=2):          # Frame: rgb (H, W, 3) uint8, depth_m (H, W) float32 m, pose...
        ...
    with LogWriter("out.mcap") as w:               # atomic: temp file renamed on success
        w.write_camera_info(intrinsics, stamp_ns=0)
        w.write_frame(stamp_ns=t, rgb=rgb, depth_m=depth, world_from_camera=pose)

Every error is a mapper.InputError (CLI exit 2). A truncated or corrupt log yields the frames before the damage
and warns (LogDamageWarning, with the byte offset); one damaged before its first frame raises CorruptLogError.
"""
from ._errors import (BadMessageError, BadOptionError, CorruptLogError, DatasetError, ImageSizeMismatchError,
                      IngestError, LogDamageWarning, LogNotFoundError, MissingTopicError, NoPairedFramesError,
                      NotMcapError, UnsupportedEncodingError, WrongTopicTypeError)
from ._info import format_info
from ._pairing import pair_nearest
from ._reader import LogReader
from ._stream import Damage
from ._types import CAMERA_FRAME, PAIR_TOLERANCE_NS, WORLD_FRAME, Frame, GroundTruthObject, LogInfo, TopicInfo, Topics
from ._writer import COLOR_FORMATS, DEPTH_FORMATS, LogWriter

__all__ = [
    "Topics", "Frame", "GroundTruthObject", "LogInfo", "TopicInfo", "LogReader", "LogWriter", "pair_nearest",
    "format_info", "Damage", "CAMERA_FRAME", "WORLD_FRAME", "PAIR_TOLERANCE_NS",
    "COLOR_FORMATS", "DEPTH_FORMATS",
    "IngestError", "MissingTopicError", "CorruptLogError", "UnsupportedEncodingError", "ImageSizeMismatchError",
    "NotMcapError", "LogNotFoundError", "WrongTopicTypeError", "BadMessageError", "BadOptionError", "DatasetError",
    "NoPairedFramesError", "LogDamageWarning",
]
