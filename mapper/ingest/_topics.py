"""Topic discovery: which topics of a log hold colour, depth, intrinsics, /tf... (a pure function of the channels).

`resolve_topics(channels, requested)` takes what the index pass learnt about each topic (ChannelSummary) and the
requested names (Topics: the contract's defaults unless a flag named another). A topic named on the command line
must exist with a usable type; a default that is absent is looked for by message type and name pattern
(realsense-ros 4.x `/camera/camera/color/image_raw`, `/camera/camera/aligned_depth_to_color/image_raw`, the
`.../compressedDepth` transport...). Every error names the topics that ARE there, so the user can pick one.
"""
from __future__ import annotations

import posixpath
from dataclasses import dataclass
from typing import Iterable

from . import _msgdefs as md
from ._depthcodec import DepthCodecError, is_compressed_depth, parse_depth_format
from ._errors import MissingTopicError, UnsupportedEncodingError, WrongTopicTypeError
from ._types import Topics

COLOR_ENCODINGS = ("rgb8", "bgr8", "rgba8", "bgra8")
DEPTH_ENCODINGS = ("16UC1", "mono16", "32FC1")
INSTANCE_ENCODINGS = ("16UC1", "mono16")
COMPRESSED_FORMATS = ("jpeg", "png")
COMPRESSED_DEPTH_FORMATS = ("16UC1; compressedDepth png", "32FC1; compressedDepth png", "16UC1; compressedDepth rvl",
                            "32FC1; compressedDepth rvl")
_IMAGE_TYPES = (md.IMAGE, md.COMPRESSED_IMAGE)
_DEFAULTS = Topics()


@dataclass(frozen=True)
class ChannelSummary:
    """What the index pass learnt about one topic. encoding: first Image.encoding / CompressedImage.format;
    size: (width, height) of the first image (None when it does not decode or there is none)."""

    topic: str
    type: str
    message_encoding: str = "cdr"
    count: int = 0
    encoding: str | None = None
    frame_id: str = ""
    size: tuple[int, int] | None = None
    has_camera_info: bool = False
    has_strings: bool = False


@dataclass(frozen=True)
class ResolvedTopics:
    """The topics a build reads. choices: one line per automatic choice (printed by `mapper info` / build)."""

    color: str
    color_compressed: bool
    depth: str
    depth_compressed: bool
    camera_info: str
    depth_camera_info: str | None = None
    tf: tuple[str, ...] = ()
    instances: str | None = None
    labels: str | None = None
    groundtruth: str | None = None
    choices: tuple[str, ...] = ()

    def used(self) -> dict[str, str]:
        out = {k: v for k, v in (("color", self.color), ("depth", self.depth), ("camera_info", self.camera_info),
                                 ("depth_camera_info", self.depth_camera_info), ("instances", self.instances),
                                 ("labels", self.labels), ("groundtruth", self.groundtruth)) if v}
        if self.tf:
            out["tf"] = ",".join(self.tf)
        return out


def compressed_kind(fmt: str) -> str | None:
    """'jpeg', 'png' or None from a CompressedImage.format such as 'jpeg' or 'rgb8; jpeg compressed bgr8'."""
    f = fmt.lower()
    if "compresseddepth" in f or f.strip().endswith("rvl"):
        return None
    if "jpeg" in f or "jpg" in f:
        return "jpeg"
    if "png" in f:
        return "png"
    return None


def _base(topic: str) -> str:
    """The image topic without its image_transport suffix."""
    for suffix in ("/compressedDepth", "/compressed"):
        if topic.endswith(suffix):
            return topic[: -len(suffix)]
    return topic


def _namespace(topic: str) -> str:
    return posixpath.dirname(_base(topic))


def _listing(chans: dict[str, ChannelSummary], types: Iterable[str]) -> str:
    types = tuple(types)
    rows = [f"{c.topic} ({c.type.rsplit('/', 1)[-1]}{', ' + c.encoding if c.encoding else ''})"
            for c in sorted(chans.values(), key=lambda c: c.topic) if c.type in types]
    return ", ".join(rows) if rows else "none"


