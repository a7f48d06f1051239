"""queryd re-segments a map's segmentation images (a keyframe's colour at a higher resolution) when it has them,
carries the masks down and back-projects them at the keyframe's depth; maps without them answer as before.

The map is built here from the simulator at 256x192 (the 'log'), with keyframes at 128x96 as a build at
--downscale 2 stores them. The segmenter is an oracle that returns the simulator's instance masks at whatever
resolution it is given, and records that resolution."""
from __future__ import annotations

import hashlib

import numpy as np
import pytest

from mapper.segment import Detection, box_from_mask

W, H = 256, 192


def _key(rgb: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(rgb).tobytes()).hexdigest()


class OracleSegmenter:
    """Returns the true instance masks of the image it is handed (looked up by its pixels), at that image's size."""

    name = "oracle"
    closed_vocabulary = True

    def __init__(self, masks_by_image: dict[str, np.ndarray], labels: dict[int, str]) -> None:
        self.masks_by_image = masks_by_image
        self.labels = labels
        self.seen: list[tuple[int, int]] = []

    def segment(self, rgb, *, depth_m=None, prompts=None, instances=None, labels=None):
        self.seen.append(rgb.shape[:2])
        inst = self.masks_by_image[_key(rgb)]
        assert depth_m is None or depth_m.shape == inst.shape     # depth handed at the image's own size
        out = []
        for i in np.unique(inst):
            label = self.labels.get(int(i))
            if i and label in (prompts or ()):
                mask = inst == i
                out.append(Detection(label=label, score=0.9, box_xyxy=box_from_mask(mask), mask=mask))
        return out


def _build(out, embedder, *, with_segmentation: bool):
    from mapper.sim import intrinsics_for, make_scene, render_frames
    from mapper.slam import resize_nearest, resize_rgb
    from mapstore import MapObject, MapWriter, Observation, Splats, backproject

    big, small = intrinsics_for(width=W, height=H), intrinsics_for(width=W // 2, height=H // 2)
    frames = list(render_frames(make_scene("office", seed=0), frames=30, width=W, height=H, seed=0))
    labels: dict[int, str] = {}
    pts, ids, kfs = [], [], []
    for f in frames[::3]:
        labels.update({int(k): v for k, v in f.labels.items()})
        rgb = resize_rgb(f.rgb, small.width, small.height)
        depth = resize_nearest(f.depth_m, small.width, small.height)
        inst = resize_nearest(f.instances, small.width, small.height)
        kfs.append((f, rgb, depth, inst))
        valid = depth > 0
        cam = backproject(depth, small)[valid].astype(np.float64)
        pts.append(cam @ f.world_from_camera[:3, :3].T + f.world_from_camera[:3, 3])
        ids.append(inst[valid].astype(np.int32))
    pts, ids = np.concatenate(pts), np.concatenate(ids)
    _, first = np.unique(np.floor(pts / 0.03).astype(np.int64), axis=0, return_index=True)
    pts, ids = pts[first], ids[first]
    n = len(pts)
    present = sorted(int(i) for i in np.unique(ids) if i > 0)
    with MapWriter.create(out, intrinsics=small) as w:
        for f, rgb, depth, inst in kfs:
            kid = w.add_keyframe(frame_index=f.index, stamp_ns=f.stamp_ns, world_from_camera=f.world_from_camera,
                                 rgb=rgb, depth_m=depth, instances=inst)
            if with_segmentation:
                w.add_segmentation_image(kid, f.rgb, intrinsics=big)
            for i in present:
                c = int(np.count_nonzero(inst == i))
                if c >= 10:
                    vs, us = np.nonzero(inst == i)
                    w.add_observation(Observation(kid, i, (us.min(), vs.min(), us.max(), vs.max()), c))
        w.set_splats(Splats(means=pts.astype(np.float32), log_scales=np.full((n, 1), np.log(0.015), np.float32),
                            rotations=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)),
                            colors=np.full((n, 3), 0.5, np.float32), opacities=np.full(n, 0.9, np.float32),
                            object_ids=ids))
        for i in present:
            sel = pts[ids == i]
            w.add_object(MapObject(i, labels[i], np.percentile(sel, 1, axis=0), np.percentile(sel, 99, axis=0),
                                   len(sel)))
        names = sorted({labels[i] for i in present})
        w.set_classes(names, embedder.embed(names), embedder=embedder.name)
        w.set_config({"segmenter": "annotations", "instance_labels": {str(k): v for k, v in labels.items()}})
    return out, labels, {kid: (f, inst) for kid, (f, _rgb, _d, inst) in enumerate(kfs)}


