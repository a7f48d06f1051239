"""What a log holds, as `mapper info` prints it (the `LogInfo` comes from `LogReader.info()`)."""
from __future__ import annotations

from ._types import LogInfo


def _mib(n: int) -> str:
    return f"{n / 2**20:.1f} MiB"


def format_info(info: LogInfo) -> str:
    i = info.intrinsics
    used = info.used_topics
    lines = [
        f"log           {info.path} ({_mib(info.size_bytes)})",
        f"frames        {info.frame_count} paired (colour {info.color_count} on {used.get('color')}, "
        f"depth {info.depth_count} on {used.get('depth')})",
        f"duration      {info.duration_s:.2f} s",
        f"resolution    {info.width} x {info.height}  colour {info.color_encoding}, depth {info.depth_encoding}",
        f"intrinsics    fx={i.fx:.3f} fy={i.fy:.3f} cx={i.cx:.3f} cy={i.cy:.3f}  ({used.get('camera_info')})",
        "poses         " + (f"yes, {info.posed_frame_count}/{info.frame_count} frames (map <- camera, {used['tf']})"
                            if info.has_poses else ("no (/tf has no chain map -> camera_color_optical_frame)"
                                                    if "tf" in used else "no")),
        "instances     " + (f"yes, {info.instance_frame_count}/{info.frame_count} frames, {info.label_count} labels "
                            f"({used.get('instances')})" if info.has_instances else "no"),
        "ground truth  " + (f"yes, {info.ground_truth_count} objects ({used.get('groundtruth')})"
                            if info.has_ground_truth else "no"),
    ]
    if info.damage_offset is not None:
        lines.append(f"DAMAGED       at byte offset {info.damage_offset}: {info.damage} "
                     f"(counts are of what comes before it)")
    lines.append("topics")
    width = max((len(t.name) for t in info.topics), default=0)
    twidth = max((len(t.type) for t in info.topics), default=0)
    for t in info.topics:
        enc = "" if t.message_encoding == "cdr" else f"  ({t.message_encoding})"
        lines.append(f"  {t.name:<{width}}  {t.type:<{twidth}}  {t.count:>7}{enc}")
    return "\n".join(lines)