def _is_depth_like(c: ChannelSummary) -> bool:
    if c.type == md.IMAGE:
        return c.encoding in DEPTH_ENCODINGS
    return c.type == md.COMPRESSED_IMAGE and is_compressed_depth(c.encoding or "")


def _check_depth(c: ChannelSummary) -> None:
    if c.type == md.IMAGE:
        if c.encoding is not None and c.encoding not in DEPTH_ENCODINGS:
            raise UnsupportedEncodingError(c.topic, c.encoding, supported=DEPTH_ENCODINGS)
        return
    if c.type != md.COMPRESSED_IMAGE:
        raise WrongTopicTypeError(c.topic, expected=f"{md.IMAGE} or {md.COMPRESSED_IMAGE} (compressedDepth)",
                                  actual=c.type or "(no schema)")
    if c.encoding is None:
        return
    try:
        parse_depth_format(c.encoding)
    except DepthCodecError:
        raise UnsupportedEncodingError(c.topic, c.encoding, supported=COMPRESSED_DEPTH_FORMATS) from None


def _check_color(c: ChannelSummary) -> None:
    if c.type not in _IMAGE_TYPES:
        raise WrongTopicTypeError(c.topic, expected=" or ".join(_IMAGE_TYPES), actual=c.type or "(no schema)")
    if c.encoding is None:
        return
    if c.type == md.COMPRESSED_IMAGE:
        if compressed_kind(c.encoding) is None:
            raise UnsupportedEncodingError(c.topic, c.encoding, supported=COMPRESSED_FORMATS)
    elif c.encoding not in COLOR_ENCODINGS:
        raise UnsupportedEncodingError(c.topic, c.encoding, supported=COLOR_ENCODINGS)


def _cdr(c: ChannelSummary) -> None:
    if c.message_encoding != "cdr":
        raise UnsupportedEncodingError(c.topic, f"message encoding {c.message_encoding}", supported=("cdr",))


def _best(cands, score) -> str | None:
    scored = sorted(((score(c), c.topic) for c in cands), key=lambda s: (-s[0], s[1]))
    scored = [s for s in scored if s[0] >= 0]
    return scored[0][1] if scored else None


def _pick_image(chans: dict[str, ChannelSummary], *, requested: tuple[str, str], defaults: tuple[str, str], what: str,
                flag: str, score, candidates: list[ChannelSummary], kinds: str) -> tuple[str, str | None]:
    """One image stream: the requested raw topic, else its compressed twin, else (only when neither was named on the
    command line) the best-scoring candidate by type. Returns (topic, the choice line when found by type)."""
    for name in requested:
        if name in chans:
            return name, None
    named = [name for name, default in zip(requested, defaults) if name != default]
    if named:
        raise MissingTopicError(named[0], what=f"{what}, named on the command line",
                                hint=f"image topics in the log: {_listing(chans, _IMAGE_TYPES)}")
    found = _best(candidates, score)
    if found is None:
        raise MissingTopicError(requested[0], what=what,
                                hint=f"nor {requested[1]}, nor any {kinds}; image topics in the log: "
                                     f"{_listing(chans, _IMAGE_TYPES)}; pass {flag}")
    return found, f"{what}: {found} (found by type; {requested[0]} is absent)"


