"""mapper.fuse on synthetic scenes: boxes and spheres ray-cast from several poses, detections from instance masks."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mapper import InputError, MapperError
from mapper.fuse import FuseConfig, FuseInputError, FusionResult, ObjectFuser, fuse_objects
from mapper.fuse import _geometry as geo
from mapper.testing import fuse_scene as S
from mapper.fuse._votes import VoteAccumulator, decide, project_keyframe, vote_reference

K = S.SynthIntrinsics(fx=100.0, fy=100.0, cx=63.5, cy=47.5, width=128, height=96)
CHAIR_A, CHAIR_B, TABLE, BALL = 1, 2, 3, 4


def _scene() -> S.Scene:
    # Two same-label chairs with centres 1 m apart (0.5 m gap), a table and a ball, in a 6 x 6 m room.
    return S.Scene([
        S.box(CHAIR_A, "office chair", (-0.75, -0.25, 0.0), (-0.25, 0.25, 0.5)),
        S.box(CHAIR_A, "office chair", (-0.75, -0.25, 0.5), (-0.25, -0.17, 0.95)),
        S.box(CHAIR_B, "office chair", (0.25, -0.25, 0.0), (0.75, 0.25, 0.5)),
        S.box(CHAIR_B, "office chair", (0.25, -0.25, 0.5), (0.75, -0.17, 0.95)),
        S.box(TABLE, "table", (-0.6, 0.7, 0.0), (0.6, 1.3, 0.7)),
        S.sphere(BALL, "ball", (0.0, -1.0, 0.2), 0.2),
    ])


def _views(scene, n=10, *, noise=True, seed=0, radius=2.4):
    rng = np.random.default_rng(seed)
    out = []
    for k, pose in enumerate(S.orbit_poses(n, center=(0.0, 0.0, 0.4), radius=radius, height=1.5)):
        depth, inst = S.render(scene, K, pose)
        sensed = S.add_depth_noise(depth, rng) if noise else depth
        out.append((k, pose, depth, sensed, inst))
    return out


def _gaussians(views, cell_m=0.03):
    pts, ids = zip(*[S.surface_points(d, i, K, p) for _, p, d, _, i in views])
    return S.voxel_downsample(np.concatenate(pts), np.concatenate(ids), cell_m)


def _run(views, scene, means, config=None, *, bleed_px=1, extra=None, **kw) -> FusionResult:
    fuser = ObjectFuser(K, config=config or FuseConfig(), **kw)
    for k, pose, _, sensed, inst in views:
        dets = S.detections_from_instances(inst, scene.labels, bleed_px=bleed_px)
        if extra and k in extra:
            dets = dets + extra[k]
        fuser.add_keyframe(k, dets, sensed, pose)
    return fuser.finalize(means)


def _iou(amin, amax, bmin, bmax) -> float:
    inter = np.clip(np.minimum(amax, bmax) - np.maximum(amin, bmin), 0, None).prod()
    return float(inter / (np.prod(amax - amin) + np.prod(bmax - bmin) - inter))


def _by_instance(result):
    out = {}
    for o in result.objects:
        out.setdefault(o.instance_id, []).append(o)
    return out


@pytest.fixture(scope="module")
def office():
    scene = _scene()
    views = _views(scene)
    means, gt = _gaussians(views)
    # A spurious one-off detection: a patch of bare wall in keyframe 3, labelled "ghost".
    _, _, _, _, inst3 = views[3]
    ghost = np.zeros(inst3.shape, bool)
    ghost[5:25, 5:30] = True
    ghost &= inst3 == 0
    extra = {3: [S.SynthDetection("ghost", 0.6, np.array([5, 5, 30, 25], np.float32), ghost)]}
    result = _run(views, scene, means, extra=extra)
    return scene, views, means, gt, result


def test_each_object_seen_from_many_views_fuses_into_one_id_with_its_label(office):
    scene, _, _, _, result = office
    by_inst = _by_instance(result)
    assert sorted(by_inst) == [CHAIR_A, CHAIR_B, TABLE, BALL]
    for inst, objs in by_inst.items():
        assert len(objs) == 1, f"instance {inst} split into {[o.id for o in objs]}"
        assert objs[0].label == scene.labels[inst]
        assert len(objs[0].keyframe_ids) >= 8
    assert [o.id for o in result.objects] == list(range(1, len(result.objects) + 1))


def test_two_same_label_chairs_one_metre_apart_stay_apart(office):
    _, _, _, gt, result = office
    by_inst = _by_instance(result)
    a, b = by_inst[CHAIR_A][0], by_inst[CHAIR_B][0]
    assert a.id != b.id and a.label == b.label == "office chair"
    assert a.bbox_max[0] < b.bbox_min[0], "the two chair boxes overlap"
    ids = result.splat_object_ids
    assert np.mean(ids[gt == CHAIR_A] == a.id) >= 0.9
    assert np.mean(ids[gt == CHAIR_B] == b.id) >= 0.9
    assert np.mean(ids[gt == CHAIR_A] == b.id) < 0.01


def test_one_off_spurious_detection_is_dropped(office):
    _, _, _, gt, result = office
    assert "ghost" not in {o.label for o in result.objects}
    assert result.stats["dropped_one_off"] >= 1
    assert all(obs.object_id in {o.id for o in result.objects} for obs in result.observations)


def test_gaussians_on_object_surfaces_get_its_id_and_background_stays_zero(office):
    _, _, _, gt, result = office
    ids = result.splat_object_ids
    assert ids.dtype == np.int32 and ids.shape == gt.shape
    for inst, objs in _by_instance(result).items():
        share = np.mean(ids[gt == inst] == objs[0].id)
        assert share >= 0.9, f"instance {inst}: only {share:.1%} of its Gaussians carry id {objs[0].id}"
    assert np.mean(ids[gt == 0] == 0) >= 0.97
    for o in result.objects:
        assert o.splat_count == int((ids == o.id).sum())
    # Explainable: every id from votes has a majority share of the keyframes that saw the Gaussian.
    v = result.votes
    from_votes = v.source == 1
    assert np.all(v.best_object[from_votes] == ids[from_votes])
    assert np.all(v.best_share[from_votes] >= 0.5)


def test_boxes_land_on_the_objects(office):
    """Fused boxes span what the cameras saw; amodal completion (as `mapper build` runs it) adds the unseen
    underside of the ball down to the floor."""
    from mapper.fuse._amodal import View, complete_boxes, floor_height, observed_points
    from mapstore import invert_pose

    scene, views, means, _, result = office
    gt_boxes = scene.gt_boxes()
    amodal_views = [View(sensed, K.fx, K.fy, K.cx, K.cy, invert_pose(pose)) for _, pose, _, sensed, _ in views]
    floor_z = floor_height(observed_points(amodal_views))
    assert floor_z == pytest.approx(0.0, abs=0.01)
    grown = complete_boxes([(o.bbox_min, o.bbox_max) for o in result.objects], [o.id for o in result.objects],
                           means, result.splat_object_ids, amodal_views, floor_z=floor_z)
    box_of = {o.id: box for o, box in zip(result.objects, grown)}
    for inst, objs in _by_instance(result).items():
        lo, hi = gt_boxes[inst]
        iou = _iou(*box_of[objs[0].id], lo, hi)
        # The ball's underside is never seen from the orbit, and completion cannot fill it: below its equator the
        # slab under the box is mostly floor seen free around a narrowing sphere (measured 0.61).
        need = 0.55 if scene.labels[inst] == "ball" else 0.7
        assert iou >= need, f"{scene.labels[inst]}: box IoU {iou:.2f}"


def test_observations_are_one_per_keyframe_and_object(office):
    _, views, _, _, result = office
    keys = [(o.keyframe_id, o.object_id) for o in result.observations]
    assert len(keys) == len(set(keys))
    obs = result.observations[0]
    kf, oid, box, px = obs  # unpacks as the (keyframe_id, object_id, box_xyxy, pixel_count) tuple
    assert box.shape == (4,) and px > 0 and box[2] > box[0]
    for o in result.objects:
        assert set(o.keyframe_ids) == {k for k, i in keys if i == o.id}


def test_occluded_gaussians_are_not_labelled_thanks_to_the_depth_test():
    scene = _scene()
    views = _views(scene, n=8, noise=False)
    means, gt = _gaussians(views)
    # Hidden Gaussians inside the table, >= 0.1 m under its surfaces: every view sees the table top or sides there.
    g = np.mgrid[-0.45:0.46:0.15, 0.85:1.16:0.1, 0.1:0.55:0.15].reshape(3, -1).T.astype(np.float32)
    all_means = np.concatenate([means, g])
    hidden = np.arange(len(means), len(all_means))
    cfg = FuseConfig(surface_radius_m=0.0, max_vote_distance_m=0.0)
    with_test = _run(views, scene, all_means, cfg)
    assert np.all(with_test.votes.visible_count[hidden] == 0)
    assert np.all(with_test.splat_object_ids[hidden] == 0)
    # The same Gaussians without a depth test land on the table mask in every view and would take its id.
    no_test = _run(views, scene, all_means, replace(cfg, depth_tolerance_abs_m=100.0))
    table = _by_instance(no_test)[TABLE][0].id
    assert np.mean(no_test.splat_object_ids[hidden] == table) >= 0.9


def test_partial_views_of_one_object_merge_at_the_end():
    # The table is first seen as its left half, then its right half only, then whole: no split survives.
    scene = S.Scene([S.box(TABLE, "table", (-0.9, -0.3, 0.0), (0.9, 0.3, 0.7))])
    views = _views(scene, n=6, noise=False, radius=2.6)
    means, gt = _gaussians(views)
    fuser = ObjectFuser(K)
    for k, pose, _, sensed, inst in views:
        dets = S.detections_from_instances(inst, scene.labels)
        if k in (0, 1):
            d = dets[0]
            cols = np.nonzero(d.mask.any(axis=0))[0]
            mid = (cols.min() + cols.max()) // 2
            mask = d.mask.copy()
            if k == 0:
                mask[:, mid - 8:] = False
            else:
                mask[:, : mid + 8] = False
            dets = [replace(d, mask=mask)]
        fuser.add_keyframe(k, dets, sensed, pose)
    result = fuser.finalize(means)
    assert [o.label for o in result.objects] == ["table"]
    assert result.stats["merges"] >= 1
    # The two half masks vote "not table" on the other half in two of six views, so a few Gaussians lose.
    assert np.mean(result.splat_object_ids[gt == TABLE] == 1) >= 0.8


def test_label_embedder_lets_synonyms_associate():
    scene = S.Scene([S.box(1, "office chair", (-0.25, -0.25, 0.0), (0.25, 0.25, 0.9))])
    views = _views(scene, n=12, noise=False)
    means, _ = _gaussians(views)

    class Embedder:
        name, dim = "toy", 2
        table = {"office chair": [1.0, 0.0], "desk chair": [0.96, 0.28], "sofa": [0.0, 1.0]}

        def embed(self, texts):
            return np.array([self.table[t] for t in texts], np.float32)

    def run(embedder):
        fuser = ObjectFuser(K, embedder=embedder)
        for k, pose, _, sensed, inst in views:
            label = "office chair" if k % 2 else "desk chair"
            d = S.detections_from_instances(inst, {1: label})
            fuser.add_keyframe(k, d, sensed, pose)
        return fuser.finalize(means)

    assert len(run(Embedder()).objects) == 1
    assert len(run(None).objects) == 2   # exact label equality only: two labels, two objects


def test_output_is_deterministic(office):
    scene, views, means, _, first = office
    _, _, _, _, inst3 = views[3]
    ghost = np.zeros(inst3.shape, bool)
    ghost[5:25, 5:30] = True
    ghost &= inst3 == 0
    extra = {3: [S.SynthDetection("ghost", 0.6, np.array([5, 5, 30, 25], np.float32), ghost)]}
    again = _run(views, scene, means, extra=extra)
    assert np.array_equal(first.splat_object_ids, again.splat_object_ids)
    assert [(o.id, o.label, o.keyframe_ids, o.splat_count) for o in first.objects] == \
           [(o.id, o.label, o.keyframe_ids, o.splat_count) for o in again.objects]
    for a, b in zip(first.objects, again.objects):
        assert np.array_equal(a.bbox_min, b.bbox_min) and np.array_equal(a.bbox_max, b.bbox_max)


def test_fuse_objects_streams_keyframes_from_a_generator_and_low_res_votes_still_work():
    scene = _scene()
    views = _views(scene, n=8)
    means, gt = _gaussians(views)

    def keyframes():
        for k, pose, _, sensed, inst in views:
            yield 10 + k, S.detections_from_instances(inst, scene.labels), sensed, pose

    cfg = FuseConfig(vote_max_width_px=64)   # stride 2: (48, 64) label images
    result = fuse_objects(keyframes=keyframes(), splat_means=means, intrinsics=K, config=cfg)
    assert result.stats["vote_memory_bytes"] == 8 * 48 * 64 * 4
    by_inst = _by_instance(result)
    assert sorted(by_inst) == [CHAIR_A, CHAIR_B, TABLE, BALL]
    for inst, objs in by_inst.items():
        assert np.mean(result.splat_object_ids[gt == inst] == objs[0].id) >= 0.85
        assert min(objs[0].keyframe_ids) >= 10


def test_renderer_visibility_replaces_the_depth_test():
    scene = _scene()
    views = _views(scene, n=6, noise=False)
    means, gt = _gaussians(views)
    fuser = ObjectFuser(K, config=FuseConfig(surface_radius_m=0.0))
    for k, pose, _, sensed, inst in views:
        fuser.add_keyframe(k, S.detections_from_instances(inst, scene.labels), sensed, pose)
    none_visible = fuser.finalize(means, splat_keyframe_visibility=np.zeros((6, len(means)), bool))
    assert np.all(none_visible.votes.visible_count == 0) and np.all(none_visible.splat_object_ids == 0)
    with pytest.raises(FuseInputError, match="splat_keyframe_visibility"):
        fuser.finalize(means, splat_keyframe_visibility=np.zeros((5, len(means)), bool))


def test_vote_kernel_matches_its_slow_reference():
    scene = _scene()
    views = _views(scene, n=5, noise=False)
    means, gt = _gaussians(views, cell_m=0.05)
    rng = np.random.default_rng(1)
    on_objects = rng.choice(np.nonzero(gt > 0)[0], 300, replace=False)
    anywhere = rng.choice(len(means), 200, replace=False)
    means = np.concatenate([means[on_objects], means[anywhere], rng.uniform(-2.5, 2.5, (100, 3))]).astype(np.float64)
    cfg = FuseConfig(vote_max_width_px=50)
    fuser = ObjectFuser(K, config=cfg)
    for k, pose, _, sensed, inst in views:
        fuser.add_keyframe(k, S.detections_from_instances(inst, scene.labels, bleed_px=1), sensed, pose)
    images = fuser._images
    n_cand = len(fuser._candidates)
    cand_to_obj = np.zeros(n_cand + 1, np.int64)
    cand_to_obj[1:] = (np.arange(n_cand) % 3) + 1     # an arbitrary many-to-one candidate -> object map
    acc = VoteAccumulator(len(means), 3)
    bg = np.zeros(len(means), np.int32)
    for vi in images:
        idx, cands = project_keyframe(means, vi, K, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel)
        obj = cand_to_obj[cands]
        acc.add(idx, obj)
        bg[idx[obj == 0]] += 1
    best_obj, best_votes = acc.best()
    ids, undecided = decide(acc.visible, best_obj, best_votes, bg, cfg.min_vote_share, cfg.background_share)
    ref = vote_reference(means, images, cand_to_obj, K, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel,
                         cfg.min_vote_share, cfg.background_share)
    assert (acc.visible > 0).sum() > 100 and (best_obj > 0).sum() > 50   # the comparison has substance
    for fast, slow in zip((ids, undecided, acc.visible, best_obj, best_votes), ref):
        assert np.array_equal(fast, slow)


def test_voxel_overlap_matches_its_slow_reference():
    rng = np.random.default_rng(2)
    for _ in range(20):
        a = geo.voxel_keys(rng.normal(0, 0.3, (200, 3)), 0.05)
        b = geo.voxel_keys(rng.normal(rng.uniform(-0.3, 0.3, 3), 0.3, (150, 3)), 0.05)
        assert geo.overlap_smaller(a, b) == pytest.approx(geo.overlap_smaller_reference(a, b))
    ijk = rng.integers(-1000, 1000, (50, 3))
    assert np.array_equal(geo.unpack(geo.pack(ijk)), ijk)


def test_noisy_mask_edges_and_flying_pixels_do_not_leak_into_the_object():
    # A mask bleeding 3 px onto the wall far behind, and flying pixels: the fused points stay on the box.
    scene = S.Scene([S.box(1, "cabinet", (-0.3, -0.3, 0.0), (0.3, 0.3, 1.0))])
    views = _views(scene, n=8, noise=True)
    fuser = ObjectFuser(K)
    for k, pose, _, sensed, inst in views:
        fuser.add_keyframe(k, S.detections_from_instances(inst, scene.labels, bleed_px=3), sensed, pose)
    assert len(fuser._candidates) == 1
    pts = fuser._candidates[0].centroids()
    lo, hi = np.array([-0.3, -0.3, 0.0]), np.array([0.3, 0.3, 1.0])
    outside = np.maximum(np.maximum(lo - pts, pts - hi), 0).max(axis=1)
    assert np.mean(outside < 0.05) >= 0.99
    # Without the cleaning (no erosion, no discontinuity test, no outlier or component filtering) it leaks.
    raw = ObjectFuser(K, config=FuseConfig(edge_erosion_px=0, depth_edge_abs_m=100.0, outlier_neighbors=0,
                                           component_min_share=0.0))
    for k, pose, _, sensed, inst in views:
        raw.add_keyframe(k, S.detections_from_instances(inst, scene.labels, bleed_px=3), sensed, pose)
    pts = np.concatenate([c.centroids() for c in raw._candidates])
    outside = np.maximum(np.maximum(lo - pts, pts - hi), 0).max(axis=1)
    assert np.mean(outside < 0.05) < 0.95


def test_bad_input_gets_a_clear_error():
    fuser = ObjectFuser(K)
    depth = np.ones((96, 128), np.float32)
    pose = np.eye(4)
    with pytest.raises(FuseInputError, match="depth_m.*shape"):
        fuser.add_keyframe(0, [], np.ones((10, 10), np.float32), pose)
    with pytest.raises(FuseInputError, match="world_from_camera"):
        fuser.add_keyframe(0, [], depth, np.eye(3))
    with pytest.raises(FuseInputError, match="orthonormal"):
        fuser.add_keyframe(0, [], depth, np.diag([2.0, 1, 1, 1]))
    bad = S.SynthDetection("x", 1.0, np.zeros(4, np.float32), np.zeros((5, 5), bool))
    with pytest.raises(FuseInputError, match="detection 0.*mask shape"):
        fuser.add_keyframe(1, [bad], depth, pose)
    fuser2 = ObjectFuser(K)
    fuser2.add_keyframe(3, [], depth, pose)
    with pytest.raises(FuseInputError, match="already added"):
        fuser2.add_keyframe(3, [], depth, pose)
    with pytest.raises(FuseInputError, match="splat_means"):
        fuser2.finalize(np.zeros((4, 2), np.float32))
    from schemas.config import ConfigError, merge_table

    with pytest.raises(ConfigError, match=r"b.toml: \[fuse\] voxel_size: unknown key"):
        merge_table(FuseConfig(), {"voxel_size": 0.1}, source="b.toml", table_name="fuse")
    with pytest.raises(ConfigError, match=r"b.toml: \[fuse\].*min_vote_share"):
        merge_table(FuseConfig(), {"min_vote_share": 1.5}, source="b.toml", table_name="fuse")
    with pytest.raises(FuseInputError, match="min_vote_share"):
        FuseConfig(min_vote_share=1.5)
    err = FuseInputError("a", "b")
    assert isinstance(err, InputError) and isinstance(err, MapperError)
    empty = ObjectFuser(K).finalize(np.zeros((0, 3), np.float32))
    assert empty.objects == [] and empty.splat_object_ids.shape == (0,)


def test_same_label_objects_a_hand_apart_stay_apart_when_seen_together():
    # Two stools 0.12 m apart: within the merge gap, but every keyframe detects them separately.
    scene = S.Scene([S.box(1, "stool", (-0.42, -0.2, 0.0), (-0.06, 0.2, 0.45)),
                     S.box(2, "stool", (0.06, -0.2, 0.0), (0.42, 0.2, 0.45))])
    views = _views(scene, n=8)
    means, gt = _gaussians(views)
    result = _run(views, scene, means)
    by_inst = _by_instance(result)
    assert sorted(by_inst) == [1, 2] and all(len(v) == 1 for v in by_inst.values())
    for inst, (o,) in by_inst.items():
        assert np.mean(result.splat_object_ids[gt == inst] == o.id) >= 0.9


def test_a_single_view_object_is_kept_only_when_large():
    scene = S.Scene([S.box(1, "cabinet", (-0.3, -0.3, 0.0), (0.3, 0.3, 1.0)),
                     S.sphere(2, "ball", (0.0, -1.2, 0.15), 0.15)])
    views = _views(scene, n=6, noise=False)
    means, _ = _gaussians(views)
    fuser = ObjectFuser(K)
    for k, pose, _, sensed, inst in views:
        dets = S.detections_from_instances(inst, scene.labels) if k == 0 else []
        fuser.add_keyframe(k, dets, sensed, pose)
    labels = [o.label for o in fuser.finalize(means).objects]
    assert labels == ["cabinet"]    # the cabinet covers > 5% of the image once; the ball is a one-off


def test_a_small_object_seen_by_one_keyframe_only_is_kept():
    # The camera passes the ball once and then looks away: no keyframe contradicts the detection.
    scene = S.Scene([S.sphere(2, "ball", (0.0, 0.0, 0.15), 0.15)])
    eye = np.array([2.0, 0.0, 1.2])
    poses = [S.look_at(eye, (0.0, 0.0, 0.15))] + [S.look_at(eye, eye + d) for d in
                                                   ((1.0, 0.3, -0.3), (0.5, 1.0, -0.3), (0.5, -1.0, -0.3))]
    fuser = ObjectFuser(K)
    pts = []
    for k, pose in enumerate(poses):
        depth, inst = S.render(scene, K, pose)
        fuser.add_keyframe(k, S.detections_from_instances(inst, scene.labels), depth, pose)
        pts.append(S.surface_points(depth, inst, K, pose)[0])
    result = fuser.finalize(np.concatenate(pts))
    assert [(o.label, o.keyframe_ids) for o in result.objects] == [("ball", (0,))]
