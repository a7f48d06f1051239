"""LogReader: stream paired RGB-D frames (with /tf poses, instances, labels) out of a contract MCAP log.

Two linear passes, neither holding more than one chunk of the log:
  1. the index (in __init__): every message's stamp and image header, camera_info, /tf, labels, ground truth;
     pixels are not decoded. Topics are resolved, images paired, poses looked up, damage found.
  2. frames(): decodes only the images of the frames asked for, yielding each as soon as it is complete.
"""
from __future__ import annotations

import bisect
import json
import logging
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterator, Mapping

import numpy as np

from mapstore import Intrinsics

from . import _msgdefs as md
from ._errors import (BadMessageError, BadOptionError, CorruptLogError, ImageSizeMismatchError, IngestError,
                      LogDamageWarning, LogNotFoundError, MissingTopicError, NoPairedFramesError,
                      UnsupportedEncodingError, WrongTopicTypeError)
from ._images import (COLOR_ENCODINGS, COMPRESSED_FORMATS, DEPTH_ENCODINGS, INSTANCE_ENCODINGS,
                      compressed_kind, compressed_size, decode_color, decode_depth, decode_instances, parse_compressed,
                      parse_image, parse_tf_message)
from ._pairing import pair_nearest
from ._stream import Damage, McapScan, check_magic
from ._tf import TfBuffer, normalise_frame
from ._types import (CAMERA_FRAME, PAIR_TOLERANCE_NS, WORLD_FRAME, Frame, GroundTruthObject, LogInfo, TopicInfo,
                     Topics)

log = logging.getLogger("mapper.ingest")

_DEFAULTS = Topics()
_IMAGE_TYPES = (md.IMAGE, md.COMPRESSED_IMAGE)


@dataclass
class _Chan:
    """What the index pass learnt about one topic."""

    topic: str
    type: str
    message_encoding: str
    count: int = 0
    stamps: list[int] = field(default_factory=list)
    encoding: str | None = None          # first Image.encoding / CompressedImage.format
    frame_id: str = ""
    size: tuple[int, int] | None = None  # (width, height) of the first image
    size_change: tuple[int, tuple[int, int]] | None = None   # (stamp, size) of the first differing image
    camera_info: tuple | None = None     # (k (9,), width, height) of the first CameraInfo
    strings: list[tuple[int, str]] = field(default_factory=list)


def _is_label_like(topic: str) -> bool:
    return "label" in topic.lower()


def _is_gt_like(topic: str) -> bool:
    t = topic.lower().replace("_", "")
    return "groundtruth" in t


