"""Plain data of log ingest: topic names, frames, ground-truth objects and the log summary."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from mapstore import Intrinsics

# Frame names of the contract (CONTRACT.md section 1).
WORLD_FRAME = "map"
CAMERA_FRAME = "camera_color_optical_frame"
# Colour, depth and instance images pair by header.stamp within this tolerance; /tf poses too.
PAIR_TOLERANCE_NS = 20_000_000


@dataclass(frozen=True)
class Topics:
    """Topic names of a log; defaults are the contract's. A default that is absent is looked for by message type."""

    color: str = "/camera/color/image_raw"
    color_compressed: str = "/camera/color/image_raw/compressed"
    depth: str = "/camera/depth/image_raw"
    depth_compressed: str = "/camera/depth/image_raw/compressedDepth"
    camera_info: str = "/camera/color/camera_info"
    depth_camera_info: str = "/camera/depth/camera_info"
    tf: str = "/tf"
    instances: str = "/camera/instances/image_raw"
    labels: str = "/camera/instances/labels"
    groundtruth: str = "/groundtruth/objects"


@dataclass(frozen=True, eq=False)
class Frame:
    """One paired RGB-D frame.

    index: 0, 1, ... in the order frames() yields them (after pairing, stride and max_frames).
    stamp_ns: header.stamp of the colour image, nanoseconds.
    rgb: (H, W, 3) uint8 RGB.  depth_m: (H, W) float32 metres, 0 = invalid.
    world_from_camera: (4, 4) float64 map <- camera_color_optical_frame from /tf, None without a pose.
    instances: (H, W) uint16 simulator instance ids (0 = none), None without an instance topic/image.
    labels: instance id -> label, the latest known at this stamp.
    """

    index: int
    stamp_ns: int
    rgb: np.ndarray
    depth_m: np.ndarray
    world_from_camera: np.ndarray | None = None
    instances: np.ndarray | None = None
    labels: Mapping[int, str] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class GroundTruthObject:
    """An evaluation object: axis-aligned box in the map frame. min, max: (3,) float64 metres, map."""

    id: int
    label: str
    min: np.ndarray
    max: np.ndarray

    def to_dict(self) -> dict:
        return {"id": int(self.id), "label": str(self.label),
                "min": [float(v) for v in self.min], "max": [float(v) for v in self.max]}


@dataclass(frozen=True)
class IngestOptions:
    """Choices a user makes about a real log (`mapper info` / `mapper build` flags; None = automatic).

    world_frame: frame the poses are expressed in (--world-frame); None: `map`, else `odom`, else the root of the
      tree that holds the camera frame.
    camera_frame: frame the poses are of (--camera-frame); None: the colour image's header.frame_id.
    max_depth_m: depth beyond this is invalid (--max-depth), metres; None: no cut.
    tf_max_gap_s: interpolation does not bridge two /tf samples further apart than this (--tf-max-gap), seconds;
      frames that would need it are dropped and counted.
    """

    world_frame: str | None = None
    camera_frame: str | None = None
    max_depth_m: float | None = None
    tf_max_gap_s: float = 0.2


@dataclass(frozen=True)
class TopicInfo:
    name: str
    type: str
    count: int
    message_encoding: str = "cdr"


@dataclass(frozen=True)
class LogInfo:
    """Summary of a log (`mapper info`). Times in ns; sizes in pixels; frame counts after pairing."""

    path: str
    size_bytes: int
    topics: tuple[TopicInfo, ...]
    used_topics: Mapping[str, str]        # role (color, depth, camera_info, tf, ...) -> topic actually read
    frame_count: int
    color_count: int
    depth_count: int
    width: int
    height: int
    intrinsics: Intrinsics | None
    color_encoding: str                   # rgb8, bgr8, jpeg, png ...
    depth_encoding: str                   # 16UC1 or 32FC1
    start_ns: int | None                  # first / last paired frame stamp
    end_ns: int | None
    has_poses: bool
    posed_frame_count: int
    has_instances: bool
    instance_frame_count: int
    label_count: int
    has_ground_truth: bool
    ground_truth_count: int
    damage_offset: int | None = None      # byte offset of the first damaged record, None for a sound log
    damage: str | None = None
    lost: tuple[str, ...] = ()            # one line per skipped stretch (offset, why, lost stamps)
    choices: tuple[str, ...] = ()         # one line per automatic choice (topic found by type, world frame ...)
    world_frame: str | None = None
    camera_frame: str | None = None
    dropped_frames: Mapping[str, int] = field(default_factory=dict)   # reason -> paired frames not served
    undistorted: tuple[str, ...] = ()     # topics whose images are undistorted (CameraInfo d non-zero)
    depth_registered: bool = False        # depth reprojected from its own optical frame into colour's
    lacks: tuple[str, ...] = ()           # why a build of this log would fail; empty when it can build
    tf_tree: tuple[str, ...] = ()         # one line per tf edge (parent -> child, static or sample rate)

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / 1e9

    def to_dict(self) -> dict:
        return {
            "path": self.path,
            "size_bytes": self.size_bytes,
            "topics": [{"name": t.name, "type": t.type, "count": t.count, "message_encoding": t.message_encoding}
                       for t in self.topics],
            "used_topics": dict(self.used_topics),
            "frame_count": self.frame_count,
            "color_count": self.color_count,
            "depth_count": self.depth_count,
            "resolution": [self.width, self.height],
            "width": self.width,
            "height": self.height,
            "intrinsics": None if self.intrinsics is None else self.intrinsics.to_dict(),
            "color_encoding": self.color_encoding,
            "depth_encoding": self.depth_encoding,
            "start_ns": self.start_ns,
            "end_ns": self.end_ns,
            "duration_s": self.duration_s,
            "has_poses": self.has_poses,
            "posed_frame_count": self.posed_frame_count,
            "has_instances": self.has_instances,
            "instance_frame_count": self.instance_frame_count,
            "label_count": self.label_count,
            "has_ground_truth": self.has_ground_truth,
            "ground_truth_count": self.ground_truth_count,
            "damaged": self.damage_offset is not None,
            "damage_offset": self.damage_offset,
            "damage": self.damage,
            "lost": list(self.lost),
            "choices": list(self.choices),
            "world_frame": self.world_frame,
            "camera_frame": self.camera_frame,
            "dropped_frames": dict(self.dropped_frames),
            "undistorted": list(self.undistorted),
            "depth_registered": self.depth_registered,
            "buildable": not self.lacks,
            "lacks": list(self.lacks),
            "tf_tree": list(self.tf_tree),
        }
