"""Re-run the semantic half of `mapper build` (segment, fuse, amodal boxes, classes) on a built map.

For evaluating fusion changes without re-running SLAM: the keyframes (images, depth, instances, SLAM poses) and the
Gaussians come from the map; the result is a new map directory. `python -m bench._refuse MAP OUT`.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np


@dataclass
class _Keyframe:
    slot: int
    rgb: np.ndarray
    depth_m: np.ndarray
    instances: np.ndarray | None
    labels: dict
    world_from_camera: np.ndarray


def refuse(map_dir: Path, out: Path) -> Path:
    from mapper._semantic import make_build_segmenter, semantic_pass
    from mapper.embed import make_embedder
    from mapstore import MapWriter, open_map

    m = open_map(map_dir)
    labels = {int(k): v for k, v in (m.config.get("instance_labels") or {}).items()}
    kfs = [_Keyframe(i, m.keyframe_rgb(k.id), m.keyframe_depth(k.id), m.keyframe_instances(k.id), labels,
                     k.world_from_camera) for i, k in enumerate(m.keyframes)]
    embedder = make_embedder(m.embedder or "minilm")
    name = m.config.get("segmenter", "annotations")
    seg = make_build_segmenter(name, m.config.get("segmenter_config") or {}, embedder=embedder)
    splats = m.splats.load()
    sem = semantic_pass(kfs, keyframe_ids=[k.id for k in m.keyframes], splat_means=splats.means,
                        intrinsics=m.intrinsics, segmenter=seg, embedder=embedder, segmenter_name=name)
    fp = m.frame_poses()
    with MapWriter.create(out, intrinsics=m.intrinsics, source_log=m.manifest.get("source_log", {}).get("path")) as w:
        for k, kf in zip(m.keyframes, kfs):
            w.add_keyframe(frame_index=k.frame_index, stamp_ns=k.stamp_ns, world_from_camera=k.world_from_camera,
                           rgb=kf.rgb, depth_m=kf.depth_m, instances=kf.instances)
        w.set_frame_poses(fp.stamps_ns, fp.world_from_camera, frame_indices=fp.frame_indices)
        w.set_splats(replace(splats, object_ids=sem.splat_object_ids))
        sem.write_to(w)
        w.set_metrics(m.metrics)
        w.set_config({**m.config, **sem.config})
    return out


if __name__ == "__main__":
    refuse(Path(sys.argv[1]), Path(sys.argv[2]))
