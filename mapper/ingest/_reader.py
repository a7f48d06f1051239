"""LogReader: stream paired RGB-D frames (with /tf poses, instances, labels) out of a ROS 2 MCAP log.

Two linear passes, neither holding more than one chunk of the log:
  1. the index (in __init__): every message's stamp and image header, camera_info, /tf, labels, ground truth;
     pixels are not decoded. Topics are resolved (`resolve_topics`, a pure function of what the pass saw),
     images paired, the world and camera frames chosen, poses interpolated, damage found.
  2. frames(): decodes only the images of the frames asked for, yielding each as soon as it is complete:
     invalid depth codes and depth beyond --max-depth zeroed, lens distortion undistorted, depth from another
     optical frame registered to the colour camera.
Damage (a truncated log, a corrupt chunk) is reported through the `mapper.ingest` logger, never `warnings`.
"""
from __future__ import annotations

import bisect
import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterator, Mapping

import numpy as np

from mapstore import Intrinsics

from . import _msgdefs as md
from ._camera import CameraModel, Undistorter, register_depth
from ._depthcodec import DepthCodecError, compressed_depth_size, decode_compressed_depth
from ._errors import (BadMessageError, BadOptionError, CorruptLogError, DepthFrameError, DistortionError,
                      ImageSizeMismatchError, IngestError, LogNotFoundError, MissingTopicError,
                      NoPairedFramesError, UnknownFrameError)
from ._images import (compressed_size, decode_color, decode_depth, decode_instances, parse_compressed, parse_image,
                      parse_tf_message)
from ._pairing import pair_nearest
from ._stream import Damage, McapScan, check_magic
from ._tf import TfBuffer, normalise_frame
from ._topics import ChannelSummary, ResolvedTopics, compressed_kind, is_gt_like, is_label_like, resolve_topics
from ._types import (CAMERA_FRAME, PAIR_TOLERANCE_NS, Frame, GroundTruthObject, IngestOptions, LogInfo, TopicInfo,
                     Topics)

log = logging.getLogger("mapper.ingest")

_IMAGE_TYPES = (md.IMAGE, md.COMPRESSED_IMAGE)


@dataclass
class _Chan:
    """What the index pass learnt about one topic."""

    topic: str
    type: str
    message_encoding: str
    count: int = 0
    stamps: list[int] = field(default_factory=list)
    bad: list[int] = field(default_factory=list)      # ordinals of messages that do not decode
    encoding: str | None = None          # first Image.encoding / CompressedImage.format
    frame_id: str = ""
    size: tuple[int, int] | None = None  # (width, height) of the first image
    size_change: tuple[int, tuple[int, int]] | None = None   # (stamp, size) of the first differing image
    camera: CameraModel | None = None    # the first CameraInfo
    strings: list[tuple[int, str]] = field(default_factory=list)

    def summary(self) -> ChannelSummary:
        return ChannelSummary(topic=self.topic, type=self.type, message_encoding=self.message_encoding,
                              count=self.count, encoding=self.encoding, frame_id=self.frame_id, size=self.size,
                              has_camera_info=self.camera is not None, has_strings=bool(self.strings))


def check_options(options: IngestOptions) -> None:
    """BadOptionError naming the flag for an option no log could satisfy."""
    if options.max_depth_m is not None and not (math.isfinite(options.max_depth_m) and options.max_depth_m > 0):
        raise BadOptionError("--max-depth", options.max_depth_m, "must be a positive number of metres")
    if not (math.isfinite(options.tf_max_gap_s) and options.tf_max_gap_s > 0):
        raise BadOptionError("--tf-max-gap", options.tf_max_gap_s, "must be a positive number of seconds")
    for flag, v in (("--world-frame", options.world_frame), ("--camera-frame", options.camera_frame)):
        if v is not None and not normalise_frame(v):
            raise BadOptionError(flag, v, "must name a tf frame")


