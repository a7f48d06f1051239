"""`migrate(path)`: rewrite a version-1 map (see _legacy.py) as the current format."""
from __future__ import annotations

from pathlib import Path

from ._errors import MapInputError
from ._reader import open_map
from ._types import Observation
from ._writer import MapWriter


def migrate(path: str | Path, *, out: str | Path | None = None) -> Path:
    """Rewrite the version-1 map at `path` as a version-2 map at `out` (default: in place, atomically).

    Centroids become the mean of each object's splats (the writer's rule); poses, images and tables carry over
    exactly (depth stays at millimetre resolution).
    """
    path = Path(path)
    m = open_map(path)
    try:
        if m.format_version != 1:
            raise MapInputError(f"{path} is already format version {m.format_version}; nothing to migrate")
        src = m.manifest.get("source_log")
        log = Path(src) if src and Path(src).is_file() else None
        with MapWriter.create(out if out is not None else path, intrinsics=m.intrinsics, source_log=log) as w:
            new_id = {}
            for kf in m.keyframes:
                new_id[kf.id] = w.add_keyframe(frame_index=kf.frame_index, stamp_ns=kf.stamp_ns, world_from_camera=kf.world_from_camera,
                               rgb=m.keyframe_rgb(kf.id), depth_m=m.keyframe_depth(kf.id),
                               instances=m.keyframe_instances(kf.id))
            fp = m.frame_poses()
            if len(fp):
                w.set_frame_poses(fp.stamps_ns, fp.world_from_camera, frame_indices=fp.frame_indices)
            w.set_splats(m.splats)
            from ._types import MapObject

            for o in m.objects:
                w.add_object(MapObject(o.id, o.label, o.bbox_min, o.bbox_max, o.splat_count))
            for ob in m.observations:
                w.add_observation(Observation(new_id[ob.keyframe_id], ob.object_id, ob.box_xyxy, ob.pixel_count))
            if m.classes:
                w.set_classes([c.label for c in m.classes], m._class_source, embedder=m.embedder or "unknown")
            w.set_metrics(m.metrics)
            w.set_config(m.config)
    finally:
        m.close()
    return Path(out if out is not None else path)
