"""Loop closure (mapper/slam/_loop.py): a drifted revisit is closed, a false candidate refused, Gaussians and frame
poses move with their keyframes, and the loop record and corrected keyframe poses round-trip through the map."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from mapper.sim import Renderer, camera_trajectory, intrinsics_for, make_scene
from mapper.slam._align import AlignConfig, RgbdPyramid, gray_from_rgb, pyramid_strides
from mapper.slam._gaussians import GaussianMap
from mapper.slam._keyframes import KeyframeStore
from mapper.slam._loop import (LoopCloser, LoopConfig, apply_corrections, descriptor, descriptor_reference,
                                optimise_pose_graph)
from mapper.slam._metrics import ate_rmse_cm
from mapstore import MapWriter, invert_pose, open_map, pose_from_quat_trans, verify

STEP = 15          # frames per keyframe along the office `laps` path: keyframe 20 (frame 300) starts lap 2
W, H = 80, 60


def _drift(k: int) -> np.ndarray:
    """What a drifting tracker adds by keyframe k: 0.15 deg of yaw (about the camera y) and 4 mm per keyframe."""
    half = math.radians(0.15 * k) / 2
    return pose_from_quat_trans(np.array([math.cos(half), 0.0, math.sin(half), 0.0]), np.array([0.004, 0.0, 0.002]) * k)


@pytest.fixture(scope="module")
def revisit():
    return _revisit()


def _revisit():
    """Keyframes every 15th frame of the office laps, into the second lap: true and drifted poses, pyramids, images."""
    scene = make_scene("office", seed=0)
    renderer = Renderer(scene)
    intr = intrinsics_for(width=W, height=H)
    gt = camera_trajectory(scene, 316, "laps")[::STEP]
    drifted = [gt[0] @ np.eye(4)]
    for k in range(1, len(gt)):   # the tracker's odometry: the true motion with a little error each step
        drifted.append(drifted[-1] @ invert_pose(gt[k - 1]) @ gt[k] @ invert_pose(_drift(k - 1)) @ _drift(k))
    frames = []
    for pose in gt:
        hits = renderer.cast(pose, intr)
        rgb = renderer.shade(hits)
        gray = gray_from_rgb(rgb)
        frames.append((gray, hits.depth_m, RgbdPyramid.build(hits.depth_m, gray, intr, pyramid_strides(W, H))))
    return SimpleNamespace(gt=np.stack(gt), drifted=[np.asarray(p) for p in drifted], frames=frames, intr=intr)


def _closer(**over) -> LoopCloser:
    cfg = LoopConfig(**{"enabled": True, "min_gap_keyframes": 10, "cooldown_keyframes": 0, **over})
    return LoopCloser(cfg, AlignConfig(levels=pyramid_strides(W, H)))


def _feed(closer: LoopCloser, rv, upto: int) -> None:
    for k in range(upto + 1):
        gray, depth, pyr = rv.frames[k]
        closer.add_keyframe(k, pyr, gray, depth, previous=None if k == 0 else rv.frames[k - 1][2],
                            previous_from_current=None if k == 0 else invert_pose(rv.drifted[k - 1]) @ rv.drifted[k],
                            measure=False)   # keep the drifted odometry: the loop alone must fix it


def test_a_drifted_revisit_is_closed_and_the_trajectory_gets_more_accurate(revisit):
    rv = revisit
    last = len(rv.gt) - 1
    closer = _closer()
    _feed(closer, rv, last)
    assert np.linalg.norm(rv.drifted[last][:3, 3] - rv.gt[last][:3, 3]) > 0.04    # drift worth closing
    loop = closer.detect(last, rv.drifted, lambda k: rv.frames[k][2], rv.frames[last][2])
    assert loop is not None and loop.match <= last - 10
    assert loop.rms_m <= closer.config.max_rms_m and loop.photometric <= closer.config.max_photometric
    new, pruned = closer.optimise(rv.drifted, loop, lambda k: rv.frames[k][2])
    assert not pruned and closer.loops == [loop]
    corrected = [new.get(k, rv.drifted[k]) for k in range(last + 1)]
    before = ate_rmse_cm(np.stack(rv.drifted), rv.gt)
    after = ate_rmse_cm(np.stack(corrected), rv.gt)
    assert after < 0.9 * before, (before, after)
    # the revisiting keyframe comes back to where it truly is, relative to the keyframe it matched and in the world
    # (the optimisation holds the match fixed)
    rel_true = invert_pose(rv.gt[loop.match]) @ rv.gt[last]
    rel = invert_pose(corrected[loop.match]) @ corrected[last]
    rel_drifted = invert_pose(rv.drifted[loop.match]) @ rv.drifted[last]
    assert np.linalg.norm(rel[:3, 3] - rel_true[:3, 3]) < 0.2 * np.linalg.norm(rel_drifted[:3, 3] - rel_true[:3, 3])
    err = lambda p: np.linalg.norm(p[:3, 3] - rv.gt[last][:3, 3])  # noqa: E731
    assert err(corrected[last]) < 0.2 * err(rv.drifted[last])


def test_tracker_re_alignments_tie_the_graph_to_the_older_lap_and_reach_the_window_back(revisit):
    """The tracker's keyframe re-alignments (here: the true pose of each keyframe relative to the one two back, and of
    the keyframe before the revisit relative to keyframe 0) are pose-graph edges: the corrected trajectory is more
    accurate than with the loop and the drifted odometry alone, and the window reaches back to keyframe 0, which
    stays where it was."""
    rv = revisit
    last = len(rv.gt) - 1
    plain, tied = _closer(), _closer()
    for closer in (plain, tied):
        _feed(closer, rv, last)
    loop = plain.detect(last, rv.drifted, lambda k: rv.frames[k][2], rv.frames[last][2])
    assert loop is not None and loop.match > 0
    assert tied.detect(last, rv.drifted, lambda k: rv.frames[k][2], rv.frames[last][2]) == loop
    tied.add_tracker_edge(3, 2, invert_pose(rv.gt[2]) @ rv.gt[3])          # the odometry edge's twin: left out
    n = len(tied.edges)
    for k in range(2, last + 1):
        tied.add_tracker_edge(k, k - 2, invert_pose(rv.gt[k - 2]) @ rv.gt[k])
    tied.add_tracker_edge(last - 1, 0, invert_pose(rv.gt[0]) @ rv.gt[last - 1])
    assert len(tied.edges) == n + last
    new_plain, _ = plain.optimise(rv.drifted, loop, lambda k: rv.frames[k][2])
    asked = []
    new_tied, pruned = tied.optimise(rv.drifted, loop, lambda k: asked.append(k) or rv.frames[k][2])
    assert not pruned and min(asked) == 0 and min(new_tied) == 0 and min(new_plain) == loop.match
    np.testing.assert_allclose(new_tied[0], rv.drifted[0], atol=1e-9)
    ate = {name: ate_rmse_cm(np.stack([new.get(k, rv.drifted[k]) for k in range(last + 1)]), rv.gt)
           for name, new in (("plain", new_plain), ("tied", new_tied))}
    assert ate["tied"] < 0.7 * ate["plain"], ate


def test_odometry_information_waits_for_an_optimisation_whose_window_holds_the_edge(revisit):
    """No Open3D information matrix per odometry edge while no loop closes; the optimisation computes those of its
    window's edges, the same matrix as computed up front, and leaves the rest alone."""
    from mapper.slam._loop import information_matrix

    rv = revisit
    last = len(rv.gt) - 1
    closer = _closer()
    _feed(closer, rv, last)
    assert closer.edges and all(e.information is None for e in closer.edges)
    loop = closer.detect(last, rv.drifted, lambda k: rv.frames[k][2], rv.frames[last][2])
    assert loop is not None and loop.match > 0      # some odometry edges lie outside the window
    asked = []
    closer.optimise(rv.drifted, loop, lambda k: asked.append(k) or rv.frames[k][2])
    for e in closer.edges:
        inside = loop.match <= e.target and e.source <= loop.slot
        assert (e.information is not None) == inside, (e.source, e.target)
        if inside and e.loop is None:
            np.testing.assert_array_equal(e.information, information_matrix(
                rv.frames[e.source][2], rv.frames[e.target][2], e.target_from_source, closer.config.info_distance_m))
    assert min(asked) == loop.match


