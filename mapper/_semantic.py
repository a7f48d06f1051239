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

from .segment import record_model_paths, segment_at_resolution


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


def segment_keyframe_full_resolution(segmenter, rgb: np.ndarray, depth_m: np.ndarray | None, *, width: int,
                                     height: int) -> list:
    """A keyframe segmented on the log's full-resolution colour (and depth), its detections carried to the SLAM
    frame's (height, width): a cup 8 px wide at 160x120 is 32 px wide at 640x480, where a detector can see it."""
    return segment_at_resolution(segmenter, rgb, depth_m, width=width, height=height)


def class_embeddings(labels: list[str], *, embedder, segmenter) -> np.ndarray:
    """(C, D) float32 unit rows, one per label: the label's own embedding, or, for a backend with synonyms
    (`segmenter.class_texts(label)`: "couch" -> ("couch", "sofa", "lounge")), the normalised mean over the name and
    its synonyms, so a query for any of them lands on the class."""
    if not labels:
        return np.zeros((0, embedder.dim), np.float32)
    texts_of = getattr(segmenter, "class_texts", None)
    if texts_of is None:
        return np.asarray(embedder.embed(labels), np.float32)
    rows = []
    for label in labels:
        v = np.asarray(embedder.embed(list(texts_of(label)) or [label]), np.float64).mean(axis=0)
        rows.append(v / max(np.linalg.norm(v), 1e-12))
    return np.stack(rows).astype(np.float32)


def semantic_pass(keyframes: Iterable, *, keyframe_ids: list[int], splat_means: np.ndarray,
                  intrinsics: Intrinsics, segmenter, embedder, segmenter_name: str,
                  segmenter_section: dict | None = None, fuse_config=None,
                  base_dir: Path | None = None, map_dir: Path | None = None,
                  detections: dict | None = None, amodal_config=None,
                  warn: Callable[[str], None] = lambda m: None, progress: bool = False) -> SemanticResult:
    """keyframes: objects with .slot, .rgb, .depth_m, .instances, .labels, .world_from_camera (SLAM keyframes).
    base_dir: the config file's folder (relative model paths); map_dir: where the map goes (the recorded model paths
    are relative to it where they can be, `segment.record_model_paths`); detections: {keyframe slot: detections on
    the SLAM frame} made while the build ran (`segment_keyframe_full_resolution`), used instead of segmenting the
    keyframe's SLAM-resolution image here. amodal_config: the box completion's `fuse.AmodalConfig` (None: its
    defaults)."""
    from .fuse import AmodalConfig, View, complete_boxes, floor_height, fuse_objects, observed_points

    keyframes = list(keyframes)
    instance_labels: dict[str, str] = {}
    for kf in keyframes:
        for k, v in (kf.labels or {}).items():
            instance_labels[str(int(k))] = str(v)

    without_masks = 0
    from .segment import ModelConfigError, segmenter_backend

    try:
        needs_instances = segmenter_backend(segmenter_name).needs_instances
    except ModelConfigError:   # a segmenter made outside the registry (tests): it says nothing about masks
        needs_instances = segmenter_name == "annotations"

    def items():
        nonlocal without_masks
        for kf in keyframes:
            if kf.instances is None and needs_instances:
                # A log cut or damaged next to a frame can lose that frame's instance image: the frame still
                # maps, it just contributes no detection (counted, not a build failure).
                without_masks += 1
                continue
            if detections is not None and kf.slot in detections:
                dets = detections[kf.slot]
            else:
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
                           amodal_config or AmodalConfig(), floor_z=floor_height(seen), observed=seen,
                           open_top=[o.open_top for o in fused])
    objects = [MapObject(id=int(o.id), label=o.label, bbox_min=np.asarray(lo, np.float64),
                         bbox_max=np.asarray(hi, np.float64), splat_count=int(np.count_nonzero(ids == o.id)))
               for o, (lo, hi) in zip(fused, boxes)]
    observations = [Observation(int(ob.keyframe_id), int(ob.object_id), tuple(float(v) for v in ob.box_xyxy),
                                int(ob.pixel_count)) for ob in result.observations]
    labels = sorted({o.label for o in objects})
    emb = class_embeddings(labels, embedder=embedder, segmenter=segmenter)
    if without_masks:
        warn(f"{without_masks} keyframe(s) have no instance masks; the {segmenter_name} segmenter skipped them")
    config = {"segmenter": segmenter_name, "instance_labels": instance_labels,
              "keyframes_without_masks": without_masks,
              "segmenter_config": record_model_paths(segmenter_name, dict(segmenter_section or {}),
                                                     base_dir=base_dir, map_dir=map_dir)}
    if labels:
        from .vocab import class_concepts_for

        # Each class name resolved to vocabulary concepts now, with the build's embedder; queryd matches queries
        # to classes through them (and resolves maps made before this at load).
        config["class_concepts"] = class_concepts_for(labels, embedder=embedder)
    return SemanticResult(objects, observations, ids, labels, np.asarray(emb, np.float32), embedder.name, config)