class LogReader:
    """Frames of a ROS 2 RGB-D log. Raises (InputError subclasses) on a log that cannot give a single frame.

    intrinsics: mapstore.Intrinsics of the colour camera (after undistortion: the same K, no distortion).
    damage: None, or the first place a truncated/corrupt log stopped being readable; `lost` lists every skipped
    stretch. The frames of every intact chunk are still served.
    """

    def __init__(self, path, *, topics: Topics = Topics(), options: IngestOptions = IngestOptions()) -> None:
        check_options(options)
        self.path = _resolve_log_path(Path(path))
        self.topics = topics
        self.options = options
        check_magic(self.path)
        self.damage: Damage | None = None
        self._index()

    # == pass 1: index ==========================================================================================

    def _scan_index(self) -> None:
        """Fill self._chans / self._tf_samples from one pass over the log (no pixels decoded)."""
        chans: dict[str, _Chan] = {}
        tf_samples: dict[str, list] = {}
        t = self.topics

        def wanted(channel, schema) -> bool:
            type_name = md.full_name(schema.name) if schema is not None else ""
            c = chans.get(channel.topic)
            if c is None:
                c = chans[channel.topic] = _Chan(channel.topic, type_name, channel.message_encoding)
            if channel.message_encoding != "cdr":
                return False
            if type_name in _IMAGE_TYPES or type_name in (md.CAMERA_INFO, md.TF_MESSAGE):
                return True
            if type_name == md.STRING:
                return channel.topic in (t.labels, t.groundtruth) or is_label_like(channel.topic) \
                    or is_gt_like(channel.topic)
            return False

        scan = McapScan(self.path, wanted=wanted)
        gen = scan.messages()
        first_bad: Damage | None = None
        try:
            for raw in gen:
                c = chans[raw.channel.topic]
                try:
                    self._index_one(c, raw, tf_samples)
                except IngestError:
                    raise
                except Exception as exc:  # CdrError, struct.error, mcap_ros2 decode errors: a corrupt message
                    # Keep its place (frames() counts messages per topic) but never pair it.
                    if c.type in _IMAGE_TYPES:
                        c.bad.append(len(c.stamps))
                        c.stamps.append(-1)
                    if first_bad is None:
                        first_bad = Damage(scan.offset, f"message on {c.topic} does not decode ({exc})")
        finally:
            gen.close()
        for cid, channel in scan.channels.items():
            if channel.topic not in chans:
                schema = scan.schemas.get(channel.schema_id)
                chans[channel.topic] = _Chan(channel.topic, md.full_name(schema.name) if schema else "",
                                             channel.message_encoding)
        counts: dict[str, int] = {}
        for cid, n in scan.counts.items():
            topic = scan.channels[cid].topic
            counts[topic] = counts.get(topic, 0) + n
        for topic, c in chans.items():
            c.count = counts.get(topic, 0)
        self.damage = scan.damage or first_bad
        self.lost = tuple(x.describe() for x in scan.lost)
        if first_bad is not None:
            self.lost += (f"byte offset {first_bad.offset}: {first_bad.detail} (that message skipped)",)
        self._chans = chans
        self._tf_samples = tf_samples
        self._size_bytes = scan.size
        self._channel_summaries = tuple(c.summary() for c in chans.values())

    def _index(self) -> None:
        self._scan_index()
        try:
            self._resolve()
        except (MissingTopicError, _NoFrames) as exc:
            if self.damage is not None:
                raise CorruptLogError(self.damage.offset, f"{self.damage.detail}; nothing usable outside the "
                                      f"damage ({exc})", path=self.path) from None
            if isinstance(exc, _NoFrames):
                raise exc.error from None
            raise
        if self.lost:
            log.warning("%s: log damaged at %s; using the %d frames of the intact chunks", self.path,
                        "; ".join(self.lost), len(self._stamps))

    def _index_one(self, c: _Chan, raw, tf_samples: dict) -> None:
        if c.type == md.IMAGE or c.type == md.COMPRESSED_IMAGE:
            compressed = c.type == md.COMPRESSED_IMAGE
            msg = parse_compressed(raw.data) if compressed else parse_image(raw.data)
            c.stamps.append(msg.stamp_ns)
            if c.encoding is None:
                c.encoding, c.frame_id = msg.encoding, normalise_frame(msg.frame_id)
                if compressed:
                    try:
                        if compressed_kind(msg.encoding) is None:
                            c.size = compressed_depth_size(msg.data)
                        else:
                            c.size = compressed_size(msg.data)
                    except Exception:
                        c.size = None   # reported when the topic is decoded
                else:
                    c.size = (msg.width, msg.height)
            elif not compressed and c.size_change is None and (msg.width, msg.height) != c.size:
                c.size_change = (msg.stamp_ns, (msg.width, msg.height))
        elif c.type == md.CAMERA_INFO:
            if c.camera is None:
                from mcap_ros2.decoder import DecoderFactory

                decoder = DecoderFactory().decoder_for("cdr", raw.schema)
                m = decoder(bytes(raw.data))
                c.camera = CameraModel(k=np.asarray(m.k, dtype=np.float64).reshape(3, 3), width=int(m.width),
                                       height=int(m.height), distortion_model=str(m.distortion_model or ""),
                                       d=tuple(float(v) for v in (m.d or ())),
                                       frame_id=normalise_frame(m.header.frame_id))
                c.frame_id = c.camera.frame_id
        elif c.type == md.TF_MESSAGE:
            tf_samples.setdefault(c.topic, []).extend(parse_tf_message(raw.data))
        elif c.type == md.STRING:
            from ._images import _Cdr

            r = _Cdr(raw.data)
            c.strings.append((raw.log_time, r.string()))

    # -- resolve everything the index pass collected ------------------------------------------------------------

    def _camera(self, topic: str, size: tuple[int, int], image_topic: str) -> tuple[CameraModel, Intrinsics]:
        cam = self._chans[topic].camera
        k = cam.k.ravel()
        if not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0:
            raise BadMessageError(topic, f"camera_info k = {k.tolist()} is not a calibrated camera matrix")
        iw, ih = (cam.width or size[0]), (cam.height or size[1])
        if (iw, ih) != size:
            raise ImageSizeMismatchError(topic, (iw, ih), image_topic, size,
                                         detail="camera_info is for another resolution")
        if not all(math.isfinite(v) for v in cam.d):
            raise DistortionError(topic, f"d = {list(cam.d)} is not finite")
        why = cam.unsupported_reason()
        if why is not None:
            raise DistortionError(topic, why)
        intr = Intrinsics(fx=float(k[0]), fy=float(k[4]), cx=float(k[2]), cy=float(k[5]), width=int(size[0]),
                          height=int(size[1]))
        return cam, intr

    def _resolve(self) -> None:
        chans = self._chans
        o = self.options
        rt: ResolvedTopics = resolve_topics(self._channel_summaries, self.topics)
        self.resolved = rt
        choices = list(rt.choices)
        color, depth, info = rt.color, rt.depth, rt.camera_info
        cc, dc = chans[color], chans[depth]
        self._color_compressed = rt.color_compressed
        self._depth_compressed = rt.depth_compressed
        if self._color_compressed and cc.size is None and cc.stamps:
            raise BadMessageError(color, "the first compressed image does not decode")
        if self._depth_compressed and dc.size is None and dc.stamps:
            raise BadMessageError(depth, "the first compressedDepth image does not decode")
        inst = rt.instances
        ic = chans[inst] if inst else None

        size = cc.size
        if size is None:
            raise _NoFrames(NoPairedFramesError(color, 0, depth, len(dc.stamps), PAIR_TOLERANCE_NS / 1e6))
        for topic, c in ((color, cc), (depth, dc), (inst, ic)):
            if c is not None and c.size_change is not None:
                stamp, sz = c.size_change
                raise ImageSizeMismatchError(topic, c.size, topic, sz, detail=f"size changes at stamp {stamp} ns")
        if ic is not None and ic.size is not None and ic.size != size:
            raise ImageSizeMismatchError(color, size, inst, ic.size)
        self.camera, self.intrinsics = self._camera(info, size, color)
        self._undistort_color = Undistorter(self.camera) if self.camera.distorted else None

        # tf: /tf (or every dynamic TFMessage topic) composed with */tf_static
        tf = TfBuffer()
        for topic in rt.tf:
            static = topic.endswith("tf_static")
            for parent, child, stamp, tr, q in self._tf_samples.get(topic, ()):
                if not all(math.isfinite(v) for v in (*tr, *q)) or sum(v * v for v in q) < 1e-12:
                    raise BadMessageError(topic, f"transform {parent} <- {child} at stamp {stamp} ns is not finite "
                                                 f"or has a zero quaternion")
                tf.add(parent, child, tr, q, stamp_ns=stamp, static=static)
        self._tf = tf

        # camera frame: --camera-frame, else the colour image's frame_id (contract logs: the optical frame)
        if o.camera_frame is not None:
            cam = normalise_frame(o.camera_frame)
            if not tf.empty and cam not in tf.frames:
                raise UnknownFrameError("--camera-frame", cam, sorted(tf.frames))
        else:
            cam = cc.frame_id or CAMERA_FRAME
            if cam not in tf.frames and CAMERA_FRAME in tf.frames:
                cam = CAMERA_FRAME
            choices.append(f"camera frame: {cam} (the colour images' frame_id)" if cam == cc.frame_id
                           else f"camera frame: {cam}")
        self._camera_frame = cam
        world = self._choose_world(tf, cam, choices)
        self._world_frame = world

        # depth: registered to colour already (same frame_id, or none given), else register it or refuse
        self._register = None
        self._undistort_depth = None
        d_frame = dc.frame_id
        same_frame = (not d_frame) or d_frame == cc.frame_id or d_frame == cam
        if same_frame:
            if dc.size is not None and dc.size != size:
                raise ImageSizeMismatchError(color, size, depth, dc.size,
                                             detail="depth in the colour frame must have the colour resolution")
            self._undistort_depth = self._undistort_color   # registered depth shares the colour lens
        else:
            self._setup_registration(rt, dc, cc, choices)

        labels, gt = rt.labels, rt.groundtruth
        self.used_topics = rt.used()

        # pairing: colour is the reference stream; frames in colour stamp order; undecodable messages never pair
        c_stamps = np.asarray(cc.stamps, dtype=np.int64)
        d_stamps = np.asarray(dc.stamps, dtype=np.int64)
        c_ok = np.ones(len(c_stamps), bool)
        c_ok[cc.bad] = False
        d_ok = np.flatnonzero(np.isin(np.arange(len(d_stamps)), dc.bad, invert=True))
        d_idx = np.full(len(c_stamps), -1, np.int64)
        sub = pair_nearest(c_stamps[c_ok], d_stamps[d_ok], PAIR_TOLERANCE_NS)
        d_idx[np.flatnonzero(c_ok)] = np.where(sub >= 0, d_ok[np.maximum(sub, 0)], -1)
        keep = np.flatnonzero(d_idx >= 0)
        keep = keep[np.argsort(c_stamps[keep], kind="stable")]
        if len(keep) == 0:
            raise _NoFrames(NoPairedFramesError(color, len(cc.stamps), depth, len(dc.stamps), PAIR_TOLERANCE_NS / 1e6))

        # poses at each frame's stamp (world <- camera), interpolated; a frame /tf cannot place is dropped when
        # the log has poses at all (a frame whose pose is unknown would corrupt a posed map), and counted
        gap_ns = int(round(o.tf_max_gap_s * 1e9))
        poses, why = [], []
        for s in c_stamps[keep]:
            if world is None:
                poses.append(None)
                why.append("")
                continue
            m, w = tf.resolve(world, cam, int(s), tol_ns=PAIR_TOLERANCE_NS, max_gap_ns=gap_ns)
            poses.append(m)
            why.append(w)
        dropped: dict[str, int] = {}
        if any(p is not None for p in poses):
            posed = [i for i, p in enumerate(poses) if p is not None]
            for w in why:
                if w:
                    key = {"gap": "tf_gap", "range": "outside_tf"}.get(w, "no_tf")
                    dropped[key] = dropped.get(key, 0) + 1
            keep = keep[posed]
            poses = [poses[i] for i in posed]
            if dropped.get("tf_gap"):
                log.info("%d frames dropped: /tf samples around them are more than %.3g s apart (--tf-max-gap)",
                         dropped["tf_gap"], o.tf_max_gap_s)
        self._dropped = dropped
        self._color_ord = keep
        self._depth_ord = d_idx[keep]
        self._stamps = c_stamps[keep]
        self._poses = poses
        if ic is not None:
            i_ok = np.flatnonzero(np.isin(np.arange(len(ic.stamps)), ic.bad, invert=True))
            sub = pair_nearest(self._stamps, np.asarray(ic.stamps, np.int64)[i_ok], PAIR_TOLERANCE_NS)
            self._inst_ord = np.where(sub >= 0, i_ok[np.maximum(sub, 0)], -1)
        else:
            self._inst_ord = np.full(len(keep), -1, dtype=np.int64)

        # labels: cumulative, newest wins per id; a frame sees what was published up to its stamp (+ tolerance)
        self._label_times: list[int] = []
        self._label_maps: list[Mapping[int, str]] = []
        if labels:
            current: dict[int, str] = {}
            for log_time, text in sorted(chans[labels].strings, key=lambda s: s[0]):
                current = {**current, **_parse_labels(labels, text)}
                self._label_times.append(log_time)
                self._label_maps.append(MappingProxyType(current))
        self._gt = _parse_ground_truth(gt, chans[gt].strings[-1][1]) if gt and chans[gt].strings else []
        undistorted = tuple(t for t, u in ((color, self._undistort_color), (depth, self._undistort_depth)) if u)
        if self.options.max_depth_m is not None:
            choices.append(f"depth beyond {self.options.max_depth_m:g} m is invalid (--max-depth)")
        self.choices = tuple(choices)
        self._info = self._make_info(cc, dc, undistorted)

    def _choose_world(self, tf: TfBuffer, cam: str, choices: list[str]) -> str | None:
        o = self.options
        if o.world_frame is not None:
            world = normalise_frame(o.world_frame)
            if world not in tf.frames:
                raise UnknownFrameError("--world-frame", world, sorted(tf.frames))
            if tf.path(world, cam) is None:
                raise UnknownFrameError("--world-frame", world, sorted(tf.frames),
                                        detail=f"it is not connected to the camera frame {cam}")
            return world
        if tf.empty or cam not in tf.frames:
            if not tf.empty:
                choices.append(f"world frame: none (no tf chain reaches the camera frame {cam}; "
                               f"frames: {', '.join(sorted(tf.frames))})")
            return None
        for name in ("map", "odom"):
            if name in tf.frames and tf.path(name, cam) is not None:
                choices.append(f"world frame: {name}")
                return name
        root = tf.root_of(cam)
        if root == cam:
            choices.append(f"world frame: none (the camera frame {cam} has no parent in the tf tree)")
            return None
        choices.append(f"world frame: {root} (root of the tf tree that holds {cam}; no map or odom)")
        return root

    def _setup_registration(self, rt: ResolvedTopics, dc: _Chan, cc: _Chan, choices: list[str]) -> None:
        """Depth in its own optical frame: register it to colour with the depth CameraInfo and tf, or refuse."""
        if rt.depth_camera_info is None:
            raise DepthFrameError(rt.depth, dc.frame_id, cc.frame_id,
                                  "the log has no depth CameraInfo next to it (pass --depth-camera-info-topic)")
        dcam, dintr = self._camera(rt.depth_camera_info, dc.size, rt.depth)
        first = dc.stamps[0] if dc.stamps else 0
        m, _why = self._tf.resolve(cc.frame_id, dc.frame_id, int(first), tol_ns=10**18, max_gap_ns=10**18)
        if m is None:
            raise DepthFrameError(rt.depth, dc.frame_id, cc.frame_id,
                                  f"no tf connects {dc.frame_id} to {cc.frame_id} (record /tf_static)")
        self._depth_camera = dcam
        self._color_from_depth = m
        self._register = dcam
        self._undistort_depth_own = Undistorter(dcam) if dcam.distorted else None
        choices.append(f"depth registered to colour: {dc.frame_id} -> {cc.frame_id} via {rt.depth_camera_info} "
                       f"and tf (baseline {np.linalg.norm(m[:3, 3]) * 100:.1f} cm)")

    def _make_info(self, cc: _Chan, dc: _Chan, undistorted) -> LogInfo:
        chans = self._chans
        return LogInfo(
            path=str(self.path),
            size_bytes=self._size_bytes,
            topics=tuple(TopicInfo(c.topic, c.type, c.count, c.message_encoding)
                         for c in sorted(chans.values(), key=lambda c: c.topic)),
            used_topics=MappingProxyType(dict(self.used_topics)),
            frame_count=len(self._stamps),
            color_count=len(cc.stamps),
            depth_count=len(dc.stamps),
            width=self.intrinsics.width,
            height=self.intrinsics.height,
            intrinsics=self.intrinsics,
            color_encoding=compressed_kind(cc.encoding) if self._color_compressed else cc.encoding,
            depth_encoding=(dc.encoding if self._depth_compressed
                            else ("16UC1" if dc.encoding == "mono16" else dc.encoding)),
            start_ns=int(self._stamps[0]) if len(self._stamps) else None,
            end_ns=int(self._stamps[-1]) if len(self._stamps) else None,
            has_poses=any(p is not None for p in self._poses),
            posed_frame_count=sum(p is not None for p in self._poses),
            has_instances=bool(np.any(self._inst_ord >= 0)),
            instance_frame_count=int(np.sum(self._inst_ord >= 0)),
            label_count=len(self._label_maps[-1]) if self._label_maps else 0,
            has_ground_truth=bool(self._gt),
            ground_truth_count=len(self._gt),
            damage_offset=None if self.damage is None else self.damage.offset,
            damage=None if self.damage is None else self.damage.detail,
            lost=self.lost,
            choices=self.choices,
            world_frame=self._world_frame,
            camera_frame=self._camera_frame,
            dropped_frames=MappingProxyType(dict(self._dropped)),
            undistorted=undistorted,
            depth_registered=self._register is not None,
        )

    # == public ================================================================================================

    def info(self) -> LogInfo:
        return self._info

    def __len__(self) -> int:
        return len(self._stamps)

    @property
    def stamps_ns(self) -> np.ndarray:
        """(F,) int64 stamps of the paired frames, in frame order."""
        return self._stamps.copy()

    def world_from_camera(self, i: int) -> np.ndarray | None:
        """(4, 4) pose of paired frame i (world <- camera frame), None when /tf gives none."""
        p = self._poses[i]
        return None if p is None else p.copy()

    def ground_truth_objects(self) -> list[GroundTruthObject]:
        """The objects of the last /groundtruth/objects message (evaluation only)."""
        return list(self._gt)

    def labels_at(self, stamp_ns: int) -> Mapping[int, str]:
        if not self._label_times:
            return MappingProxyType({})
        i = bisect.bisect_right(self._label_times, int(stamp_ns) + PAIR_TOLERANCE_NS) - 1
        return self._label_maps[max(i, 0)]   # before the first message: labels published "once" still apply

    def frames(self, *, stride: int = 1, max_frames: int | None = None) -> Iterator[Frame]:
        """Paired frames in stamp order: every `stride`-th, at most `max_frames`. Decodes only those."""
        if not isinstance(stride, int) or stride < 1:
            raise BadOptionError("stride", stride, "must be an integer >= 1")
        if max_frames is not None and (not isinstance(max_frames, int) or max_frames < 0):
            raise BadOptionError("max_frames", max_frames, "must be an integer >= 0 or None")
        picked = np.arange(0, len(self._stamps), stride)
        if max_frames is not None:
            picked = picked[:max_frames]
        if len(picked) == 0:
            return
        yield from self._decode(picked)

    def _depth(self, raw, topic: str) -> np.ndarray:
        """(H, W) float32 metres in the colour camera, 0 = invalid (codes 0 / 65535 / NaN / inf, > --max-depth)."""
        if self._depth_compressed:
            msg = parse_compressed(raw.data)
            try:
                d = decode_compressed_depth(msg.encoding, msg.data)
            except DepthCodecError as exc:
                raise BadMessageError(topic, f"compressedDepth image at stamp {msg.stamp_ns} ns: {exc}") from None
        else:
            d = decode_depth(parse_image(raw.data), topic)
        if self.options.max_depth_m is not None:
            d[d > self.options.max_depth_m] = 0.0
        if self._register is not None:
            if d.shape[::-1] != (self._register.width or d.shape[1], self._register.height or d.shape[0]):
                raise ImageSizeMismatchError(topic, d.shape[::-1], self.used_topics["depth_camera_info"],
                                             (self._register.width, self._register.height))
            if self._undistort_depth_own is not None:
                d = self._undistort_depth_own.depth(d)
            k = self.camera.k
            d = register_depth(d, depth_k=self._register.k, color_k=k, color_from_depth=self._color_from_depth,
                               color_size=(self.intrinsics.width, self.intrinsics.height))
        elif self._undistort_depth is not None:
            d = self._undistort_depth.depth(d)
        return d

    def _decode(self, picked: np.ndarray) -> Iterator[Frame]:
        color, depth = self.used_topics["color"], self.used_topics["depth"]
        inst = self.used_topics.get("instances")
        need = {color: {}, depth: {}}
        if inst:
            need[inst] = {}
        for slot, f in enumerate(picked):
            need[color][int(self._color_ord[f])] = slot
            need[depth][int(self._depth_ord[f])] = slot
            if inst and self._inst_ord[f] >= 0:
                need[inst][int(self._inst_ord[f])] = slot
        role = {color: "rgb", depth: "depth"}
        if inst:
            role[inst] = "inst"
        ordinal = {topic: 0 for topic in need}
        pending: dict[int, dict] = {}
        next_slot = 0
        size = (self.intrinsics.width, self.intrinsics.height)

        scan = McapScan(self.path, wanted=lambda ch, _s: ch.topic in need)
        gen = scan.messages()
        try:
            for raw in gen:
                topic = raw.channel.topic
                k = ordinal[topic]
                ordinal[topic] = k + 1
                slot = need[topic].get(k)
                if slot is None:
                    continue
                r = role[topic]
                if r == "rgb":
                    msg = parse_compressed(raw.data) if self._color_compressed else parse_image(raw.data)
                    arr = decode_color(msg, topic, compressed=self._color_compressed)
                    got = (arr.shape[1], arr.shape[0])
                    if got != size:
                        raise ImageSizeMismatchError(topic, got, self.used_topics["camera_info"], size,
                                                     detail=f"at stamp {msg.stamp_ns} ns")
                    if self._undistort_color is not None:
                        arr = self._undistort_color.color(arr)
                elif r == "depth":
                    arr = self._depth(raw, topic)
                else:
                    arr = decode_instances(parse_image(raw.data), topic)
                    if self._undistort_color is not None:
                        arr = self._undistort_color.labels(arr)   # ids: nearest neighbour, never blended
                pending.setdefault(slot, {})[r] = arr
                while next_slot in pending and self._complete(picked[next_slot], pending[next_slot]):
                    parts = pending.pop(next_slot)
                    yield self._frame(next_slot, picked[next_slot], parts)
                    next_slot += 1
                if next_slot == len(picked):
                    return
        finally:
            gen.close()
        if next_slot < len(picked):
            # Only possible if the file changed since it was indexed.
            msg = f"{self.path}: only {next_slot} of {len(picked)} frames could be read"
            if scan.damage is not None:
                msg += f" (damage at byte offset {scan.damage.offset}: {scan.damage.detail})"
            log.warning(msg)

    def _complete(self, f: int, parts: dict) -> bool:
        return "rgb" in parts and "depth" in parts and (self._inst_ord[f] < 0 or "inst" in parts)

    def _frame(self, slot: int, f: int, parts: dict) -> Frame:
        stamp = int(self._stamps[f])
        pose = self._poses[f]
        return Frame(index=slot, stamp_ns=stamp, rgb=parts["rgb"], depth_m=parts["depth"],
                     world_from_camera=None if pose is None else pose.copy(),
                     instances=parts.get("inst"), labels=self.labels_at(stamp))