def test_a_false_loop_candidate_is_refused(revisit):
    rv = revisit
    closer = _closer()
    _feed(closer, rv, 10)
    # keyframe 10 is across the room from keyframe 0, looking the other way; claim it stands where 0 does
    gray, depth, pyr = rv.frames[10]
    assert closer.verify(10, 0, pyr, rv.frames[0][2], np.eye(4)) is None
    poses = list(rv.drifted[:11])
    poses[10] = poses[0].copy()           # a tracker that wrongly believes it is back at the start
    assert closer.detect(10, poses, lambda k: rv.frames[k][2], pyr) is None
    assert closer.refused >= 1 and not closer.loops


def test_descriptor_tells_a_revisit_from_another_view(revisit):
    d = [descriptor(g, dep) for g, dep, _ in revisit.frames]
    assert np.isclose(np.linalg.norm(d[0]), 1.0)
    assert d[0] @ d[20] > d[0] @ d[10]


@pytest.mark.parametrize("shape", [(60, 80), (61, 83), (5, 7), (3, 4)])
def test_descriptor_block_means_agree_with_the_per_cell_reference(revisit, shape):
    """Fewer pixels than cells, uneven blocks, cells with no valid depth, NaN depth: the summed blocks give the
    per-cell means to round-off."""
    rng = np.random.default_rng(shape[0])
    gray, depth = rng.random(shape), rng.uniform(0.3, 4.0, shape)
    depth[rng.random(shape) < 0.3] = 0.0
    depth[: shape[0] // 5] = 0.0
    depth[-1, -1] = np.nan
    frames = [(gray, depth)] + ([f[:2] for f in revisit.frames[:5]] if shape == (H, W) else [])
    for g, d in frames:
        np.testing.assert_allclose(descriptor(g, d), descriptor_reference(g, d), rtol=0, atol=1e-13)


def test_a_gaussian_moves_with_its_keyframe_and_keeps_its_anchor_through_pruning():
    g = GaussianMap(backend="torch")
    g.anchor_keyframe = 0
    g.add(torch.tensor([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), torch.ones(2, 3), torch.zeros(2, 1), torch.zeros(2))
    g.add(torch.tensor([[0.0, 0.0, 1.0]]), torch.ones(1, 3), torch.zeros(1, 1), torch.zeros(1), keyframe=3)
    g.keep(torch.tensor([False, True, True]))            # pruning keeps the survivors' anchors
    assert g.keyframe_ids.tolist() == [0, 3]
    corr = pose_from_quat_trans(np.array([math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]), np.array([0.0, 0.0, 0.5]))
    assert g.move_with_keyframes({3: corr}) == 1
    assert torch.allclose(g.means, torch.tensor([[0.0, 1.0, 0.0], [0.0, 0.0, 1.5]]), atol=1e-6)
    g.move_with_keyframes({0: corr})                     # 90 deg about z: (0, 1, 0) -> (-1, 0, 0), lifted 0.5
    assert torch.allclose(g.means[0], torch.tensor([-1.0, 0.0, 0.5]), atol=1e-6)


def test_corrections_reach_frame_poses_keyframes_and_gaussians():
    store = KeyframeStore(cache_in_memory=4)
    img = np.zeros((4, 4, 3), np.uint8)
    for slot in range(3):                                 # keyframes at frames 0, 5, 10 along x
        p = np.eye(4)
        p[0, 3] = 0.1 * slot
        store.add(frame_index=5 * slot, stamp_ns=slot, world_from_camera=p, rgb=img, depth_m=np.zeros((4, 4)))
    frame_poses = []
    for f in range(12):
        p = np.eye(4)
        p[0, 3] = 0.02 * f
        frame_poses.append(p)
    g = GaussianMap(backend="torch")
    for slot in range(3):
        g.add(torch.tensor([[0.1 * slot, 1.0, 0.0]]), torch.ones(1, 3), torch.zeros(1, 1), torch.zeros(1), keyframe=slot)
    slam = SimpleNamespace(keyframes=store, poses=frame_poses, frame_indices=list(range(12)),
                           _previous=(frame_poses[-1], "pyramid"), gaussians=g)
    kept = store.get(2)                                   # a cached keyframe sees the move too
    new = {1: store.poses[1].copy(), 2: store.poses[2].copy()}
    new[1][1, 3] = 0.1                                    # keyframe 1 moves 10 cm in y, keyframe 2 20 cm
    new[2][1, 3] = 0.2
    apply_corrections(slam, new)
    y = np.array([p[1, 3] for p in slam.poses])
    assert np.allclose(y[:6], [0, 0, 0, 0, 0, 0.1]) or np.allclose(y[:5], 0)
    assert np.allclose(y[5:11], [0.1, 0.12, 0.14, 0.16, 0.18, 0.2])   # interpolated between keyframes 1 and 2
    assert np.isclose(y[11], 0.2)                         # after the last keyframe: its correction
    assert np.isclose(kept.world_from_camera[1, 3], 0.2) and np.isclose(store.poses[1][1, 3], 0.1)
    assert slam._previous[0] is slam.poses[-1] and slam._previous[1] == "pyramid"
    assert torch.allclose(g.means[:, 1], torch.tensor([1.0, 1.1, 1.2]))


def test_loop_record_and_corrected_keyframe_poses_round_trip_through_the_map(tmp_path, revisit):
    from mapstore import Intrinsics

    intr = Intrinsics(width=W, height=H, fx=revisit.intr.fx, fy=revisit.intr.fy, cx=revisit.intr.cx,
                      cy=revisit.intr.cy)
    record = {"loops": [{"slot": 29, "match": 0, "rms_m": 0.004, "inlier_fraction": 0.9, "photometric": 0.01,
                         "correction_m": 0.08, "global_guess": False}], "refused": 2, "optimisations": 1}
    moved = revisit.gt[1].copy()
    out = tmp_path / "m.map"
    with MapWriter.create(out, intrinsics=intr) as w:
        for k in range(2):
            w.add_keyframe(frame_index=k, stamp_ns=k, world_from_camera=revisit.drifted[k], rgb=np.zeros((H, W, 3), np.uint8),
                           depth_m=revisit.frames[k][1])
        w.set_keyframe_pose(1, moved)
        w.set_frame_poses(np.arange(2), np.stack([revisit.drifted[0], moved]))
        w.set_metrics({"loop_closure": record})
    m = open_map(out)
    assert m.metrics["loop_closure"] == record
    assert np.allclose(m.keyframe_pose(1), moved) and np.allclose(m.keyframe_pose(0), revisit.drifted[0])
    assert np.allclose(m.frame_poses().world_from_camera[1], moved)
    assert verify(out).ok


def test_overlap_scoring_is_bounded_and_agrees_with_the_reference():
    """Long logs: only keyframes that can see the view are scored, at most max_scored of them, and those scores
    are the reference's; below the cap nothing changes at all."""
    scene = make_scene("office", seed=0)
    intr = intrinsics_for(width=W, height=H)
    poses = camera_trajectory(scene, 1500, "laps")
    frame = 1499
    depth = Renderer(scene).cast(poses[frame], intr).depth_m
    few, many = KeyframeStore(max_scored=1000), KeyframeStore(max_scored=20)
    for store in (few, many):
        store.poses = [poses[k] for k in range(0, frame, 5)]   # 300 keyframes, 5 laps (poses are all it scores)
    ref = few.overlap_scores_reference(depth, poses[frame], intr, samples=512)
    assert np.array_equal(few.overlap_scores(depth, poses[frame], intr, samples=512), ref)   # the cone test is exact
    capped = many.overlap_scores(depth, poses[frame], intr, samples=512)
    scored = capped > 0
    assert 0 < scored.sum() <= 20 < (ref > 0).sum()
    assert np.array_equal(capped[scored], ref[scored])
    # the cap keeps the keyframes that see the view best: every one seeing >= 0.7 of it on some lap is kept
    assert (capped >= 0.7).sum() >= min(20, (ref >= 0.7).sum()) and ref.max() == capped.max()


LOOP_BUILD = """
[tracking]
iterations = 30
[mapping]
iterations = 10
every_n_frames = 2
[keyframes]
every_n_frames = 3
[loop]
enabled = true
min_gap_keyframes = 2
cooldown_keyframes = 0
min_similarity = 0.0
"""


def test_mapper_build_with_loop_closure_stores_the_loops_and_the_corrected_keyframe_poses(tmp_path):
    """The whole build with [loop] on: a 10-frame log whose keyframe 3 sees what keyframe 0 saw; the map records the
    loop and its keyframe poses are the corrected frame poses."""
    import json

    import mapper.ingest as ingest
    from mapper.cli import main
    from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory

    intr = default_intrinsics(48, 36)
    poses = trajectory(10, step_m=0.01)
    log = tmp_path / "loop.mcap"
    with ingest.LogWriter(log) as w:
        w.write_camera_info(intr, stamp_ns=0)
        for i, pose in enumerate(poses):
            rgb, depth = render_frame(pose, intr)
            w.write_frame(stamp_ns=(i + 1) * 33_333_333, rgb=rgb, depth_m=depth, world_from_camera=pose)
    cfg = tmp_path / "loop.toml"
    cfg.write_text(LOOP_BUILD)
    out = tmp_path / "loop.map"
    torch.set_num_threads(1)
    assert main(["build", str(log), "--out", str(out), "--config", str(cfg), "--json"]) == 0
    m = open_map(out)
    record = m.metrics["loop_closure"]
    assert record["loops"] and all(lp["match"] <= lp["slot"] - 2 for lp in record["loops"])
    fp = m.frame_poses()
    by_frame = dict(zip(fp.frame_indices.tolist(), fp.world_from_camera))
    for k, kf in enumerate(m.keyframes):
        assert np.allclose(m.keyframe_pose(k), by_frame[kf.frame_index], atol=1e-9)
    assert m.metrics["ate_rmse_cm"] < 1.0
    assert verify(out).ok
    assert json.loads(json.dumps(record)) == record


def test_a_refused_place_gets_no_fpfh_retries_until_its_cooldown_ends(revisit, monkeypatch):
    import mapper.slam._loop as loop_module

    rv = revisit
    closer = _closer(min_gap_keyframes=1, refusal_cooldown_keyframes=3, refusal_radius_keyframes=1)
    _feed(closer, rv, 15)
    pyr = lambda k: rv.frames[k][2]  # noqa: E731
    retried = []                          # (slot, match) given FPFH + RANSAC guesses
    never = SimpleNamespace(converged=False, ok=False)
    monkeypatch.setattr(loop_module, "align", lambda source, ref, guess, cfg: never)   # no guess converges
    monkeypatch.setattr(loop_module, "motion_hypotheses",
                        lambda source, ref, cfg, seed: retried.append((slot, ref)) or [])
    poses = [rv.drifted[0].copy() for _ in range(16)]   # the tracker believes every keyframe stands at keyframe 0
    by_slot = {}
    for slot in range(4, 9):
        before = (closer.verifications, len(retried))
        assert closer.detect(slot, poses, pyr, pyr(slot)) is None
        by_slot[slot] = (closer.verifications - before[0], len(retried) - before[1])
    assert all(v == closer.config.max_candidates for v, _ in by_slot.values())   # every candidate still verified
    assert all(r <= 1 for _, r in by_slot.values())      # FPFH retries: one candidate per keyframe at most
    assert by_slot[4][1] == 1 and by_slot[5][1] == 0     # the next keyframe sees the refused place: no retries
    assert closer.refused == 2 * 5


def test_the_end_of_log_solve_moves_every_keyframe_and_gaussian_onto_the_joint_optimum(revisit):
    """`LoopCloser.finish` (SplatSlam.finish_loops): once a loop has closed, one optimisation of every keyframe
    over every edge, keyframe 0 fixed; keyframe poses, frame poses and Gaussians move with it. Nothing happens
    while no loop has closed."""
    rv = revisit
    last = len(rv.gt) - 1
    closer = _closer()
    _feed(closer, rv, last)
    store = KeyframeStore(cache_in_memory=4)
    img = np.zeros((H, W, 3), np.uint8)
    for k in range(last + 1):
        store.add(frame_index=k, stamp_ns=k, world_from_camera=rv.drifted[k].copy(), rgb=img, depth_m=rv.frames[k][1])
    g = GaussianMap(backend="torch")
    for k in range(last + 1):
        g.add(torch.tensor(rv.drifted[k][None, :3, 3], dtype=torch.float32), torch.ones(1, 3), torch.zeros(1, 1),
              torch.zeros(1), keyframe=k)
    slam = SimpleNamespace(keyframes=store, poses=[p.copy() for p in rv.drifted], frame_indices=list(range(last + 1)),
                           _previous=None, gaussians=g, _keyframe_pyramid=lambda k: rv.frames[k][2])
    assert closer.finish(slam) is None and np.array_equal(store.poses[last], rv.drifted[last])
    loop = closer.detect(last, rv.drifted, lambda k: rv.frames[k][2], rv.frames[last][2])
    assert loop is not None and loop.match > 0
    closer.optimise(rv.drifted, loop, lambda k: rv.frames[k][2])    # keeps the loop edge, moves nothing here
    corr = closer.finish(slam)
    assert set(corr) == set(range(last + 1)) and all(e.information is not None for e in closer.edges)
    np.testing.assert_allclose(store.poses[0], rv.drifted[0], atol=1e-9)
    joint, _ = optimise_pose_graph({k: rv.drifted[k] for k in range(last + 1)}, closer.edges, closer.config, reference=0)
    for k in range(last + 1):
        np.testing.assert_allclose(store.poses[k], joint[k], atol=1e-6)
        np.testing.assert_allclose(slam.poses[k], joint[k], atol=1e-6)
        np.testing.assert_allclose(g.means[k].numpy(), joint[k][:3, 3], atol=1e-5)
    assert np.linalg.norm(store.poses[last][:3, 3] - rv.drifted[last][:3, 3]) > 0.02        # the revisit moved
    assert ate_rmse_cm(np.stack(store.poses), rv.gt) < 0.9 * ate_rmse_cm(np.stack(rv.drifted), rv.gt)


def test_keyframes_older_than_the_window_that_its_edges_reach_stay_put_and_hold_it(revisit):
    """On a long log the tracker re-aligns to a lap older than max_gap_keyframes. Those keyframes are not in the
    window, but their edges take part, with the keyframes held where they are. Here every keyframe from 1 on sits 4
    cm off keyframe 0 (a window that once moved away from it), the window starts at keyframe 1 and is held there,
    and the tracker's true re-alignment of keyframe last - 1 to keyframe 0 pulls the window back towards keyframe 0."""
    rv = revisit
    last = len(rv.gt) - 1
    shift = np.eye(4)
    shift[:3, 3] = [0.04, 0.0, -0.02]
    poses = [rv.drifted[0]] + [shift @ p for p in rv.drifted[1:]]
    probe = _closer()
    _feed(probe, rv, last)
    loop = probe.detect(last, poses, lambda k: rv.frames[k][2], rv.frames[last][2])
    assert loop is not None and loop.match > 0
    closer = _closer(max_gap_keyframes=last - loop.match)      # the window starts at loop.match: keyframe 0 is older
    _feed(closer, rv, last)
    assert closer.detect(last, poses, lambda k: rv.frames[k][2], rv.frames[last][2]) == loop
    true_rel = invert_pose(rv.gt[0]) @ rv.gt[last - 1]
    closer.add_tracker_edge(last - 1, 0, true_rel)
    new, pruned = closer.optimise(poses, loop, lambda k: rv.frames[k][2])
    assert not pruned and min(new) == loop.match and 0 not in new     # keyframe 0 stays where it is
    np.testing.assert_allclose(new[loop.match], poses[loop.match], atol=1e-6)   # and so does the fixed keyframe
    rel_err = lambda p: np.linalg.norm((invert_pose(true_rel) @ invert_pose(poses[0]) @ p)[:3, 3])  # noqa: E731
    assert rel_err(new[last - 1]) < 0.35 * rel_err(poses[last - 1]), (rel_err(new[last - 1]),
                                                                      rel_err(poses[last - 1]))