def resolve_topics(channels: Iterable[ChannelSummary], requested: Topics = Topics()) -> ResolvedTopics:
    """The topics to read (see the module doc). Raises MissingTopicError / WrongTopicTypeError /
    UnsupportedEncodingError naming the topic, with the candidate topics that are in the log."""
    chans = {c.topic: c for c in channels}
    t = requested
    choices: list[str] = []
    usable = [c for c in chans.values() if c.message_encoding == "cdr" and c.count > 0]

    # -- colour -------------------------------------------------------------------------------------------------
    def color_score(c: ChannelSummary) -> int:
        n = c.topic.lower()
        if any(k in n for k in ("depth", "instance", "label", "seg", "infra", "/ir")):
            return -1
        return 4 * ("color" in n or "colour" in n or "rgb" in n) + 2 * (c.type == md.IMAGE) + ("rect" not in n)

    color, choice = _pick_image(
        chans, requested=(t.color, t.color_compressed), defaults=(_DEFAULTS.color, _DEFAULTS.color_compressed),
        what="colour images", flag="--color-topic", score=color_score,
        candidates=[c for c in usable if (c.type == md.IMAGE and c.encoding in COLOR_ENCODINGS)
                    or (c.type == md.COMPRESSED_IMAGE and compressed_kind(c.encoding or ""))],
        kinds=f"Image ({'/'.join(COLOR_ENCODINGS)}) or CompressedImage (jpeg/png)")
    choices += [choice] if choice else []
    cc = chans[color]
    _cdr(cc)
    _check_color(cc)

    # -- depth --------------------------------------------------------------------------------------------------
    csize = cc.size

    def depth_score(c: ChannelSummary) -> int:
        n = c.topic.lower()
        if any(k in n for k in ("instance", "label", "seg")):
            return -1
        # raw beats its own compressedDepth twin; aligned (registered) beats the depth camera's own stream
        return 16 * ("depth" in n) + 8 * ("aligned" in n or "registered" in n) + 4 * (c.size == csize) \
            + 2 * (c.type == md.IMAGE)

    depth, choice = _pick_image(
        chans, requested=(t.depth, t.depth_compressed), defaults=(_DEFAULTS.depth, _DEFAULTS.depth_compressed),
        what="depth images", flag="--depth-topic", score=depth_score,
        candidates=[c for c in usable if c.topic != color and _is_depth_like(c)],
        kinds=f"Image ({'/'.join(DEPTH_ENCODINGS)}) or compressedDepth CompressedImage")
    choices += [choice] if choice else []
    dc = chans[depth]
    _cdr(dc)
    _check_depth(dc)

    # -- intrinsics ---------------------------------------------------------------------------------------------
    infos = [c for c in chans.values() if c.type == md.CAMERA_INFO]

    def info_for(image_topic: str, exclude: str | None = None):
        ns = _namespace(image_topic)

        def score(c: ChannelSummary) -> int:
            return 16 * (c.topic == ns + "/camera_info") + 4 * (bool(ns) and c.topic.startswith(ns + "/"))
        cands = [c for c in infos if c.has_camera_info and c.topic != exclude]
        return sorted(cands, key=lambda c: (-score(c), c.topic)), score

    if t.camera_info in chans:
        info = t.camera_info
        if chans[info].type != md.CAMERA_INFO:
            raise WrongTopicTypeError(info, expected=md.CAMERA_INFO, actual=chans[info].type or "(no schema)")
    elif t.camera_info != _DEFAULTS.camera_info:
        raise MissingTopicError(t.camera_info, what="camera intrinsics, named on the command line",
                                hint=f"CameraInfo topics in the log: {_listing(chans, (md.CAMERA_INFO,))}")
    else:
        ranked, score = info_for(color)

        def color_info_score(c):
            n = c.topic.lower()
            return 2 * score(c) + 2 * ("color" in n or "rgb" in n) - 3 * ("depth" in n and "aligned" not in n)
        ranked = sorted(ranked, key=lambda c: (-color_info_score(c), c.topic))
        if not ranked:
            raise MissingTopicError(t.camera_info, what="camera intrinsics",
                                    hint=f"CameraInfo topics in the log: {_listing(chans, (md.CAMERA_INFO,))}; "
                                         f"pass --camera-info-topic")
        info = ranked[0].topic
        choices.append(f"colour intrinsics: {info} (found by type; {t.camera_info} is absent)")
    if not chans[info].has_camera_info:
        raise MissingTopicError(info, what="camera intrinsics", hint="the topic holds no message")

    depth_info = None
    if t.depth_camera_info in chans and t.depth_camera_info != info:
        depth_info = t.depth_camera_info
        if chans[depth_info].type != md.CAMERA_INFO:
            raise WrongTopicTypeError(depth_info, expected=md.CAMERA_INFO,
                                      actual=chans[depth_info].type or "(no schema)")
    elif t.depth_camera_info != _DEFAULTS.depth_camera_info:
        raise MissingTopicError(t.depth_camera_info, what="depth intrinsics, named on the command line",
                                hint=f"CameraInfo topics in the log: {_listing(chans, (md.CAMERA_INFO,))}")
    else:
        ranked, score = info_for(depth, exclude=info)
        ranked = [c for c in ranked if score(c) >= 4]     # only one in the depth topic's own namespace
        depth_info = ranked[0].topic if ranked else None
    if depth_info is not None and not chans[depth_info].has_camera_info:
        depth_info = None

    # -- /tf ----------------------------------------------------------------------------------------------------
    tf_topics: list[str] = []
    if t.tf in chans:
        if chans[t.tf].type != md.TF_MESSAGE:
            raise WrongTopicTypeError(t.tf, expected=md.TF_MESSAGE, actual=chans[t.tf].type or "(no schema)")
        _cdr(chans[t.tf])
        tf_topics.append(t.tf)
    elif t.tf != _DEFAULTS.tf:
        raise MissingTopicError(t.tf, what="poses, named on the command line",
                                hint=f"TFMessage topics in the log: {_listing(chans, (md.TF_MESSAGE,))}")
    else:
        tf_topics += sorted(c.topic for c in usable if c.type == md.TF_MESSAGE and not c.topic.endswith("tf_static"))
    tf_topics += sorted(c.topic for c in chans.values() if c.type == md.TF_MESSAGE and c.message_encoding == "cdr"
                        and c.topic.endswith("tf_static") and c.topic not in tf_topics)

    # -- optional: instances, labels, ground truth ---------------------------------------------------------------
    def optional(name: str, default: str, type_name: str, found, what: str) -> str | None:
        if name in chans:
            c = chans[name]
            if c.type != type_name:
                raise WrongTopicTypeError(name, expected=type_name, actual=c.type or "(no schema)")
            _cdr(c)
            return name
        if name != default:
            raise MissingTopicError(name, what=what + ", named on the command line")
        return found()

    def find_instances():
        cands = [c for c in usable if c.type == md.IMAGE and c.encoding in INSTANCE_ENCODINGS
                 and c.topic not in (color, depth) and "instance" in c.topic.lower()]
        return sorted(cands, key=lambda c: c.topic)[0].topic if cands else None

    def find_string(like):
        cands = [c for c in chans.values() if c.type == md.STRING and like(c.topic) and c.has_strings]
        return sorted(cands, key=lambda c: c.topic)[0].topic if cands else None

    inst = optional(t.instances, _DEFAULTS.instances, md.IMAGE, find_instances, "instance images")
    if inst is not None and chans[inst].encoding not in (None,) + INSTANCE_ENCODINGS:
        raise UnsupportedEncodingError(inst, chans[inst].encoding or "", supported=INSTANCE_ENCODINGS)
    labels = optional(t.labels, _DEFAULTS.labels, md.STRING, lambda: find_string(is_label_like), "instance labels")
    gt = optional(t.groundtruth, _DEFAULTS.groundtruth, md.STRING, lambda: find_string(is_gt_like),
                  "ground-truth objects")
    return ResolvedTopics(color=color, color_compressed=cc.type == md.COMPRESSED_IMAGE, depth=depth,
                          depth_compressed=dc.type == md.COMPRESSED_IMAGE, camera_info=info,
                          depth_camera_info=depth_info, tf=tuple(tf_topics), instances=inst, labels=labels,
                          groundtruth=gt, choices=tuple(choices))


def is_label_like(topic: str) -> bool:
    return "label" in topic.lower()


def is_gt_like(topic: str) -> bool:
    return "groundtruth" in topic.lower().replace("_", "")