class LogReader:
    """Frames of a contract log. Raises (InputError subclasses) on a log that cannot give a single frame.

    intrinsics: mapstore.Intrinsics from camera_info k (distortion ignored: the images are taken as rectified).
    damage: None, or where a truncated/corrupt log stops being readable; the frames before it are still served.
    """

    def __init__(self, path, *, topics: Topics = Topics()) -> None:
        self.path = _resolve_log_path(Path(path))
        self.topics = topics
        check_magic(self.path)
        self.damage: Damage | None = None
        self._index()

    # == pass 1: index ==========================================================================================

    def _index(self) -> None:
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
                return channel.topic in (t.labels, t.groundtruth) or _is_label_like(channel.topic) \
                    or _is_gt_like(channel.topic)
            return False

        scan = McapScan(self.path, wanted=wanted)
        gen = scan.messages()
        try:
            for raw in gen:
                c = chans[raw.channel.topic]
                try:
                    self._index_one(c, raw, tf_samples)
                except IngestError:
                    raise
                except Exception as exc:  # CdrError, struct.error, mcap_ros2 decode errors: a corrupt message
                    scan.damage = Damage(scan.offset, f"message on {c.topic} does not decode ({exc})")
                    break
        finally:
            gen.close()
        for cid, channel in scan.channels.items():
            chans.setdefault(channel.topic, _Chan(channel.topic, "", channel.message_encoding))
        counts: dict[str, int] = {}
        for cid, n in scan.counts.items():
            topic = scan.channels[cid].topic
            counts[topic] = counts.get(topic, 0) + n
        for topic, c in chans.items():
            c.count = counts.get(topic, 0)
        self.damage = scan.damage
        self._chans = chans
        self._size_bytes = scan.size
        try:
            self._resolve(chans, tf_samples)
        except (MissingTopicError, _NoFrames) as exc:
            if self.damage is not None:
                raise CorruptLogError(self.damage.offset, f"{self.damage.detail}; nothing usable before it ({exc})",
                                      path=self.path) from None
            if isinstance(exc, _NoFrames):
                raise exc.error from None
            raise
        if self.damage is not None:
            msg = (f"{self.path}: log damaged at byte offset {self.damage.offset}: {self.damage.detail}; "
                   f"using the {len(self._stamps)} frames before it")
            log.debug(msg)
            warnings.warn(LogDamageWarning(msg), stacklevel=3)

    def _index_one(self, c: _Chan, raw, tf_samples: dict) -> None:
        if c.type == md.IMAGE or c.type == md.COMPRESSED_IMAGE:
            compressed = c.type == md.COMPRESSED_IMAGE
            msg = parse_compressed(raw.data) if compressed else parse_image(raw.data)
            c.stamps.append(msg.stamp_ns)
            if c.encoding is None:
                c.encoding, c.frame_id = msg.encoding, msg.frame_id
                if compressed:
                    try:
                        c.size = compressed_size(msg.data)
                    except Exception:
                        c.size = None   # reported when the colour topic is decoded
                else:
                    c.size = (msg.width, msg.height)
            elif not compressed and c.size_change is None and (msg.width, msg.height) != c.size:
                c.size_change = (msg.stamp_ns, (msg.width, msg.height))
        elif c.type == md.CAMERA_INFO:
            if c.camera_info is None:
                from mcap_ros2.decoder import DecoderFactory

                decoder = DecoderFactory().decoder_for("cdr", raw.schema)
                m = decoder(bytes(raw.data))
                c.camera_info = (np.asarray(m.k, dtype=np.float64), int(m.width), int(m.height))
                c.frame_id = m.header.frame_id
        elif c.type == md.TF_MESSAGE:
            tf_samples.setdefault(c.topic, []).extend(parse_tf_message(raw.data))
        elif c.type == md.STRING:
            from ._images import _Cdr

            r = _Cdr(raw.data)
            c.strings.append((raw.log_time, r.string()))

    # -- topic resolution ----------------------------------------------------------------------------------

    def _find(self, role: str, want_types: tuple[str, ...], *, required: bool, what: str,
              discover=None) -> str | None:
        """The topic for `role`: the configured name if present; else (only for a default name) discovery."""
        name = getattr(self.topics, role)
        c = self._chans.get(name)
        if c is not None:
            if c.type not in want_types:
                raise WrongTopicTypeError(name, expected=" or ".join(want_types), actual=c.type or "(no schema)")
            if c.message_encoding != "cdr":
                raise UnsupportedEncodingError(name, f"message encoding {c.message_encoding}", supported=("cdr",))
            return name
        if name == getattr(_DEFAULTS, role) and discover is not None:
            found = discover()
            if found is not None:
                log.info("topic %s absent; using %s for %s", name, found, what)
                return found
        if required:
            raise MissingTopicError(name, what=what, hint=f"pass --{role.replace('_', '-')}-topic to name another")
        if name != getattr(_DEFAULTS, role):
            raise MissingTopicError(name, what=what + ", named on the command line")
        return None

    def _candidates(self, type_name: str, encodings=None, exclude=()) -> list[_Chan]:
        out = []
        for c in self._chans.values():
            if c.type != type_name or c.message_encoding != "cdr" or c.topic in exclude or not c.stamps:
                continue
            if encodings is not None and c.encoding not in encodings:
                continue
            out.append(c)
        return out

    @staticmethod
    def _best(cands: list[_Chan], score) -> str | None:
        scored = sorted(((score(c), c.topic) for c in cands), key=lambda s: (-s[0], s[1]))
        scored = [s for s in scored if s[0] >= 0]
        return scored[0][1] if scored else None

    def _discover_color(self) -> str | None:
        def score(c: _Chan) -> int:
            n = c.topic.lower()
            if any(k in n for k in ("depth", "instance", "label", "seg", "infra", "/ir")):
                return -1
            return 2 * ("color" in n or "colour" in n or "rgb" in n) + (c.type == md.IMAGE)

        raw = self._candidates(md.IMAGE, encodings=COLOR_ENCODINGS)
        found = self._best(raw, score)
        if found is None:
            comp = [c for c in self._candidates(md.COMPRESSED_IMAGE) if compressed_kind(c.encoding or "")]
            found = self._best(comp, score)
        return found

    def _discover_depth(self, color: str) -> str | None:
        csize = self._chans[color].size

        def score(c: _Chan) -> int:
            n = c.topic.lower()
            if any(k in n for k in ("instance", "label", "seg")):
                return -1
            return 4 * ("depth" in n) + 2 * ("aligned" in n or "registered" in n) + (c.size == csize)

        return self._best(self._candidates(md.IMAGE, encodings=DEPTH_ENCODINGS, exclude=(color,)), score)

    def _discover_instances(self, exclude) -> str | None:
        cands = [c for c in self._candidates(md.IMAGE, encodings=INSTANCE_ENCODINGS, exclude=exclude)
                 if "instance" in c.topic.lower()]
        return self._best(cands, lambda c: 0)

    def _discover_camera_info(self, color: str) -> str | None:
        ns = color.rsplit("/", 2)[0] if color.count("/") >= 2 else ""
        cands = [c for c in self._chans.values() if c.type == md.CAMERA_INFO and c.camera_info is not None]

        def score(c: _Chan) -> int:
            n = c.topic.lower()
            return 4 * (bool(ns) and c.topic.startswith(ns + "/")) + 2 * ("color" in n or "rgb" in n) \
                - 3 * ("depth" in n)

        scored = sorted(cands, key=lambda c: (-score(c), c.topic))
        return scored[0].topic if scored else None

    def _discover_string(self, like) -> str | None:
        cands = [c for c in self._chans.values() if c.type == md.STRING and like(c.topic) and c.strings]
        return sorted(cands, key=lambda c: c.topic)[0].topic if cands else None

    # -- resolve everything the index pass collected ------------------------------------------------------------

    def _resolve(self, chans: dict[str, _Chan], tf_samples: dict) -> None:
        t = self.topics
        # colour: raw topic, else the compressed one, else discovery (each Image/CompressedImage type accepted)
        color = None
        if t.color in chans:
            color = self._find("color", _IMAGE_TYPES, required=True, what="colour images")
        elif t.color_compressed in chans:
            color = self._find("color_compressed", _IMAGE_TYPES, required=True, what="compressed colour images")
        elif t.color != _DEFAULTS.color:
            raise MissingTopicError(t.color, what="colour images")
        elif t.color_compressed != _DEFAULTS.color_compressed:
            raise MissingTopicError(t.color_compressed, what="compressed colour images")
        else:
            color = self._discover_color()
            if color is None:
                raise MissingTopicError(
                    t.color, what="colour images",
                    hint=f"nor {t.color_compressed}, nor any sensor_msgs/msg/Image with "
                         f"{'/'.join(COLOR_ENCODINGS)} or CompressedImage with jpeg/png; pass --color-topic")
            log.info("topic %s absent; using %s for colour images", t.color, color)
        cc = chans[color]
        self._color_compressed = cc.type == md.COMPRESSED_IMAGE
        if self._color_compressed:
            if compressed_kind(cc.encoding or "") is None:
                raise UnsupportedEncodingError(color, cc.encoding or "", supported=COMPRESSED_FORMATS)
            if cc.size is None:
                raise BadMessageError(color, "the first compressed image does not decode")
        elif cc.encoding not in COLOR_ENCODINGS:
            raise UnsupportedEncodingError(color, cc.encoding or "", supported=COLOR_ENCODINGS)

        depth = self._find("depth", (md.IMAGE,), required=True, what="depth images",
                           discover=lambda: self._discover_depth(color))
        dc = chans[depth]
        if dc.encoding not in DEPTH_ENCODINGS:
            raise UnsupportedEncodingError(depth, dc.encoding or "", supported=DEPTH_ENCODINGS)

        inst = self._find("instances", (md.IMAGE,), required=False, what="instance images",
                          discover=lambda: self._discover_instances((color, depth)))
        ic = chans[inst] if inst else None
        if ic is not None and ic.encoding not in INSTANCE_ENCODINGS:
            raise UnsupportedEncodingError(inst, ic.encoding or "", supported=INSTANCE_ENCODINGS)

        info = self._find("camera_info", (md.CAMERA_INFO,), required=True, what="camera intrinsics",
                          discover=lambda: self._discover_camera_info(color))
        if chans[info].camera_info is None:
            raise MissingTopicError(info, what="camera intrinsics", hint="the topic holds no message")

        # sizes: colour (first image) is the reference
        size = cc.size
        for topic, c in ((depth, dc), (inst, ic)):
            if c is None or c.size is None:   # no message on the topic: nothing to compare
                continue
            if c.size != size:
                raise ImageSizeMismatchError(color, size, topic, c.size)
        for topic, c in ((color, cc), (depth, dc), (inst, ic)):
            if c is not None and c.size_change is not None:
                stamp, sz = c.size_change
                raise ImageSizeMismatchError(topic, c.size, topic, sz, detail=f"size changes at stamp {stamp} ns")
        k, iw, ih = chans[info].camera_info
        if not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0:
            raise BadMessageError(info, f"camera_info k = {k.tolist()} is not a calibrated camera matrix")
        iw, ih = (iw or size[0]), (ih or size[1])
        if (iw, ih) != size:
            raise ImageSizeMismatchError(info, (iw, ih), color, size, detail="camera_info is for another resolution")
        self.intrinsics = Intrinsics(fx=float(k[0]), fy=float(k[4]), cx=float(k[2]), cy=float(k[5]),
                                     width=int(size[0]), height=int(size[1]))

        # /tf: the dynamic topic (or every TFMessage topic when the default is absent) plus any */tf_static
        tf_topics = []
        if t.tf in chans:
            self._find("tf", (md.TF_MESSAGE,), required=False, what="poses")
            tf_topics.append(t.tf)
        elif t.tf != _DEFAULTS.tf:
            raise MissingTopicError(t.tf, what="poses, named on the command line")
        else:
            tf_topics += [c.topic for c in chans.values()
                          if c.type == md.TF_MESSAGE and not c.topic.endswith("tf_static")]
        tf_topics += [c.topic for c in chans.values() if c.type == md.TF_MESSAGE and c.topic.endswith("tf_static")
                      and c.topic not in tf_topics]
        tf = TfBuffer()
        for topic in tf_topics:
            static = topic.endswith("tf_static")
            for parent, child, stamp, tr, q in tf_samples.get(topic, ()):
                if not all(math.isfinite(v) for v in (*tr, *q)) or sum(v * v for v in q) < 1e-12:
                    raise BadMessageError(topic, f"transform {parent} <- {child} at stamp {stamp} ns is not finite "
                                                 f"or has a zero quaternion")
                tf.add(parent, child, tr, q, stamp_ns=stamp, static=static)
        self._tf = tf

        labels = self._find("labels", (md.STRING,), required=False, what="instance labels",
                            discover=lambda: self._discover_string(_is_label_like))
        gt = self._find("groundtruth", (md.STRING,), required=False, what="ground-truth objects",
                        discover=lambda: self._discover_string(_is_gt_like))
        self.used_topics = {k: v for k, v in (("color", color), ("depth", depth), ("camera_info", info),
                                               ("instances", inst), ("labels", labels), ("groundtruth", gt))
                            if v}
        if tf_topics:
            self.used_topics["tf"] = ",".join(tf_topics)

        # pairing: colour is the reference stream; frames in colour stamp order
        c_stamps = np.asarray(cc.stamps, dtype=np.int64)
        d_idx = pair_nearest(c_stamps, dc.stamps, PAIR_TOLERANCE_NS)
        keep = np.flatnonzero(d_idx >= 0)
        keep = keep[np.argsort(c_stamps[keep], kind="stable")]
        if len(keep) == 0:
            raise _NoFrames(NoPairedFramesError(color, len(cc.stamps), depth, len(dc.stamps), PAIR_TOLERANCE_NS / 1e6))
        self._color_ord = keep
        self._depth_ord = d_idx[keep]
        self._stamps = c_stamps[keep]
        if ic is not None:
            i_idx = pair_nearest(self._stamps, ic.stamps, PAIR_TOLERANCE_NS)
        else:
            i_idx = np.full(len(keep), -1, dtype=np.int64)
        self._inst_ord = i_idx

        # poses at each frame's stamp: map <- camera optical frame
        cam = CAMERA_FRAME
        if cam not in tf.frames and normalise_frame(cc.frame_id) in tf.frames:
            cam = normalise_frame(cc.frame_id)
        self._camera_frame = cam
        self._poses = [tf.lookup(WORLD_FRAME, cam, int(s), tol_ns=PAIR_TOLERANCE_NS) for s in self._stamps]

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

        self._info = LogInfo(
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
            depth_encoding="16UC1" if dc.encoding == "mono16" else dc.encoding,
            start_ns=int(self._stamps[0]),
            end_ns=int(self._stamps[-1]),
            has_poses=any(p is not None for p in self._poses),
            posed_frame_count=sum(p is not None for p in self._poses),
            has_instances=bool(np.any(self._inst_ord >= 0)),
            instance_frame_count=int(np.sum(self._inst_ord >= 0)),
            label_count=len(self._label_maps[-1]) if self._label_maps else 0,
            has_ground_truth=bool(self._gt),
            ground_truth_count=len(self._gt),
            damage_offset=None if self.damage is None else self.damage.offset,
            damage=None if self.damage is None else self.damage.detail,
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
        """(4, 4) pose of paired frame i (map <- camera optical frame), None when /tf gives none."""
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
                elif r == "depth":
                    arr = decode_depth(parse_image(raw.data), topic)
                else:
                    arr = decode_instances(parse_image(raw.data), topic)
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
            log.debug(msg)
            warnings.warn(LogDamageWarning(msg), stacklevel=2)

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
