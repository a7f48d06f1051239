"""A small map built straight from the simulator's ground truth (no SLAM), so queryd tests are fast and exact.

Splats are back-projected keyframe pixels, voxel-deduplicated; each splat takes the instance id of its pixel as its
object id. This is test scaffolding, not a product path: `mapper build --poses log` is the real equivalent.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _build(out, scene, frames, width, height, keyframe_every, voxel_m, embedder):
    from mapper.sim import intrinsics_for, make_scene, render_frames
    from mapstore import MapObject, MapWriter, Observation, Splats, backproject

    sc = make_scene(scene, seed=0)
    intr = intrinsics_for(width=width, height=height)
    pts, cols, ids = [], [], []
    keyframes = []
    stamps, poses = [], []
    labels: dict[int, str] = {}
    for f in render_frames(sc, frames=frames, width=width, height=height, seed=0):
        stamps.append(f.stamp_ns)
        poses.append(f.world_from_camera)
        labels.update({int(k): v for k, v in f.labels.items()})
        if f.index % keyframe_every:
            continue
        keyframes.append(f)
        cam = backproject(f.depth_m, intr)
        valid = f.depth_m > 0
        p = cam[valid].astype(np.float64) @ f.world_from_camera[:3, :3].T + f.world_from_camera[:3, 3]
        pts.append(p)
        cols.append(f.rgb[valid].astype(np.float32) / 255.0)
        ids.append(f.instances[valid].astype(np.int32))
    pts = np.concatenate(pts)
    cols = np.concatenate(cols)
    ids = np.concatenate(ids)
    _, first = np.unique(np.floor(pts / voxel_m).astype(np.int64), axis=0, return_index=True)
    pts, cols, ids = pts[first], cols[first], ids[first]
    n = len(pts)
    splats = Splats(means=pts.astype(np.float32), log_scales=np.full((n, 1), np.log(voxel_m / 2), np.float32),
                    rotations=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)), colors=cols,
                    opacities=np.full(n, 0.9, np.float32), object_ids=ids)
    present = sorted(int(i) for i in np.unique(ids) if i > 0)
    if embedder is None:
        from mapper.embed import make_embedder

        embedder = make_embedder("minilm")
    class_labels = sorted({labels[i] for i in present})
    # The same amodal completion the build applies to fused boxes.
    from mapper.fuse._amodal import View, complete_boxes
    from mapstore import invert_pose

    raw = [(np.percentile(pts[ids == i], 1, axis=0), np.percentile(pts[ids == i], 99, axis=0)) for i in present]
    views = [View(f.depth_m, intr.fx, intr.fy, intr.cx, intr.cy, invert_pose(f.world_from_camera)) for f in keyframes]
    boxes = dict(zip(present, complete_boxes(raw, present, pts, ids, views)))
    with MapWriter.create(out, intrinsics=intr, source_log=None) as w:
        for f in keyframes:
            kid = w.add_keyframe(frame_index=f.index, stamp_ns=f.stamp_ns, world_from_camera=f.world_from_camera,
                                 rgb=f.rgb, depth_m=f.depth_m, instances=f.instances)
            for i in present:
                mask = f.instances == i
                c = int(mask.sum())
                if c >= 20:
                    vs, us = np.nonzero(mask)
                    w.add_observation(Observation(kid, i, (us.min() - 0.5, vs.min() - 0.5, us.max() + 0.5,
                                                           vs.max() + 0.5), c))
        w.set_frame_poses(np.asarray(stamps), np.asarray(poses))
        w.set_splats(splats)
        for i in present:
            w.add_object(MapObject(i, labels[i], boxes[i][0], boxes[i][1], int(np.count_nonzero(ids == i))))
        w.set_classes(class_labels, embedder.embed(class_labels), embedder=embedder.name)
        w.set_config({"segmenter": "annotations", "instance_labels": {str(k): v for k, v in labels.items()}})
    return Path(out)


def build_oracle_map(out: Path, *, scene: str = "office", frames: int = 60, width: int = 128, height: int = 96,
                     keyframe_every: int = 3, voxel_m: float = 0.03, embedder=None) -> Path:
    return _build(out, scene, frames, width, height, keyframe_every, voxel_m, embedder)