def _resolve_log_path(path: Path) -> Path:
    """A file, or a `ros2 bag record -s mcap` folder holding one .mcap file (split bags are not supported)."""
    if path.is_dir():
        logs = sorted(path.glob("*.mcap"))
        if len(logs) == 1:
            return logs[0]
        if not logs:
            raise LogNotFoundError(f"{path}/*.mcap")
        raise BadOptionError("log folder", str(path), f"holds {len(logs)} .mcap files (a split bag); pass one file")
    return path


class _NoFrames(Exception):
    def __init__(self, error: IngestError) -> None:
        super().__init__(str(error))
        self.error = error


def _parse_labels(topic: str, text: str) -> dict[int, str]:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadMessageError(topic, f"labels are not JSON ({exc})") from None
    if not isinstance(obj, dict):
        raise BadMessageError(topic, 'labels must be a JSON object {"<id>": "<label>"}')
    out = {}
    for k, v in obj.items():
        try:
            out[int(k)] = str(v)
        except ValueError:
            raise BadMessageError(topic, f"label key {k!r} is not an integer instance id") from None
    return out


def _parse_ground_truth(topic: str, text: str) -> list[GroundTruthObject]:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadMessageError(topic, f"ground truth is not JSON ({exc})") from None
    if not isinstance(obj, list):
        raise BadMessageError(topic, 'ground truth must be a JSON list [{"id", "label", "min", "max"}]')
    out = []
    for i, o in enumerate(obj):
        try:
            lo = np.asarray(o["min"], dtype=np.float64).reshape(3)
            hi = np.asarray(o["max"], dtype=np.float64).reshape(3)
            out.append(GroundTruthObject(id=int(o["id"]), label=str(o["label"]), min=lo, max=hi))
        except (KeyError, TypeError, ValueError) as exc:
            raise BadMessageError(topic, f"ground-truth object {i} is malformed ({exc})") from None
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise BadMessageError(topic, f"ground-truth object {i} has a non-finite box")
    return out
