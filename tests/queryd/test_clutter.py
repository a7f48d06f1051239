"""Queries in cluttered rooms (issue 19) on synthetic scenes mapped through the build's semantic half
(mapper.testing.fuse_scene.build_fused_map): touching neighbours of one class, a small object on a counter, a tall
object seen in part, near-neighbour classes."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mapper.sim import intrinsics_for
from mapper.testing import fuse_scene as S
from mapstore import backproject, look_at, open_map

K = intrinsics_for(width=160, height=120)


def _iou(a0, a1, b0, b1) -> float:
    a0, a1, b0, b1 = map(np.asarray, (a0, a1, b0, b1))
    inter = np.clip(np.minimum(a1, b1) - np.maximum(a0, b0), 0, None).prod()
    return float(inter / (np.prod(a1 - a0) + np.prod(b1 - b0) - inter))


def _engine(path, embedder, segmenter=None):
    from mapper.segment import make_segmenter
    from queryd import QueryEngine

    seg = segmenter or make_segmenter("annotations", {"match_threshold": 0.45}, embedder=embedder)
    return QueryEngine(open_map(path), embedder=embedder, segmenter=seg, plan=False)


def test_touching_cabinets_and_stools_stay_one_id_and_one_box_each(tmp_path, embedder):
    # Five cabinets side by side against a wall and four stools touching in a row, in a room turned 30 degrees off
    # the map's axes (their boxes overlap in x and y), with SLAM-like pose error per keyframe.
    shapes = [S.box(1 + i, "kitchen cabinet", (-1.5 + 0.6 * i, 2.4, 0.0), (-0.9 + 0.6 * i, 3.0, 0.9)) for i in range(5)]
    shapes += [S.box(10 + i, "stool", (-1.0 + 0.38 * i, 1.6, 0.0), (-0.62 + 0.38 * i, 1.98, 0.65)) for i in range(4)]
    scene = S.Scene(shapes)
    world_from_scene = S.yaw(30.0)
    poses = [look_at(np.array([x, 1.0, 1.5]), (x, 2.3, 0.45)) for x in np.linspace(-1.2, 1.2, 12)]
    path, sem, _ = S.build_fused_map(tmp_path / "m", scene, K, poses, embedder=embedder,
                                     world_from_scene=world_from_scene, pose_error=(0.01, 0.3))
    gt = S.world_gt_boxes(scene, world_from_scene)
    eng = _engine(path, embedder)
    for query, members in (("kitchen cabinet", range(1, 6)), ("stool", range(10, 14))):
        assert sum(o.label == query for o in sem.objects) == len(members)
        hits = eng.localize(query, max_results=10).objects
        assert all(len(h.object_ids) == 1 for h in hits)            # no merged box
        best = {i: max(_iou(h.bbox_min, h.bbox_max, *gt[i]) for h in hits) for i in members}
        assert len(hits) == len(members) and min(best.values()) >= 0.5, best


@pytest.mark.parametrize("size_m", [0.10, 0.08])
def test_a_10_cm_mug_on_a_counter_is_found_and_boxed_on_the_counter(tmp_path, embedder, size_m):
    # From 2.8 m at 160x120 the 10 cm mug covers about 25 pixels, the 8 cm one 16-20; nobody sees the counter
    # under it, only around it.
    mug = ((0.2, 2.6, 0.9), (0.2 + size_m, 2.6 + size_m, 0.9 + size_m))
    scene = S.Scene([S.box(1, "counter", (-1.0, 2.4, 0.0), (1.0, 3.0, 0.9)), S.box(2, "mug", *mug)])
    poses = [look_at(np.array([x, -0.2, 1.55]), (x * 0.5, 2.6, 0.8)) for x in np.linspace(-0.8, 0.8, 8)]
    path, _, _ = S.build_fused_map(tmp_path / "m", scene, K, poses, embedder=embedder)
    [hit] = _engine(path, embedder).localize("mug").objects
    assert hit.bbox_min[2] > 0.85                 # on the counter, not grown through it to the floor
    assert _iou(hit.bbox_min, hit.bbox_max, *mug) >= 0.4


def _wardrobe_keyframes(cut_at_m: float, *, free_above: bool):
    """A 2 m wardrobe whose doors give no depth above cut_at_m; free_above: the wall above it (and the rays to it
    passing over its top) is seen, else nothing above cut_at_m is."""
    scene = S.Scene([S.box(1, "wardrobe", (-0.5, 2.4, 0.0), (0.5, 3.0, 2.0))])
    poses = [look_at(np.array([x, 0.4, 1.4]), (x * 0.3, 2.4, 1.2)) for x in np.linspace(-0.8, 0.8, 6)]
    out = []
    for k in S.render_keyframes(scene, K, poses, noise=False):
        z = backproject(k.depth_m, K) @ k.world_from_camera[:3, :3].T[:, 2] + k.world_from_camera[2, 3]
        depth = k.depth_m.copy()
        depth[((k.instances == 1) | (not free_above)) & (z > cut_at_m)] = 0.0
        out.append(replace(k, depth_m=depth))
    return scene, out


def test_a_wardrobe_seen_only_below_1_5_m_reaches_its_top_where_free_space_bounds_it(tmp_path, embedder):
    scene, kfs = _wardrobe_keyframes(1.5, free_above=True)
    path, sem, _ = S.build_fused_map(tmp_path / "m", scene, K, None, embedder=embedder, keyframes=kfs)
    [hit] = _engine(path, embedder).localize("wardrobe").objects
    assert hit.bbox_max[2] == pytest.approx(2.0, abs=0.05) and hit.bbox_min[2] == pytest.approx(0.0, abs=0.05)
    # Nothing seen above 1.5 m at all: no evidence of the top and no room above to grow into; the box stays.
    scene, kfs = _wardrobe_keyframes(1.5, free_above=False)
    _, sem, _ = S.build_fused_map(tmp_path / "m2", scene, K, None, embedder=embedder, keyframes=kfs)
    assert sem.objects[0].bbox_max[2] == pytest.approx(1.5, abs=0.05)


class _PromptNamingDetector:
    """Behaves like an open-vocabulary detector asked for a prompt: every instance whose label holds the prompt's
    words comes back named as the prompt ("toaster" fires on the toaster oven too). Reads the keyframe instances."""

    name = "prompt-naming"

    def segment(self, rgb, *, depth_m=None, prompts=None, instances=None, labels=None):
        from mapper.segment import Detection

        out = []
        for inst in np.unique(instances):
            label = (labels or {}).get(int(inst))
            mask = instances == inst
            for p in prompts or []:
                if inst and label and set(p.split()) <= set(label.split()) and mask.sum() >= 20:
                    vs, us = np.nonzero(mask)
                    out.append(Detection(p, 0.9, np.array([us.min(), vs.min(), us.max() + 1, vs.max() + 1],
                                                          np.float32), mask, int(inst)))
                    break
        return out


def test_toaster_is_answered_with_the_toaster_not_the_toaster_oven_beside_it(tmp_path, embedder):
    scene = S.Scene([S.box(1, "counter", (-1.0, 2.4, 0.0), (1.0, 3.0, 0.9)),
                     S.box(2, "toaster", (-0.7, 2.6, 0.9), (-0.42, 2.76, 1.1)),
                     S.box(3, "toaster oven", (-0.3, 2.55, 0.9), (0.15, 2.9, 1.15)),
                     S.box(4, "microwave", (0.35, 2.5, 0.9), (0.85, 2.9, 1.2))])
    poses = [look_at(np.array([x, 1.2, 1.6]), (x * 0.5, 2.6, 0.9)) for x in np.linspace(-0.8, 0.8, 6)]
    path, _, _ = S.build_fused_map(tmp_path / "m", scene, K, poses, embedder=embedder)
    eng = _engine(path, embedder, _PromptNamingDetector())
    assert [h.label for h in eng.localize("toaster").objects] == ["toaster"]
    assert [h.label for h in eng.localize("toaster oven").objects] == ["toaster oven"]
    # A query naming neither exactly is ambiguous between the two ovens; the matcher's classes answer it.
    oven = {h.label for h in _engine(path, embedder).localize("oven").objects}
    assert oven == {"microwave", "toaster oven"}
