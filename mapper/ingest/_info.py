"""What any MCAP log holds, as `mapper info` prints it, without decoding a single pixel.

`summarise_log` never refuses a readable MCAP: a log a build could not use (no camera, a bad topic, distortion it
cannot undo...) is still listed topic by topic, with the reason a build would stop in `lacks` (exit 0).
"""
from __future__ import annotations

import math
import statistics
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType

from . import _msgdefs as md
from ._errors import BadOptionError, IngestError, LogNotFoundError, MissingTopicError, NotMcapError, UnknownFrameError
from ._images import parse_tf_message
from ._tf import TfBuffer, normalise_frame
from ._reader import LogReader, _resolve_log_path, check_options
from ._stream import McapScan, check_magic
from ._types import IngestOptions, LogInfo, TopicInfo, Topics


def summarise_log(path, *, topics: Topics = Topics(), options: IngestOptions = IngestOptions()) -> LogInfo:
    """LogInfo of any MCAP file. Raises only when the file is not a readable MCAP (missing, not MCAP, bad flags)."""
    check_options(options)
    try:
        reader = LogReader(path, topics=topics, options=options)
        return replace(reader.info(), tf_tree=_tree_lines(reader._tf))
    except (LogNotFoundError, NotMcapError, UnknownFrameError, BadOptionError):
        raise          # not a fact about the log: a bad file name or flag
    except IngestError as exc:
        lacks = str(exc)
    p = _resolve_log_path(Path(path))
    check_magic(p)

    def is_tf(ch, schema) -> bool:
        return ch.message_encoding == "cdr" and schema is not None and md.full_name(schema.name) == md.TF_MESSAGE

    scan = McapScan(p, wanted=is_tf)
    tf = TfBuffer()
    for raw in scan.messages():
        try:
            for parent, child, stamp, tr, q in parse_tf_message(raw.data):
                if all(math.isfinite(v) for v in (*tr, *q)) and sum(v * v for v in q) > 1e-12:
                    tf.add(parent, child, tr, q, stamp_ns=stamp, static=raw.channel.topic.endswith("tf_static"))
        except Exception:   # an undecodable /tf message says nothing about the rest of the summary
            continue
    world = camera = None
    if not tf.empty:
        camera = normalise_frame(options.camera_frame) if options.camera_frame else None
        if camera is not None and camera not in tf.frames:
            raise UnknownFrameError("--camera-frame", camera, sorted(tf.frames))
        if camera is not None:
            world = normalise_frame(options.world_frame) if options.world_frame else next(
                (n for n in ("map", "odom") if n in tf.frames and tf.path(n, camera) is not None), tf.root_of(camera))
    present = {ch.topic for ch in scan.channels.values()}
    defaults = Topics()
    for name in Topics.__dataclass_fields__:
        wanted = getattr(topics, name)
        if wanted != getattr(defaults, name) and wanted not in present:
            # a topic the user named that is not there is bad usage, not a fact about the log
            raise MissingTopicError(wanted, what=f"--{name.replace('_', '-')}-topic",
                                    hint=f"topics in the log: {', '.join(sorted(present)) or 'none'}")
    names: dict[str, TopicInfo] = {}
    for cid, ch in scan.channels.items():
        schema = scan.schemas.get(ch.schema_id)
        t = md.full_name(schema.name) if schema is not None else ""
        prev = names.get(ch.topic)
        n = scan.counts.get(cid, 0) + (prev.count if prev else 0)
        names[ch.topic] = TopicInfo(ch.topic, t, n, ch.message_encoding)
    return LogInfo(
        path=str(p), size_bytes=scan.size, topics=tuple(names[k] for k in sorted(names)),
        used_topics=MappingProxyType({}), frame_count=0, color_count=0, depth_count=0, width=0, height=0,
        intrinsics=None, color_encoding="", depth_encoding="", start_ns=None, end_ns=None, has_poses=False,
        posed_frame_count=0, has_instances=False, instance_frame_count=0, label_count=0, has_ground_truth=False,
        ground_truth_count=0, damage_offset=None if scan.damage is None else scan.damage.offset,
        damage=None if scan.damage is None else scan.damage.detail,
        lost=tuple(x.describe() for x in scan.lost), lacks=(lacks,), tf_tree=_tree_lines(tf),
        world_frame=world, camera_frame=camera)


