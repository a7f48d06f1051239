"""The semantic half of `mapper build`: segment keyframes, fuse objects, complete their boxes, embed the classes.

Runs after SLAM on the final Gaussians and keyframe poses; the result is everything the map store needs for
objects, per-Gaussian IDs and the class index.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from mapstore import Intrinsics, MapObject, Observation, invert_pose


@dataclass(frozen=True)
class SemanticResult:
    objects: list[MapObject]
    observations: list[Observation]
    splat_object_ids: np.ndarray          # (N,) int32, 0 = none
    class_labels: list[str]
    class_embeddings: np.ndarray          # (C, D) float32 unit rows
    embedder_name: str
    config: dict = field(default_factory=dict)   # goes into the map's config (queryd re-creates the segmenter)

    def write_to(self, writer) -> None:
        """Objects, observations and the class index into a mapstore.MapWriter (splats and config are the
        caller's: they carry other stages' fields too)."""
        for o in self.objects:
            writer.add_object(o)
        for ob in self.observations:
            writer.add_observation(ob)
        if self.class_labels:
            writer.set_classes(self.class_labels, self.class_embeddings, embedder=self.embedder_name)


def make_build_segmenter(name: str, section: dict | None, *, embedder, device: str = "cpu",
                         base_dir: Path | None = None):
    """The segmenter for a build, checked (model files, VLM reachability) before the first frame."""
    if name == "none":
        return None
    from .segment import make_segmenter

    seg = make_segmenter(name, dict(section or {}), embedder=embedder, device=device, base_dir=base_dir)
    check = getattr(seg, "check", None)
    if check is not None:
        check()
    return seg


def _absolute_paths(section: dict, base_dir: Path | None) -> dict:
    """Model paths made absolute, so queryd can rebuild the segmenter from the map wherever it runs from."""
    out = {}
    for k, v in section.items():
        if isinstance(v, str) and (k.endswith(("detector", "tokenizer", "encoder", "decoder", "model", "path"))):
            p = Path(v)
            out[k] = str((base_dir / p).resolve() if base_dir and not p.is_absolute() else p.resolve())
        else:
            out[k] = v
    return out


def semantic_pass(keyframes: Iterable, *, keyframe_ids: list[int], splat_means: np.ndarray,
                  intrinsics: Intrinsics, segmenter, embedder, segmenter_name: str,
                  segmenter_section: dict | None = None, fuse_config=None,
                  base_dir: Path | None = None,
                  warn: Callable[[str], None] = lambda m: None, progress: bool = False) -> SemanticResult:
    """keyframes: objects with .slot, .rgb, .depth_m, .instances, .labels, .world_from_camera (SLAM keyframes)."""
    from .fuse import View, complete_boxes, floor_height, fuse_objects, observed_points

    keyframes = list(keyframes)
    instance_labels: dict[str, str] = {}
    for kf in keyframes:
        for k, v in (kf.labels or {}).items():
            instance_labels[str(int(k))] = str(v)

    def items():
        for kf in keyframes:
            dets = segmenter.segment(kf.rgb, depth_m=kf.depth_m, instances=kf.instances, labels=kf.labels)
            yield keyframe_ids[kf.slot], dets, kf.depth_m, kf.world_from_camera

    result = fuse_objects(items(), splat_means, intrinsics, fuse_config, embedder=embedder, progress=progress)
    ids = np.asarray(result.splat_object_ids, dtype=np.int32)
    fused = list(result.objects)

    # Fused boxes hold only what a camera saw; grow them into unobserved space (mapper.fuse._amodal).
    # Every other pixel: original pixel (2u, 2v) becomes (u, v), so f and c halve.
    views = [View(kf.depth_m[::2, ::2], intrinsics.fx / 2, intrinsics.fy / 2, intrinsics.cx / 2,
                  intrinsics.cy / 2, invert_pose(np.asarray(kf.world_from_camera, np.float64)))
             for kf in keyframes]
    seen = observed_points(views)
    boxes = complete_boxes([(np.asarray(o.bbox_min), np.asarray(o.bbox_max)) for o in fused],
                           [int(o.id) for o in fused], np.asarray(splat_means, np.float64), ids, views,
                           floor_z=floor_height(seen), observed=seen)
    objects = [MapObject(id=int(o.id), label=o.label, bbox_min=np.asarray(lo, np.float64),
                         bbox_max=np.asarray(hi, np.float64), splat_count=int(np.count_nonzero(ids == o.id)))
               for o, (lo, hi) in zip(fused, boxes)]
    observations = [Observation(int(ob.keyframe_id), int(ob.object_id), tuple(float(v) for v in ob.box_xyxy),
                                int(ob.pixel_count)) for ob in result.observations]
    labels = sorted({o.label for o in objects})
    emb = embedder.embed(labels) if labels else np.zeros((0, embedder.dim), np.float32)
    config = {"segmenter": segmenter_name, "instance_labels": instance_labels,
              "segmenter_config": _absolute_paths(dict(segmenter_section or {}), base_dir)}
    return SemanticResult(objects, observations, ids, labels, np.asarray(emb, np.float32), embedder.name, config)