@pytest.fixture(scope="module")
def maps(tmp_path_factory, embedder):
    import mapstore
    from mapstore import _db

    d = tmp_path_factory.mktemp("segimg")
    seg_map, labels, kfs = _build(d / "seg", embedder, with_segmentation=True)
    # the writer of the version before: no segmentation_images table at all
    schema = _db.SCHEMA_V2
    _db.SCHEMA_V2 = [s for s in schema if s != _db.SEGMENTATION_IMAGES_DDL]
    try:
        old_map, _, _ = _build(d / "old", embedder, with_segmentation=False)
    finally:
        _db.SCHEMA_V2 = schema
    masks = {}
    for path in (seg_map, old_map):
        m = mapstore.open_map(path)
        for kid, (f, inst_small) in kfs.items():
            masks[_key(m.keyframe_rgb(kid))] = inst_small
            if m.keyframe(kid).segmentation_file:
                masks[_key(m.keyframe_rgb(kid, resolution="segmentation"))] = f.instances
        m.close()
    return {"seg": seg_map, "old": old_map, "labels": labels, "masks": masks}


def _engine(path, embedder, segmenter, **config):
    import mapstore
    from queryd._engine import EngineConfig, QueryEngine

    return QueryEngine(mapstore.open_map(path), embedder=embedder, segmenter=segmenter,
                       config=EngineConfig(**config), plan=False)


def _answer(engine, text):
    from queryd._request import QueryRequest

    return engine.answer(QueryRequest(text, plan=False))["objects"]


def test_the_segmentation_images_are_what_the_segmenter_sees(maps, embedder):
    seg = OracleSegmenter(maps["masks"], maps["labels"])
    engine = _engine(maps["seg"], embedder, seg)
    seen_at = len(seg.seen)
    hits = _answer(engine, "office chair")
    assert set(seg.seen[seen_at:]) == {(H, W)}                   # 256x192, not the 128x96 keyframes
    chairs = {i for i, lab in maps["labels"].items() if lab == "office chair"}
    assert hits and {i for h in hits for i in h["object_ids"]} <= chairs

    # the same query re-segmenting the keyframes themselves finds the same chairs with the same boxes: the masks
    # carried down from 256x192 back-project onto the same Gaussians
    small = OracleSegmenter(maps["masks"], maps["labels"])
    engine_small = _engine(maps["seg"], embedder, small, use_segmentation_images=False)
    at = len(small.seen)
    hits_small = _answer(engine_small, "office chair")
    assert set(small.seen[at:]) == {(H // 2, W // 2)}
    assert sorted(h["object_ids"] for h in hits) == sorted(h["object_ids"] for h in hits_small)
    by_ids = {tuple(h["object_ids"]): h for h in hits_small}
    for h in hits:
        assert np.allclose(h["bbox_min"], by_ids[tuple(h["object_ids"])]["bbox_min"])


def test_a_map_without_segmentation_images_answers_as_before(maps, embedder):
    import mapstore

    old = mapstore.open_map(maps["old"])
    assert not old.has_segmentation_images and mapstore.verify(maps["old"]).ok
    seg = OracleSegmenter(maps["masks"], maps["labels"])
    engine = _engine(maps["old"], embedder, seg)
    at = len(seg.seen)
    hits_old = _answer(engine, "office chair")
    assert hits_old and set(seg.seen[at:]) == {(H // 2, W // 2)}

    # the annotations backend reads instance masks at the keyframe's size, so it never takes the larger images:
    # both maps give the same answers
    from mapper.segment import make_segmenter

    for text in ("office chair", "desk", "monitor"):
        a = _answer(_engine(maps["old"], embedder, make_segmenter("annotations", {}, embedder=embedder)), text)
        b = _answer(_engine(maps["seg"], embedder, make_segmenter("annotations", {}, embedder=embedder)), text)
        assert a == b