def _tree_lines(tf: TfBuffer) -> tuple[str, ...]:
    """One line per tf edge: 'parent -> child static' or '... N samples, median / max gap'."""
    out = []
    for parent, child, static, n in tf.edges():
        if static:
            out.append(f"{parent} -> {child} (static)")
            continue
        stamps = sorted(tf.stamps_of(parent, child))
        gaps = [(b - a) / 1e9 for a, b in zip(stamps, stamps[1:])]
        gap = f", gaps median {statistics.median(gaps):.3f} s / max {max(gaps):.3f} s" if gaps else ""
        out.append(f"{parent} -> {child} ({n} samples{gap})")
    return tuple(out)


def _mib(n: int) -> str:
    return f"{n / 2**20:.1f} MiB"


def format_info(info: LogInfo) -> str:
    used = info.used_topics
    lines = [f"log           {info.path} ({_mib(info.size_bytes)})"]
    if info.lacks:
        lines.append("build         not possible: " + "; ".join(info.lacks))
    else:
        i = info.intrinsics
        dropped = sum(info.dropped_frames.values())
        lines += [
            f"frames        {info.frame_count} paired (colour {info.color_count} on {used.get('color')}, "
            f"depth {info.depth_count} on {used.get('depth')})"
            + (f"; {dropped} more dropped ({', '.join(f'{k} {v}' for k, v in info.dropped_frames.items())})"
               if dropped else ""),
            f"duration      {info.duration_s:.2f} s",
            f"resolution    {info.width} x {info.height}  colour {info.color_encoding}, depth {info.depth_encoding}",
            f"intrinsics    fx={i.fx:.3f} fy={i.fy:.3f} cx={i.cx:.3f} cy={i.cy:.3f}  ({used.get('camera_info')})"
            + (f"; undistorted: {', '.join(info.undistorted)}" if info.undistorted else ""),
            "poses         " + (f"yes, {info.posed_frame_count}/{info.frame_count} frames ({info.world_frame} <- "
                                f"{info.camera_frame}, {used['tf']})" if info.has_poses
                                else (f"no (no tf chain to {info.camera_frame} gives a pose at the image stamps)"
                                      if "tf" in used else "no (the log has no /tf)")),
            "instances     " + (f"yes, {info.instance_frame_count}/{info.frame_count} frames, {info.label_count} "
                                f"labels ({used.get('instances')})" if info.has_instances else "no"),
            "ground truth  " + (f"yes, {info.ground_truth_count} objects ({used.get('groundtruth')})"
                                if info.has_ground_truth else "no"),
        ]
        for c in info.choices:
            lines.append(f"chosen        {c}")
    if info.lacks and info.camera_frame:
        lines.append(f"poses         {info.world_frame} <- {info.camera_frame} would come from the tf tree")
    if info.tf_tree:
        lines.append("tf tree")
        lines += [f"  {x}" for x in info.tf_tree]
    if info.damage_offset is not None:
        lines.append(f"DAMAGED       {len(info.lost) or 1} stretch(es) skipped; the intact chunks are used")
        for x in info.lost:
            lines.append(f"  {x}")
    lines.append("topics")
    width = max((len(t.name) for t in info.topics), default=0)
    twidth = max((len(t.type) for t in info.topics), default=0)
    for t in info.topics:
        enc = "" if t.message_encoding == "cdr" else f"  ({t.message_encoding})"
        lines.append(f"  {t.name:<{width}}  {t.type or '(no schema)':<{twidth}}  {t.count:>7}{enc}")
    return "\n".join(lines)
