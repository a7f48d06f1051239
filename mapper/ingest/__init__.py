"""mapper.ingest: read and write ROS 2 MCAP RGB-D logs (contract logs and what real drivers record; CONTRACT.md 1).

    reader = LogReader("run.mcap")                 # indexes the log (no pixels decoded), resolves topics
    reader.intrinsics, reader.info()               # mapstore.Intrinsics, LogInfo
    for frame in reader.frames(stride=2):          # Frame: rgb (H, W, 3) uint8, depth_m (H, W) float32 m, pose...
        ...
    summarise_log("any.mcap")                      # LogInfo of any MCAP; `lacks` says what a build would miss
    resolve_topics(channels, Topics())             # pure topic discovery
    with LogWriter("out.mcap") as w:               # atomic: temp file renamed on success
        w.write_camera_info(intrinsics, stamp_ns=0)
        w.write_frame(stamp_ns=t, rgb=rgb, depth_m=depth, world_from_camera=pose)

Real logs: compressedDepth (png / rvl, 16UC1 / 32FC1), /tf + /tf_static trees interpolated at the image stamp,
lens distortion undistorted, depth from another optical frame registered to colour (IngestOptions holds the
user's choices: world / camera frame, max depth, tf max gap). Every error is a mapper.InputError (CLI exit 2).
A damaged chunk is skipped (the summary's chunk index, else a resynchronising scan) and reported through the
`mapper.ingest` logger; a log with nothing usable outside the damage raises CorruptLogError.
"""
from ._camera import (CameraModel, Undistorter, distort_normalised, register_depth, register_depth_reference,
                      undistort_maps, undistort_maps_reference)
from ._driverlog import DriverLogWriter
from ._depthcodec import (decode_compressed_depth, encode_compressed_depth, rvl_decode, rvl_decode_reference,
                          rvl_encode)
from ._errors import (BadMessageError, BadOptionError, CorruptLogError, DatasetError, DepthFrameError,
                      DistortionError, ImageSizeMismatchError, IngestError, LogDamageWarning, LogNotFoundError,
                      MissingTopicError, NoPairedFramesError, NotMcapError, UnknownFrameError,
                      UnsupportedEncodingError, WrongTopicTypeError)
from ._info import format_info, summarise_log
from ._msgdefs import CAMERA_INFO, COMPRESSED_IMAGE, IMAGE, STRING, TF_MESSAGE, schema_text
from ._pairing import pair_nearest
from ._reader import LogReader
from ._stream import Damage, LostRange
from ._topics import ChannelSummary, ResolvedTopics, resolve_topics
from ._types import (CAMERA_FRAME, PAIR_TOLERANCE_NS, WORLD_FRAME, Frame, GroundTruthObject, IngestOptions, LogInfo,
                     TopicInfo, Topics)
from ._writer import COLOR_FORMATS, DEPTH_FORMATS, LogWriter

__all__ = [
    "Topics", "IngestOptions", "Frame", "GroundTruthObject", "LogInfo", "TopicInfo", "LogReader", "LogWriter",
    "summarise_log", "format_info", "pair_nearest", "resolve_topics", "ChannelSummary", "ResolvedTopics",
    "Damage", "LostRange", "CAMERA_FRAME", "WORLD_FRAME", "PAIR_TOLERANCE_NS", "COLOR_FORMATS", "DEPTH_FORMATS",
    "CameraModel", "Undistorter", "distort_normalised", "undistort_maps", "undistort_maps_reference",
    "register_depth", "register_depth_reference", "decode_compressed_depth", "encode_compressed_depth",
    "rvl_encode", "rvl_decode", "rvl_decode_reference", "DriverLogWriter",
    "IMAGE", "COMPRESSED_IMAGE", "CAMERA_INFO", "TF_MESSAGE", "STRING", "schema_text",
    "IngestError", "MissingTopicError", "CorruptLogError", "UnsupportedEncodingError", "ImageSizeMismatchError",
    "NotMcapError", "LogNotFoundError", "WrongTopicTypeError", "BadMessageError", "BadOptionError", "DatasetError",
    "NoPairedFramesError", "LogDamageWarning", "UnknownFrameError", "DistortionError", "DepthFrameError",
]
